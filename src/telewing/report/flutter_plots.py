"""V-g and V-f diagrams of a flutter sweep (matplotlib, Agg canvas, PNG).

Every branch is a curve; the flutter point (open red circle), humps that do not count as flutter
(open triangles: up where g rises through zero, down where it is back at zero), further
crossings of g = 0 from below (black crosses) and divergence speeds (dashed vertical lines) are
marked, and every curve and marker kind has one legend entry. The legend sits right of the
axes, off the curves (docs/aero_flutter.md for crossings and humps).

Figures are built on :class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot state, no
display needed) and written atomically (:func:`telewing.io.files.write_atomic`).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..flutter.points import FlutterPoints
from ..flutter.results import FlutterResult
from ..io.files import write_atomic


def _figure(title: str) -> tuple[Figure, object]:
    fig = Figure(figsize=(8.0, 4.5), dpi=120, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.set_title(title)
    ax.set_xlabel("speed [m/s]")
    ax.grid(True, alpha=0.3)
    return fig, ax


def _branch_style(j: int) -> dict:
    """Colour and line style of branch ``j`` (ten colours, then dashed, dotted, ...)."""
    return {"color": f"C{j % 10}", "ls": ("-", "--", ":", "-.")[(j // 10) % 4], "lw": 1.2}


def crossing_roles(points: FlutterPoints) -> list[str]:
    """The role of every crossing on the plots (no plotting): ``"flutter"`` (the flutter
    point), ``"hump"`` (a hump that does not count as flutter: its peak g stays at or below
    ``hump_peak_g``, docs/aero_flutter.md) or ``"further"`` (any other crossing).

    Points without crossing kinds (``kind``, ``is_flutter``, ``flutter_index``) take the
    lowest crossing as the flutter point and the others as further crossings.
    """
    n = int(np.asarray(points.speed_mps).size)
    flutter = getattr(points, "flutter_index", 0 if n else None)
    kind = getattr(points, "kind", None)
    counts = getattr(points, "is_flutter", None)
    roles = []
    for c in range(n):
        if c == flutter:
            roles.append("flutter")
        elif kind is not None and counts is not None and kind[c] == "hump" and not counts[c]:
            roles.append("hump")
        else:
            roles.append("further")
    return roles


def _mark_points(ax, points: FlutterPoints | None, values: np.ndarray | None) -> None:
    """The flutter point, the humps that are not flutter (their return to g = 0 too on the
    V-g plot, ``values`` None), the further crossings and the divergence speeds, each kind
    with one legend entry."""
    if points is None:
        return
    roles = crossing_roles(points)
    threshold = getattr(points, "hump_peak_g", None)
    back = getattr(points, "return_speed_mps", None)
    seen = set()

    def once(label: str) -> str | None:
        key = label.split(":")[0]
        if key in seen:
            return None
        seen.add(key)
        return label

    for c, role in enumerate(roles):
        v = points.speed_mps[c]
        y = 0.0 if values is None else values[c]
        if role == "flutter":
            ax.plot(v, y, "o", color="r", ms=9, mfc="none", mew=2, linestyle="none", zorder=5,
                    label=f"flutter point: {v:.0f} m/s (mode {int(points.mode[c]) + 1})")
        elif role == "hump":
            text = "hump, not flutter" + (f" (peak g <= {threshold:g})" if threshold is not None
                                          else "")
            ax.plot(v, y, "^", color="k", ms=8, mfc="none", mew=1.5, linestyle="none",
                    zorder=5, label=once(text))
            if values is None and back is not None and np.isfinite(back[c]):
                ax.plot(back[c], 0.0, "v", color="k", ms=8, mfc="none", mew=1.5,
                        linestyle="none", zorder=5, label=once("hump: g back to 0"))
        else:
            ax.plot(v, y, "x", color="k", ms=8, mew=1.5, linestyle="none", zorder=5,
                    label=once("further crossing of g = 0"))
    for i, v in enumerate(points.divergence_speed_mps):
        ax.axvline(v, color="k", ls="--", lw=1,
                   label=f"divergence: {v:.0f} m/s" if i == 0 else None)


def _legend(fig: Figure, ax) -> None:
    """One legend right of the axes (off the curves): the branches, then the markers."""
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right upper", fontsize=7,
               ncols=2 if len(labels) > 16 else 1)


def vg_figure(result: FlutterResult, points: FlutterPoints | None = None,
              title: str = "V-g") -> Figure:
    """Damping g of every branch against speed [m/s]; the flutter point, further crossings
    and divergence speeds marked, the legend right of the axes."""
    fig, ax = _figure(title)
    g = result.damping_g
    for j in range(result.n_modes):
        ax.plot(result.speeds_mps, g[:, j], label=f"mode {j + 1}", **_branch_style(j))
    ax.axhline(0.0, color="k", lw=0.8)
    _mark_points(ax, points, None)
    finite = g[np.isfinite(g)]
    if finite.size:
        span = max(np.percentile(np.abs(finite), 95), 1e-6)
        ax.set_ylim(-1.5 * span, 1.5 * span)
    ax.set_ylabel("damping g")
    _legend(fig, ax)
    return fig


def vf_figure(result: FlutterResult, points: FlutterPoints | None = None,
              title: str = "V-f") -> Figure:
    """Frequency [Hz] of every branch against speed [m/s]; the flutter point, further
    crossings and divergence speeds marked, the legend right of the axes."""
    fig, ax = _figure(title)
    f = np.where(result.is_real, np.nan, result.frequency_hz)
    for j in range(result.n_modes):
        ax.plot(result.speeds_mps, f[:, j], label=f"mode {j + 1}", **_branch_style(j))
    _mark_points(ax, points, None if points is None else points.frequency_hz)
    ax.set_ylabel("frequency [Hz]")
    _legend(fig, ax)
    return fig


def _png(fig: Figure) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def write_vg_vf_plots(result: FlutterResult, points: FlutterPoints | None, out_dir,
                      title: str = "") -> tuple[Path, Path]:
    """Write ``vg.png`` and ``vf.png`` into ``out_dir``; returns their paths."""
    out = Path(out_dir)
    prefix = f"{title}: " if title else ""
    vg = write_atomic(out / "vg.png", _png(vg_figure(result, points, prefix + "V-g")))
    vf = write_atomic(out / "vf.png", _png(vf_figure(result, points, prefix + "V-f")))
    return vg, vf
