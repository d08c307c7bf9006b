"""``telewing contact MODEL.toml``: the contact reference of a user's structure described by the
file's ``[model]`` table (docs/structure.md, "telewing contact and telewing identify").

Reads the deck (:func:`telewing.structure.read_structure`), places the moving parts at the
position (``--position MM``, default the first of ``[model] positions_mm``), solves the static
case under the structure's load with hard frictionless contact and the modes about the loaded or
the touching state with their classes (:func:`telewing.structure.chain.contact_reference`), and
writes the files of the wing's ``telewing contact`` (:mod:`telewing.io.contact_files`).

Also the flag handling both commands share for a ``[model]`` file: the wing's own flags are
refused (:func:`refuse_wing_flags`), the others override the file's settings and are validated
as the file's keys (:func:`model_settings`), and the deck's unsupported cards are the message of
``telewing run`` (:func:`read_user_structure`). Exit codes: 0 done, 2 bad input, 1 the active set
did not converge (the last state is written).
"""

from __future__ import annotations

import copy
import re
import sys
import time
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path

from ..config import ConfigError
from ._common import fail, make_out_dir
from ._shared import done, interface_lines, iteration_lines, labelled, stage

PROG = "telewing contact"
#: The wing's flags of ``telewing contact`` (argparse dest -> flag), refused with MODEL.toml.
WING_FLAGS = {"preset": "--preset", "extension": "--extension",
              "chordwise_limiter": "--chordwise-limiter", "spanwise_lock": "--spanwise-lock"}


def refuse_wing_flags(args, flags: Mapping[str, str]) -> None:
    """Refuse the wing's flags with a ``[model]`` file.

    Parameters
    ----------
    args : argparse.Namespace
        A flag counts as given when its attribute is neither None nor empty.
    flags : mapping of str to str
        argparse dest -> the flag's spelling.

    Raises
    ------
    ConfigError
        Naming the first flag given.
    """
    for dest, flag in flags.items():
        if getattr(args, dest, None) not in (None, (), []):
            hint = ("; the morph position of a [model] structure is --position MM"
                    if flag == "--extension" else "")
            raise ConfigError(f"{flag} applies to the built-in wing only, not to a [model] "
                              f"file ({args.model}): the file describes the structure "
                              f"(docs/structure.md){hint}")


#: A command-line value for a ``[model]`` key: (flag, section, key, value); see
#: :func:`model_settings`.
Override = tuple[str, str | None, str, object]


def _flag_named(text: str, flags: Sequence[Override]) -> str | None:
    """The flag whose key the settings' message names: ``[model.<section>] <key>`` first, else
    the key as a word that is not another table's key (``n_modes = 2`` in a message about
    ``n_correlation_modes``, not ``[model.flutter] n_modes``)."""
    given = [(flag, section, key) for flag, section, key, value in flags if value is not None]
    for flag, section, key in given:
        if f"[model{'' if section is None else '.' + section}] {key}" in text:
            return flag
    for flag, _, key in given:
        if re.search(rf"(?<!\] )(?<![\w.]){re.escape(key)}(?!\w)", text):
            return flag
    return None


def model_settings(path, flags: Sequence[Override], prog: str):
    """The :class:`~telewing.structure.settings.StructureSettings` of a ``[model]`` file with
    command-line values in place of the file's.

    Parameters
    ----------
    path : str or Path
        The TOML file; its ``[model]`` table is read by
        :func:`telewing.structure.model_settings_from_toml` (the deck relative to the file).
    flags : sequence of (flag, section, key, value)
        ``("--population", "identification", "n_particles", 6)``: the flag's value under
        ``[model.<section>]`` (``[model]`` itself for section None) and key, in the file's
        units (mm, mm^2). None: not given. A callable value is called with the file's value
        (None when absent) and returns the value to use.
    prog : str
        The command (named in the message for a file without ``[model]``).

    Returns
    -------
    StructureSettings
        Validated as the file (same ranges and messages).

    Raises
    ------
    ConfigError
        The file cannot be read, has no ``[model]`` table, or a value is outside its range:
        the message is prefixed with the flag whose value it names.
    """
    from ..structure import model_settings_from_toml

    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the file: {exc.strerror or exc}") from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ConfigError(f"{path}: not a TOML file: {exc}") from None
    if "model" not in data:
        raise ConfigError(f"{path} has no [model] table: `{prog} MODEL.toml` needs a user's "
                          f"structure described by a [model] table (docs/structure.md); the "
                          f"built-in wing needs no file (`{prog} --preset P`)")
    table = copy.deepcopy(data["model"])
    if isinstance(table, dict):
        for _, section, key, value in flags:
            if value is None:
                continue
            target = table if section is None else table.setdefault(section, {})
            if isinstance(target, dict):
                target[key] = value(target.get(key)) if callable(value) else value
    try:
        return model_settings_from_toml(table, path.parent)
    except ConfigError as exc:
        flag = _flag_named(str(exc), flags)
        raise ConfigError(f"{flag}: {exc}" if flag else str(exc)) from None


def read_user_structure(settings, path):
    """Read the deck of ``settings`` and build the structure
    (:func:`telewing.structure.read_structure`).

    Raises
    ------
    ConfigError
        For cards telewing cannot represent (the message of ``telewing run``, with the
        ``[model] ignore`` line: :func:`telewing.commands.run_structure.unsupported_text`), a
        set the deck does not have, or pyNastran missing.
    """
    from ..io.nastran.bulk_fields import UnsupportedCardsError
    from ..structure import read_structure
    from .run_structure import unsupported_text

    try:
        return read_structure(settings)
    except UnsupportedCardsError as exc:
        raise ConfigError(f"{path}: [model] bdf: {unsupported_text(exc)}") from None
    except (ValueError, ImportError) as exc:
        raise ConfigError(f"{path}: {exc}") from None


