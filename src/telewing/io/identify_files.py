"""Files of the identification stage (``telewing identify``): parameters, convergence,
correlation and sensitivity tables — of the built-in wing and of a user's structure alike
(docs/equivalence.md, docs/structure.md; the sensitivity tables are the wing's only).

Engineering units at the boundary (MPa, mm, Hz, percent), every field names its unit. Every
file is written atomically (:func:`telewing.io.files.write_atomic`).

=========================  ==============================================================
file                       content
=========================  ==============================================================
parameters.json            where (the wing's preset and extension [mm], or a structure's
                           file, deck, units and position [mm]), identified E [MPa],
                           h [mm], alpha, fitness, swarm settings, timings, rod statistics
                           per interface
convergence.csv            iteration, best fitness, mean swarm fitness
frequencies.csv            paired modes: reference / equivalent mode number and class,
                           frequency [Hz], error [%], MAC
mac.csv                    MAC matrix (rows: reference modes, columns: equivalent modes)
correlation.json           summary figures, the compared modes (numbers, classes), pairs,
                           frequencies, errors, MAC, static error normalisation, the
                           reference's modal base state
static_error.csv           per focus node: coordinates [mm], reference / equivalent
                           displacement [mm], error [%]
states.json                the identified rods at other morph states against their own
                           contact reference (``--extension`` / ``--position``)
identify.vtu               the mesh with both static displacement fields [m] and the
                           static error [%] on the focus nodes (0 elsewhere)
sensitivity_h_alpha.csv    fitness on the (h, alpha) grid at the identified E
sensitivity_modulus.csv    fitness over E at the identified (h, alpha)
=========================  ==============================================================

Mode numbers count from 1 in each model's full mode list: the correlation compares the first n
out-of-plane wing modes (bending, torsion) of each model, so they need not be 1 ... n; classes
are those of :mod:`telewing.modal.classes` (docs/modal.md).
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np

from ..contact.reference import BASE_STATES
from ..equivalence.identify import IdentificationResult
from ..equivalence.pso import WALLS
from ..equivalence.rods import RodStatistics
from ..equivalence.sensitivity import GapCoefficientScan, ModulusScan
from ..equivalence.wing import Correlation
from ..fem.dofs import DofMap
from ..fem.mesh import Mesh
from .files import write_atomic
from .vtu import write_vtu


def _csv(rows, header) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([f"{v:.10g}" if isinstance(v, float) else v for v in row])
    return buf.getvalue()


def _num(v: float) -> float | None:
    v = float(v)
    return v if np.isfinite(v) else None


def rod_statistics_record(stats: RodStatistics) -> dict:
    """One interface's rod statistics in file units (lengths in mm, angles in degrees)."""
    d = stats.as_dict()
    out = {}
    for key, value in d.items():
        if key.endswith("_m"):
            out[key[:-2] + "_mm"] = _num(1e3 * value)
        else:
            out[key] = _num(value) if isinstance(value, float) else int(value)
    return out


def parameters_record(result: IdentificationResult, extension_mm: float, preset: str,
                      area_m2: float, wing_side_move: str, measure: str,
                      rod_statistics: dict[str, RodStatistics]) -> dict:
    """JSON record of the wing's identification (engineering units): its preset and
    extension [mm], then :func:`identification_record`."""
    return identification_record(result, area_m2, measure, rod_statistics,
                                 where={"preset": preset, "extension_mm": float(extension_mm)},
                                 wing_side_move=wing_side_move)


def identification_record(result: IdentificationResult, area_m2: float, measure: str,
                          rod_statistics: dict[str, RodStatistics], *, where: dict,
                          wing_side_move: str = "offset_rods", **extra) -> dict:
    """JSON record of an identification (engineering units).

    Parameters
    ----------
    result : IdentificationResult
    area_m2 : float
        Rod area [m^2].
    measure : str
        The fitness criterion.
    rod_statistics : dict of str to RodStatistics
        Per interface, of the rod model at the identified set.
    where : dict
        The first keys: what was identified (the wing's preset and extension [mm], a
        structure's file, deck, units and position [mm]).
    wing_side_move : {"offset_rods", "surface_nodes"}
        How the rods' wing side (a structure's moving side) is moved by h.
    extra : the last keys (for example ``notes``)
    """
    p, s, b = result.parameters, result.swarm.settings, result.bounds
    return {
        **where,
        "youngs_modulus_mpa": 1e-6 * p.youngs_modulus_pa,
        "gap_mm": 1e3 * p.gap_m,
        "length_coefficient": p.length_coefficient,
        "fitness": result.fitness,
        "fitness_measure": measure,
        "rod_area_mm2": 1e6 * area_m2,
        "wing_side_move": wing_side_move,
        "swarm": {"n_particles": s.n_particles, "n_iterations": s.n_iterations,
                  "inertia_w": s.inertia, "c1": s.cognitive, "c2": s.social, "seed": s.seed,
                  "bounds": {"youngs_modulus_mpa": [1e-6 * v for v in b.youngs_modulus_pa],
                             "gap_mm": [1e3 * v for v in b.gap_m],
                             "length_coefficient": list(b.length_coefficient)},
                  "search_space": "log10 E, h, alpha",
                  "walls": s.walls, "bound_handling": WALLS[s.walls]},
        "timings_s": {k: float(v) for k, v in result.timings_s.items()},
        "rods": {k: rod_statistics_record(v) for k, v in rod_statistics.items()},
        **extra,
    }


