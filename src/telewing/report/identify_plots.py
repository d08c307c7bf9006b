"""Plots of the identification stage: convergence curve, MAC matrix, static error map,
sensitivity (matplotlib, Agg canvas, PNG).

Figures are built on :class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot state, no
display needed) and written atomically (:func:`telewing.io.flutter_files.write_atomic`).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..equivalence.identify import IdentificationResult
from ..equivalence.sensitivity import GapCoefficientScan, ModulusScan
from ..equivalence.wing import Correlation
from ..io.flutter_files import write_atomic


def _figure(size=(7.0, 4.5)) -> Figure:
    fig = Figure(figsize=size, dpi=120, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def convergence_figure(result: IdentificationResult) -> Figure:
    """Best fitness per iteration (and the swarm mean), ``1 - F`` on a log axis."""
    fig = _figure()
    ax = fig.add_subplot()
    it = np.arange(1, result.swarm.history_best.size + 1)
    ax.semilogy(it, np.maximum(1.0 - result.swarm.history_best, 1e-16), "o-", ms=3,
                label="best")
    ax.semilogy(it, np.maximum(1.0 - result.swarm.history_mean, 1e-16), lw=1, alpha=0.7,
                label="swarm mean")
    ax.set_xlabel("iteration")
    ax.set_ylabel("1 - F")
    ax.set_title(f"PSO convergence: F = {result.fitness:.7f}")
    ax.grid(True, which="both", alpha=0.3)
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
