"""Figures (PNG) and the one-page Markdown report of a study (docs/method.md §8, issue 7).

Figures, on :class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot state):

- ``static_maps.png``: displacement magnitude of the focus nodes (planform view) of the
  contact reference and of the rod-equivalent model, and the static error map;
- ``pso_convergence.png``: best ``1 - F`` per swarm iteration on a log axis (for the default
  criterion ``relative_error`` the static error norm, docs/equivalence.md); not written for
  rods given with ``[identification] method = "given"``;
- ``mac.png``: the MAC matrix of the correlated modes;
- ``modes_reference_e<mm>.png``, ``modes_e<mm>.png``: the first modes of the contact reference
  and of each state's rod model on the planform (upper-skin normal displacement), each panel
  titled with its frequency and class (:mod:`telewing.report.mode_plots`);
- ``vg_e<mm>.png``, ``vf_e<mm>.png``: V-g and V-f at the reference condition, every extension
  (:mod:`telewing.report.flutter_plots`: a legend entry for every marker, right of the axes);
- ``flutter_vs_extension_aoa.png`` / ``flutter_vs_extension_altitude.png``: flutter Mach and
  frequency against extension, one curve per angle of attack / per altitude
  (:func:`flutter_boundary_figure`, from the summary's flutter rows): a dashed line at Mach 4
  (piston theory's lower limit) on the Mach plot, hollow markers for points outside piston
  theory's range (``valid`` false, docs/study.md), the legend below the axes;
- ``flutter_rods_vs_reference.png``: flutter speed against extension at the reference
  condition, rod model and the contact reference's own modes, and their difference in percent
  (:func:`reference_flutter_figure`; with ``[study] correlate_states``).

The report (``report.md``) shows the identified (or given) parameters, the correlation figures
(which modes were compared, the paired modes' numbers and classes), every mode of the reference
and of each state with its class (docs/modal.md), the flutter table, the humps (a "Humps" table
when a row has any: every mode whose g crosses zero and comes back, its peak g and whether it
counts as flutter against ``[flutter] hump_peak_g``), NASTRAN-95's flutter point of the
reference state beside telewing's (``[output] nastran95``) and the figures; it states the modal
base state of the reference and lists the aerodynamics' validity warnings (Mach outside piston
theory's range is a warning, not an error).
"""

from __future__ import annotations

import io
import math
import re
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..aero.piston import PistonTheory
from ..equivalence.fitness import DEFAULT_MEASURE
from ..fem.dofs import build_dof_map
from ..io.files import write_atomic
from ..io.study_files import NO_FLUTTER, flutter_row, reference_flutter_records, sweeps_of
from ..report.flutter_plots import vf_figure, vg_figure
from ..report.identify_plots import misfit_axis
from ..report.mode_plots import write_mode_figures


