"""Mode classes by where a mode's kinetic energy goes (docs/modal.md).

For a mass-normalised mode ``phi`` (``phi^T M phi = 1``) the kinetic-energy density per DOF is
``e = phi * (M phi)``; it sums to one, so any sum of ``e`` over a group of DOFs is that group's
fraction of the mode's kinetic energy (the factor omega^2 / 2 cancels). With a consistent mass
matrix single entries may be slightly negative; group sums are not.

Fractions reported for every mode:

- ``normal``: translations along the wing's normal (Z), ``inplane``: translations in the wing's
  plane (X, Y), ``rotation``: the shells' rotational DOFs;
- ``local``: the DOFs of the part that stays in the fuselage (the middle actuator part), the
  rest being the wing (skins, spars, ribs and the actuator parts that move with it);
- ``torsion``: of the wing's normal motion, the share carried by section rotation. The normal
  displacement ``w`` of the wing's shell nodes is fitted, per spanwise strip (nodes within
  :data:`STRIP_WIDTH_M` in span), by a heave and a pitch about the strip's mass centre,
  ``w = a(y) + b(y) (x - x_c(y))``, with the lumped
  translational masses as weights; ``torsion`` is the pitch part's share of ``sum m w^2`` and
  ``section`` the share of heave and pitch together (what the beam-like section motion
  explains; the rest deforms the section: skin panels, ribs).

Classes: ``actuator-local`` when ``local >= 0.5``; otherwise ``in-plane`` when
``inplane > normal``; otherwise ``panel`` (a local mode of the skins and ribs) when
``section < 0.5``; otherwise an out-of-plane wing mode, ``torsion`` when ``torsion`` is more
than half of ``section`` and ``bending`` otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..fem.dofs import DofMap
from ..fem.mesh import Mesh

#: Classes of :func:`classify_modes`; the first two are the out-of-plane wing modes.
MODE_CLASSES = ("bending", "torsion", "in-plane", "actuator-local", "panel")
OUT_OF_PLANE = ("bending", "torsion")
#: Width of the spanwise strips of the torsion fit [m]: nodes within this distance of a strip's
#: first node (in span order) share it. Structured meshes (coarse, medium: spanwise spacing
#: 20-40 mm) keep one node row per strip; unstructured triangular skins (paper) have no common
#: rows and need strips that hold a few.
STRIP_WIDTH_M = 0.02


@dataclass(frozen=True)
class ModeClasses:
    """Class and kinetic-energy fractions of every mode.

    Attributes
    ----------
    classes : tuple of str, length n_modes
        One of :data:`MODE_CLASSES` per mode.
    normal, inplane, rotation, local, torsion, section : ndarray, shape (n_modes,)
        Kinetic-energy fractions [-] (module docstring).
    """

    classes: tuple[str, ...]
    normal: np.ndarray
    inplane: np.ndarray
    rotation: np.ndarray
    local: np.ndarray
    torsion: np.ndarray
    section: np.ndarray

    @property
    def out_of_plane(self) -> np.ndarray:
        """Indices of the out-of-plane wing modes (bending, torsion), ascending."""
        return np.array([i for i, c in enumerate(self.classes) if c in OUT_OF_PLANE], int)

    def rows(self, frequencies_hz: np.ndarray) -> list[dict]:
        """One record per mode (mode number from 1, frequency, class, fractions)."""
        return [{"mode": i + 1, "frequency_hz": float(frequencies_hz[i]),
                 "class": self.classes[i], "normal_fraction": float(self.normal[i]),
                 "inplane_fraction": float(self.inplane[i]),
                 "rotation_fraction": float(self.rotation[i]),
                 "local_fraction": float(self.local[i]),
                 "torsion_fraction": float(self.torsion[i]),
                 "section_fraction": float(self.section[i])} for i in range(len(self.classes))]


def classify_modes(
    phi: np.ndarray,
    m: sp.spmatrix,
    dofmap: DofMap,
    nodes_m: np.ndarray,
    wing_shell_nodes: np.ndarray,
    local_nodes: np.ndarray,
    normal_axis: int = 2,
    span_axis: int = 1,
) -> ModeClasses:
    """Classify modes by where their kinetic energy goes (module docstring).

    Parameters
    ----------
    phi : ndarray, shape (n_dofs, n_modes)
        Mass-normalised mode shapes.
    m : sparse matrix, shape (n_dofs, n_dofs)
        Mass matrix [kg] (without constraints: the DOF ordering of ``phi``).
    dofmap : DofMap
    nodes_m : ndarray, shape (n_nodes, 3)
        Node coordinates [m].
    wing_shell_nodes : int ndarray
        Nodes of the wing's shells (skins, spars, ribs): the torsion fit.
    local_nodes : int ndarray
        Nodes of the part that stays in the fuselage.
    normal_axis, span_axis : int
        Global axes of the wing's normal and of its span.
    """
    phi = np.asarray(phi, dtype=float)
    if phi.ndim != 2 or phi.shape[0] != dofmap.n_dofs:
        raise ValueError(f"mode shapes must have shape (n_dofs = {dofmap.n_dofs}, n_modes), "
                         f"got {phi.shape}")
    energy = phi * (m @ phi)
    total = energy.sum(axis=0)
    total = np.where(np.abs(total) > 0.0, total, 1.0)
    node, comp = dofmap.node_of_dof()

    def share(mask: np.ndarray) -> np.ndarray:
        return energy[mask].sum(axis=0) / total

    normal = share(comp == normal_axis)
    inplane = share((comp < 3) & (comp != normal_axis))
    rotation = share(comp >= 3)
    is_local = np.zeros(dofmap.index.shape[0], dtype=bool)
    is_local[np.asarray(local_nodes, dtype=np.int64)] = True
    local = share(is_local[node])
    torsion, section = _section_shares(phi, m, dofmap, nodes_m,
                                       np.asarray(wing_shell_nodes, np.int64), normal_axis,
                                       span_axis)
    classes = []
    for i in range(phi.shape[1]):
        if local[i] >= 0.5:
            classes.append("actuator-local")
        elif inplane[i] > normal[i]:
            classes.append("in-plane")
        elif section[i] < 0.5:
            classes.append("panel")
        else:
            classes.append("torsion" if torsion[i] > 0.5 * section[i] else "bending")
    return ModeClasses(tuple(classes), normal, inplane, rotation, local, torsion, section)


def _section_shares(phi, m, dofmap, nodes_m, nodes, normal_axis, span_axis):
    """Pitch share and heave + pitch share of the weighted normal motion of ``nodes``, fitted
    per spanwise station; two arrays of shape (n_modes,)."""
    n_modes = phi.shape[1]
    dofs = dofmap.index[nodes, normal_axis]
    keep = dofs >= 0
    nodes, dofs = nodes[keep], dofs[keep]
    if nodes.size == 0:
        return np.zeros(n_modes), np.zeros(n_modes)
    mass = np.asarray(m[dofs].sum(axis=1)).ravel()  # lumped translational mass [kg]
    mass = np.maximum(mass, 0.0)
    w = phi[dofs]  # (n, n_modes)
    chord_axis = 3 - normal_axis - span_axis
    x = nodes_m[nodes, chord_axis]
    st = span_strips(nodes_m[nodes, span_axis], STRIP_WIDTH_M)
    n_st = int(st.max()) + 1
    m_st = np.bincount(st, mass, n_st)
    m_st = np.where(m_st > 0.0, m_st, 1.0)
    x_c = np.bincount(st, mass * x, n_st) / m_st
    dx = x - x_c[st]
    jx = np.bincount(st, mass * dx**2, n_st)
    pitch = np.zeros_like(w)
    heave = np.zeros_like(w)
    ok = jx[st] > 0.0
    for j in range(n_modes):  # a few tens of modes; each step is vectorised over the nodes
        a = np.bincount(st, mass * w[:, j], n_st) / m_st
        b = np.bincount(st, mass * dx * w[:, j], n_st) / np.where(jx > 0.0, jx, 1.0)
        heave[:, j] = a[st]
        pitch[:, j] = np.where(ok, b[st] * dx, 0.0)
    total = (mass[:, None] * w**2).sum(axis=0)
    total = np.where(total > 0.0, total, 1.0)
    p = (mass[:, None] * pitch**2).sum(axis=0) / total
    return p, p + (mass[:, None] * heave**2).sum(axis=0) / total


#: Node sets of the telescopic wing whose shells carry the torsion fit, and the part that stays
#: in the fuselage.
WING_SHELL_SETS = ("upper_skin", "lower_skin", "front_spar", "rear_spar", "ribs")
LOCAL_SET = "middle"


def wing_mode_classes(mesh: Mesh, dofmap: DofMap, m: sp.spmatrix,
                      phi: np.ndarray) -> ModeClasses:
    """Mode classes of the telescopic wing's reference or rod-equivalent model.

    Parameters
    ----------
    mesh : Mesh
        The wing at one extension, global coordinates [m], with the node sets of
        :data:`WING_SHELL_SETS` and :data:`LOCAL_SET` (the middle actuator part).
    dofmap : DofMap
    m : sparse matrix, shape (n_dofs, n_dofs)
        Mass matrix [kg] (the rods are massless: the reference's and the rod model's agree).
    phi : ndarray, shape (n_dofs, n_modes)
        Mass-normalised modes.
    """
    sets = mesh.node_sets
    shell = np.unique(np.concatenate([sets[p] for p in WING_SHELL_SETS if p in sets]))
    return classify_modes(phi, m, dofmap, mesh.nodes_m, shell, sets[LOCAL_SET])


def span_strips(y_m: np.ndarray, width_m: float) -> np.ndarray:
    """Strip index (0, 1, ...) of every coordinate: in ascending order, a new strip starts at the
    first value more than ``width_m`` beyond the current strip's first value, so equal values
    always share a strip. ``y_m`` shape (n,) [m]; returns int ndarray, shape (n,)."""
    values, inverse = np.unique(np.asarray(y_m, dtype=float), return_inverse=True)
    strip = np.empty(values.size, dtype=np.int64)
    k, start = 0, values[0] if values.size else 0.0
    for i, v in enumerate(values):  # a loop over distinct span positions (at most ~10^5)
        if v - start > width_m:
            k, start = k + 1, v
        strip[i] = k
    return strip[inverse]
