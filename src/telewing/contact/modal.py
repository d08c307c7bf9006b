"""Modes of the contact model linearised about a base state.

About a loaded state (the method's default base state, docs/method.md §3: the contact state of
the static reference solution) the nodes closed in that static solution are tied along the
normal only (frictionless: no tangential tie) and the others are free. About the touching state
(the option; what :func:`contact_modes` does when no closed sets are given) every slave node of
the overlap is closed.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse as sp

from ..fem.constraints import LinearConstraints, Prescribed
from ..fem.dofs import DofMap
from ..fem.modal import ModalSolution, solve_modes
from .mortar import MortarCoupling
from .solve import contact_reduction


def contact_modes(
    k: sp.spmatrix,
    m: sp.spmatrix,
    dofmap: DofMap,
    couplings: Sequence[MortarCoupling],
    n_modes: int,
    prescribed: Sequence[Prescribed] = (),
    constraints: Sequence[LinearConstraints] = (),
    closed: Sequence[np.ndarray] | None = None,
    **modal_options,
) -> ModalSolution:
    """Lowest modes of the contact model with the given closed sets (default: all closed).

    Parameters
    ----------
    k, m : sparse matrices, shape (n_dofs, n_dofs) [N/m], [kg]
    dofmap : DofMap
    couplings : sequence of MortarCoupling
    n_modes : int
    prescribed, constraints : the model's other constraints
    closed : sequence of bool arrays (one per coupling, shape (n_s,)), optional
        Closed slave nodes of the base state; ``None`` = the touching state, all closed.
    modal_options : passed to :func:`telewing.fem.modal.solve_modes`
    """
    if closed is None:
        closed = [np.ones(c.slave_nodes.size, dtype=bool) for c in couplings]
    red = contact_reduction(dofmap, couplings, closed, prescribed, constraints)
    return solve_modes(k, m, red, n_modes, **modal_options)