def _surface(load) -> str:
    return load.surface.key or f"{len(load.surface.faces)} element faces"


def deck_record(path, settings, position_m: float) -> dict:
    """What a summary records of the structure: the TOML file, the deck, its units, the
    position [mm], the load (its deck set, or its pressure [Pa] and face set) and the axes of
    the mode classes."""
    load = settings.load
    axes = "xyz"
    return {"model": str(path), "bdf": str(settings.bdf_path), "units": settings.units,
            "position_mm": 1e3 * position_m,
            "load": ({"load_set": load.load_id} if load.load_id is not None else
                     {"pressure_pa": load.pressure_pa, "surface": _surface(load)}),
            "normal_axis": axes[settings.normal_axis], "span_axis": axes[settings.span_axis]}


def load_text(settings) -> str:
    """The structure's load in words: its deck set or its pressure [Pa] and face set."""
    load = settings.load
    if load.load_id is not None:
        return f"load set {load.load_id}"
    return f"{load.pressure_pa:g} Pa on {_surface(load)}"


def run_structure(args) -> int:
    """``telewing contact MODEL.toml`` (``args`` of :mod:`telewing.commands.contact`); exit code
    (2 bad input, 1 no convergence of the active set, 0 success)."""
    n_modes = args.modes
    try:
        refuse_wing_flags(args, WING_FLAGS)
        settings = model_settings(args.model, [
            ("--position", None, "positions_mm",
             None if args.position is None else [args.position]),
            ("--modes", None, "n_modes", n_modes),
            # the correlation's count does not apply here; it must not exceed --modes
            ("--modes", None, "n_correlation_modes", None if n_modes is None else
             lambda v: min(v, n_modes) if isinstance(v, int) else n_modes),
            ("--base-state", None, "base_state", args.base_state),
        ], PROG)
    except ConfigError as exc:
        return fail(PROG, str(exc))

    from ..io.contact_files import (
        contact_record,
        interface_rows,
        write_contact_files,
        write_contact_json,
    )
    from ..structure.chain import contact_reference

    timings: dict[str, float] = {}
    t = stage(1, 4, f"reading the deck {settings.bdf_path} ({settings.units}), assembling K "
                    f"and M")
    try:
        structure = read_user_structure(settings, args.model)
    except ConfigError as exc:
        return fail(PROG, str(exc))
    timings["deck"] = done(t, f": {structure.bulk.mesh.n_nodes} nodes, "
                              f"{structure.dofmap.n_dofs} DOFs, "
                              f"{structure.moving_nodes.size} moving nodes")
    out_dir, error = make_out_dir(args.out)
    if error:
        return fail(PROG, error)

    position_m = settings.positions_m[0]
    t = stage(2, 4, f"placing the moving parts at {1e3 * position_m:g} mm: contact pairing, "
                    f"supports, load")
    state = structure.at_position(position_m)
    n_slave = sum(c.slave_nodes.size for c in state.couplings.values())
    timings["position"] = done(t, f": {n_slave} contact slave nodes in "
                                  f"{len(state.couplings)} interfaces")

    t = stage(3, 4, f"static case ({load_text(settings)}), active set; {settings.n_modes} "
                    f"modes about the {settings.base_state} state")
    ref = contact_reference(state, raise_on_failure=False)
    sol, modes, classes = ref.static, ref.modes, ref.classes
    status = 0 if sol.converged else 1
    timings["static"], timings["modes"] = ref.seconds["static_s"], ref.seconds["modes_s"]
    done(t, f": {len(sol.history)} iterations, "
            f"{'converged' if sol.converged else 'NOT converged'} (static "
            f"{timings['static']:.1f} s, modes {timings['modes']:.1f} s)")
    if status:
        print(f"{PROG}: warning: the contact active set did not converge in "
              f"{len(sol.history)} iterations; writing the last state", file=sys.stderr)
    for note in sol.notes:
        print(f"      {note}")
    for line in iteration_lines(sol.history):
        print(line)
    modes_text = labelled(modes.frequencies_hz, classes.classes)
    print(f"      modes: {', '.join(modes_text[:6])}{' ...' if modes.n_modes > 6 else ''}")

    t = stage(4, 4, f"writing files to {out_dir}")
    written = write_contact_files(out_dir, state.mesh, state.dofmap, state.couplings, sol,
                                  modes, classes, ref.base_state)
    timings["writing"] = time.perf_counter() - t
    record = contact_record(
        state.dofmap, state.couplings, sol, modes, classes,
        **deck_record(args.model, settings, position_m), n_nodes=int(state.mesh.n_nodes),
        n_dofs=int(state.dofmap.n_dofs), base_state=ref.base_state, timings_s=timings)
    written.append(write_contact_json(out_dir / "contact_summary.json", record))
    done(t)

    for line in interface_lines(interface_rows(state.couplings, sol)):
        print(line)
    print(f"largest displacement {1e3 * ref.max_displacement_m:.4g} mm")
    print(f"modes ({ref.base_state} base state, backend {modes.backend}): "
          + ", ".join(modes_text))
    for path in written:
        print(f"wrote {path}")
    return status