def convergence_csv_text(result: IdentificationResult) -> str:
    """Best and mean fitness per iteration (iterations from 1)."""
    sw = result.swarm
    return _csv(((i + 1, float(b), float(m)) for i, (b, m) in
                 enumerate(zip(sw.history_best, sw.history_mean, strict=True))),
                ("iteration", "best_fitness", "mean_fitness"))


def frequencies_csv_text(corr: Correlation) -> str:
    """Paired modes (numbers from 1 in each model's mode list, classes), frequencies [Hz],
    relative error [%], paired MAC (empty class: not classified)."""
    rows = ((p["reference_mode"], p["equivalent_mode"], p["reference_class"] or "",
             p["equivalent_class"] or "", p["reference_hz"], p["equivalent_hz"],
             100.0 * p["relative_error"], p["mac"]) for p in corr.pairs())
    return _csv(rows, ("reference_mode", "equivalent_mode", "reference_class",
                       "equivalent_class", "reference_hz", "equivalent_hz", "error_percent",
                       "mac"))


def mac_csv_text(corr: Correlation) -> str:
    """The MAC matrix of the compared modes; first column the reference mode number, the
    header names the equivalent mode numbers (from 1 in each model's mode list)."""
    mac = corr.modal.mac
    header = ("reference_mode", *[f"equivalent_{int(j) + 1}" for j in corr.equivalent_mode_index])
    return _csv(([int(i) + 1, *map(float, row)] for i, row in
                 zip(corr.reference_mode_index, mac, strict=True)), header)


def states_record(states) -> dict:
    """JSON record of the identified rods at other morph states of the wing (``telewing
    identify --extension``): per state the extension [mm], then :func:`state_record`
    (``telewing.equivalence.states.StateCorrelation``)."""
    return {"states": [state_record({"extension_mm": 1e3 * s.extension_m}, s.n_rods,
                                    s.closed_fraction, s.misses, s.correlation, s.base_state)
                       for s in states]}


def state_record(where: dict, n_rods: int, closed_fraction, misses, corr: Correlation,
                 base_state: str) -> dict:
    """One morph state of ``states.json``: ``where`` (the extension or position [mm]), rods,
    closed share of each interface's contact points in that state's reference, the accuracy
    bounds missed (``telewing.equivalence.states.AccuracyBounds.misses``) and the correlation
    record (:func:`correlation_record`)."""
    return {**where, "n_rods": int(n_rods),
            "closed_fraction": [float(f) for f in closed_fraction],
            "bounds_missed": list(misses),
            "correlation": correlation_record(corr, base_state)}


def correlation_record(corr: Correlation, base_state: str) -> dict:
    """JSON record of the correlation (summary, compared modes, pairs, MAC, static
    normalisation, the reference's modal base state ``"loaded"`` or ``"touching"``)."""
    return {
        "summary": {k: _num(v) for k, v in corr.summary().items()},
        "static_error_normalisation": corr.static.normalisation,
        "static_error_definition": {
            "focus_max": "|u_eq,i - u_ref,i| / max_k |u_ref,k| over the focus nodes",
            "magnitude_focus_max": "(|u_eq,i| - |u_ref,i|) / max_k |u_ref,k|",
            "local": "|u_eq,i - u_ref,i| / |u_ref,i|",
        }[corr.static.normalisation],
        "reference_max_displacement_mm": 1e3 * corr.static.reference_max_m,
        "mode_selection": corr.selection,
        "reference_modes": [int(i) + 1 for i in corr.reference_mode_index],
        "equivalent_modes": [int(i) + 1 for i in corr.equivalent_mode_index],
        "reference_classes": list(corr.reference_classes),
        "equivalent_classes": list(corr.equivalent_classes),
        "reference_hz": corr.reference_hz.tolist(),
        "equivalent_hz": corr.equivalent_hz.tolist(),
        "pairs": [{"reference_mode": p["reference_mode"], "equivalent_mode": p["equivalent_mode"],
                   "reference_class": p["reference_class"],
                   "equivalent_class": p["equivalent_class"],
                   "reference_hz": p["reference_hz"], "equivalent_hz": p["equivalent_hz"],
                   "error_percent": 100.0 * p["relative_error"], "mac": p["mac"]}
                  for p in corr.pairs()],
        "mac": corr.modal.mac.tolist(),
        "modal_base_state": base_state,
        "modal_base_state_definition": (f"reference linearised about the {base_state} state: "
                                        f"{BASE_STATES.get(base_state, base_state)}"),
    }


