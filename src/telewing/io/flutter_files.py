"""Files of the flutter stage: the modal input (.npz), V-g / V-f data (CSV), flutter point (JSON).

Every file is written atomically (:func:`telewing.io.files.write_atomic`).

Modal file (``.npz``, SI units):

=================  ====================  ==================================================
key                shape                 meaning
=================  ====================  ==================================================
points_m           (n_points, 3)         spline points [m] (X chordwise, Y spanwise, Z up)
w_modes_m          (n_points, n_modes)   z-displacement of the mass-normalised modes
frequencies_hz     (n_modes,)            natural frequencies [Hz]
damping_g          (n_modes,)            optional modal structural damping g
span_m             (2,)                  optional planform: exposed span interval [m]
chord_m            ()                    optional planform: chord [m]
x_le_m             ()                    optional planform: leading-edge x [m] (default 0)
airfoil            ()                    optional planform: NACA 4-digit code (default 0012)
=================  ====================  ==================================================
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np

from ..aero.panels import WingPlanform
from ..flutter.basis import ModalBasis
from ..flutter.points import FlutterPoints
from ..flutter.results import FlutterResult
from .files import write_atomic

#: Columns of the V-g / V-f CSV file, one row per speed and mode.
VG_COLUMNS = ("speed_mps", "mach", "mode", "damping_g", "frequency_hz", "real_part_1ps",
              "imag_part_radps", "is_real", "converged")


def vg_csv_text(result: FlutterResult) -> str:
    """The V-g / V-f table as CSV text (columns :data:`VG_COLUMNS`; mode numbers from 1)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(VG_COLUMNS)
    g, f, p = result.damping_g, result.frequency_hz, result.eigenvalues
    for i, speed in enumerate(result.speeds_mps):
        for j in range(result.n_modes):
            writer.writerow([f"{speed:.10g}", f"{result.mach[i]:.10g}", j + 1,
                             "" if np.isnan(g[i, j]) else f"{g[i, j]:.10g}",
                             f"{f[i, j]:.10g}", f"{p[i, j].real:.10g}", f"{p[i, j].imag:.10g}",
                             int(result.is_real[i, j]), int(result.converged[i, j])])
    return buf.getvalue()


def write_vg_csv(path, result: FlutterResult) -> Path:
    """Write the V-g / V-f table of a sweep (see :func:`vg_csv_text`)."""
    return write_atomic(path, vg_csv_text(result))


def read_vg_csv(path) -> dict[str, np.ndarray]:
    """Read a V-g / V-f table back as columns (``damping_g`` NaN for real roots)."""
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    out = {}
    for key in VG_COLUMNS:
        values = [r[key] for r in rows]
        if key in ("mode", "is_real", "converged"):
            out[key] = np.array(values, dtype=np.int64)
        else:
            out[key] = np.array([float(v) if v != "" else np.nan for v in values])
    return out


def flutter_record(points: FlutterPoints, result: FlutterResult, **metadata) -> dict:
    """A JSON-ready record of a flutter analysis: the flutter point, all crossings, divergence.

    Mode numbers start at 1. ``metadata`` (for example ``altitude_km``, ``aoa_deg``) is stored
    under ``"case"``. Every crossing of g = 0 from below has its ``kind`` (``"hump"``: stable
    again at ``return_speed_mps`` within the sweep; ``"unstable"``), ``peak_g``, whether it
    counts as ``flutter`` (``[flutter] hump_peak_g``, docs/aero_flutter.md) and whether it is
    the ``flutter_point`` (the lowest crossing that counts); ``"flutter"`` is that crossing.
    """
    flags, first = points.is_flutter, points.flutter_index

    def crossing(c: int) -> dict:
        back = float(points.return_speed_mps[c])
        return {
            "speed_mps": float(points.speed_mps[c]),
            "mach": float(points.mach[c]),
            "frequency_hz": float(points.frequency_hz[c]),
            "mode": int(points.mode[c]) + 1,
            "participating_modes": [m + 1 for m in points.participating_modes(c)],
            "participation": [float(x) for x in points.participation[c]],
            "kind": str(points.kind[c]),
            "peak_g": float(points.peak_g[c]),
            "return_speed_mps": back if np.isfinite(back) else None,
            "flutter": bool(flags[c]),
            "flutter_point": c == first,
        }

    return {
        "case": metadata,
        "method": result.method,
        "altitude_m": None if np.isnan(result.altitude_m) else float(result.altitude_m),
        "density_kgm3": float(result.density_kgm3),
        "sound_speed_mps": float(result.sound_speed_mps),
        "speed_range_mps": [float(result.speeds_mps[0]), float(result.speeds_mps[-1])],
        "n_speeds": int(result.speeds_mps.size),
        "n_modes": int(result.n_modes),
        "all_converged": bool(result.converged.all()),
        "flutter": None if first is None else crossing(first),
        "no_flutter_below_mps": None if points.has_flutter else points.max_speed_mps,
        "crossings": [crossing(c) for c in range(points.speed_mps.size)],
        "divergence_speeds_mps": [float(v) for v in points.divergence_speed_mps],
        "unstable_at_first_speed": [int(j) + 1 for j in
                                    np.flatnonzero(result.damping_g[0] > 0.0)],
        "participation_threshold": points.participation_threshold,
        "hump_peak_g": float(points.hump_peak_g),
        "n_humps": int(points.n_humps),
    }


def write_flutter_json(path, record: dict) -> Path:
    """Write a flutter record (see :func:`flutter_record`) as indented JSON."""
    return write_atomic(path, json.dumps(record, indent=2) + "\n")


def save_modal_npz(path, basis: ModalBasis, planform: WingPlanform | None = None) -> Path:
    """Write a modal basis (and optionally its planform) in the modal file format."""
    arrays = {"points_m": basis.points_m, "w_modes_m": basis.w_modes_m,
              "frequencies_hz": basis.frequencies_hz, "damping_g": basis.damping_g}
    if planform is not None:
        arrays.update(span_m=np.array([planform.span_start_m, planform.span_end_m]),
                      chord_m=np.array(planform.chord_m), x_le_m=np.array(planform.x_le_m),
                      airfoil=np.array(planform.airfoil))
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return write_atomic(path, buf.getvalue())


def load_modal_npz(path) -> tuple[ModalBasis, WingPlanform | None]:
    """Read a modal file. Raises ValueError naming a missing or malformed key."""
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ValueError(f"cannot read modal file {path}: {exc}") from exc
    with data:
        missing = [k for k in ("points_m", "w_modes_m", "frequencies_hz") if k not in data]
        if missing:
            raise ValueError(f"modal file {path} lacks {', '.join(missing)}")
        basis = ModalBasis(data["points_m"], data["w_modes_m"], data["frequencies_hz"],
                           data["damping_g"] if "damping_g" in data else None)
        planform = None
        if "span_m" in data or "chord_m" in data:
            if "span_m" not in data or "chord_m" not in data:
                raise ValueError(f"modal file {path}: a planform needs both span_m and chord_m")
            span = np.asarray(data["span_m"], dtype=float).ravel()
            if span.size != 2:
                raise ValueError(f"modal file {path}: span_m must have 2 values [start, end]")
            planform = WingPlanform(
                float(span[0]), float(span[1]), float(data["chord_m"]),
                float(data["x_le_m"]) if "x_le_m" in data else 0.0,
                str(data["airfoil"]) if "airfoil" in data else "0012")
    return basis, planform