def _new(nrows: int = 1, ncols: int = 1, size=(7.0, 4.5)):
    fig = Figure(figsize=size, dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes.ravel()


def _png(fig: Figure) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def static_maps_figure(result) -> Figure:
    """Reference and equivalent displacement magnitude [mm] and the error map [%] (focus)."""
    corr = result.identification.correlation
    model = result.wing.at_extension(result.reference.extension_m)
    focus = np.asarray(corr.focus_nodes)
    xy = model.mesh.nodes_m[focus, :2] * 1e3
    idx = build_dof_map(model.mesh).index[focus, :3]
    u_ref = np.linalg.norm(corr.u_reference[idx], axis=1) * 1e3
    u_eq = np.linalg.norm(corr.u_equivalent[idx], axis=1) * 1e3
    err = np.asarray(corr.static.error, float) * 100.0
    if err.ndim > 1:
        err = np.linalg.norm(err, axis=1)
    fig, axes = _new(3, 1, (8.0, 8.5))
    vmax = max(u_ref.max(), u_eq.max())
    for ax, values, title, unit, lim in (
            (axes[0], u_ref, "contact reference |u|", "mm", (0, vmax)),
            (axes[1], u_eq, "rod-equivalent |u|", "mm", (0, vmax)),
            (axes[2], err, f"error ({corr.static.normalisation})", "%", (None, None))):
        sc = ax.scatter(xy[:, 1], xy[:, 0], c=values, s=6, cmap="viridis", vmin=lim[0],
                        vmax=lim[1])
        fig.colorbar(sc, ax=ax, label=unit)
        ax.set_title(title)
        ax.set_xlabel("Y [mm]")
        ax.set_ylabel("X [mm]")
        ax.invert_yaxis()
    return fig


def convergence_figure(history_best, measure: str = DEFAULT_MEASURE) -> Figure:
    """Best ``1 - F`` per swarm iteration on a log axis (the convergence curve), labelled with
    what it is for the criterion ``measure`` (the static error norm for ``relative_error``,
    docs/equivalence.md); never an offset axis."""
    fig, (ax,) = _new()
    h = np.asarray(history_best, float)
    misfit_axis(ax, np.arange(1, h.size + 1), [(h, None, {"marker": "o", "ms": 3})], measure)
    title = "PSO convergence"
    if h.size:
        title += f": best 1 - F = {1.0 - h[-1]:.3g} (F = {h[-1]:.7f}, {measure})"
    ax.set_title(title)
    return fig


def mac_figure(mac, reference_modes=None, equivalent_modes=None) -> Figure:
    """The MAC matrix (reference modes as rows, equivalent modes as columns), labelled with the
    mode numbers (from 1) of the compared modes (default 1, 2, ...)."""
    fig, (ax,) = _new(size=(5.5, 4.8))
    mac = np.asarray(mac, float)
    rows = range(1, mac.shape[0] + 1) if reference_modes is None else reference_modes
    cols = range(1, mac.shape[1] + 1) if equivalent_modes is None else equivalent_modes
    im = ax.imshow(mac, vmin=0.0, vmax=1.0, cmap="Blues")
    for (i, j), v in np.ndenumerate(mac):
        ax.text(j, i, f"{v:.3f}", ha="center", va="center", fontsize=7,
                color="white" if v > 0.6 else "black")
    ax.set_xticks(range(mac.shape[1]), [str(int(j)) for j in cols])
    ax.set_yticks(range(mac.shape[0]), [str(int(i)) for i in rows])
    ax.set_xlabel("equivalent mode")
    ax.set_ylabel("reference mode")
    ax.set_title("MAC")
    fig.colorbar(im, ax=ax)
    return fig


#: The flutter-boundary figures: file stem, sweep, grouping key of a row, legend label, title.
BOUNDARY_FIGURES = (
    ("flutter_vs_extension_aoa", "aoa", "aoa_deg", "{:g} deg",
     "angle of attack sweep at {altitude_km:g} km"),
    ("flutter_vs_extension_altitude", "altitude", "altitude_km", "{:g} km",
     "altitude sweep at {aoa_deg:g} deg"),
)


def flutter_boundary_figure(rows: list[dict], sweep: str,
                            theory: PistonTheory | None = None) -> Figure:
    """Flutter Mach and frequency [Hz] against extension [mm] of one sweep, one curve per
    angle of attack (``sweep="aoa"``) or per altitude (``"altitude"``).

    Filled markers are valid points, hollow markers (same colour) points outside piston
    theory's range (``valid`` false); the Mach plot has a dashed line at ``theory.min_mach``
    (and at ``theory.max_mach`` when a point lies above it). Points without flutter are not
    drawn. The legend sits below the axes, off the curves.

    Parameters
    ----------
    rows : list of dict
        Flutter rows of the summary (:func:`telewing.io.study_files.flutter_row`): their
        ``sweeps``, ``extension_mm``, ``altitude_km``, ``aoa_deg``, ``flutter_mach``,
        ``flutter_frequency_hz`` and ``valid``.
    sweep : {"aoa", "altitude"}
    theory : PistonTheory, optional
        Its Mach range (default 4 to 20).
    """
    theory = PistonTheory() if theory is None else theory
    _, _, key, label, title = next(f for f in BOUNDARY_FIGURES if f[1] == sweep)
    selected = [r for r in rows if sweep in r["sweeps"]]
    fig, (ax_m, ax_f) = _new(1, 2, (10.0, 4.8))
    groups: dict = {}
    for r in selected:
        groups.setdefault(r[key], []).append(r)
    handles = []
    machs = []
    for k, value in enumerate(sorted(groups)):
        rs = sorted(groups[value], key=lambda r: r["extension_mm"])
        color = f"C{k % 10}"
        e = np.array([r["extension_mm"] for r in rs], float)
        valid = np.array([r.get("valid", True) is not False for r in rs])
        for ax, column in ((ax_m, "flutter_mach"), (ax_f, "flutter_frequency_hz")):
            y = np.array([np.nan if r[column] is None else r[column] for r in rs], float)
            ax.plot(e, y, "-", color=color)
            ax.plot(e[valid], y[valid], "o", color=color, linestyle="none")
            ax.plot(e[~valid], y[~valid], "o", color=color, linestyle="none",
                    markerfacecolor="none")
            if column == "flutter_mach":
                machs += [float(m) for m in y[np.isfinite(y)]]
        handles.append(Line2D([], [], color=color, marker="o", label=label.format(value)))
    limits = [theory.min_mach] + ([theory.max_mach] if max(machs, default=0.0)
                                  > theory.max_mach else [])
    for m, ls, sign in zip(limits, ("--", ":"), (">=", "<="), strict=False):
        handles.append(ax_m.axhline(m, color="k", ls=ls, lw=1,
                                    label=f"piston theory: Mach {sign} {m:g}"))
    lo, hi = min(machs + limits), max(machs + limits)
    pad = 0.06 * (hi - lo) if hi > lo else 0.5
    ax_m.set_ylim(lo - pad, hi + pad)  # the limit lines clear of the frame
    handles.append(Line2D([], [], color="0.3", marker="o", linestyle="none",
                          markerfacecolor="none",
                          label=f"hollow: outside piston theory's range (Mach "
                                f"{theory.min_mach:g}-{theory.max_mach:g})"))
    for ax, ylabel in ((ax_m, "flutter Mach"), (ax_f, "flutter frequency [Hz]")):
        ax.set_xlabel("extension [mm]")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 4),
               fontsize=8)
    first = selected[0] if selected else {"altitude_km": float("nan"), "aoa_deg": float("nan")}
    fig.suptitle(title.format(**first))
    return fig