def static_error_csv_text(corr: Correlation, nodes_m: np.ndarray, dofmap) -> str:
    """Per focus node: coordinates [mm], both displacement vectors [mm], error [%]."""
    focus = corr.focus_nodes
    ur = dofmap.nodal_field(corr.u_reference)[focus, :3]
    ue = dofmap.nodal_field(corr.u_equivalent)[focus, :3]
    x = nodes_m[focus]
    rows = ((int(n), *(1e3 * x[k]).tolist(), *(1e3 * ur[k]).tolist(), *(1e3 * ue[k]).tolist(),
             100.0 * float(corr.static.error[k])) for k, n in enumerate(focus))
    return _csv(rows, ("node", "x_mm", "y_mm", "z_mm", "ref_ux_mm", "ref_uy_mm", "ref_uz_mm",
                       "eq_ux_mm", "eq_uy_mm", "eq_uz_mm", "error_percent"))


def sensitivity_h_alpha_csv_text(scan: GapCoefficientScan) -> str:
    """Fitness on the (h, alpha) grid at fixed E (empty cell: singular rod model)."""
    rows = []
    for i, h in enumerate(scan.gap_m):
        for j, a in enumerate(scan.length_coefficient):
            f = scan.fitness[i, j]
            rows.append((1e-6 * scan.youngs_modulus_pa, 1e3 * float(h), float(a),
                         "" if not np.isfinite(f) else float(f)))
    return _csv(rows, ("youngs_modulus_mpa", "gap_mm", "length_coefficient", "fitness"))


def sensitivity_modulus_csv_text(scan: ModulusScan) -> str:
    """Fitness over E at fixed (h, alpha)."""
    rows = ((1e-6 * float(e), 1e3 * scan.gap_m, scan.length_coefficient,
             "" if not np.isfinite(f) else float(f))
            for e, f in zip(scan.youngs_modulus_pa, scan.fitness, strict=True))
    return _csv(rows, ("youngs_modulus_mpa", "gap_mm", "length_coefficient", "fitness"))


def write_correlation_files(out_dir, result: IdentificationResult, corr: Correlation,
                            mesh: Mesh, dofmap: DofMap, base_state: str) -> list[Path]:
    """Write the files of an identification that any structure has: ``convergence.csv``,
    ``frequencies.csv``, ``mac.csv``, ``correlation.json``, ``static_error.csv`` and
    ``identify.vtu`` into the existing folder ``out_dir``.

    Parameters
    ----------
    result : IdentificationResult
    corr : Correlation
    mesh : Mesh
        The mesh at the identification's morph state [m].
    dofmap : DofMap
        Of ``corr.u_reference`` and ``corr.u_equivalent``, shape (n_dofs,) each.
    base_state : {"loaded", "touching"}
        The reference's modal base state.

    Returns
    -------
    list of Path
    """
    out_dir = Path(out_dir)
    error = np.zeros(mesh.n_nodes)
    error[corr.focus_nodes] = 100.0 * corr.static.error
    return [
        write_text(out_dir / "convergence.csv", convergence_csv_text(result)),
        write_text(out_dir / "frequencies.csv", frequencies_csv_text(corr)),
        write_text(out_dir / "mac.csv", mac_csv_text(corr)),
        write_json(out_dir / "correlation.json", correlation_record(corr, base_state)),
        write_text(out_dir / "static_error.csv",
                   static_error_csv_text(corr, mesh.nodes_m, dofmap)),
        write_vtu(out_dir / "identify.vtu", mesh, point_data={
            "u_reference_m": dofmap.nodal_field(corr.u_reference)[:, :3],
            "u_equivalent_m": dofmap.nodal_field(corr.u_equivalent)[:, :3],
            "static_error_percent": error,
        }),
    ]


def write_json(path, record: dict) -> Path:
    """Write a JSON record atomically (indented, NaN-free)."""
    return write_atomic(path, json.dumps(record, indent=2, allow_nan=False) + "\n")


def write_text(path, text: str) -> Path:
    """Write CSV (or other) text atomically."""
    return write_atomic(path, text)
