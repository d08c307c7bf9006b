"""The result files of a user's structure (docs/structure.md, "telewing run").

Engineering units at the boundary (mm, MPa, Hz, m/s, percent), every field naming its unit;
every file written atomically (:func:`telewing.io.files.write_atomic`; the VTU files through
:func:`telewing.io.vtu.write_vtu`). The objects come from :mod:`telewing.structure`
(``ChainResult``, ``UserStructure``); this module reads their attributes and imports nothing
from it.

=====================  ==================================================================
file                   content
=====================  ==================================================================
summary.json           :func:`structure_record`: deck, units, model size, every stage's
                       figures, per position the rods' check against the contact there
                       (:func:`position_check_records`), the flutter rows, warnings, which
                       stages were reused
flutter.csv            one row per position (:data:`FLUTTER_COLUMNS`); empty flutter fields
                       and ``status`` = ``no flutter below V_max`` where no crossing in the
                       speed range counts as flutter
frequencies.csv        every mode of the contact reference (first position) and of the rod
                       model at every position: model, position [mm], mode, frequency [Hz],
                       class
correlation.json       :func:`telewing.io.identify_files.correlation_record`
mac.csv                :func:`telewing.io.identify_files.mac_csv_text`
convergence.csv        :func:`telewing.io.identify_files.convergence_csv_text`
static_error.csv       :func:`telewing.io.identify_files.static_error_csv_text`
vtu/reference_p<mm>    the first position: static fields of both models, the contact state,
                       the reference's modes
vtu/equivalent_p<mm>   every position: the mesh there with the rods as line cells, the rod
                       model's static field and modes
=====================  ==================================================================

:func:`deck_digest` is the SHA-256 of the deck's bytes and of the INCLUDE files it names: the
cache key of the stages that read the deck (:mod:`telewing.study.structure_runner`).
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
import re
from pathlib import Path

import numpy as np

from ..equivalence.rods import rod_block
from ..equivalence.states import ACCURACY_BOUNDS
from ..fem.mesh import Mesh
from .identify_files import correlation_record, rod_statistics_record, write_json
from .study_files import (  # the study's rounding of numbers in JSON
    NO_FLUTTER,
    WARNING_SEPARATOR,
    _list,
    _num,
    check_record,
    crossing_records,
    hump_note,
    mode_class_rows,
    point_validity_note,
)
from .vtu import write_vtu

#: The result file of a structure run (written last: a run folder with it is complete).
STRUCTURE_SUMMARY = "summary.json"

#: Columns of ``flutter.csv``, one row per position.
FLUTTER_COLUMNS = ("position_mm", "flutter_speed_mps", "flutter_mach", "flutter_frequency_hz",
                   "flutter_mode", "coupled_modes", "status", "max_speed_mps", "density_kgm3",
                   "sound_speed_mps", "altitude_m", "humps", "valid", "warnings")

#: Columns of ``frequencies.csv``.
FREQUENCY_COLUMNS = ("model", "position_mm", "mode", "frequency_hz", "class")

#: INCLUDE statements of a deck (the file name in quotes or bare).
_INCLUDE = re.compile(r"^\s*include\s+'?([^'\s]+)'?", re.IGNORECASE | re.MULTILINE)


def deck_digest(path) -> str:
    """SHA-256 (hex) of a deck's bytes and, in the order they appear, of the INCLUDE files it
    names (recursively; a name is relative to the including file's folder; a file that is
    not found counts by its name, so that the reader's own error reports it)."""
    sha = hashlib.sha256()
    seen: set[Path] = set()

    def add(p: Path) -> None:
        p = p.resolve()
        if p in seen:
            return
        seen.add(p)
        data = p.read_bytes()
        sha.update(len(data).to_bytes(8, "little"))
        sha.update(data)
        for name in _INCLUDE.findall(data.decode("latin-1")):
            target = p.parent / name
            if target.is_file():
                add(target)
            else:
                sha.update(f"missing INCLUDE {name}".encode())

    add(Path(path))
    return sha.hexdigest()


def position_tag(position_m: float) -> str:
    """The tag of a position in file names: ``p<mm>`` (``p40``, ``p-12.5``; ten significant
    digits, so that positions that differ get different names)."""
    return f"p{1e3 * float(position_m):.10g}"


# ----------------------------------------------------------------------------- the records


def flutter_rows(result) -> list[dict]:
    """One row per position of a ``ChainResult`` with ``[model.aero]`` (empty without): the
    columns of :data:`FLUTTER_COLUMNS` plus ``crossings`` (every crossing of g = 0 from below,
    :func:`telewing.io.study_files.crossing_records`) and ``divergence_speeds_mps``.

    ``coupled_modes``: 1-based modes participating in the flutter crossing, largest first;
    ``valid``: the point lies in piston theory's Mach range
    (:func:`telewing.io.study_files.point_validity_note`); ``altitude_m`` is None when the air
    state was given as a density and a speed of sound.
    """
    rows = []
    for fl in result.flutter:
        p, air = fl.points, fl.condition
        has = p.has_flutter
        note, humps = point_validity_note(p), hump_note(p)
        rows.append({
            "position_mm": _num(1e3 * fl.position_m),
            "flutter_speed_mps": _num(p.flutter_speed_mps) if has else None,
            "flutter_mach": _num(p.flutter_mach) if has else None,
            "flutter_frequency_hz": _num(p.flutter_frequency_hz) if has else None,
            "flutter_mode": p.flutter_mode + 1 if has else None,
            "coupled_modes": [m + 1 for m in p.participating_modes()],
            "status": "flutter" if has else NO_FLUTTER,
            "max_speed_mps": _num(p.max_speed_mps),
            "density_kgm3": _num(air.density_kgm3),
            "sound_speed_mps": _num(air.sound_speed_mps),
            "altitude_m": _num(air.altitude_m),
            "humps": p.n_humps,
            "valid": note is None,
            "warnings": list(fl.warnings) + [w for w in (note, humps) if w is not None],
            "crossings": crossing_records(p),
            "divergence_speeds_mps": _list(p.divergence_speed_mps),
        })
    return rows


def _interfaces(result, settings) -> list[dict]:
    """Closed contact points of the reference per interface, with their share."""
    out = []
    for pair, iface in zip(settings.contact, result.reference.static.interfaces, strict=True):
        n = int(np.asarray(iface.closed).size)
        closed = int(np.count_nonzero(iface.closed))
        out.append({"name": pair.name, "n_contact_points": n, "n_closed": closed,
                    "closed_fraction": _num(closed / n if n else float("nan"))})
    return out


def _rods(state, settings) -> dict:
    return {pair.name: rod_statistics_record(rods.statistics())
            for pair, rods in zip(settings.contact, state.rod_sets, strict=True)}


def position_check_records(result, correlate_positions: bool = True) -> list:
    """Per position of a ``ChainResult``: its rod model against the contact reference of that
    position (:func:`telewing.io.study_files.check_record`: static error, paired frequencies
    and MAC, the accuracy bounds missed), or None for every position when
    ``correlate_positions`` is off. The first position's record is the identification's own
    correlation (``identified_here``)."""
    if not correlate_positions:
        return [None] * len(result.states)
    corr = result.correlation
    closed = [float(np.asarray(i.closed).mean()) for i in result.reference.static.interfaces]
    out = [check_record(corr, ACCURACY_BOUNDS.misses(corr), closed, result.states[0].n_rods,
                        True)]
    by_position = {round(c.position_m, 12): c for c in result.checks}
    for state in result.states[1:]:
        c = by_position.get(round(state.position_m, 12))
        out.append(None if c is None else check_record(c.correlation, c.misses,
                                                       c.closed_fraction, c.n_rods, False))
    return out


def contact_flutter_records(result) -> list:
    """Per position of a ``ChainResult``: the flutter point of the contact reference's own
    modes beside the rod model's (``ChainResult.reference_flutter``), or None where the run
    has none (no ``[model.aero]``, ``correlate_positions`` off).

    Each record: ``position_mm``, ``flutter_speed_mps``, ``flutter_mach``,
    ``flutter_frequency_hz`` (None without flutter below ``max_speed_mps``), ``coupled_modes``
    (1-based, largest first),
    ``rod_model_flutter_speed_mps`` and ``difference_percent`` (rods against the contact
    reference, 100 (V_rods / V_ref - 1); None unless both flutter)."""
    rods = {round(f.position_m, 12): f.points for f in result.flutter}
    contact = {round(f.position_m, 12): f.points for f in result.reference_flutter}
    out = []
    for state in result.states:
        key = round(state.position_m, 12)
        ref, eq = contact.get(key), rods.get(key)
        if ref is None:
            out.append(None)
            continue
        v_ref = float(ref.flutter_speed_mps) if ref.has_flutter else None
        v_eq = float(eq.flutter_speed_mps) if eq is not None and eq.has_flutter else None
        out.append({
            "position_mm": _num(1e3 * state.position_m),
            "flutter_speed_mps": _num(v_ref),
            "flutter_mach": _num(ref.flutter_mach) if ref.has_flutter else None,
            "flutter_frequency_hz": _num(ref.flutter_frequency_hz) if ref.has_flutter else None,
            "coupled_modes": [m + 1 for m in ref.participating_modes()],
            "max_speed_mps": _num(ref.max_speed_mps),
            "rod_model_flutter_speed_mps": _num(v_eq),
            "difference_percent": (_num(100.0 * (v_eq / v_ref - 1.0))
                                   if v_eq is not None and v_ref is not None else None),
        })
    return out


def structure_record(result, structure, *, deck_sha256: str, seconds: float,
                     reused: dict | None = None, wall_s: dict | None = None,
                     resumed_at: int | None = None) -> dict:
    """The JSON-ready record of a structure run (``summary.json``), engineering units.

    Parameters
    ----------
    result : ChainResult
        :func:`telewing.structure.chain.run_chain`'s result (or the cached runner's).
    structure : UserStructure
    deck_sha256 : str
        :func:`deck_digest` of the deck.
    seconds : float
        Wall time of the run [s].
    reused : dict of str to bool, optional
        Per stage whether it came from the run folder's cache.
    wall_s : dict of str to float, optional
        Wall time of each stage in this run [s].
    resumed_at : int, optional
        The swarm iteration this run resumed from (None: not resumed).

    Returns
    -------
    dict
        ``ChainResult.summary()`` (``reference``, ``identification``, ``correlation``,
        ``positions``, ``notes``: the figures of ``examples/sliding_plate/expected.json``)
        extended by: ``deck``, ``deck_sha256``, ``units``, ``model`` (nodes, elements,
        DOFs, blocks), ``flutter_settings`` (method, speeds, panels; None without
        ``[model.aero]``), ``reference.interfaces`` (closed points per interface),
        ``positions[].check`` (:func:`position_check_records`; None with ``[model]
        correlate_positions = false``), ``positions[].reference_flutter``
        (:func:`contact_flutter_records`),
        ``reference.mode_classes`` (every mode), ``identification`` (criterion, rod area,
        swarm, box, convergence curve, timings), ``correlation_record`` (every compared mode,
        the pairs, the MAC), ``bounds_missed``, per position ``mode_classes`` and ``rods``
        (per interface), ``flutter`` (:func:`flutter_rows`), ``warnings``, ``stages``.
    """
    from .. import __version__

    s = structure.settings
    summary = result.summary()
    summary.pop("checks")  # positions[].check has them, with every paired mode
    summary.pop("reference_flutter")  # positions[].reference_flutter, with the difference
    ref, ident, corr = result.reference, result.identification, result.correlation
    mesh = structure.bulk.mesh
    pso, box = ident.swarm.settings, ident.bounds
    summary["reference"].update({
        "base_state": ref.base_state,
        "static_converged": bool(ref.static.converged),
        "interfaces": _interfaces(result, s),
        "mode_classes": mode_class_rows(ref.classes, ref.modes.frequencies_hz),
        "seconds": {k: _num(v, 4) for k, v in ref.seconds.items()},
    })
    summary["identification"].update({
        "fitness_criterion": s.identification.measure,
        "rod_area_mm2": _num(1e6 * s.identification.area_m2),
        "swarm": {"n_particles": pso.n_particles, "n_iterations": pso.n_iterations,
                  "inertia_w": pso.inertia, "c1": pso.cognitive, "c2": pso.social,
                  "seed": pso.seed, "walls": pso.walls},
        "bounds": {"youngs_modulus_mpa": [1e-6 * v for v in box.youngs_modulus_pa],
                   "gap_mm": [1e3 * v for v in box.gap_m],
                   "length_coefficient": list(box.length_coefficient)},
        "n_evaluations": int(ident.swarm.n_evaluations),
        "history_best_fitness": _list(ident.swarm.history_best),
        "timings_s": {k: _num(v, 6) for k, v in ident.timings_s.items()},
    })
    summary["correlation_record"] = correlation_record(corr, ref.base_state)
    summary["bounds_missed"] = list(ACCURACY_BOUNDS.misses(corr))
    for row, state in zip(summary["positions"], result.states, strict=True):
        row["mode_classes"] = mode_class_rows(state.classes, state.modes.frequencies_hz)
        row["rods"] = _rods(state, s)
    checks = position_check_records(result, s.correlate_positions)
    contact = contact_flutter_records(result)
    for row, check, fl in zip(summary["positions"], checks, contact, strict=True):
        row["check"] = check
        row["reference_flutter"] = fl
    missed = {round(r["position_mm"], 6): (
        f"the rod model misses the accuracy bounds against the contact reference there: "
        f"{'; '.join(r['check']['bounds_missed'])}")
        for r in summary["positions"][1:] if r["check"] and r["check"]["bounds_missed"]}
    rows = flutter_rows(result)
    for r in rows:  # a flutter point of a position whose rods miss the bounds there
        if round(r["position_mm"], 6) in missed:
            r["warnings"].insert(0, missed[round(r["position_mm"], 6)])
    for row, fl in zip(summary["positions"], rows or [None] * len(result.states), strict=True):
        if fl is not None:
            row.update({k: fl[k] for k in ("flutter_mach", "coupled_modes", "status", "valid")})
    warnings = list(result.notes) + [f"position {r['position_mm']:g} mm: {w}" for r in rows
                                     for w in r["warnings"]]
    if not rows:  # no flutter points to carry them
        warnings += [f"position {p:g} mm: {w}" for p, w in missed.items()]
    for r in rows:  # every flutter point uses the identified rods: their warnings go with it
        r["warnings"] = list(result.notes) + r["warnings"]
    return {
        "telewing_version": __version__, "kind": "user structure",
        "deck": str(s.bdf_path), "deck_sha256": deck_sha256, "units": s.units,
        "seconds": round(float(seconds), 3),
        "model": {"n_nodes": int(mesh.n_nodes),
                  "n_elements": int(sum(b.n_elements for b in mesh.blocks)),
                  "n_dofs": int(structure.dofmap.n_dofs),
                  "n_moving_nodes": int(structure.moving_nodes.size),
                  "n_focus_nodes": int(np.asarray(structure.focus_nodes).size),
                  "blocks": [{"name": b.name, "kind": b.kind, "n_elements": int(b.n_elements)}
                             for b in mesh.blocks]},
        "positions_mm": [_num(1e3 * p) for p in s.positions_m],
        "n_modes": s.n_modes, "n_correlation_modes": s.n_correlation_modes,
        "correlate_positions": s.correlate_positions,
        "flutter_settings": None if s.aero is None else {
            "method": s.flutter.method, "n_modes": s.flutter.n_modes,
            "speed_min_mps": _num(s.flutter.speed_min_mps),
            "speed_max_mps": _num(s.flutter.speed_max_mps), "n_speeds": s.flutter.n_speeds,
            "n_span": s.aero.n_span, "n_chord": s.aero.n_chord, "airfoil": s.aero.airfoil,
            "moves": s.aero.moves},
        **summary,
        "flutter": rows,
        "warnings": warnings,
        "stages": {"reused": dict(reused or {}),
                   "wall_s": {k: _num(v, 4) for k, v in (wall_s or {}).items()},
                   "resumed_swarm_at_iteration": resumed_at},
    }


def finite(value):
    """``value`` (nested dicts, lists, tuples) with every non-finite float as None (JSON has no
    NaN)."""
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite(v) for v in value]
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    return value


