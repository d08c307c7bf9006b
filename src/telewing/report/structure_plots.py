"""Figures of a user's structure run (docs/structure.md, "telewing run"; PNG, matplotlib, Agg
canvas, written atomically).

- ``pso_convergence.png``: best and mean ``1 - F`` per swarm iteration
  (:func:`telewing.report.identify_plots.convergence_figure`);
- ``mac.png``: the MAC matrix of the compared modes, ticks with mode number and frequency, the
  pairs outlined (:func:`telewing.report.identify_plots.mac_figure`);
- ``static_error.png``: the static error per focus node over the XY plane
  (:func:`telewing.report.identify_plots.error_map_figure`);
- ``vg_p<mm>.png``, ``vf_p<mm>.png``: V-g and V-f of every position with the flutter point,
  humps, further crossings and divergence marked (:mod:`telewing.report.flutter_plots`);
- ``flutter_vs_position.png``: flutter speed and frequency against position, the contact
  reference's own modes beside the rod model's when the run flew them
  (:func:`flutter_position_figure`).

The objects come from :mod:`telewing.structure` (``ChainResult``, ``UserStructure``); this
module reads their attributes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..io.structure_files import contact_flutter_records, position_tag
from ..io.study_files import NO_FLUTTER
from .flutter_plots import vf_figure, vg_figure
from .identify_plots import convergence_figure, error_map_figure, mac_figure, save_png


def flutter_position_figure(rows: list[dict], contact: list | None = None) -> Figure:
    """Flutter speed [m/s] and frequency [Hz] against position [mm].

    Filled circles are flutter points in piston theory's Mach range, hollow circles points
    outside it (``valid`` false), each speed labelled with its Mach number; a position without
    flutter below V_max is an upward triangle at V_max on the speed plot and has no
    frequency.

    Parameters
    ----------
    rows : list of dict
        :func:`telewing.io.structure_files.flutter_rows` (``position_mm``,
        ``flutter_speed_mps``, ``flutter_mach``, ``flutter_frequency_hz``, ``status``,
        ``max_speed_mps``, ``valid``).
    contact : list of (dict or None), optional
        :func:`telewing.io.structure_files.contact_flutter_records` (``position_mm``,
        ``flutter_speed_mps``, ``flutter_frequency_hz``): the contact reference's own flutter
        points, drawn as squares on a dashed line; None entries and points without flutter
        are left out.
    """
    fig = Figure(figsize=(10.0, 4.6), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    ax_v, ax_f = fig.subplots(1, 2, sharex=True)
    rows = sorted(rows, key=lambda r: r["position_mm"])
    x = np.array([r["position_mm"] for r in rows], float)
    flutter = np.array([r["status"] != NO_FLUTTER for r in rows], bool)
    valid = np.array([r.get("valid", True) is not False for r in rows], bool)
    for ax, column in ((ax_v, "flutter_speed_mps"), (ax_f, "flutter_frequency_hz")):
        y = np.array([np.nan if r[column] is None else r[column] for r in rows], float)
        ax.plot(x[flutter], y[flutter], "-", color="C0", lw=1.2)
        ax.plot(x[flutter & valid], y[flutter & valid], "o", color="C0", ls="none")
        ax.plot(x[flutter & ~valid], y[flutter & ~valid], "o", color="C0", ls="none",
                mfc="none")
        ax.set_xlabel("position [mm]")
        ax.grid(True, alpha=0.3)
    for r in rows:
        if r["flutter_mach"] is not None:
            ax_v.annotate(f"Mach {r['flutter_mach']:.2f}", (r["position_mm"],
                                                            r["flutter_speed_mps"]),
                          textcoords="offset points", xytext=(4, 6), fontsize=7)
    ref = sorted(((c["position_mm"], c) for c in contact or ()
                  if c and c["flutter_speed_mps"] is not None), key=lambda t: t[0])
    for ax, column in ((ax_v, "flutter_speed_mps"), (ax_f, "flutter_frequency_hz")):
        if ref:
            ax.plot([x for x, _ in ref], [c[column] for _, c in ref], "s--", color="C1",
                    lw=1.0, mfc="none")
    v_max = np.array([r["max_speed_mps"] for r in rows], float)
    ax_v.plot(x[~flutter], v_max[~flutter], "^", color="C3", ls="none", mfc="none", ms=9)
    ax_v.margins(x=0.08, y=0.1)
    ax_v.set_ylabel("flutter speed [m/s]")
    ax_f.set_ylabel("flutter frequency [Hz]")
    handles = [Line2D([], [], color="C0", marker="o", ls="none",
                      label="flutter point" if not ref else "rod model")]
    if ref:
        handles.append(Line2D([], [], color="C1", marker="s", ls="--", mfc="none",
                              label="contact reference's own modes"))
    if (flutter & ~valid).any():
        handles.append(Line2D([], [], color="C0", marker="o", ls="none", mfc="none",
                              label="outside piston theory's Mach range"))
    if (~flutter).any():
        handles.append(Line2D([], [], color="C3", marker="^", ls="none", mfc="none",
                              label=f"{NO_FLUTTER} (drawn at V_max)"))
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=8)
    fig.suptitle("flutter against morph position")
    return fig


def write_structure_figures(result, structure, rows: list[dict], out_dir) -> list[Path]:
    """Write every figure of a structure run into ``out_dir`` (see the module notes).

    Parameters
    ----------
    result : ChainResult
    structure : UserStructure
    rows : list of dict
        :func:`telewing.io.structure_files.flutter_rows` (empty without ``[model.aero]``:
        no V-g, V-f or flutter-position figures).
    out_dir : path

    Returns
    -------
    list of Path
    """
    out = Path(out_dir)
    measure = structure.settings.identification.measure
    corr = result.correlation
    p0 = result.reference.position_m
    written = [
        save_png(convergence_figure(result.identification, measure), out / "pso_convergence.png"),
        save_png(mac_figure(corr), out / "mac.png"),
        save_png(error_map_figure(corr, structure.nodes_at(p0)), out / "static_error.png"),
    ]
    for fl in result.flutter:
        tag = position_tag(fl.position_m)
        air = fl.condition
        where = (f"{air.altitude_m / 1e3:g} km" if np.isfinite(air.altitude_m) else
                 f"rho = {air.density_kgm3:.4g} kg/m^3, a = {air.sound_speed_mps:.4g} m/s")
        title = f"position {1e3 * fl.position_m:g} mm, {where}"
        written.append(save_png(vg_figure(fl.result, fl.points, f"V-g: {title}"),
                                out / f"vg_{tag}.png"))
        written.append(save_png(vf_figure(fl.result, fl.points, f"V-f: {title}"),
                                out / f"vf_{tag}.png"))
    if rows:
        written.append(save_png(flutter_position_figure(rows, contact_flutter_records(result)),
                                out / "flutter_vs_position.png"))
    return written
