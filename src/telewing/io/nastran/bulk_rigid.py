"""Rigid elements of a bulk data deck (RBE2, RBE3) as constraint rows, and the row collector
of all the deck's linear constraints (docs/bulk_data.md, "Constraints")."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ...fem.constraints import LinearConstraints
from ...fem.dofs import COMPONENTS, DofMap
from ...fem.point_masses import cross_matrices


@dataclass(frozen=True)
class Rbe3:
    """One RBE3 (node indices, SI coordinates elsewhere).

    Attributes
    ----------
    eid : int
    ref : int
        Reference (dependent) node.
    refc : tuple of int
        Dependent components of the reference node (0-based).
    weights : ndarray, shape (n,)
        Weight of each independent (node, component) observation.
    nodes, comps : int ndarray, shape (n,)
        Independent node and component (0-based) of each observation.
    """

    eid: int
    ref: int
    refc: tuple[int, ...]
    weights: np.ndarray
    nodes: np.ndarray
    comps: np.ndarray


@dataclass
class Rows:
    """Constraint rows being collected: COO terms, the slave DOF and a label of each row."""

    rows: list = field(default_factory=list)
    cols: list = field(default_factory=list)
    vals: list = field(default_factory=list)
    slaves: list = field(default_factory=list)
    labels: list = field(default_factory=list)

    def add(self, slaves: np.ndarray, cols: np.ndarray, vals: np.ndarray, label: str) -> None:
        """Rows ``u[slave] + sum vals u[cols] = 0``: slaves (n,), terms (n, k) (-1: none)."""
        n = slaves.size
        start = len(self.slaves)
        r = np.arange(start, start + n)
        keep = (cols >= 0) & (vals != 0.0)
        self.rows += [r, np.broadcast_to(r[:, None], cols.shape)[keep]]
        self.cols += [slaves, cols[keep]]
        self.vals += [np.ones(n), vals[keep]]
        self.slaves += list(slaves)
        self.labels += [label] * n

    def constraints(self, n_dofs: int) -> LinearConstraints:
        if not self.slaves:
            return LinearConstraints(sp.csr_matrix((0, n_dofs)), np.zeros(0, np.int64))
        mat = sp.csr_matrix((np.concatenate(self.vals), (np.concatenate(self.rows),
                                                         np.concatenate(self.cols))),
                            shape=(len(self.slaves), n_dofs))
        return LinearConstraints(mat, np.asarray(self.slaves, np.int64))


def dof_name(dofmap: DofMap, grid_ids: np.ndarray, dof: int) -> str:
    """``"GRID <id> <component>"`` of a global DOF number (for messages)."""
    node, comp = np.argwhere(dofmap.index == dof)[0]
    return f"GRID {int(grid_ids[node])} {COMPONENTS[comp]}"


def need_dofs(dofmap: DofMap, nodes: np.ndarray, comps: np.ndarray, grid_ids: np.ndarray,
              where: str) -> np.ndarray:
    """DOF numbers of (node, component) pairs that must exist."""
    dofs = dofmap.index[nodes, comps]
    if np.any(dofs < 0):
        k = int(np.nonzero(dofs < 0)[0][0])
        raise ValueError(f"{where}: GRID {int(grid_ids[nodes[k]])} has no DOF "
                         f"{COMPONENTS[comps[k]]} in telewing's model (a rotation of a node of "
                         f"solids or rods only, or a node no element uses; docs/bulk_data.md, "
                         f"'Constraints')")
    return dofs


def rbe2_rows(rbe2, dofmap: DofMap, nodes_m: np.ndarray, grid_ids: np.ndarray,
              out: Rows) -> None:
    """Rows of every RBE2: ``u_m = u_n + theta_n x (x_m - x_n)``, ``theta_m = theta_n`` for
    the components CM of each dependent node m (docs/bulk_data.md, "Constraints")."""
    for eid, gn, cm, gm in rbe2:
        where = f"RBE2 {eid}"
        r = nodes_m[gm] - nodes_m[gn]  # (m, 3)
        a = -cross_matrices(r)  # u_m = u_n + a theta_n, (m, 3, 3)
        for comp in cm:
            slaves = dofmap.index[gm, comp]
            exists = slaves >= 0
            if not np.any(exists):
                continue
            if comp < 3:
                coef = np.concatenate([np.ones((gm.size, 1)), a[:, comp, :]], axis=1)
                comps = np.r_[comp, 3, 4, 5]
            else:
                coef, comps = np.ones((gm.size, 1)), np.r_[comp]
            coef, used = coef[exists], np.any(coef[exists] != 0.0, axis=0)
            dofs = need_dofs(dofmap, np.full(used.sum(), gn), comps[used], grid_ids, where)
            out.add(slaves[exists], np.broadcast_to(dofs, (exists.sum(), dofs.size)),
                    -coef[:, used], where)


def rbe3_fit(ref_m: np.ndarray, points_m: np.ndarray, comps: np.ndarray,
             weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The weighted least-squares rigid motion of the reference point from observed components.

    Observation j is component ``comps[j]`` of the motion of ``points_m[j]``: a translation
    ``u + theta x r_j`` (``r_j = x_j - x_ref``) for components 0-2, a rotation ``theta`` for 3-5,
    weighted by ``weights[j]`` (times ``L^2`` for rotations, L the mean distance of the distinct
    points from their centroid). ``q = (u, theta) = (B^T W B)^+ B^T W y`` (docs/bulk_data.md,
    "Constraints").

    Parameters
    ----------
    ref_m : ndarray, shape (3,)
    points_m : ndarray, shape (n, 3)
    comps : int ndarray, shape (n,)
    weights : ndarray, shape (n,)

    Returns
    -------
    g : ndarray, shape (6, n)
        ``q = g y`` [1, m for translations; 1/m, 1 for rotations].
    determined : bool ndarray, shape (6,)
        Components of q the observations determine (the fit's null space has no part along
        them).
    """
    r = points_m - ref_m
    points = np.unique(points_m, axis=0)
    length = float(np.mean(np.linalg.norm(points - points.mean(axis=0), axis=1)))
    if length == 0.0:
        length = float(max(np.max(np.linalg.norm(r, axis=1)), 1.0))
    # Scaled unknowns q' = (u, L theta) and observations y' = (y, L y_rotation): every entry of
    # B' is of order one, and the rotations' weight w L^2 becomes w.
    a = -cross_matrices(r) / length  # translation: u + (theta x r) = u + a (L theta)
    b = np.zeros((r.shape[0], 6))
    trans = comps < 3
    b[trans, comps[trans]] = 1.0
    b[trans, 3:] = a[trans, comps[trans], :]
    b[~trans, comps[~trans]] = 1.0
    w = np.asarray(weights, float)
    normal = b.T @ (w[:, None] * b)
    vals, vecs = np.linalg.eigh(normal)
    tol = 1e-10 * max(vals.max(initial=0.0), 1e-300)
    null = vecs[:, vals <= tol]
    determined = np.all(np.abs(null) <= 1e-8, axis=1)
    inv = (vecs[:, vals > tol] / vals[vals > tol]) @ vecs[:, vals > tol].T
    g = inv @ (b.T * w)  # q' = g' y', y' = y (translations), L y (rotations)
    scale_obs = np.where(trans, 1.0, length)
    scale_q = np.r_[np.ones(3), np.full(3, 1.0 / length)]
    return scale_q[:, None] * g * scale_obs[None, :], determined


def rbe3_rows(rbe3, dofmap: DofMap, nodes_m: np.ndarray, grid_ids: np.ndarray,
              out: Rows) -> None:
    """Rows of every RBE3: component k of REFC of the reference node equals row k of
    :func:`rbe3_fit` applied to the independent DOFs."""
    for e in rbe3:
        where = f"RBE3 {e.eid}"
        refc = np.asarray(e.refc)
        slaves = dofmap.index[e.ref, refc]
        if not np.any(slaves >= 0):
            continue
        y = need_dofs(dofmap, e.nodes, e.comps, grid_ids, where)
        g, determined = rbe3_fit(nodes_m[e.ref], nodes_m[e.nodes], e.comps, e.weights)
        bad = [k for k in refc if not determined[k]]
        if bad:
            raise ValueError(f"{where}: its independent points do not determine component "
                             f"{COMPONENTS[bad[0]]} of the reference GRID "
                             f"{int(grid_ids[e.ref])} (collinear points, or too few "
                             f"components); add points or rotational components")
        keep = slaves >= 0
        out.add(slaves[keep], np.broadcast_to(y, (keep.sum(), y.size)), -g[refc[keep]], where)