def reference_flutter_figure(states: list[dict]) -> Figure:
    """Flutter speed [m/s] against extension [mm] at the reference condition: the rod model
    and the contact reference's own modes (left), and the rods' difference from the
    reference [%] (right).

    Parameters
    ----------
    states : list of dict
        State records of the summary with a ``reference_flutter`` record
        (:func:`telewing.io.study_files.reference_flutter_records`) and ``extension_mm``.
    """
    states = sorted((s for s in states if s.get("reference_flutter")),
                    key=lambda s: s["extension_mm"])
    fig, (ax_v, ax_d) = _new(1, 2, (10.0, 4.4))
    e = np.array([s["extension_mm"] for s in states], float)

    def column(name):
        return np.array([np.nan if s["reference_flutter"][name] is None
                         else s["reference_flutter"][name] for s in states], float)

    ax_v.plot(e, column("rod_model_flutter_speed_mps"), "o-", color="C0", label="rod model")
    ax_v.plot(e, column("flutter_speed_mps"), "s--", color="C3",
              label="contact reference's own modes")
    ax_d.axhline(0.0, color="k", lw=0.8)
    ax_d.plot(e, column("difference_percent"), "o-", color="C0")
    for ax, ylabel in ((ax_v, "flutter speed [m/s]"),
                       (ax_d, "rods against the contact reference [%]")):
        ax.set_xlabel("extension [mm]")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    ax_v.legend(fontsize=8)
    r0 = states[0]["reference_flutter"] if states else {"altitude_km": float("nan"),
                                                         "aoa_deg": float("nan")}
    fig.suptitle(f"flutter speed of the rod model and of the contact reference, "
                 f"{r0['altitude_km']:g} km, {r0['aoa_deg']:g} deg")
    return fig


