"""Mode-shape figures: the normal displacement of the upper skin over the wing's planform
(matplotlib, Agg canvas, PNG).

One figure per model: the first modes (default :data:`N_MODE_PANELS`) of the contact
reference (``modes_reference_e<mm>.png``) and of each morph state's rod model
(``modes_e<mm>.png``), one small panel per mode, each titled with its frequency [Hz] and class
(bending, torsion, in-plane, actuator-local, panel: docs/modal.md). The colour is the normal
displacement ``uz`` of the upper-skin nodes, scaled per mode to its largest ``|uz|`` and signed
so that the largest is positive (mode shapes have no sign); the panels span the whole upper
skin, the part inside the fuselage (``Y < 0``, left of the dashed line) included.

:func:`planform_modes` only collects the numbers (no plotting); :func:`mode_shapes_figure`
draws them. Figures use :class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot
state, no display needed) and are written atomically
(:func:`telewing.io.files.write_atomic`).
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.tri import Triangulation

from ..fem.dofs import build_dof_map
from ..fem.kinds import element_kind
from ..fem.mesh import Mesh
from ..io.files import write_atomic

#: Modes drawn per model (the first ones).
N_MODE_PANELS = 6
#: Skin part whose nodes are drawn.
SKIN_PART = "upper_skin"
#: A panel says how small ``uz`` is against the in-plane motion below this ratio of
#: ``max |uz|`` to ``max |u|`` [-].
SMALL_NORMAL_RATIO = 0.5


@dataclass(frozen=True)
class PlanformModes:
    """Mode shapes of one model on the upper skin's planform.

    Attributes
    ----------
    xy_m : ndarray, shape (n_nodes, 2)
        Global X (chordwise) and Y (spanwise) of the skin nodes [m].
    triangles : ndarray of int, shape (n_triangles, 3), or None
        The skin's elements as triangles (quadrilaterals split in two), indices into ``xy_m``;
        None: no elements (the nodes are drawn as points).
    uz : ndarray, shape (n_modes, n_nodes)
        Normal displacement of the mass-normalised modes [m kg^-1/2].
    u_max : ndarray, shape (n_modes,)
        Largest translation magnitude ``|u|`` of each mode on the skin [m kg^-1/2].
    frequencies_hz : ndarray, shape (n_modes,)
    classes : tuple of str
        Class of each mode (docs/modal.md).
    """

    xy_m: np.ndarray
    triangles: np.ndarray | None
    uz: np.ndarray
    u_max: np.ndarray
    frequencies_hz: np.ndarray
    classes: tuple[str, ...]


def skin_triangles(mesh: Mesh, part: str = SKIN_PART) -> tuple[np.ndarray, np.ndarray | None]:
    """The nodes of a shell part and its elements as triangles.

    Parameters
    ----------
    mesh : Mesh
    part : str
        Block name and node set of the part.

    Returns
    -------
    nodes : ndarray of int, shape (n,)
        Global node numbers, ascending.
    triangles : ndarray of int, shape (m, 3), or None
        Triangles as indices into ``nodes``; None when the mesh has no shell block named
        ``part`` (then ``nodes`` is the node set ``part``).
    """
    tris = []
    for b in mesh.blocks:
        if b.name != part or not element_kind(b.kind).is_shell:
            continue
        c = b.connectivity
        tris += [c[:, [0, 1, 2]], c[:, [0, 2, 3]]] if c.shape[1] == 4 else [c]
    if not tris:
        return np.asarray(mesh.node_sets[part], dtype=np.int64), None
    tri = np.concatenate(tris)
    nodes, local = np.unique(tri, return_inverse=True)
    return nodes, local.reshape(tri.shape)


def planform_modes(mesh: Mesh, shapes_m: np.ndarray, frequencies_hz, classes,
                   n_modes: int = N_MODE_PANELS, part: str = SKIN_PART) -> PlanformModes:
    """The first ``n_modes`` mode shapes on the skin's planform (no plotting).

    Parameters
    ----------
    mesh : Mesh
        The model's mesh (global coordinates [m]).
    shapes_m : ndarray, shape (n_all_modes, n_nodes, 3)
        Nodal translations of the mass-normalised modes [m kg^-1/2].
    frequencies_hz : array_like, shape (n_all_modes,)
    classes : sequence of str, length n_all_modes
    n_modes : int
        Modes kept (the first ones; fewer if there are fewer).
    part : str
        The skin part (block name and node set).
    """
    shapes = np.asarray(shapes_m, dtype=float)
    k = min(int(n_modes), shapes.shape[0])
    nodes, triangles = skin_triangles(mesh, part)
    u = shapes[:k][:, nodes, :]
    return PlanformModes(xy_m=np.asarray(mesh.nodes_m)[nodes, :2], triangles=triangles,
                         uz=u[:, :, 2], u_max=np.linalg.norm(u, axis=2).max(axis=1, initial=0.0),
                         frequencies_hz=np.asarray(frequencies_hz, float)[:k],
                         classes=tuple(classes[:k]))


def panel_title(number: int, frequency_hz: float, mode_class: str) -> str:
    """Title of one mode's panel, e.g. ``"mode 2: 31.42 Hz, torsion"`` (number from 1)."""
    return f"mode {number}: {frequency_hz:.2f} Hz, {mode_class}"


