"""Plots of the identification stage: convergence curve, MAC matrix, static error map,
sensitivity (matplotlib, Agg canvas, PNG).

Figures are built on :class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot state, no
display needed) and written atomically (:func:`telewing.io.files.write_atomic`).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from ..equivalence.fitness import DEFAULT_MEASURE
from ..equivalence.identify import IdentificationResult
from ..equivalence.sensitivity import GapCoefficientScan, ModulusScan
from ..equivalence.wing import Correlation
from ..io.files import write_atomic


def _figure(size=(7.0, 4.5)) -> Figure:
    fig = Figure(figsize=size, dpi=120, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


#: What ``1 - F`` is for each fitness criterion (docs/equivalence.md, "Fitness").
ONE_MINUS_F = {
    "relative_error": "1 - F = |u_eq - u_ref| / |u_ref| (static error norm)",
    "cosine": "1 - F = 1 - cos(u_eq, u_ref) (shape misfit)",
    "cosine_magnitude": "1 - F (shape and size misfit)",
}
#: Floor of ``1 - F`` on the log axis (F = 1 exactly would have no place on it).
MISFIT_FLOOR = 1e-16


def misfit_label(measure: str = DEFAULT_MEASURE) -> str:
    """Axis label of ``1 - F`` for the fitness criterion ``measure``."""
    return ONE_MINUS_F.get(measure, f"1 - F ({measure})")


def misfit_axis(ax, iterations: np.ndarray, curves, measure: str = DEFAULT_MEASURE) -> None:
    """Plot ``1 - F`` of each ``(F per iteration, label, style)`` on a log axis, labelled with
    what it is (:func:`misfit_label`); values below :data:`MISFIT_FLOOR` sit on it."""
    for fitness, label, style in curves:
        misfit = np.maximum(1.0 - np.asarray(fitness, float), MISFIT_FLOOR)
        ax.semilogy(iterations, misfit, label=label, **style)
    ax.set_xlabel("iteration")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel(misfit_label(measure))
    ax.grid(True, which="both", alpha=0.3)


def convergence_figure(result: IdentificationResult, measure: str = DEFAULT_MEASURE) -> Figure:
    """Best ``1 - F`` per iteration (and the swarm mean) on a log axis.

    Parameters
    ----------
    result : IdentificationResult
    measure : str
        The fitness criterion of the run (:data:`telewing.equivalence.fitness.MEASURES`):
        names what ``1 - F`` is on the axis (the static error norm for ``relative_error``).
    """
    fig = _figure()
    ax = fig.add_subplot()
    it = np.arange(1, result.swarm.history_best.size + 1)
    misfit_axis(ax, it, [(result.swarm.history_best, "best", {"marker": "o", "ms": 3}),
                         (result.swarm.history_mean, "swarm mean", {"lw": 1, "alpha": 0.7})],
                measure)
    ax.set_title(f"PSO convergence: best 1 - F = {1.0 - result.fitness:.3g} "
                 f"(F = {result.fitness:.7f})")
    ax.legend()
    return fig


def mac_figure(corr: Correlation) -> Figure:
    """The MAC matrix of the compared modes with its values (ticks: mode number and frequency);
    the one-to-one pairs outlined."""
    fig = _figure((5.5, 4.8))
    ax = fig.add_subplot()
    mac = corr.modal.mac
    im = ax.imshow(mac, vmin=0.0, vmax=1.0, cmap="viridis", origin="upper")
    for i in range(mac.shape[0]):
        for j in range(mac.shape[1]):
            ax.text(j, i, f"{mac[i, j]:.2f}", ha="center", va="center", fontsize=7,
                    color="k" if mac[i, j] > 0.5 else "w")
    pr = corr.modal.pairing
    ax.plot(pr.equivalent_modes, pr.reference_modes, "rs", mfc="none", ms=14)
    ax.set_xticks(range(mac.shape[1]), [f"{int(n) + 1}: {f:.1f}" for n, f in
                                        zip(corr.equivalent_mode_index, corr.equivalent_hz,
                                            strict=True)], rotation=45)
    ax.set_yticks(range(mac.shape[0]), [f"{int(n) + 1}: {f:.1f}" for n, f in
                                        zip(corr.reference_mode_index, corr.reference_hz,
                                            strict=True)])
    ax.set_xlabel("equivalent model mode: frequency [Hz]")
    ax.set_ylabel("reference mode: frequency [Hz]")
    ax.set_title("MAC")
    fig.colorbar(im, ax=ax)
    return fig


def error_map_figure(corr: Correlation, nodes_m: np.ndarray) -> Figure:
    """Static error per focus node over the planform (X chordwise, Y spanwise) [%]."""
    fig = _figure()
    ax = fig.add_subplot()
    x = 1e3 * nodes_m[corr.focus_nodes]
    order = np.argsort(corr.static.error)
    sc = ax.scatter(x[order, 1], x[order, 0], c=100.0 * corr.static.error[order], s=8,
                    cmap="magma")
    ax.set_xlabel("Y [mm]")
    ax.set_ylabel("X [mm]")
    ax.invert_yaxis()
    ax.set_title(f"static error ({corr.static.normalisation}), max "
                 f"{100.0 * corr.static.max_abs_error:.3g} %")
    fig.colorbar(sc, ax=ax, label="error [%]")
    return fig


def plane_error_map_figure(corr: Correlation, nodes_m: np.ndarray, normal_axis: int = 2,
                           span_axis: int = 1) -> Figure:
    """Static error per focus node in the plane normal to ``normal_axis`` [%]: a scatter of
    the focus nodes with the span axis across and the third axis up (any structure's map; the
    wing's planform map is :func:`error_map_figure`).

    Parameters
    ----------
    corr : Correlation
        ``corr.static.error`` shape (n_focus,), on ``corr.focus_nodes``.
    nodes_m : ndarray, shape (n_nodes, 3)
        Node coordinates [m] (plotted in mm).
    normal_axis, span_axis : int
        Global axes (0 x, 1 y, 2 z), different.
    """
    if normal_axis == span_axis:
        raise ValueError(f"normal_axis and span_axis must differ, got {normal_axis}")
    third = 3 - normal_axis - span_axis
    names = "XYZ"
    fig = _figure()
    ax = fig.add_subplot()
    x = 1e3 * nodes_m[corr.focus_nodes]
    order = np.argsort(corr.static.error)
    sc = ax.scatter(x[order, span_axis], x[order, third], c=100.0 * corr.static.error[order],
                    s=12, cmap="magma")
    ax.set_xlabel(f"{names[span_axis]} [mm]")
    ax.set_ylabel(f"{names[third]} [mm]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"static error ({corr.static.normalisation}) on {corr.focus_nodes.size} "
                 f"focus nodes, max {100.0 * corr.static.max_abs_error:.3g} %")
    fig.colorbar(sc, ax=ax, label="error [%]")
    return fig


def sensitivity_figure(grid: GapCoefficientScan, modulus: ModulusScan) -> Figure:
    """Fitness over (h, alpha) at fixed E (``1 - F``, log colours) and over E."""
    fig = _figure((11.0, 4.5))
    ax1, ax2 = fig.subplots(1, 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        z = np.log10(np.maximum(1.0 - grid.fitness, 1e-16))
    im = ax1.pcolormesh(grid.length_coefficient, 1e3 * grid.gap_m, z, shading="nearest",
                        cmap="viridis_r")
    ax1.set_xlabel("alpha [-]")
    ax1.set_ylabel("h [mm]")
    ax1.set_title(f"log10(1 - F) at E = {1e-6 * grid.youngs_modulus_pa:.4g} MPa")
    fig.colorbar(im, ax=ax1)
    ax2.semilogx(1e-6 * modulus.youngs_modulus_pa, modulus.fitness, "o-", ms=3)
    ax2.set_xlabel("E [MPa]")
    ax2.set_ylabel("F")
    ax2.set_title(f"F over E at h = {1e3 * modulus.gap_m:.3g} mm, "
                  f"alpha = {modulus.length_coefficient:.3g}")
    ax2.grid(True, which="both", alpha=0.3)
    return fig


def save_png(fig: Figure, path) -> Path:
    """Render ``fig`` as PNG and write it atomically."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return write_atomic(path, buf.getvalue())
