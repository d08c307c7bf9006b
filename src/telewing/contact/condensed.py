"""Active-set contact solve on one factorization, condensed onto the contact rows.

The refactorizing solve (:func:`telewing.contact.solve.solve_contact` with
``method="refactor"``) eliminates the closed rows and factorizes the whole model again in every
active-set iteration. Here the model is factorized once and every iteration works in the small
space of the n_s contact rows (one row per slave node, closed or open), exactly — no penalty
enters the answer.

Notation (reduced by the model's other constraints, ``u = T u_r + u0``): stiffness ``K_r``,
load ``f_r``, contact rows ``G_r`` (n_s, n_free) with right-hand sides ``h`` (closed row j:
``(G_r u_r)_j = h_j``), contact pressures ``p`` (``K_r u_r + G_r^T p = f_r``, ``p_j = 0`` on
open rows). ``K_r`` alone is singular (the wing only rests on the contact), so the factored
matrix is augmented on a set R of contact rows,

    K_0 = K_r + G_R^T W_R G_R,      W = diag(w_j) > 0,

R spread over each interface (every few slave nodes plus the extreme ones; all rows for small
interfaces), enough to hold every body that rests on the contact. On any active set the term
``G_R^T W_R G_R u_r`` is moved to the right-hand side (an algebraic identity, not a penalty):
with ``q_j = w_j [j in R] (G_r u_r)_j - p_j`` on the rows T = closed + R,
``u_r = K_0^-1 (f_r + G_T^T q_T)``; the closed rows demand ``G_r u_r = h`` and the open rows of
R ``p = 0``, i.e. ``G_r u_r = q / w``. With the contact compliance ``H = G_r K_0^-1 G_r^T``
(dense, n_s x n_s, computed once: with PARDISO from the dense Schur complement ``S_0`` of
``K_0`` on the columns c of ``G_r``, ``H = G_c S_0^-1 G_c^T``, see
:mod:`telewing.fem.condensation`; otherwise by block solves) and ``b = G_r K_0^-1 f_r`` every
iteration solves one dense symmetric system on the rows T only,

    (H_TT - diag(open_T and R_T / w_T)) q_T = where(closed_T, h_T - b_T, -b_T),

so its size is the number of closed rows plus |R|, not n_s. The gaps of all rows follow from
``G_r u_r = b + H_:T q_T``; the displacements need one back-substitution with the factor.
This is the dual (Schur complement) form of the Lagrange-multiplier saddle point problem, as
in FETI-type contact solvers (Dostal, Horak & Kucera 2006) and the Delassus operator of
multibody contact (Moreau 1988); the partial augmentation follows the augmented-Lagrangian
regularization of Fortin & Glowinski (1983). The weights are ``w_j = K_jj / |G_r row j|^2``
(the stiffness of the slave DOF), so that ``K_0`` is about as well conditioned as ``K_r`` with
the contact closed.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from ..fem.condensation import compliance_by_schur, compliance_by_solves
from ..fem.constraints import LinearConstraints, Prescribed, build_reduction
from ..fem.dofs import DofMap
from ..fem.linsolve import Factorization, available_backends, factorize
from .mortar import MortarCoupling
from .rows import all_contact_rows

#: Right-hand-side columns per block solve when forming the compliance H.
BLOCK_COLUMNS = 128
#: Every AUGMENT_STRIDE-th slave node (in-plane lexicographic order) is augmented.
AUGMENT_STRIDE = 8
#: Interfaces with fewer slave nodes are augmented on every row.
AUGMENT_ALL_BELOW = 200
#: Relative size of one iterative-refinement correction above which K_0 is taken as singular
#: (measured on the coarse wing: 1e-8 non-singular, 1.4-2.3 with the augmentation removed).
SINGULAR_DRIFT = 1e-3


def augmented_rows(
    coupling: MortarCoupling, nodes_m: np.ndarray | None, stride: int
) -> np.ndarray:
    """Rows R of the augmentation for one coupling, bool (n_s,).

    Every ``stride``-th slave node in lexicographic order of its in-plane coordinates (so the
    rows spread over the whole interface) plus the eight extreme nodes (min / max of both
    in-plane coordinates, of their sum and of their difference); every node if the coupling
    has fewer than :data:`AUGMENT_ALL_BELOW` slave nodes, ``stride <= 1`` or no coordinates
    ``nodes_m`` (n_nodes, 3) [m] are given.
    """
    n = coupling.slave_nodes.size
    out = np.zeros(n, dtype=bool)
    if stride <= 1 or n < AUGMENT_ALL_BELOW or nodes_m is None:
        out[:] = True
        return out
    t1 = np.cross(coupling.normal, [1.0, 0.0, 0.0])
    if np.linalg.norm(t1) < 0.5:
        t1 = np.cross(coupling.normal, [0.0, 1.0, 0.0])
    t1 /= np.linalg.norm(t1)
    xy = nodes_m[coupling.slave_nodes] @ np.stack([t1, np.cross(coupling.normal, t1)]).T
    order = np.lexsort((xy[:, 0], xy[:, 1]))
    out[order[::stride]] = True
    for v in (xy[:, 0], xy[:, 1], xy[:, 0] + xy[:, 1], xy[:, 0] - xy[:, 1]):
        out[np.argmin(v)] = out[np.argmax(v)] = True
    return out


@dataclass
class CondensedContact:
    """The model factorized once, with its contact compliance.

    Attributes
    ----------
    reduction : Reduction
        Elimination of the model's other constraints (not the contact rows).
    g_r : csr_matrix, shape (n_s, n_free)
        All contact rows of all couplings, reduced; row order = couplings, then slave nodes.
    h : ndarray, shape (n_s,)
        Right-hand sides of the closed-row condition ``G_r u_r = h`` [m^3].
    w : ndarray, shape (n_s,)
        Augmentation weights [N/m / m^4].
    augmented : bool ndarray, shape (n_s,)
        The rows R of the augmentation.
    k_r : csr_matrix, shape (n_free, n_free)
        Reduced stiffness without contact [N/m].
    fac : Factorization
        Of ``K_0 = K_r + G_R^T W_R G_R``.
    compliance : ndarray, shape (n_s, n_s)
        ``H = G_r K_0^-1 G_r^T`` [m^6 / N].
    f_r : ndarray, shape (n_free,)
    b : ndarray, shape (n_s,)
        ``G_r K_0^-1 f_r``.
    timings_s : dict of str to float
        ``reduction``, ``factorization`` and ``compliance`` wall times [s].
    """

    reduction: object
    g_r: sp.csr_matrix
    h: np.ndarray
    w: np.ndarray
    augmented: np.ndarray
    k_r: sp.csr_matrix
    fac: Factorization
    compliance: np.ndarray
    f_r: np.ndarray
    b: np.ndarray
    timings_s: dict
    stride: int = AUGMENT_STRIDE
    note: str = ""

    def _multipliers(self, closed: np.ndarray, h: np.ndarray, b: np.ndarray):
        """Rows T = closed or augmented, and ``q_T`` (the dense solve of the docstring)."""
        t = np.nonzero(closed | self.augmented)[0]
        a = self.compliance[np.ix_(t, t)]
        free_aug = np.nonzero(self.augmented[t] & ~closed[t])[0]
        a[free_aug, free_aug] -= 1.0 / self.w[t[free_aug]]
        rhs = np.where(closed, h - b, -b)[t]
        try:
            q = sla.solve(a, rhs, assume_a="sym", overwrite_a=True, check_finite=False)
        except sla.LinAlgError as exc:
            raise ValueError("contact: the active set leaves a body unsupported (singular "
                             "contact system)") from exc
        return t, q

    def _pressure(self, closed, t, q, h):
        p = np.zeros(closed.size)
        p[t] = np.where(self.augmented[t], self.w[t] * h[t], 0.0) - q
        return np.where(closed, p, 0.0)

    def contact_state(self, closed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pressures and weighted gaps of the active set, in the contact space only.

        Returns
        -------
        pressure : ndarray, shape (n_s,)
            ``p`` on the closed rows, zero on the open ones [Pa].
        opening : ndarray, shape (n_s,)
            ``h - G_r u_r`` [m^3] (the gap times ``D_j``; zero on closed rows).
        """
        t, q = self._multipliers(closed, self.h, self.b)
        y = self.b + self.compliance[:, t] @ q
        return self._pressure(closed, t, q, self.h), np.where(closed, 0.0, self.h - y)

    def _solve(self, closed, f_r, h, b):
        t, q = self._multipliers(closed, h, b)
        u_r = self.fac.solve(f_r + self.g_r[t].T @ q)
        return u_r, self._pressure(closed, t, q, h)

    def solve(self, closed: np.ndarray, refinements: int = 1) -> np.ndarray:
        """Displacements (n_dofs,) with the rows ``closed`` (bool, n_s) closed, the others open.

        One dense symmetric solve and one back-substitution with the factor, then
        ``refinements`` steps of iterative refinement on the residuals of the equilibrium
        ``K_r u_r + G_r^T p = f_r`` and of the closed rows (Wilkinson 1963).
        """
        u_r, p = self._solve(closed, self.f_r, self.h, self.b)
        for _ in range(refinements):
            r_f = self.f_r - self.k_r @ u_r - self.g_r.T @ p
            r_h = np.where(closed, self.h - self.g_r @ u_r, 0.0)
            du, dp = self._solve(closed, r_f, r_h, self.g_r @ self.fac.solve(r_f))
            u_r, p = u_r + du, p + dp
        return self.reduction.expand(u_r)

    def close(self) -> None:
        """Release the factorization."""
        self.fac.close()


