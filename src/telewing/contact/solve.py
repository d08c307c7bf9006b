"""Frictionless hard contact: exact Lagrange-multiplier enforcement with an active set.

Each slave node of a mortar coupling is either *closed* (its weighted gap is held at zero by an
exact linear constraint, eliminated like any multipoint constraint) or *open* (no constraint).
The primal-dual active-set iteration (Hintermueller, Ito & Kunisch 2002; Hueeber & Wohlmuth
2005) updates the closed set from the contact pressures of the closed nodes and the gaps of the
open ones until it no longer changes; for this linear, frictionless problem that is the exact
solution of the Signorini conditions gap >= 0, pressure >= 0, gap * pressure = 0 at every
slave node. No penalty parameter enters the answer.

Two ways to solve the linear problem of each iteration, with the same iterates:
``method="condensed"`` (default) factorizes the model once and solves every iteration in the
space of the contact rows (:mod:`telewing.contact.condensed`); ``method="refactor"`` eliminates
the closed rows and factorizes the whole model again in every iteration.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..fem.constraints import LinearConstraints, Prescribed, Reduction, build_reduction
from ..fem.dofs import DofMap
from ..fem.static import solve_static
from .condensed import condense_contact
from .mortar import MortarCoupling
from .rows import normal_constraints

log = logging.getLogger(__name__)

#: Ways of solving the linear problem of each active-set iteration.
METHODS = ("condensed", "refactor")


@dataclass(frozen=True)
class InterfaceState:
    """Contact state of one interface at the end of the solve.

    Attributes
    ----------
    closed : bool ndarray, shape (n_s,)
    pressure_pa : ndarray, shape (n_s,)
        Contact pressure per slave node [Pa], positive in compression, zero where open.
    gap_m : ndarray, shape (n_s,)
        Normal gap per slave node [m], positive open, zero where closed.
    """

    closed: np.ndarray
    pressure_pa: np.ndarray
    gap_m: np.ndarray


@dataclass(frozen=True)
class ContactSolution:
    """Result of :func:`solve_contact`.

    Attributes
    ----------
    u : ndarray, shape (n_dofs,)  [m, rad]
    interfaces : tuple of InterfaceState, one per coupling
    history : tuple of (n_closed, n_changed) per iteration
    converged : bool
    backend : str
    method : str
        ``"condensed"`` or ``"refactor"``.
    timings_s : dict of str to float
        Wall times [s]: ``setup`` (reduction, factorization, compliance; condensed only, also
        split into ``reduction``, ``factorization``, ``compliance``) and ``iterations``, a tuple
        with the time of every active-set iteration.
    notes : tuple of str
        What the solver did that a report should say (condensed: the augmentation used).
    """

    u: np.ndarray
    interfaces: tuple[InterfaceState, ...]
    history: tuple[tuple[int, int], ...]
    converged: bool
    backend: str
    method: str = "refactor"
    timings_s: dict = field(default_factory=dict)
    notes: tuple[str, ...] = ()


class ContactNotConverged(RuntimeError):
    """The active set did not settle; ``solution`` holds the last iterate."""

    def __init__(self, message: str, solution: ContactSolution):
        super().__init__(message)
        self.solution = solution


def _state(coupling, dofmap, closed, u, reactions):
    u_nodes = dofmap.nodal_field(u)[:, :3]
    gap = coupling.gaps_m(u_nodes)
    c_main = int(np.argmax(np.abs(coupling.normal)))
    r = reactions[dofmap.dofs(coupling.slave_nodes, [c_main])]
    pressure = -r / (coupling.d * coupling.normal[c_main])
    return InterfaceState(
        closed=closed.copy(),
        pressure_pa=np.where(closed, pressure, 0.0),
        gap_m=np.where(closed, 0.0, gap),
    )


def contact_reduction(
    dofmap: DofMap,
    couplings: Sequence[MortarCoupling],
    closed: Sequence[np.ndarray],
    prescribed: Sequence[Prescribed] = (),
    constraints: Sequence[LinearConstraints] = (),
) -> Reduction:
    """Reduction with the closed sets tied along the normal, plus the other constraints."""
    rows = [normal_constraints(c, dofmap, s) for c, s in zip(couplings, closed, strict=True)]
    return build_reduction(dofmap.n_dofs, prescribed, [*constraints, *rows])


def _update(closed, states, scale_u):
    """Next active set from the iterate's states; returns (new sets, number changed).

    A closed node opens when its pressure is below ``-1e-9`` of the largest pressure, an open
    node closes when its gap is below ``-1e-10 * scale_u`` (the largest DOF value).
    """
    scale_u = max(scale_u, 1e-300)
    new_closed, n_changed = [], 0
    for s, st in zip(closed, states, strict=True):
        p_tol = 1e-9 * max(np.max(np.abs(st.pressure_pa), initial=0.0), 1e-300)
        nxt = np.where(s, st.pressure_pa > -p_tol, st.gap_m < -1e-10 * scale_u)
        n_changed += int(np.sum(nxt != s))
        new_closed.append(nxt)
    return new_closed, n_changed


def _condensed_states(cond, couplings, closed):
    """Interface states of an active set from the contact-space solve (no displacements)."""
    pressure, opening = cond.contact_state(np.concatenate(closed))
    splits = np.cumsum([c.slave_nodes.size for c in couplings])[:-1]
    return [InterfaceState(closed=s.copy(), pressure_pa=p, gap_m=o / c.d)
            for c, s, p, o in zip(couplings, closed, np.split(pressure, splits),
                                  np.split(opening, splits), strict=True)]


def solve_contact(
    k: sp.spmatrix,
    f: np.ndarray,
    dofmap: DofMap,
    couplings: Sequence[MortarCoupling],
    prescribed: Sequence[Prescribed] = (),
    constraints: Sequence[LinearConstraints] = (),
    *,
    max_iterations: int = 50,
    backend: str = "auto",
    raise_on_failure: bool = True,
    method: str = "condensed",
    nodes_m: np.ndarray | None = None,
    augment_stride: int | None = None,
) -> ContactSolution:
    """Static solution with frictionless hard contact on the mortar couplings.

    Parameters
    ----------
    k : sparse matrix, shape (n_dofs, n_dofs) [N/m]
    f : ndarray, shape (n_dofs,) [N]
    dofmap : DofMap
    couplings : sequence of MortarCoupling
    prescribed, constraints : the model's other single- and multipoint constraints
    max_iterations : int
        Active-set iterations allowed.
    backend : str
        Sparse direct solver, see :func:`telewing.fem.linsolve.factorize`.
    raise_on_failure : bool
        Raise :class:`ContactNotConverged` (with the last state) if the active set does not
        settle; otherwise return the last state with ``converged = False``.
    method : {"condensed", "refactor"}
        One factorization and dense iterations in the contact-row space (default), or a new
        factorization of the whole model per iteration. Both give the same iterates (to
        round-off).
    nodes_m : ndarray, shape (n_nodes, 3), optional
        Node coordinates [m]; condensed method only: augment a spread subset of the contact
        rows (every ``augment_stride``-th slave node) instead of all, which keeps every
        iteration's dense solve at the size of the closed set.
    augment_stride : int, optional
        Default :data:`telewing.contact.condensed.AUGMENT_STRIDE`.

    Returns
    -------
    ContactSolution
    """
    if method not in METHODS:
        raise ValueError(f"contact method must be one of {METHODS}, got {method!r}")
    t_start = time.perf_counter()
    timings: dict = {}
    closed = [c.gap0_m <= 0.0 for c in couplings]
    cond = None
    if method == "condensed":
        extra = {} if augment_stride is None else {"stride": augment_stride}
        cond = condense_contact(k, f, dofmap, couplings, prescribed, constraints,
                                backend=backend, nodes_m=nodes_m, **extra)
        timings.update(cond.timings_s)
        log.debug("contact condensed: %s; %s", cond.note,
                  ", ".join(f"{k} {v:.2f} s" for k, v in cond.timings_s.items()))
        timings["setup"] = time.perf_counter() - t_start
        used = cond.fac.backend
    history: list[tuple[int, int]] = []
    times: list[float] = []
    scale_u = None
    u = None
    try:
        for _ in range(max_iterations):
            t_it = time.perf_counter()
            if cond is None:
                red = contact_reduction(dofmap, couplings, closed, prescribed, constraints)
                sol = solve_static(k, f, red, backend=backend)
                u, used = sol.u, sol.backend
                states = [_state(c, dofmap, s, u, sol.reactions)
                          for c, s in zip(couplings, closed, strict=True)]
                scale_u = np.max(np.abs(u))
            else:
                # iterate in the contact space; displacements only on the first iterate (for
                # the gap tolerance) and to confirm the final active set
                if scale_u is None:
                    scale_u = np.max(np.abs(cond.solve(np.concatenate(closed), 0)))
                states = _condensed_states(cond, couplings, closed)
            new_closed, n_changed = _update(closed, states, scale_u)
            if cond is not None and n_changed == 0:
                u = cond.solve(np.concatenate(closed))
                reactions = k @ u - f
                states = [_state(c, dofmap, s, u, reactions)
                          for c, s in zip(couplings, closed, strict=True)]
                scale_u = np.max(np.abs(u))
                new_closed, n_changed = _update(closed, states, scale_u)
            history.append((int(sum(s.sum() for s in closed)), n_changed))
            times.append(time.perf_counter() - t_it)
            log.debug("active-set iteration %d: %d closed, %d changing (%.2f s)", len(history),
                      history[-1][0], n_changed, times[-1])
            if n_changed == 0:
                break
            closed = new_closed
        if u is None or history[-1][1] != 0 and cond is not None:
            # not converged: the displacements of the last iterate
            closed = [st.closed for st in states]
            u = cond.solve(np.concatenate(closed))
            reactions = k @ u - f
            states = [_state(c, dofmap, s, u, reactions)
                      for c, s in zip(couplings, closed, strict=True)]
    finally:
        if cond is not None:
            cond.close()
    timings["iterations"] = tuple(times)
    converged = history[-1][1] == 0
    notes = () if cond is None else (cond.note,)
    result = ContactSolution(u, tuple(states), tuple(history), converged, used, method,
                             timings, notes)
    if not converged and raise_on_failure:
        raise ContactNotConverged(
            f"contact active set did not settle in {max_iterations} iterations "
            f"(last: {history[-1][0]} closed, {history[-1][1]} changing)", result)
    return result
