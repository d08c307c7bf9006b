"""Files of the study: ``summary.json`` and the flutter table ``flutter.csv`` (issue 7).

Both are written atomically (temporary file, then :func:`os.replace`). Engineering units, named
in every key (docs/method.md §9): mm, km, deg, m/s, Hz, MPa, percent.

summary.json
    ``software`` (name, version), ``settings`` (the configuration in file units, as ``telewing
    init`` writes it), ``mesh``, ``reference`` (extension, modal base state and its meaning,
    frequencies, ``mode_classes``), ``identification`` (E [MPa], h [mm], alpha, fitness,
    convergence curve), ``correlation`` (static error map maximum and its normalisation; which
    modes were compared, their numbers and classes; the paired modes' numbers, classes,
    frequencies, errors and MAC; the MAC matrix), ``states`` (per extension: frequencies,
    ``mode_classes``, rods), ``flutter`` (one row per sweep point, the
    columns of :data:`FLUTTER_COLUMNS` (``valid`` a boolean, ``warnings`` a list) plus
    ``sweeps``, ``divergence_speeds_mps``, ``crossings`` (every crossing of g = 0 from below
    with its kind, hump or unstable, and peak g: :func:`crossing_records`), ``hump_peak_g``,
    ``similarity``, ``seconds``, ``reused``), ``nastran95``, ``warnings`` and
    ``timings_s``.

    ``nastran95`` (``[output] nastran95 = true``, else null; :func:`nastran95_record`):
    NASTRAN-95's flutter point of the reference state beside telewing's (docs/nastran.md, "The
    study's NASTRAN-95 deck"): ``extension_mm``, ``altitude_km``, ``aoa_deg``, ``structure``
    (modal or matrices), ``status`` (flutter, no matched point, failed, not run) and
    ``message``, ``deck`` (relative path), ``n_loops``, ``n_spline_points``,
    ``k_method_machs``, ``telewing`` and ``nastran95`` (each ``flutter_speed_mps``,
    ``flutter_mach``, ``flutter_frequency_hz``; ``telewing_note`` says why telewing has no
    point there, "" when it has one), ``speed_difference_percent`` and
    ``frequency_difference_percent`` (telewing / NASTRAN-95 - 1, in percent),
    ``lowest_crossings`` (NASTRAN-95's lowest V-g crossing per Mach number),
    ``telewing_modes_hz``, ``nastran95_modes_hz``, ``max_mode_difference_percent``,
    ``wall_time_s``, ``reused``.

    ``mode_classes`` lists every mode of a model (:meth:`telewing.modal.classes.ModeClasses.rows`):
    ``mode`` (from 1), ``frequency_hz``, ``class`` (bending, torsion, in-plane, actuator-local,
    panel) and the kinetic-energy fractions ``normal_fraction``, ``inplane_fraction``,
    ``rotation_fraction``, ``local_fraction``, ``torsion_fraction``, ``section_fraction``
    (docs/modal.md). Mode numbers in ``correlation`` count from 1 in each model's full mode
    list; the MAC matrix's rows and columns are ``reference_modes`` and ``equivalent_modes``.

flutter.csv
    The rows of ``flutter`` with the columns :data:`FLUTTER_COLUMNS`; ``coupled_modes`` is a
    space-separated list of 1-based mode numbers; an empty flutter speed with ``status`` =
    ``no flutter below V_max`` means no crossing up to ``max_speed_mps`` that counts as flutter
    (humps at or below ``[flutter] hump_peak_g`` do not; ``humps`` counts the crossings of kind
    hump, the summary's ``crossings`` lists every crossing); ``valid`` is ``true``
    or ``false`` (:func:`point_validity_note`); ``warnings`` is the row's warnings joined by
    ``"; "`` (one CSV field, quoted).

Validity of a flutter point (docs/study.md): ``valid`` is false when the flutter Mach lies
outside piston theory's Mach range [4, 20] (:class:`telewing.aero.piston.PistonTheory`
``min_mach``, ``max_mach``), or, for a row without flutter, when the Mach at ``max_speed_mps``
is below 4 (no speed of "no flutter below V_max" in the range); the row's ``warnings`` then say
so (:func:`point_validity_note`). The aerodynamics' own
:class:`~telewing.aero.piston.PistonTheoryValidityWarning` messages in ``warnings`` are about
the whole speed sweep (its lowest and highest Mach; M * |flow angle| at its highest Mach, which
the blunt leading-edge panels of a NACA section always exceed, docs/aero_flutter.md), so they do
not by themselves make a point invalid; identification and rod-coverage warnings never do.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from ..aero.piston import PistonTheory
from ..contact.reference import BASE_STATES
from .files import write_atomic
from .identify_files import rod_statistics_record

#: Columns of the flutter table.
FLUTTER_COLUMNS = ("extension_mm", "altitude_km", "aoa_deg", "flutter_speed_mps",
                   "flutter_mach", "flutter_frequency_hz", "flutter_mode", "coupled_modes",
                   "status", "max_speed_mps", "humps", "valid", "warnings")
NO_FLUTTER = "no flutter below V_max"
#: Separator of the warnings in the ``warnings`` column of flutter.csv.
WARNING_SEPARATOR = "; "


def _num(x, digits: int = 10):
    if x is None:
        return None
    x = float(x)
    return float(f"{x:.{digits}g}") if math.isfinite(x) else None


def _list(a) -> list:
    return [_num(v) for v in np.asarray(a, dtype=float).ravel()]


#: What the reference's modal base states mean (summary, report).



def mode_class_rows(classes, frequencies_hz) -> list[dict]:
    """``ModeClasses.rows`` with the numbers rounded as in the rest of the summary."""
    return [{k: (_num(v) if isinstance(v, float) else v) for k, v in row.items()}
            for row in classes.rows(np.asarray(frequencies_hz, dtype=float))]


def sweeps_of(config, altitude_m: float, aoa_rad: float) -> list[str]:
    """Names of the sweeps a condition belongs to: reference, aoa, altitude."""
    s = config.study
    out = []
    same_h = abs(altitude_m - s.reference_altitude_m) < 1e-6
    same_a = abs(aoa_rad - s.reference_aoa_rad) < 1e-12
    if same_h and same_a:
        out.append("reference")
    if same_h and any(abs(aoa_rad - a) < 1e-12 for a in s.aoa_sweep_rad):
        out.append("aoa")
    if same_a and any(abs(altitude_m - h) < 1e-6 for h in s.altitude_sweep_m):
        out.append("altitude")
    return out


def point_validity_note(points, theory: PistonTheory | None = None) -> str | None:
    """Why a flutter point lies outside piston theory's Mach range, or None if it lies inside.

    Parameters
    ----------
    points : FlutterPoints
        The point's crossings: the flutter Mach must lie in [min_mach, max_mach]; without
        flutter, the Mach at ``max_speed_mps`` (``max_speed_mps / sound_speed_mps``) must reach
        min_mach (else no speed of "no flutter below V_max" lies in the range).
    theory : PistonTheory, optional
        Its ``min_mach`` and ``max_mach`` (default 4 and 20).

    Returns
    -------
    str or None
        The warning of the row (see the module notes), None when the point is valid.
    """
    theory = PistonTheory() if theory is None else theory
    if points.has_flutter:
        mach = float(points.flutter_mach)
        if theory.min_mach <= mach <= theory.max_mach:
            return None
        return (f"flutter Mach {mach:.3g} is outside piston theory's validity range "
                f"[{theory.min_mach:g}, {theory.max_mach:g}]: not a valid point")
    mach = float(points.max_speed_mps / points.sound_speed_mps)
    if mach >= theory.min_mach:
        return None
    return (f"Mach at V_max {mach:.3g} is below piston theory's validity range "
            f"[{theory.min_mach:g}, {theory.max_mach:g}]: \"{NO_FLUTTER}\" is not a valid "
            f"result")


def crossing_records(points) -> list[dict]:
    """Every crossing of g = 0 from below of a flutter point, lowest first (summary.json).

    Parameters
    ----------
    points : FlutterPoints

    Returns
    -------
    list of dict
        ``speed_mps``, ``mach``, ``frequency_hz``, ``mode`` (branch, from 1), ``kind``
        (``"hump"``: stable again within the sweep, or ``"unstable"``: up to V_max),
        ``peak_g`` (largest sampled g before the return or the end), ``return_speed_mps``
        (a hump's speed of g = 0 on the way back; None for ``"unstable"``), ``flutter``
        (counts as flutter: unstable, or a hump with ``peak_g > hump_peak_g``) and
        ``flutter_point`` (the reported flutter point).
    """
    flutter = points.is_flutter
    first = points.flutter_index
    return [{"speed_mps": _num(points.speed_mps[c]),
             "mach": _num(points.mach[c]),
             "frequency_hz": _num(points.frequency_hz[c]),
             "mode": int(points.mode[c]) + 1,
             "kind": str(points.kind[c]),
             "peak_g": _num(points.peak_g[c]),
             "return_speed_mps": _num(points.return_speed_mps[c]),
             "flutter": bool(flutter[c]),
             "flutter_point": c == first}
            for c in range(points.speed_mps.size)]


def hump_note(points) -> str | None:
    """The warning of a flutter point with humps at or below ``hump_peak_g`` (listed in
    ``crossings``, not taken as the flutter point), or None without such humps."""
    flagged = points.flagged_humps
    if flagged.size == 0:
        return None
    items = "; ".join(
        f"mode {int(points.mode[c]) + 1} at {points.speed_mps[c]:.1f} m/s (Mach "
        f"{points.mach[c]:.3g}), peak g {points.peak_g[c]:.3g}, stable again at "
        f"{points.return_speed_mps[c]:.1f} m/s" for c in flagged)
    return (f"{flagged.size} hump(s) with peak g <= hump_peak_g = {points.hump_peak_g:g}, "
            f"not taken as the flutter point: {items}")


def flutter_row(point, config, reused: bool = False) -> dict:
    """One row of the flutter table (see the module notes) from a FlutterPointResult.

    Besides the columns of :data:`FLUTTER_COLUMNS` (``humps``: the number of crossings of kind
    ``"hump"``), the summary's row has ``crossings`` (:func:`crossing_records`),
    ``hump_peak_g`` and ``similarity`` (piston theory's M |delta_0| at the flutter Mach,
    None without flutter); flagged humps add a warning (:func:`hump_note`).
    """
    p = point.points
    has = p.has_flutter
    note = point_validity_note(p)
    humps = hump_note(p)
    s = getattr(point, "similarity", None)
    similarity = None if s is None else {
        "mach": _num(s.mach), "max_similarity": _num(s.max_similarity),
        "aoa_similarity": _num(s.aoa_similarity), "area_fraction": _num(s.area_fraction),
        "n_panels_over": s.n_panels_over, "limit": _num(s.limit)}
    return {
        "extension_mm": _num(1e3 * point.extension_m),
        "altitude_km": _num(1e-3 * point.altitude_m),
        "aoa_deg": _num(math.degrees(point.aoa_rad)),
        "flutter_speed_mps": _num(p.flutter_speed_mps) if has else None,
        "flutter_mach": _num(p.flutter_mach) if has else None,
        "flutter_frequency_hz": _num(p.flutter_frequency_hz) if has else None,
        "flutter_mode": p.flutter_mode + 1 if has else None,
        "coupled_modes": list(point.coupled_modes),
        "status": "flutter" if has else NO_FLUTTER,
        "max_speed_mps": _num(p.max_speed_mps),
        "humps": p.n_humps,
        "valid": note is None,
        "sweeps": sweeps_of(config, point.altitude_m, point.aoa_rad),
        "divergence_speeds_mps": _list(p.divergence_speed_mps),
        "crossings": crossing_records(p),
        "hump_peak_g": _num(p.hump_peak_g),
        "similarity": similarity,
        "warnings": (list(point.warnings) + ([] if note is None else [note])
                     + ([] if humps is None else [humps])),
        "seconds": _num(point.seconds, 4),
        "reused": bool(reused),
    }


def check_record(corr, misses, closed, n_rods, identified: bool) -> dict:
    """The JSON record of a rod model against the contact reference of its own morph state
    (extension or position): rods, closed share per interface, static error [%], paired
    frequencies [Hz] and errors [%], paired and largest off-pair MAC, the bounds missed;
    ``identified_here`` marks the state the rods were identified at."""
    modal = corr.modal
    return {"identified_here": identified,
            "n_rods": int(n_rods),
            "closed_fraction": [_num(c) for c in closed],
            "static_error_percent": _num(100.0 * corr.static.max_abs_error),
            "reference_hz": _list(corr.reference_hz),
            "equivalent_hz": _list(corr.equivalent_hz),
            "paired_frequency_error_percent": _list(100.0 * modal.relative_error),
            "paired_mac": _list(modal.pairing.paired_mac),
            "max_off_pair_mac": _num(modal.pairing.max_off_pair_mac),
            "bounds_missed": list(misses)}


def _bounds():
    from ..equivalence.states import ACCURACY_BOUNDS

    return ACCURACY_BOUNDS


def state_check_records(result) -> list:
    """Per state: its rod model against its own contact reference (static error, paired
    frequencies and MAC, the accuracy bounds missed; docs/equivalence.md "Every morph
    state"), or None when ``[study] correlate_states`` is off. The identified state's record is
    the identification's own correlation."""
    from ..equivalence.states import ACCURACY_BOUNDS

    ident, ref = result.identification, result.reference
    checks = list(result.state_checks) or [None] * len(result.states)
    out = []
    for s, c in zip(result.states, checks, strict=True):
        if c is not None:
            out.append(check_record(c.correlation, c.misses, c.closed_fraction, c.n_rods,
                                     False))
        elif (abs(s.extension_m - ref.extension_m) < 1e-12
              and result.config.study.correlate_states):
            corr = ident.correlation  # its contact state: reference.closed_contact_points
            out.append(check_record(corr, ACCURACY_BOUNDS.misses(corr), (), s.n_rods, True))
        else:
            out.append(None)
    return out


def reference_flutter_records(result) -> list:
    """Per state: the flutter point of the contact reference's own modes at the reference
    flight condition beside the rod model's there (docs/study.md, "The contact reference's
    flutter point at every state"), or None when the study has none (``[study]
    correlate_states`` off, or a check stored without the reference's modes).

    Each record: ``altitude_km``, ``aoa_deg``, ``flutter_speed_mps``, ``flutter_mach``,
    ``flutter_frequency_hz``, ``coupled_modes`` (None / [] without flutter below
    ``max_speed_mps``), ``rod_model_flutter_speed_mps`` and ``difference_percent`` (rods
    against the reference, 100 (V_rods / V_ref - 1); None unless both flutter)."""
    refs = list(result.reference_points) or [None] * len(result.states)
    out = []
    for s, r in zip(result.states, refs, strict=True):
        if r is None:
            out.append(None)
            continue
        rods = [q for q in result.points if abs(q.extension_m - s.extension_m) < 1e-12
                and abs(q.altitude_m - r.altitude_m) < 1e-9 and abs(q.aoa_rad - r.aoa_rad) < 1e-12]
        v_ref = r.points.flutter_speed_mps if r.points.has_flutter else None
        v_rod = (rods[0].points.flutter_speed_mps
                 if rods and rods[0].points.has_flutter else None)
        out.append({
            "altitude_km": _num(1e-3 * r.altitude_m),
            "aoa_deg": _num(math.degrees(r.aoa_rad)),
            "flutter_speed_mps": _num(v_ref),
            "flutter_mach": _num(r.points.flutter_mach) if v_ref is not None else None,
            "flutter_frequency_hz": (_num(r.points.flutter_frequency_hz)
                                     if v_ref is not None else None),
            "coupled_modes": list(r.coupled_modes),
            "max_speed_mps": _num(r.points.max_speed_mps),
            "rod_model_flutter_speed_mps": _num(v_rod),
            "difference_percent": (None if v_ref is None or v_rod is None
                                   else _num(100.0 * (v_rod / v_ref - 1.0))),
        })
    return out


def mach_warnings(rows: list[dict]) -> list[str]:
    """Warnings for flutter points whose Mach lies outside piston theory's validity range
    (the rows with ``valid`` false: flutter Mach outside [4, 20], or no flutter below a V_max
    under Mach 4), and for points whose crossing refinement failed (crossings interpolated on
    the grid).

    (Every sweep that starts below Mach 4 also triggers the aerodynamics' range warning; those
    stay in each row's ``warnings``; the summary warns about the flutter points themselves.)
    """
    theory = PistonTheory()
    out = []
    for r in rows:
        m = r["flutter_mach"]
        if m is not None and not theory.min_mach <= m <= theory.max_mach:
            out.append(f"flutter Mach {m:.3g} at e = {r['extension_mm']:g} mm, "
                       f"{r['altitude_km']:g} km, {r['aoa_deg']:g} deg is outside piston "
                       f"theory's validity range [{theory.min_mach:g}, {theory.max_mach:g}]")
        out += [f"e = {r['extension_mm']:g} mm, {r['altitude_km']:g} km, {r['aoa_deg']:g} deg: "
                f"{w}" for w in r["warnings"]
                if w.startswith("refinement") or (m is None and w.startswith("Mach at V_max"))]
    return out


def nastran95_record(c) -> dict:
    """The summary's ``nastran95`` record of a
    :class:`~telewing.study.nastran95.Nastran95Comparison` (see the module notes)."""
    def point(speed, mach, frequency):
        return {"flutter_speed_mps": _num(speed), "flutter_mach": _num(mach),
                "flutter_frequency_hz": _num(frequency)}

    def percent(x):
        return None if x is None else _num(100.0 * x, 6)

    return {
        "extension_mm": _num(1e3 * c.extension_m), "altitude_km": _num(1e-3 * c.altitude_m),
        "aoa_deg": _num(math.degrees(c.aoa_rad)), "structure": c.structure,
        "status": c.status, "message": c.message, "deck": c.deck, "n_loops": c.n_loops,
        "n_spline_points": c.n_spline_points, "k_method_machs": _list(c.machs),
        "telewing": point(c.telewing_speed_mps, c.telewing_mach, c.telewing_frequency_hz),
        "telewing_note": c.telewing_note,
        "nastran95": point(c.speed_mps, c.mach, c.frequency_hz),
        "speed_difference_percent": percent(c.speed_difference),
        "frequency_difference_percent": percent(c.frequency_difference),
        "lowest_crossings": [{"mach": _num(m), "speed_mps": _num(v), "frequency_hz": _num(f)}
                             for m, v, f in c.lowest_crossings],
        "telewing_modes_hz": _list(c.telewing_modes_hz),
        "nastran95_modes_hz": _list(c.nastran_modes_hz),
        "max_mode_difference_percent": percent(c.max_mode_difference),
        "wall_time_s": _num(c.wall_time_s, 4), "reused": bool(c.reused),
    }


def summary_record(result, nastran95=None) -> dict:
    """The JSON-ready summary of a :class:`telewing.study.runner.StudyResult`.

    Parameters
    ----------
    result : StudyResult
    nastran95 : Nastran95Comparison, optional
        NASTRAN-95's point of the reference state (``[output] nastran95``): the record's
        ``nastran95`` (:func:`nastran95_record`; None without it).
    """
    from ..config import to_file_dict

    config = result.config
    ref, ident = result.reference, result.identification
    corr = ident.correlation
    pairing = corr.modal.pairing
    params = ident.parameters
    rows = [flutter_row(p, config, result.reused.get(f"point {k}", False))
            for p, k in zip(result.points, result.point_keys, strict=True)]
    checks = state_check_records(result)
    ref_flutter = reference_flutter_records(result)
    rod_notes = {round(1e3 * s.extension_m, 6): s.rod_notes() + tuple(
                     f"extension {1e3 * s.extension_m:g} mm: the rod model misses the accuracy "
                     f"bounds against the contact reference there: {'; '.join(c['bounds_missed'])}"
                     for c in [checks[k]] if c and c["bounds_missed"])
                 for k, s in enumerate(result.states)}
    for r in rows:  # a state whose interface is mostly without rods
        r["warnings"] = list(rod_notes.get(round(r["extension_mm"], 6), ())) + r["warnings"]
    # the notes on the rods themselves (on a bound, a swarm not settled: identification_notes)
    rods = [n for n in ident.notes if n.startswith("identification: ")]
    for r in rows:  # every flutter point uses those rods
        r["warnings"] = rods + r["warnings"]
    warnings = (list(ident.notes) + [n for notes in rod_notes.values() for n in notes]
                + mach_warnings(rows))
    pairs = corr.pairs()
    mesh = result.wing.mesh
    timings = {
        "mesh_s": _num(result.wall_s.get("mesh"), 4),
        "reference_static_s": _num(ref.seconds["static_s"], 4),
        "reference_modes_s": _num(ref.seconds["modes_s"], 4),
        "identification_s": _num(ident.seconds["identification_s"], 4),
        "correlation_s": _num(ident.seconds["correlation_s"], 4),
        "states_s": {f"{1e3 * s.extension_m:g}": _num(s.seconds, 4) for s in result.states},
        "flutter_points_s": _num(sum(p.seconds for p in result.points), 4),
        "this_run_wall_s": {k: _num(v, 4) for k, v in result.wall_s.items()},
    }
    return {
        "software": {"name": "telewing", "version": result.version},
        "settings": to_file_dict(config),
        "mesh": {"n_nodes": int(mesh.nodes_m.shape[0]),
                 "n_elements": int(sum(b.connectivity.shape[0] for b in mesh.blocks))},
        "reference": {
            "extension_mm": _num(1e3 * ref.extension_m),
            "modal_base_state": ref.base_state,
            "modal_base_state_definition": BASE_STATES.get(ref.base_state, ref.base_state),
            "static_converged": ref.static_converged,
            "closed_contact_points": list(ref.n_closed),
            "frequencies_hz": _list(ref.modes.frequencies_hz),
            "mode_classes": mode_class_rows(ref.classes, ref.modes.frequencies_hz),
        },
        "identification": {
            "youngs_modulus_mpa": _num(params.youngs_modulus_pa / 1e6),
            "gap_mm": _num(1e3 * params.gap_m),
            "length_coefficient": _num(params.length_coefficient),
            "rod_area_mm2": _num(1e6 * config.identification.rod_area_m2),
            "fitness": _num(ident.fitness, 12),
            "fitness_criterion": config.identification.fitness,
            "n_evaluations": ident.n_evaluations,
            "history_best_fitness": _list(ident.history_best),
            "method": config.identification.method,
            "search": ("log10 E, linear h and alpha; global-best PSO"
                       if config.identification.method == "swarm" else
                       "none: given parameters (identification method = 'given')"),
        },
        "correlation": {
            "fitness": _num(corr.fitness, 12),
            "criteria": {k: _num(v, 12) for k, v in corr.criteria.items()},
            "bounds_missed": list(_bounds().misses(corr)),
            "max_static_error_percent": _num(100.0 * corr.static.max_abs_error),
            "static_error_normalisation": corr.static.normalisation,
            "mode_selection": corr.selection,
            "reference_modes": [int(i) + 1 for i in corr.reference_mode_index],
            "equivalent_modes": [int(i) + 1 for i in corr.equivalent_mode_index],
            "reference_classes": list(corr.reference_classes),
            "equivalent_classes": list(corr.equivalent_classes),
            "reference_hz": _list(corr.reference_hz),
            "equivalent_hz": _list(corr.equivalent_hz),
            "paired_reference_modes": [p["reference_mode"] for p in pairs],
            "paired_equivalent_modes": [p["equivalent_mode"] for p in pairs],
            "paired_reference_classes": [p["reference_class"] for p in pairs],
            "paired_equivalent_classes": [p["equivalent_class"] for p in pairs],
            "paired_reference_hz": _list(corr.modal.reference_hz),
            "paired_equivalent_hz": _list(corr.modal.equivalent_hz),
            "paired_frequency_error_percent": _list(100.0 * corr.modal.relative_error),
            "max_abs_frequency_error_percent": _num(100.0 * corr.modal.max_abs_relative_error),
            "paired_mac": _list(pairing.paired_mac),
            "min_paired_mac": _num(pairing.min_paired_mac),
            "max_off_pair_mac": _num(pairing.max_off_pair_mac),
            "mac": [_list(r) for r in corr.modal.mac],
        },
        "states": [{"extension_mm": _num(1e3 * s.extension_m),
                    "frequencies_hz": _list(s.frequencies_hz),
                    "mode_classes": mode_class_rows(s.classes, s.frequencies_hz),
                    "n_rods": int(s.n_rods),
                    "rods": {k: rod_statistics_record(v) for k, v in s.rod_statistics.items()},
                    "check": checks[k],
                    "reference_flutter": ref_flutter[k],
                    "warnings": list(rod_notes[round(1e3 * s.extension_m, 6)])}
                   for k, s in enumerate(result.states)],
        "flutter": rows,
        "nastran95": None if nastran95 is None else nastran95_record(nastran95),
        "warnings": warnings,
        "timings_s": timings,
    }


def write_summary_json(path, record: dict) -> Path:
    """Write the summary record as indented JSON (atomically)."""
    return write_atomic(path, json.dumps(record, indent=2) + "\n")


def _csv_cell(column: str, value):
    if value is None:
        return ""
    if column == "coupled_modes":
        return " ".join(str(m) for m in value)
    if column == "valid":
        return "true" if value else "false"
    if column == "warnings":
        return WARNING_SEPARATOR.join(value)
    return value


def flutter_csv_text(rows: list[dict]) -> str:
    """The flutter table as CSV text (columns :data:`FLUTTER_COLUMNS`; ``valid`` as
    ``true`` / ``false``, ``warnings`` joined by ``"; "`` in one quoted field)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(FLUTTER_COLUMNS)
    for r in rows:
        writer.writerow([_csv_cell(c, r[c]) for c in FLUTTER_COLUMNS])
    return buf.getvalue()


def write_flutter_csv(path, rows: list[dict]) -> Path:
    """Write the flutter table (see :func:`flutter_csv_text`) atomically."""
    return write_atomic(path, flutter_csv_text(rows))


def read_flutter_csv(path) -> list[dict]:
    """Read the flutter table back (numbers as float, missing values as None).

    ``valid`` comes back as bool and ``humps`` as int (None in a table written before the
    column existed),
    ``warnings`` as the text of the field (the warnings joined by ``"; "``; a warning may itself
    contain ``"; "``, so it is not split).
    """
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    out = []
    for r in rows:
        row = {}
        for c in FLUTTER_COLUMNS:
            v = r.get(c)
            if c == "valid":
                row[c] = None if v in (None, "") else v == "true"
            elif c == "warnings":
                row[c] = v or ""
            elif c in ("status",):
                row[c] = v
            elif c == "humps":
                row[c] = None if v in (None, "") else int(v)
            elif c == "coupled_modes":
                row[c] = [int(m) for m in v.split()]
            else:
                row[c] = None if v == "" else float(v)
        out.append(row)
    return out
