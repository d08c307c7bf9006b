"""Linear constraint rows across a mortar-coupled interface.

The rows that close a contact point (``gap_j(u) = 0`` along the interface normal) and the same
mortar-weighted equality along any direction (the chordwise limiter of the telescopic wing,
docs/method.md §2). Used by the active-set solve (:mod:`telewing.contact.solve`), its condensed
form (:mod:`telewing.contact.condensed`) and the wing's supports (:mod:`telewing.contact.wing`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse as sp

from ..fem.constraints import LinearConstraints, stack_constraints
from ..fem.dofs import DofMap
from .mortar import MortarCoupling


def normal_constraints(
    coupling: MortarCoupling, dofmap: DofMap, closed: np.ndarray
) -> LinearConstraints:
    """Constraints ``gap_j(u) = 0`` for the closed slave nodes of one coupling.

    Row j: ``D_j u_j . n - sum_l M_jl u_l . n = D_j gap0_j``, solved for the slave node's
    displacement component along the largest normal component.

    Parameters
    ----------
    coupling : MortarCoupling
    dofmap : DofMap
    closed : bool ndarray, shape (n_s,)
        Which slave nodes are closed.
    """
    return directional_constraints(
        coupling, dofmap, closed, coupling.normal, coupling.d * coupling.gap0_m
    )


def directional_constraints(
    coupling: MortarCoupling,
    dofmap: DofMap,
    rows: np.ndarray,
    direction: np.ndarray,
    rhs: np.ndarray | None = None,
) -> LinearConstraints:
    """Mortar-weighted equality of the displacement along ``direction`` across an interface.

    Row j: ``D_j u_j . d - sum_l M_jl u_l . d = rhs_j`` for the selected slave nodes, solved for
    the slave node's component along the largest component of ``d``. With ``d`` the normal and
    ``rhs = D gap0`` this is the closed-contact condition; with ``d = e_x`` and ``rhs = 0`` the
    chordwise limiter of the telescopic wing (docs/method.md §2).

    Parameters
    ----------
    coupling : MortarCoupling
    dofmap : DofMap
    rows : bool ndarray, shape (n_s,)
        Slave nodes that get a row.
    direction : ndarray, shape (3,)
        Unit vector d.
    rhs : ndarray, shape (n_s,), optional
        Right-hand side per slave node [m^3 = m^2 x m]; default zero.
    """
    n = np.asarray(direction, dtype=float)
    closed = np.asarray(rows, dtype=bool)
    comps = np.nonzero(np.abs(n) > 1e-14)[0]
    c_main = int(np.argmax(np.abs(n)))
    rows_j = np.nonzero(closed)[0]
    nr = rows_j.size
    sl_nodes = coupling.slave_nodes[rows_j]
    m = coupling.m[rows_j].tocoo()
    r_idx, c_idx, vals = [], [], []
    for c in comps:
        r_idx += [np.arange(nr), m.row]
        c_idx += [dofmap.dofs(sl_nodes, [c]), dofmap.dofs(coupling.master_nodes[m.col], [c])]
        vals += [coupling.d[rows_j] * n[c], -m.data * n[c]]
    mat = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(r_idx), np.concatenate(c_idx))),
        shape=(nr, dofmap.n_dofs),
    )
    rhs_rows = np.zeros(nr) if rhs is None else np.asarray(rhs, dtype=float)[rows_j]
    return LinearConstraints(mat, dofmap.dofs(sl_nodes, [c_main]), rhs_rows)


def all_contact_rows(
    couplings: Sequence[MortarCoupling], dofmap: DofMap
) -> LinearConstraints:
    """Closed-contact rows of every slave node of every coupling, stacked in coupling order."""
    rows = [normal_constraints(c, dofmap, np.ones(c.slave_nodes.size, dtype=bool))
            for c in couplings]
    return stack_constraints(rows, dofmap.n_dofs)