def write_flutter_boundary_figures(rows: list[dict], out_dir) -> list[Path]:
    """Write ``flutter_vs_extension_aoa.png`` and ``flutter_vs_extension_altitude.png``
    (:func:`flutter_boundary_figure`) for the sweeps that have rows; returns the paths."""
    out = Path(out_dir)
    written = []
    for stem, sweep, *_ in BOUNDARY_FIGURES:
        if any(sweep in r["sweeps"] for r in rows):
            written.append(write_atomic(out / f"{stem}.png",
                                        _png(flutter_boundary_figure(rows, sweep))))
    return written


def _select(result, sweep: str):
    return [p for p in result.points if sweep in sweeps_of(result.config, p.altitude_m,
                                                            p.aoa_rad)]


def write_figures(result, out_dir) -> list[Path]:
    """Write every PNG figure of the study into ``out_dir``; returns the paths."""
    out = Path(out_dir)
    corr = result.identification.correlation
    written = [write_atomic(out / "static_maps.png", _png(static_maps_figure(result)))]
    if result.config.identification.method == "swarm":  # given rods: no swarm to plot
        written.append(write_atomic(out / "pso_convergence.png", _png(convergence_figure(
            result.identification.history_best, result.config.identification.fitness))))
    written.append(write_atomic(out / "mac.png", _png(mac_figure(
        corr.modal.mac, corr.reference_mode_index + 1, corr.equivalent_mode_index + 1))))
    written += write_mode_figures(result, out)
    for p in _select(result, "reference"):
        tag = f"e{1e3 * p.extension_m:g}"
        title = (f"e = {1e3 * p.extension_m:g} mm, {p.altitude_m / 1e3:g} km, "
                 f"{math.degrees(p.aoa_rad):g} deg")
        written.append(write_atomic(out / f"vg_{tag}.png",
                                    _png(vg_figure(p.result, p.points, f"V-g: {title}"))))
        written.append(write_atomic(out / f"vf_{tag}.png",
                                    _png(vf_figure(p.result, p.points, f"V-f: {title}"))))
    rows = [flutter_row(p, result.config) for p in result.points]
    written += write_flutter_boundary_figures(rows, out)
    refs = reference_flutter_records(result)
    if any(r is not None for r in refs):
        states = [{"extension_mm": 1e3 * s.extension_m, "reference_flutter": r}
                  for s, r in zip(result.states, refs, strict=True)]
        written.append(write_atomic(out / "flutter_rods_vs_reference.png",
                                    _png(reference_flutter_figure(states))))
    return written


#: Captions of the figures by file-name pattern (``{e}``: the extension [mm] in the name).
FIGURE_CAPTIONS = (
    (r"static_maps\.png", "static displacement of the focus nodes: contact reference, rod "
                          "model and error"),
    (r"pso_convergence\.png", "PSO convergence: 1 - F per iteration (log axis)"),
    (r"mac\.png", "MAC of the compared modes"),
    (r"modes_reference_e(?P<e>[\d.]+)\.png", "modes of the contact reference at e = {e} mm "
                                             "(upper-skin normal displacement)"),
    (r"modes_e(?P<e>[\d.]+)\.png", "modes of the rod-equivalent model at e = {e} mm "
                                   "(upper-skin normal displacement)"),
    (r"vg_e(?P<e>[\d.]+)\.png", "V-g at e = {e} mm, reference condition"),
    (r"vf_e(?P<e>[\d.]+)\.png", "V-f at e = {e} mm, reference condition"),
    (r"flutter_vs_extension_aoa\.png", "flutter Mach and frequency against extension, angle "
                                       "of attack sweep"),
    (r"flutter_vs_extension_altitude\.png", "flutter Mach and frequency against extension, "
                                            "altitude sweep"),
    (r"flutter_rods_vs_reference\.png", "flutter speed against extension: rod model and the "
                                        "contact reference's own modes"),
)


def figure_caption(name: str) -> str:
    """The caption (image alt text) of a figure file of the report; its stem if unknown."""
    for pattern, caption in FIGURE_CAPTIONS:
        m = re.fullmatch(pattern, name)
        if m:
            return caption.format(**m.groupdict())
    return Path(name).stem


def _fmt(x, spec: str = ".4g") -> str:
    return "-" if x is None else format(x, spec)


def _definition(ref: dict) -> str:
    text = ref.get("modal_base_state_definition")
    return f" ({text})" if text and text != ref["modal_base_state"] else ""


