"""Typed values of a TOML table with errors that name the key and what is allowed (the
``[model]`` table of a user's structure, docs/structure.md). Numeric ranges are the declared
ranges of :func:`telewing.geometry.settings.setting`, tested by ``outside_range``."""

from __future__ import annotations

import numpy as np

from ..config import ConfigError
from ..geometry.settings import allowed_range, outside_range

#: Largest deviation of a direction of travel or tie from unit length.
UNIT_TOL = 1e-9


def type_name(value) -> str:
    return {bool: "boolean", int: "integer", float: "float", str: "string", list: "array",
            dict: "table"}.get(type(value), type(value).__name__)


def table_keys(where: str, table, allowed) -> dict:
    if not isinstance(table, dict):
        raise ConfigError(f"{where} must be a table, got {type_name(table)}")
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise ConfigError(f"{where}: unknown key {unknown[0]!r}; allowed keys: "
                          f"{', '.join(allowed)}")
    return table


def int_value(where: str, value, meta=None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(f"{where} must be an integer, got {type_name(value)} {value!r}")
    if meta is not None and outside_range(value, meta):
        raise ConfigError(f"{where} = {value} is outside the allowed range "
                          f"{allowed_range(meta)}")
    return value


def number_value(where: str, value, meta) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{where} must be a number, got {type_name(value)} {value!r}")
    if outside_range(float(value), meta):
        unit = "" if meta["unit"] == "-" else f" {meta['unit']}"
        raise ConfigError(f"{where} = {value:g}{unit} is outside the allowed range "
                          f"{allowed_range(meta)}{unit}")
    return float(value)


def string_value(where: str, value, choices=None) -> str:
    if not isinstance(value, str):
        raise ConfigError(f"{where} must be a string, got {type_name(value)} {value!r}")
    if choices is not None and value not in choices:
        raise ConfigError(f"{where} = {value!r} is not one of "
                          f"{', '.join(repr(c) for c in choices)}")
    return value


def vector_value(where: str, value, unit: bool) -> tuple[float, float, float]:
    if (not isinstance(value, list) or len(value) != 3
            or any(isinstance(v, bool) or not isinstance(v, int | float) for v in value)):
        raise ConfigError(f"{where} must be an array of 3 numbers, got {value!r}")
    v = np.array(value, dtype=float)
    if not np.all(np.isfinite(v)):
        raise ConfigError(f"{where} = {value!r} must be finite")
    if unit and abs(np.linalg.norm(v) - 1.0) > UNIT_TOL:
        raise ConfigError(f"{where} = {value!r} must be a unit vector (length "
                          f"{np.linalg.norm(v):.6g}, allowed 1 within {UNIT_TOL:g})")
    return tuple(float(x) for x in v)


def bool_value(where: str, value) -> bool:
    if not isinstance(value, bool):
        raise ConfigError(f"{where} must be a boolean (true or false), got {type_name(value)}")
    return value
