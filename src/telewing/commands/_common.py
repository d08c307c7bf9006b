"""Helpers shared by the subcommands: error exit, the output folder and the configuration
that command-line flags describe."""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Mapping
from pathlib import Path

from ..config import ConfigError


def fail(prog: str, message: str) -> int:
    """Print ``prog: error: message`` on stderr and return the bad-input exit code 2."""
    print(f"{prog}: error: {message}", file=sys.stderr)
    return 2


def make_out_dir(path) -> tuple[Path, str | None]:
    """Create the output folder; returns it and an error message (None when it worked)."""
    out_dir = Path(path)
    if out_dir.exists() and not out_dir.is_dir():
        return out_dir, f"--out {out_dir} exists and is not a directory"
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return out_dir, f"cannot create --out {out_dir}: {exc}"
    return out_dir, None


def config_from_flags(flags: Mapping[str, tuple[str, str, object]]):
    """The study :class:`~telewing.config.Config` that command-line values describe.

    Parameters
    ----------
    flags : mapping of str to (table, key, value)
        ``"--population": ("identification", "n_particles", 50)``: each flag's value under the
        configuration file's table and key, in the file's units (mm, MPa, km, deg).

    Returns
    -------
    Config
        Validated exactly as a study file (:func:`telewing.config.config_from_dict`).

    Raises
    ------
    ValueError
        The configuration's message, prefixed with the flag whose setting it names.
    """
    from ..config import config_from_dict

    data: dict[str, dict] = {}
    for table, key, value in flags.values():
        data.setdefault(table, {})[key] = value
    try:
        return config_from_dict(data)
    except ConfigError as exc:
        text = str(exc)
        named = [flag for flag, (table, key, _) in flags.items() if f"[{table}] {key}" in text]
        raise ValueError(f"{named[0]}: {text}" if named else text) from None


def check_writable(folder: Path) -> None:
    """Create the run folder and check that a file can be written in it.

    Raises
    ------
    ConfigError
        Naming the folder and the reason; a folder this call created is removed again.
    """
    created = []
    try:
        for parent in reversed([folder, *folder.parents]):
            if not parent.exists():
                parent.mkdir()
                created.append(parent)
        if not folder.is_dir():
            raise NotADirectoryError(f"{folder} is not a folder")
        fd, probe = tempfile.mkstemp(prefix=".telewing-probe.", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        for path in reversed(created):
            try:
                path.rmdir()
            except OSError:
                pass
        raise ConfigError(f"--out {folder}: the output folder cannot be written: "
                          f"{exc.strerror or exc}") from None


def check_run_folder(folder: Path, force: bool = False) -> None:
    """Refuse a folder that is not a telewing run folder
    (:func:`telewing.study.outputs.is_run_folder`) unless ``force``.

    Raises
    ------
    ConfigError
        Naming the folder and ``--force``.
    """
    from ..study.outputs import MANIFEST, is_run_folder

    if force or not folder.is_dir() or is_run_folder(folder):
        return
    raise ConfigError(f"--out {folder} is not a telewing run folder (it holds other files and "
                      f"no {MANIFEST} or cache/): choose a new or empty folder, or use --force "
                      f"to write into it anyway")