def _verdict(corr: dict) -> str:
    missed = corr.get("bounds_missed")
    if missed is None:
        return "not recorded"
    return "all hold" if not missed else "**missed**: " + "; ".join(missed)


def _criteria(corr: dict) -> str:
    crit = corr.get("criteria") or {}
    return ", ".join(f"{k} {v:.6f}" for k, v in crit.items()) or "not recorded"


def _compared(corr: dict) -> str:
    ref = ", ".join(str(m) for m in corr["reference_modes"])
    eq = ", ".join(str(m) for m in corr["equivalent_modes"])
    n = len(corr["reference_modes"])
    what = (f"the first {n} out-of-plane wing modes (bending, torsion) of each model"
            if corr["mode_selection"] == "out-of-plane" else f"the first {n} modes of each model")
    return f"{what}: reference modes {ref}; equivalent modes {eq}"


def _modes_table(summary: dict) -> list[str]:
    """Every mode of the reference and of each state: frequency [Hz] and class."""
    ref = summary["reference"]
    columns = [(f"reference e = {ref['extension_mm']:g} mm ({ref['modal_base_state']})",
                ref["mode_classes"])]
    columns += [(f"equivalent e = {s['extension_mm']:g} mm", s["mode_classes"])
                for s in summary["states"]]
    n = max(len(c) for _, c in columns)
    lines = ["", "## Modes and their classes", "",
             "Frequency [Hz] and class of every mode (by where its kinetic energy goes; "
             "docs/modal.md).", "",
             "| mode | " + " | ".join(name for name, _ in columns) + " |",
             "|---|" + "---|" * len(columns)]
    for k in range(n):
        cells = [f"{c[k]['frequency_hz']:.3f} {c[k]['class']}" if k < len(c) else "-"
                 for _, c in columns]
        lines.append(f"| {k + 1} | " + " | ".join(cells) + " |")
    return lines


def _given(summary: dict) -> bool:
    """Whether the study's rods were given (``[identification] method = "given"``), not
    identified; summaries written before the method was recorded were identified."""
    return summary["identification"].get("method", "swarm") == "given"


def _checks_table(summary: dict) -> list[str]:
    """Every state's rod model against its own contact reference, with the bounds missed."""
    states = [s for s in summary["states"] if s.get("check")]
    if not states:
        return []
    given = _given(summary)
    rods = ("The rods given in the configuration" if given
            else "The rods identified at the reference extension")
    lines = ["", "## The rod model at every state, against that state's contact reference", "",
             f"{rods}, correlated at each extension with "
             "the contact reference solved there (docs/equivalence.md, \"Every morph state\"; "
             "bounds: static 3 %, frequencies 1 %, paired MAC 0.99, off-pair 0.1).", "",
             "| extension [mm] | rods | static error [%] | frequency errors [%] | paired MAC min "
             "| bounds |", "|---|---|---|---|---|---|"]
    for s in states:
        c = s["check"]
        errors = " / ".join(f"{e:+.2f}" for e in c["paired_frequency_error_percent"])
        verdict = ("all hold" if not c["bounds_missed"]
                   else "**missed**: " + "; ".join(c["bounds_missed"]))
        here = (" (reference)" if given else " (identified)") if c["identified_here"] else ""
        lines.append(f"| {s['extension_mm']:g}{here} | {c['n_rods']} | "
                     f"{c['static_error_percent']:.2f} | {errors} | "
                     f"{min(c['paired_mac']):.4f} | {verdict} |")
    return lines