def write_structure_summary(folder, record: dict) -> Path:
    """Write ``summary.json`` (:func:`structure_record`, non-finite numbers as null) into
    ``folder`` atomically; returns its path."""
    return write_json(Path(folder) / STRUCTURE_SUMMARY, finite(record))


# -------------------------------------------------------------------------------- the tables


def _csv_text(header, rows) -> str:
    """CSV text: floats with 10 significant digits, None as an empty field."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow(["" if v is None else f"{v:.10g}" if isinstance(v, float) else v
                         for v in row])
    return buf.getvalue()


def _flutter_cell(column: str, value):
    if column == "coupled_modes":
        return " ".join(str(m) for m in value)
    if column == "valid":
        return "true" if value else "false"
    if column == "warnings":
        return WARNING_SEPARATOR.join(value)
    return value


def flutter_csv_text(rows: list[dict]) -> str:
    """``flutter.csv`` of :func:`flutter_rows`: columns :data:`FLUTTER_COLUMNS`; empty fields
    where there is no value (no flutter, an air state without altitude), ``coupled_modes``
    space-separated, ``valid`` ``true`` / ``false``, ``warnings`` joined by ``"; "``."""
    return _csv_text(FLUTTER_COLUMNS, ([_flutter_cell(c, r[c]) for c in FLUTTER_COLUMNS]
                                       for r in rows))


def frequencies_csv_text(result) -> str:
    """``frequencies.csv``: every mode of the contact reference (``model`` = ``reference``, at
    the first position) and of the rod model at every position (``rod model``): position
    [mm], mode (from 1), frequency [Hz], class (docs/modal.md)."""
    def rows(model, position_m, modes, classes):
        return ((model, 1e3 * position_m, k + 1, float(f), classes.classes[k])
                for k, f in enumerate(modes.frequencies_hz))

    ref = result.reference
    out = list(rows("reference", ref.position_m, ref.modes, ref.classes))
    for s in result.states:
        out += rows("rod model", s.position_m, s.modes, s.classes)
    return _csv_text(FREQUENCY_COLUMNS, out)


# ----------------------------------------------------------------------------------- VTU


def mesh_at(structure, position_m: float, rod_blocks=()) -> Mesh:
    """The deck's mesh with the moving parts at ``position_m`` [m] (and extra blocks, the
    rods)."""
    mesh = structure.bulk.mesh
    return Mesh(structure.nodes_at(position_m), (*mesh.blocks, *rod_blocks), mesh.node_sets)


def _mode_fields(dofmap, modes) -> dict:
    shapes = dofmap.translations(modes.phi)
    return {f"mode_{k + 1}_{f:.3f}Hz": shapes[k] for k, f in enumerate(modes.frequencies_hz)}


def write_structure_vtus(folder, result, structure, couplings) -> list[Path]:
    """The VTU files of a structure run in ``folder/vtu`` (see the module notes).

    - ``reference_p<mm>.vtu``: the first position, point data ``u_reference_m`` and
      ``u_equivalent_m`` (static fields of both models [m]), ``contact_closed_<pair>``
      (1 on closed contact points) and ``contact_pressure_<pair>_pa`` [Pa], the reference's
      modes ``mode_<k>_<f>Hz`` (mass-normalised translations);
    - ``equivalent_p<mm>.vtu`` for every position: the mesh there plus one ``rod2`` block
      (VTK line cells) per interface, ``rods <pair>``, point data ``u_static_m`` and the rod
      model's modes. The rods are drawn between the nodes they join; the offset of the
      moving side by h exists for the rods' length only (docs/structure.md).

    Parameters
    ----------
    folder : path
    result : ChainResult
    structure : UserStructure
    couplings : sequence of MortarCoupling
        The pairs' couplings at the first position (``StructureState.couplings``), in the
        settings' order: their slave nodes carry the contact state.
    """
    out = Path(folder) / "vtu"
    out.mkdir(exist_ok=True)
    s, dofmap = structure.settings, structure.dofmap
    ref = result.reference
    fields = {"u_reference_m": dofmap.translations(ref.static.u),
              "u_equivalent_m": dofmap.translations(result.states[0].u)}
    for pair, coupling, iface in zip(s.contact, couplings, ref.static.interfaces, strict=True):
        closed = np.zeros(structure.bulk.mesh.n_nodes)
        pressure = np.zeros(structure.bulk.mesh.n_nodes)
        closed[coupling.slave_nodes] = np.asarray(iface.closed, float)
        pressure[coupling.slave_nodes] = iface.pressure_pa
        fields[f"contact_closed_{pair.name}"] = closed
        fields[f"contact_pressure_{pair.name}_pa"] = pressure
    fields.update(_mode_fields(dofmap, ref.modes))
    written = [write_vtu(out / f"reference_{position_tag(ref.position_m)}.vtu",
                         mesh_at(structure, ref.position_m), fields)]
    area = s.identification.area_m2
    for state in result.states:
        e = state.parameters.youngs_modulus_pa
        rods = [rod_block(r, e, area_m2=area, name=f"rods {pair.name}")
                for pair, r in zip(s.contact, state.rod_sets, strict=True) if r.n_rods]
        data = {"u_static_m": dofmap.translations(state.u), **_mode_fields(dofmap, state.modes)}
        written.append(write_vtu(out / f"equivalent_{position_tag(state.position_m)}.vtu",
                                 mesh_at(structure, state.position_m, rods), data))
    return written