def mode_shapes_figure(modes: PlanformModes, title: str = "", ncols: int = 2) -> Figure:
    """One panel per mode: ``uz / max |uz|`` of the skin over the planform (Y span
    horizontal, X chord downward, equal axes [mm]), titled with the mode's frequency [Hz] and
    class; a dashed line at the fuselage side (Y = 0) when the skin crosses it.

    Parameters
    ----------
    modes : PlanformModes
    title : str
        Figure title.
    ncols : int
        Panels per row.
    """
    n = modes.uz.shape[0]
    ncols = max(1, min(ncols, n))
    nrows = max(1, math.ceil(n / ncols))
    xy = 1e3 * modes.xy_m
    span = np.ptp(xy[:, 1]) if xy.size else 1.0
    chord = np.ptp(xy[:, 0]) if xy.size else 1.0
    width = 5.2 * ncols + 1.2
    panel_h = 4.6 * min(max(chord / span, 0.15), 1.0) if span > 0 else 2.0
    fig = Figure(figsize=(width, nrows * (panel_h + 0.8) + 0.7), dpi=110,
                 layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    levels = np.linspace(-1.0, 1.0, 21)
    tri = None if modes.triangles is None else Triangulation(xy[:, 1], xy[:, 0],
                                                             modes.triangles)
    crosses = xy.size and xy[:, 1].min() < 0.0 < xy[:, 1].max()
    mappable = None
    for k, ax in enumerate(axes):
        if k >= n:
            ax.set_axis_off()
            continue
        uz = modes.uz[k]
        peak = uz[np.argmax(np.abs(uz))] if uz.size else 0.0
        v = uz / peak if peak != 0.0 else np.zeros_like(uz)
        if tri is not None:
            mappable = ax.tricontourf(tri, v, levels=levels, cmap="RdBu_r", extend="neither")
        else:
            mappable = ax.scatter(xy[:, 1], xy[:, 0], c=v, s=6, cmap="RdBu_r", vmin=-1.0,
                                  vmax=1.0)
        text = panel_title(k + 1, modes.frequencies_hz[k], modes.classes[k])
        ratio = abs(peak) / modes.u_max[k] if modes.u_max[k] > 0 else 0.0
        if ratio < SMALL_NORMAL_RATIO:
            text += f"\nmax |uz| = {100 * ratio:.0f} % of max |u| (mostly in-plane)"
        ax.set_title(text, fontsize=9)
        if crosses:
            ax.axvline(0.0, color="0.2", ls="--", lw=1)
        ax.set_aspect("equal")
        ax.invert_yaxis()
        ax.set_xlabel("Y [mm]", fontsize=8)
        ax.set_ylabel("X [mm]", fontsize=8)
        ax.tick_params(labelsize=7)
    if mappable is not None:
        cb = fig.colorbar(mappable, ax=axes.tolist(), shrink=0.8,
                          label="uz / max |uz| of the mode [-]")
        cb.set_ticks(np.linspace(-1.0, 1.0, 5))
    if crosses:
        fig.legend(handles=[Line2D([], [], color="0.2", ls="--", lw=1,
                                   label="fuselage side (Y = 0): left of it, inside the "
                                         "fuselage")],
                   loc="outside lower center", fontsize=8, frameon=False)
    if title:
        fig.suptitle(title)
    return fig


def _png(fig: Figure) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def write_mode_figures(result, out_dir, n_modes: int = N_MODE_PANELS) -> list[Path]:
    """Write the mode-shape figures of a study (:func:`mode_shapes_figure`): the contact
    reference's ``modes_reference_e<mm>.png`` and each state's ``modes_e<mm>.png``.

    Parameters
    ----------
    result : StudyResult
        Its ``reference`` (modes on all DOFs, classes) and ``states`` (nodal mode shapes,
        classes).
    out_dir : path
    n_modes : int
        Modes per figure (the first ones).

    Returns
    -------
    list of Path
    """
    out = Path(out_dir)
    ref = result.reference
    e_mm = 1e3 * ref.extension_m
    mesh = result.wing.at_extension(ref.extension_m).mesh
    idx = build_dof_map(mesh).index[:, :3]
    shapes = np.moveaxis(np.asarray(ref.modes.phi)[:, :n_modes][idx], -1, 0)
    modes = planform_modes(mesh, shapes, ref.modes.frequencies_hz, ref.classes.classes, n_modes)
    written = [write_atomic(out / f"modes_reference_e{e_mm:g}.png", _png(mode_shapes_figure(
        modes, f"Contact reference, e = {e_mm:g} mm ({ref.base_state} state): first "
               f"{modes.uz.shape[0]} modes, upper-skin normal displacement")))]
    for s in result.states:
        e_mm = 1e3 * s.extension_m
        mesh = result.wing.at_extension(s.extension_m).mesh
        modes = planform_modes(mesh, s.mode_shapes_m, s.frequencies_hz, s.classes.classes,
                               n_modes)
        written.append(write_atomic(out / f"modes_e{e_mm:g}.png", _png(mode_shapes_figure(
            modes, f"Rod-equivalent model, e = {e_mm:g} mm: first {modes.uz.shape[0]} modes, "
                   "upper-skin normal displacement"))))
    return written