def _reference_flutter_table(summary: dict) -> list[str]:
    """The rod model's flutter point at the reference flight condition beside that of the
    contact reference's own modes, per state; [] when the study has none."""
    states = [s for s in summary["states"] if s.get("reference_flutter")]
    if not states:
        return []
    r0 = states[0]["reference_flutter"]

    def speed(v, r):
        return f"{v:.1f}" if v is not None else f"none below {r['max_speed_mps']:.0f}"

    lines = ["", "## Flutter on the contact reference's own modes", "",
             f"At {r0['altitude_km']:g} km, {r0['aoa_deg']:g} deg: the rod model's flutter "
             "point against the same flutter analysis of the contact reference's modes at that "
             "extension (docs/study.md, \"The contact reference's flutter point at every "
             "state\"): what the equivalence costs in the flutter speed.", "",
             "| extension [mm] | V_f rods [m/s] | V_f contact reference [m/s] | rods / reference "
             "| coupled modes (reference) |", "|---|---|---|---|---|"]
    for s in states:
        r = s["reference_flutter"]
        diff = ("" if r["difference_percent"] is None
                else f"{r['difference_percent']:+.2f} %")
        lines.append(f"| {s['extension_mm']:g} | {speed(r['rod_model_flutter_speed_mps'], r)} | "
                     f"{speed(r['flutter_speed_mps'], r)} | {diff} | "
                     f"{' '.join(map(str, r['coupled_modes']))} |")
    return lines


def _rods_table(summary: dict) -> list[str]:
    """Rods of every morph state, per interface: count, wing-side overlap nodes without a rod,
    mean length and inclination."""
    states = [s for s in summary["states"] if s.get("rods")]
    if not states:
        return []
    lines = ["", "## Rods per morph state", "",
             "| extension [mm] | interface | rods | wing-side nodes without a rod | mean length "
             "[mm] | inclination mean / max [deg] |", "|---|---|---|---|---|---|"]
    for s in states:
        for name, r in s["rods"].items():
            lines.append(f"| {s['extension_mm']:g} | {name} | {r['n_rods']} | "
                         f"{r['n_wing_nodes_without_rod']} | {r['length_mean_mm']:.3f} | "
                         f"{r['inclination_mean_deg']:.1f} / {r['inclination_max_deg']:.1f} |")
    return lines