def condense_contact(
    k: sp.spmatrix,
    f: np.ndarray,
    dofmap: DofMap,
    couplings: Sequence[MortarCoupling],
    prescribed: Sequence[Prescribed] = (),
    constraints: Sequence[LinearConstraints] = (),
    *,
    backend: str = "auto",
    block_columns: int = BLOCK_COLUMNS,
    nodes_m: np.ndarray | None = None,
    stride: int = AUGMENT_STRIDE,
) -> CondensedContact:
    """Factorize the augmented model once and form its contact compliance (module docstring).

    Parameters
    ----------
    k : sparse matrix, shape (n_dofs, n_dofs) [N/m]
    f : ndarray, shape (n_dofs,) [N]
    dofmap : DofMap
    couplings : sequence of MortarCoupling
    prescribed, constraints : the model's other single- and multipoint constraints
    backend : str
        See :func:`telewing.fem.linsolve.factorize`.
    block_columns : int
        Right-hand sides per block solve for ``H``.
    nodes_m : ndarray, shape (n_nodes, 3), optional
        Node coordinates [m]; with them only a spread subset of the rows is augmented (see
        :func:`augmented_rows`), which makes every iteration's dense solve much smaller.
        Without them every row is augmented.
    stride : int
        Augment every ``stride``-th slave node; 1 = all rows.

    Returns
    -------
    CondensedContact
    """
    t0 = time.perf_counter()
    red = build_reduction(dofmap.n_dofs, prescribed, constraints)
    rows = all_contact_rows(couplings, dofmap)
    g_r = (rows.matrix @ red.t).tocsr()
    h = rows.rhs - rows.matrix @ red.u0
    k_r = red.reduce_matrix(k)
    f_r = red.reduce_load(k, f)
    kdiag = k.diagonal()[rows.slave_dofs]
    row_norm2 = np.asarray(g_r.multiply(g_r).sum(axis=1)).ravel()
    if np.any(row_norm2 == 0.0):
        raise ValueError("a contact row has no free DOF (its nodes are all constrained)")
    w = kdiag / row_norm2
    t1 = time.perf_counter()
    if backend == "auto":
        backend = available_backends()[0]
    tried = []
    while True:
        aug = np.concatenate([augmented_rows(c, nodes_m, stride) for c in couplings])
        fac, compliance, x0, t_fac, t_comp, drift, failure = _factor_augmented(
            k_r, g_r, w, aug, f_r, backend, block_columns)
        tried.append((stride, drift))
        if drift < SINGULAR_DRIFT or stride <= 1 or nodes_m is None:
            break
        if fac is not None:
            fac.close()
        stride = max(1, stride // 2)  # too sparse to hold every body: augment more rows
    if not drift < SINGULAR_DRIFT:
        if fac is not None:
            fac.close()
        how = failure or f"refinement correction {drift:.1e} of the solution"
        raise ValueError(
            f"contact: the augmented matrix K_0 is singular even with every contact row "
            f"augmented ({how}): a body of the model is not held by its supports and the "
            f"contact interfaces")
    b = g_r @ x0
    timings = {"reduction": t1 - t0, "factorization": t_fac, "compliance": t_comp}
    how = (f"stride {stride}" if aug.sum() < aug.size else
           f"every row: stride 1 or fewer than {AUGMENT_ALL_BELOW} slave nodes per interface")
    note = f"K_0 augmented on {int(aug.sum())} of {aug.size} contact rows ({how})"
    if len(tried) > 1:
        note += " (" + ", ".join(f"stride {s_} left K_0 singular, correction {d:.1e}"
                                 for s_, d in tried[:-1]) + ")"
    return CondensedContact(red, g_r, h, w, aug, k_r, fac, compliance, f_r, b, timings,
                            stride, note)


def _factor_augmented(k_r, g_r, w, aug, f_r, backend, block_columns):
    """Factorize ``K_0`` for the augmented rows ``aug``, form its compliance and test it.

    Returns the factorization, the compliance, the refined solution ``K_0^-1 f_r``, the
    factorization and compliance times [s], the singularity measure (infinite, with the
    solver's message as the last item, when the factorization itself fails): the relative size of
    one refinement correction, ``|K_0^-1 r| / |x|``. A residual test ``|r| / |f|`` is no test
    here: with a 1 Pa load on steel and shells its round-off floor (1e-8 ... 1e-6) moves with
    the mesh, the extension and the CPU's MKL code path, while a non-singular K_0 gives a
    correction of 1e-8 and a singular one (a body that floats, its pivots perturbed) of order 1.
    """
    k0 = (k_r + g_r.T @ sp.diags(np.where(aug, w, 0.0)) @ g_r).tocsr()
    try:
        return _factor_and_test(k0, g_r, f_r, backend, block_columns)
    except MemoryError:
        raise
    except Exception as exc:  # noqa: BLE001 - every backend has its own singular-factor error
        # (PARDISO error -4 "zero pivot", SuperLU "exactly singular", CHOLMOD "not positive
        # definite"): a factorization that fails is the singular case of the test
        return None, None, None, 0.0, 0.0, float("inf"), f"{type(exc).__name__}: {exc}"


def _factor_and_test(k0, g_r, f_r, backend, block_columns):
    t1 = time.perf_counter()
    if backend == "pardiso":
        # the Schur complement's partial factorization first, so that only one PARDISO
        # factor is in memory at a time
        compliance = compliance_by_schur(k0, g_r)
        t2 = time.perf_counter()
        fac = factorize(k0, positive_definite=True, backend=backend)
        t3 = time.perf_counter()
        t_fac, t_comp = t3 - t2, t2 - t1
    else:
        fac = factorize(k0, positive_definite=True, backend=backend)
        t2 = time.perf_counter()
        compliance = compliance_by_solves(fac, g_r, block_columns)
        t3 = time.perf_counter()
        t_fac, t_comp = t2 - t1, t3 - t2
    x0 = fac.solve(f_r)
    dx = fac.solve(f_r - k0 @ x0)
    scale = np.linalg.norm(x0)
    drift = float(np.linalg.norm(dx) / scale) if scale > 0.0 else 0.0
    if not np.isfinite(drift):
        drift = np.inf
    return fac, compliance, x0 + dx, t_fac, t_comp, drift, ""
