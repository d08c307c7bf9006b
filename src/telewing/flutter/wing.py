"""The telescopic wing's modal basis and planform for the flutter stage.

The spline points are the upper-skin nodes of the wing outside the fuselage (one node per
planform point, as the infinite plate spline needs; upper and lower skin nodes share x-y), and
the panels cover the exposed span ``[max(e - span, 0), e]`` (docs/method.md §7).
"""

from __future__ import annotations

import numpy as np

from ..aero.panels import WingPlanform
from ..aero.spline import spread_subset
from ..fem.dofs import DofMap
from ..fem.modal import ModalSolution
from ..geometry.model import WingModel
from .basis import ModalBasis

#: Node set of the spline points.
SPLINE_NODE_SET = "outside_fuselage_upper_skin"
#: Default cap on the spline points: the infinite plate spline is a dense solve of order n
#: (8000 points: 0.5 GB, seconds); the paper mesh has up to 41,485 such nodes (14 GB).
DEFAULT_SPLINE_POINTS = 8000


def spline_nodes(model: WingModel, max_points: int = DEFAULT_SPLINE_POINTS) -> np.ndarray:
    """Nodes of the spline cloud: the exposed upper skin's nodes, thinned evenly to at most
    about ``max_points`` (:func:`telewing.aero.spline.spread_subset`; all of them on coarse
    and medium meshes).

    Returns
    -------
    ndarray of int, shape (n_points,)
    """
    nodes = np.asarray(model.mesh.node_sets[SPLINE_NODE_SET])
    return nodes[spread_subset(model.mesh.nodes_m[nodes], max_points)]


def exposed_planform(geometry, extension_m: float) -> WingPlanform:
    """Planform of the wing outside the fuselage at extension e [m]: Y in [max(e - span, 0), e]
    (docs/method.md §7). ``geometry`` has ``span_m``, ``chord_m`` and ``naca_designation``
    (:class:`~telewing.geometry.settings.GeometrySettings` or
    :class:`~telewing.study.settings.PlanformSettings`)."""
    return WingPlanform(max(extension_m - geometry.span_m, 0.0), extension_m, geometry.chord_m,
                        0.0, geometry.naca_designation)


def wing_planform(model: WingModel) -> WingPlanform:
    """Exposed planform of the wing at its extension (SI)."""
    return exposed_planform(model.settings.geometry, model.extension_m)


def wing_modal_basis(
    model: WingModel, dofmap: DofMap, modes: ModalSolution, n_modes: int | None = None,
    structural_damping_g: float = 0.0, max_points: int = DEFAULT_SPLINE_POINTS,
) -> ModalBasis:
    """The flutter basis of a morph state: uz of its modes at the spline nodes.

    Parameters
    ----------
    model : WingModel
        The wing at the state's extension (global coordinates) [m].
    dofmap : DofMap
    modes : ModalSolution
        ``phi`` (n_dofs, n_modes) mass-normalised, ``frequencies_hz`` (n_modes,), of the
        reference or an equivalent model.
    n_modes : int, optional
        Use the first ``n_modes`` (default all).
    structural_damping_g : float
        Modal structural damping g of every mode.
    max_points : int
        Cap on the spline points (:func:`spline_nodes`).

    Returns
    -------
    ModalBasis
        Points (n_points, 3) [m], w (n_points, n_modes); negative frequencies (rigid-body
        round-off) are set to 0.
    """
    nodes = spline_nodes(model, max_points)
    n = modes.n_modes if n_modes is None else int(n_modes)
    if not 1 <= n <= modes.n_modes:
        raise ValueError(f"n_modes must be in [1, {modes.n_modes}], got {n_modes}")
    freqs = np.maximum(modes.frequencies_hz[:n], 0.0)
    return ModalBasis.from_dof_modes(model.mesh.nodes_m[nodes], modes.phi[:, :n],
                                     dofmap.index[nodes, 2], freqs,
                                     np.full(n, float(structural_damping_g)))