def _humps_table(summary: dict) -> list[str]:
    """Every hump (a mode whose g crosses zero and is stable again within the sweep) of the
    flutter rows, with its peak g and whether it counts as flutter; [] without humps."""
    humps = [(r, c) for r in summary["flutter"] for c in r.get("crossings", ())
             if c["kind"] == "hump"]
    if not humps:
        return []
    threshold = humps[0][0].get("hump_peak_g")
    lines = ["", "## Humps", "",
             f"A hump is a mode whose damping g crosses zero from below and is stable again "
             f"within the speed range; it is the flutter point only when its peak g exceeds "
             f"`[flutter] hump_peak_g` = {_fmt(threshold, 'g')} (a hump below it is removed by "
             f"the structural damping of a real structure, g = 0.01-0.03; "
             f"docs/aero_flutter.md). Humps at or below it are listed here and in the rows' "
             f"warnings, not taken as the flutter point.", "",
             "| extension [mm] | altitude [km] | aoa [deg] | mode | V [m/s] | Mach | f [Hz] | "
             "peak g | stable again at [m/s] | taken as flutter |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r, c in humps:
        taken = ("**flutter point**" if c["flutter_point"] else
                 "yes (above the threshold)" if c["flutter"] else "no (below the threshold)")
        lines.append(f"| {r['extension_mm']:g} | {r['altitude_km']:g} | {r['aoa_deg']:g} | "
                     f"{c['mode']} | {_fmt(c['speed_mps'], '.1f')} | {_fmt(c['mach'])} | "
                     f"{_fmt(c['frequency_hz'], '.3f')} | {_fmt(c['peak_g'], '.3g')} | "
                     f"{_fmt(c['return_speed_mps'], '.1f')} | {taken} |")
    return lines


#: What each route of the NASTRAN-95 deck gives it (docs/nastran.md).
NASTRAN95_ROUTES = {
    "modal": "the exact modal reduction of telewing's flutter basis onto the spline points",
    "matrices": "telewing's assembled stiffness and mass with the supports as SPC1 / MPC",
}


def _nastran95_section(summary: dict) -> list[str]:
    """NASTRAN-95's flutter point of the reference state beside telewing's (``[output]
    nastran95``); [] when it was not asked for."""
    n = summary.get("nastran95")
    if not n:
        return []
    route = NASTRAN95_ROUTES.get(n["structure"], n["structure"])
    ms = n["k_method_machs"]
    machs = ("Mach " + ", ".join(f"{m:.4g}" for m in ms) if len(ms) <= 5 else
             f"{len(ms)} Mach numbers from {ms[0]:.4g} to {ms[-1]:.4g}")
    lines = ["", "## NASTRAN-95: a second opinion on the reference point", "",
             f"NASTRAN-95 (NASA's Nastran; docs/nastran.md, \"The study's NASTRAN-95 deck\") on "
             f"the reference state e = {n['extension_mm']:g} mm at {n['altitude_km']:g} km, "
             f"{n['aoa_deg']:g} deg: {route} (route `{n['structure']}`), its own infinite "
             f"plate spline on the same {n['n_spline_points']} points, CAERO5 piston-theory "
             f"strips on telewing's panels and the K method at {machs} "
             f"({n['n_loops']} loops). Deck: `{n['deck']}`.", ""]
    if n["status"] in ("not run", "failed"):
        return lines + [f"**Not compared**: the deck was written, NASTRAN-95 {n['status']}: "
                        f"{n['message']}"]
    t, m = n["telewing"], n["nastran95"]
    lines += ["| | V_f [m/s] | Mach | f [Hz] |", "|---|---|---|---|",
              f"| telewing (flutter stage) | {_fmt(t['flutter_speed_mps'], '.1f')} | "
              f"{_fmt(t['flutter_mach'])} | {_fmt(t['flutter_frequency_hz'], '.3f')} |",
              f"| NASTRAN-95 (K method, matched point) | {_fmt(m['flutter_speed_mps'], '.1f')} | "
              f"{_fmt(m['flutter_mach'])} | {_fmt(m['flutter_frequency_hz'], '.3f')} |",
              f"| telewing / NASTRAN-95 - 1 [%] | {_fmt(n['speed_difference_percent'], '+.3f')} "
              f"| | {_fmt(n['frequency_difference_percent'], '+.3f')} |"]
    if n["status"] != "flutter":
        lines += ["", f"NASTRAN-95: {n['status']} ({n['message']})."]
    if n.get("telewing_note"):
        lines += ["", f"{n['telewing_note']}: the K method ran over the whole speed sweep."]
    shown = n["lowest_crossings"]
    if len(shown) > 3:  # the three nearest the matched point (all of them in summary.json)
        at = m["flutter_mach"] if m["flutter_mach"] is not None else shown[0]["mach"]
        shown = sorted(sorted(shown, key=lambda c: abs(c["mach"] - at))[:3],
                       key=lambda c: c["mach"])
    if shown:
        crossings = "; ".join(f"Mach {c['mach']:.4g}: {c['speed_mps']:.1f} m/s, "
                              f"{c['frequency_hz']:.3f} Hz" for c in shown)
        which = ("" if len(shown) == len(n["lowest_crossings"]) else
                 f" (the {len(shown)} nearest the matched point; all "
                 f"{len(n['lowest_crossings'])} in summary.json)")
        lines += ["", f"NASTRAN-95's lowest V-g crossing per Mach number{which}: {crossings}."]
    if n["max_mode_difference_percent"] is not None:
        lines += ["", f"Modes of the flutter basis: NASTRAN-95's within "
                      f"{n['max_mode_difference_percent']:.2g} % of telewing's "
                      f"({len(n['telewing_modes_hz'])} modes)."]
    if n["wall_time_s"] is not None:
        lines += ["", f"NASTRAN-95 run: {n['wall_time_s']:.0f} s"
                      + (" (reused from the run folder's cache)." if n["reused"] else ".")]
    return lines


def report_markdown(summary: dict, figures: list[str]) -> str:
    """The one-page Markdown report from the summary record and the figure file names."""
    ident, corr, ref = summary["identification"], summary["correlation"], summary["reference"]
    if _given(summary):
        rods = 'Rods given in the configuration ([identification] method = "given")'
        search, at = "at the given set, no search.", "given"
    else:
        rods, at = "Identified rods", "identified"
        search = f"after {ident['n_evaluations']} evaluations ({ident['search']})."
    lines = [
        "# telewing study report",
        "",
        f"telewing {summary['software']['version']}; mesh: {summary['settings']['mesh']['preset']}"
        f" preset, {summary['mesh']['n_nodes']} nodes, {summary['mesh']['n_elements']} "
        "elements.",
        "",
        "## Identification and correlation (reference extension "
        f"{ref['extension_mm']:g} mm)",
        "",
        f"- **Verdict against the accuracy bounds** (static error 3 %, frequency errors 1 %, "
        f"paired MAC 0.99, off-pair MAC 0.1): {_verdict(corr)}.",
        f"- {rods}: E = {ident['youngs_modulus_mpa']:.6g} MPa, h = "
        f"{ident['gap_mm']:.4g} mm, alpha = {ident['length_coefficient']:.4g} (A = "
        f"{ident['rod_area_mm2']:g} mm^2); fitness F = {ident['fitness']:.9f} "
        f"({ident.get('fitness_criterion', 'cosine')}) {search}",
        f"- Every criterion at the {at} set: {_criteria(corr)}.",
        f"- Static: maximum error {corr['max_static_error_percent']:.3g} % "
        f"(normalisation {corr['static_error_normalisation']}).",
        f"- Modes of the reference linearised about the **{ref['modal_base_state']}** state"
        f"{_definition(ref)}.",
        f"- Compared: {_compared(corr)}.",
        f"- Paired modes: MAC >= {corr['min_paired_mac']:.4f}, off-pair <= "
        f"{corr['max_off_pair_mac']:.4f}; largest frequency error "
        f"{corr['max_abs_frequency_error_percent']:.3g} %.",
        "",
        "| mode (ref / eq) | class (ref / eq) | reference [Hz] | equivalent [Hz] | error [%] | "
        "MAC |",
        "|---|---|---|---|---|---|",
    ]
    for i, (a, b) in enumerate(zip(corr["paired_reference_modes"],
                                   corr["paired_equivalent_modes"], strict=True)):
        ca, cb = corr["paired_reference_classes"][i], corr["paired_equivalent_classes"][i]
        lines.append(f"| {a} / {b} | {ca or '-'} / {cb or '-'} | "
                     f"{corr['paired_reference_hz'][i]:.3f} | "
                     f"{corr['paired_equivalent_hz'][i]:.3f} | "
                     f"{corr['paired_frequency_error_percent'][i]:+.3f} | "
                     f"{corr['paired_mac'][i]:.4f} |")
    lines += _modes_table(summary)
    lines += _checks_table(summary)
    lines += _reference_flutter_table(summary)
    lines += _rods_table(summary)
    theory = PistonTheory()
    lines += ["", "## Flutter", "",
              f"Piston theory: whether the point lies in piston theory's Mach range "
              f"[{theory.min_mach:g}, {theory.max_mach:g}] (`valid` in flutter.csv and "
              "summary.json; docs/study.md).", "",
              "| extension [mm] | altitude [km] | aoa [deg] | V_f [m/s] | Mach | f [Hz] | "
              "coupled modes | piston theory |", "|---|---|---|---|---|---|---|---|"]
    for r in summary["flutter"]:
        if r["status"] == NO_FLUTTER:
            text = f"{NO_FLUTTER} ({r['max_speed_mps']:g} m/s) | - | - | -"
        else:
            text = (f"{_fmt(r['flutter_speed_mps'], '.1f')} | {_fmt(r['flutter_mach'])} | "
                    f"{_fmt(r['flutter_frequency_hz'], '.3f')} | "
                    f"{' '.join(str(m) for m in r['coupled_modes'])}")
        valid = {True: "in range", False: "**outside**"}.get(r.get("valid"), "-")
        lines.append(f"| {r['extension_mm']:g} | {r['altitude_km']:g} | {r['aoa_deg']:g} | "
                     f"{text} | {valid} |")
    lines += _humps_table(summary)
    lines += _nastran95_section(summary)
    if summary["warnings"]:
        lines += ["", "## Warnings", ""] + [f"- {w}" for w in summary["warnings"]]
    lines += ["", "## Figures"]
    for f in figures:
        lines += ["", f"![{figure_caption(Path(f).name)}]({Path(f).name})"]
    return "\n".join(lines) + "\n"


def write_report(path, summary: dict, figures: list) -> Path:
    """Write the Markdown report (see :func:`report_markdown`) atomically."""
    return write_atomic(path, report_markdown(summary, [str(f) for f in figures]))
