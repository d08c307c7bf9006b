"""Woodbury rod update of the condensed interface system, batched over parameter sets.

The interface system of :mod:`telewing.equivalence.fast` is ``K_J(p) u_J = b(p)`` with

    K_J(p) = S_JJ + U_r^T diag(k_r) U_r,

``S_JJ`` the rod-free Schur complement on the interface DOFs J (n_j of them, parameter-free),
``U_r`` the rods' elongation rows on J (one row per rod, the direction cosines on the wing
node's translations and their negatives on the middle node's) and ``k_r = E A / l`` the rods'
axial stiffness. ``S_JJ`` is singular (the wing side hangs on the rods), so a fixed
regularisation ``P = k_0 U_p^T U_p`` (grounded springs on the translations of three
non-collinear wing-side nodes, ``k_0`` the mean diagonal of ``S_JJ``) makes
``A = S_JJ + P`` positive definite; ``A^-1`` is formed once (in place: LAPACK ``potrf`` +
``potri``, :mod:`telewing.fem.dense`). With ``U = [U_r; U_p]`` and ``D = diag(k_r, -k_0)``
(the springs removed again) the Sherman-Morrison-Woodbury identity (Woodbury 1950; Hager,
SIAM Review 31, 1989) gives

    K_J^-1 = A^-1 - A^-1 U^T C^-1 U A^-1,        C = D^-1 + U A^-1 U^T,

a dense system of order ``n_rods + n_p`` instead of ``n_j``. ``C`` is factored in block form:
its rod block ``C_rr = diag(1 / k_r) + U_r A^-1 U_r^T`` is symmetric positive definite
(Cholesky, ``n_rods^3 / 3`` flops), and the small block of the springs is eliminated after it
(``T = C_pp - C_pr C_rr^-1 C_rp``, order ``n_p <= 9``, LU). By the matrix determinant lemma
``det K_J = det A det D det C_rr det T``: the rod model is singular (a mechanism) exactly when
``T`` is; a pivot of ``T`` below :data:`SPRING_PIVOT_TOLERANCE` ``/ k_0`` marks the parameter set
singular.

Batched solve (:func:`solve_batch`): the capacitance factors are formed one parameter set at a
time (their cost depends only on the rod count), while the products with the ``n_j x n_j``
matrix ``A^-1`` — the memory-bound part — are done for all sets at once as one matrix-matrix
product. The subtraction of the regularisation loses digits when the rods are soft, so each
solution is refined (Wilkinson's iterative refinement) against a residual supplied by the
caller — either ``b - S_JJ u - U_r^T k_r U_r u`` with the dense ``S_JJ``, or the residual of the
full sparse system after one back-substitution (which then also gives the rest of the
displacement field); a solution whose relative residual stays above the tolerance after the
allowed steps is reported as NaN.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import nullcontext
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from ..fem.dense import (
    SINGULAR_PIVOT_RATIO,
    SpdFactor,
    matmul,
    spd_factor,
    spd_inverse_inplace,
    spd_inverse_single,
    to_single_inplace,
    uses_mkl,
)

try:  # optional: small dense factorizations are far faster on one BLAS thread
    from threadpoolctl import threadpool_limits as _threadpool_limits
except ImportError:  # pragma: no cover - performance only
    _threadpool_limits = None

#: Pivot of the springs' block ``T`` (times ``k_0``, so relative to the springs' own
#: compliance) below which the rod model is singular.
SPRING_PIVOT_TOLERANCE = 1.0e-12
#: Capacitance orders from which the per-set factorization uses the BLAS library's own thread
#: count instead of the caller's limit (a dense Cholesky of this order takes a second or more).
LARGE_CAPACITANCE = 4000
#: Capacitance orders from which its products run in parallel threads.
THREADED_FROM = 500
#: Memory of one block of rows of ``U A^-1`` while the capacitance is formed [bytes]: small
#: blocks keep the temporaries beside the capacitance small and were also faster than 256 MiB
#: ones at the paper size (measurements: docs/study.md, "Performance at the paper size").
ROW_BLOCK_BYTES = 32 * 2**20


def blas_limit(threads: int | None):
    """Context manager that limits the BLAS threads (no-op for None or without threadpoolctl)."""
    if threads is None or _threadpool_limits is None:
        return nullcontext()
    return _threadpool_limits(threads, user_api="blas")


def spread_triplet(points: np.ndarray) -> np.ndarray:
    """Indices of three well-spread (non-collinear if possible) points of ``points (n, 3)``."""
    a = 0
    b = int(np.argmax(np.linalg.norm(points - points[a], axis=1)))
    ab = points[b] - points[a]
    ab = ab / max(np.linalg.norm(ab), 1e-300)
    rel = points - points[a]
    c = int(np.argmax(np.linalg.norm(rel - np.outer(rel @ ab, ab), axis=1)))
    return np.unique([a, b, c])


@dataclass(frozen=True, eq=False)
class RegularisedInverse:
    """``A^-1 = (S_JJ + k_0 U_p^T U_p)^-1`` and its springs.

    Attributes
    ----------
    ainv : ndarray, shape (n_j, n_j)
        Symmetric [m/N]; float64, or float32 when it only serves deflated PCG's preconditioner
        and the fallback of its left-over sets (``single=True`` of :func:`regularised_inverse`):
        the solutions are then those of a nearby ``A``, which the residual checks and the
        iterative refinement of :func:`solve_batch` correct.
    u_p : csr_matrix, shape (n_p, n_j)
        Unit rows of the regularisation springs on J.
    k0 : float
        Their stiffness [N/m].
    null_part : ndarray, shape (n_j, n_p)
        ``A^-1 U_p^T`` formed in float64 [m/N]: its span holds the null space of ``S_JJ``
        (if ``S_JJ v = 0`` then ``v = k_0 A^-1 U_p^T U_p v``).
    """

    ainv: np.ndarray
    u_p: sp.csr_matrix
    k0: float
    null_part: np.ndarray | None = None

    @property
    def n(self) -> int:
        return int(self.ainv.shape[0])

    def times(self, v: np.ndarray) -> np.ndarray:
        """``A^-1 v`` for v of shape (n_j, q), float64 [m]."""
        return matmul(self.ainv, v)

    def block(self, rows: np.ndarray) -> np.ndarray:
        """``A^-1[rows][:, rows]`` in float64, shape (len(rows), len(rows))."""
        return np.asarray(self.ainv[np.ix_(rows, rows)], dtype=float)


def regularised_inverse(schur: np.ndarray, u_p: sp.csr_matrix, *,
                        overwrite: bool = False, single: bool = False) -> RegularisedInverse:
    """Form ``(S_JJ + k_0 U_p^T U_p)^-1`` with ``k_0`` the mean diagonal of ``S_JJ``.

    Parameters
    ----------
    schur : ndarray, shape (n_j, n_j)
        Symmetric ``S_JJ`` [N/m]; C-contiguous.
    u_p : csr_matrix, shape (n_p, n_j)
        Rows of the springs (``n_p <= 9``).
    overwrite : bool
        True: ``schur`` is overwritten by the inverse (no second n_j x n_j array; the caller
        must not use ``schur`` afterwards).
    single : bool
        Keep the inverse in float32 (half the memory and the memory traffic of its products;
        docs/equivalence.md, "Products with the interface matrices").

    Raises
    ------
    ValueError
        If ``S_JJ + P`` is singular: a part is free beyond a rigid motion of the wing side.
    """
    k0 = float(np.mean(np.diag(schur)))
    p = (u_p.T @ u_p).tocoo()
    u_p = sp.csr_matrix(u_p)
    if single and not overwrite and uses_mkl(schur.shape[0]):
        # beside S_JJ, in one of its triangles: S_JJ and the float32 inverse only
        cols = np.unique(u_p.indices)
        res = spd_inverse_single(schur, p.row, p.col, k0 * p.data, cols)
        if res is None:
            raise _singular()
        out, rows, piv = res
        local = sp.csr_matrix((u_p.data, np.searchsorted(cols, u_p.indices), u_p.indptr),
                              shape=(u_p.shape[0], cols.size))
        null_part = np.asarray(local @ rows).T  # A^-1 U_p^T from the float64 rows
    else:
        a = schur if overwrite else schur.copy()
        a[p.row, p.col] += k0 * p.data
        res = spd_inverse_inplace(a)
        if res is None:
            raise _singular()
        out, piv = res
        null_part = np.asarray(u_p @ out).T  # A^-1 U_p^T, A^-1 symmetric
        if single:
            out = to_single_inplace(out)  # in the buffer of the inverse (ours or overwritable)
    if not piv.min() > SINGULAR_PIVOT_RATIO * piv.max():
        raise ValueError("fast rod model (Woodbury): the regularised interface matrix is "
                         f"singular (pivot ratio {piv.min() / piv.max():.1e})")
    return RegularisedInverse(ainv=out, u_p=u_p, k0=k0, null_part=null_part)


def _singular() -> ValueError:
    return ValueError("fast rod model (Woodbury): the regularised interface matrix is "
                      "singular: a part is free beyond a rigid motion of the wing side")


@dataclass(frozen=True, eq=False)
class Capacitance:
    """Block factorization of ``C = D^-1 + U A^-1 U^T`` for one parameter set.

    Attributes
    ----------
    u : csr_matrix, shape (n_rods + n_p, n_j)
        ``[U_r; U_p]``.
    n_rods : int
    chol_rr : SpdFactor or None
        Cholesky factor of ``C_rr`` (None without rods).
    c_rp : ndarray, shape (n_rods, n_p)
    t_lu : tuple or None
        ``scipy.linalg.lu_factor`` of ``T = C_pp - C_pr C_rr^-1 C_rp`` (None without springs).
    """

    u: sp.csr_matrix
    n_rods: int
    chol_rr: SpdFactor | None
    c_rp: np.ndarray
    t_lu: tuple | None

    def solve(self, v: np.ndarray) -> np.ndarray:
        """``C^-1 v`` for v of shape (n_rods + n_p,) or (n_rods + n_p, m)."""
        v_r, v_p = v[: self.n_rods], v[self.n_rods:]
        if self.t_lu is None:
            return self.chol_rr.solve(v_r)
        if self.chol_rr is None:
            return sla.lu_solve(self.t_lu, v_p, check_finite=False)
        w_r = self.chol_rr.solve(v_r)
        x_p = sla.lu_solve(self.t_lu, v_p - self.c_rp.T @ w_r, check_finite=False)
        x_r = self.chol_rr.solve(v_r - self.c_rp @ x_p)
        return np.concatenate([x_r, x_p])


def capacitance(inv: RegularisedInverse, u_rods: sp.csr_matrix, k_rods: np.ndarray,
                blas_threads: int | None = None) -> Capacitance | None:
    """Factor the capacitance of one rod set; None if the rod model is singular.

    Parameters
    ----------
    inv : RegularisedInverse
    u_rods : csr_matrix, shape (n_rods, n_j)
        Rods' elongation rows on J.
    k_rods : ndarray, shape (n_rods,)
        Rods' axial stiffness ``E A / l`` [N/m], > 0.
    blas_threads : int or None
        BLAS threads for factorizations of order below :data:`LARGE_CAPACITANCE`.
    """
    u_r, u_p = sp.csr_matrix(u_rods), inv.u_p
    n_r, n_p = u_r.shape[0], u_p.shape[0]
    u = sp.vstack([u_r, u_p]).tocsr()
    u.sum_duplicates()
    n_u = n_r + n_p
    # Only the rows and columns of A^-1 on the touched DOFs t enter: C = U_t A^-1_tt U_t^T.
    touched = np.unique(u.indices)
    if touched.size <= inv.n // 2:
        g = inv.block(touched)
        u_loc = sp.csr_matrix((u.data, np.searchsorted(touched, u.indices), u.indptr),
                              shape=(n_u, touched.size))
    else:
        g, u_loc = inv.ainv, u
    cap = np.empty((n_u, n_u))
    rows = max(1, ROW_BLOCK_BYTES // (8 * g.shape[0]))
    threads = (os.cpu_count() or 1) if n_u >= THREADED_FROM else 1
    with ThreadPoolExecutor(threads) if threads > 1 else nullcontext() as pool:
        for start in range(0, n_u, rows):
            blk = slice(start, min(start + rows, n_u))
            k = np.empty((blk.stop - start, g.shape[0]))
            _sparse_times(u_loc[blk], g, k, pool, threads)    # rows of U A^-1
            _sparse_times(u_loc, np.ascontiguousarray(k.T), cap[:, blk], pool, threads)  # C sym.
    cap[np.diag_indices(n_u)] += np.concatenate(
        [1.0 / np.asarray(k_rods, dtype=float), np.full(n_p, -1.0 / inv.k0)])
    c_rr, c_rp, c_pp = cap[:n_r, :n_r], cap[:n_r, n_r:], cap[n_r:, n_r:]
    chol = None
    with blas_limit(blas_threads if n_r < LARGE_CAPACITANCE else None):
        if n_r:
            chol = spd_factor(c_rr, overwrite=True)
            if chol is None:
                return None
            t = c_pp - c_rp.T @ chol.solve(c_rp)
        else:
            t = c_pp
    lu = None
    if t.size:
        lu = sla.lu_factor(0.5 * (t + t.T), check_finite=False)
        if not np.abs(np.diag(lu[0])).min() > SPRING_PIVOT_TOLERANCE / inv.k0:
            return None
    elif chol is None:
        return None
    return Capacitance(u=u, n_rods=n_r, chol_rr=chol, c_rp=np.array(c_rp), t_lu=lu)


def _sparse_times(m: sp.csr_matrix, d: np.ndarray, out: np.ndarray, pool, threads: int) -> None:
    """``out[...] = m @ d`` (sparse x dense); with a thread pool, in ``threads`` blocks of rows
    in parallel (scipy's sparse kernels release the GIL: 1.6-1.8x on two cores, measured)."""
    if pool is None or m.shape[0] < 2:
        out[...] = m @ d
        return

    def rows(r):
        out[r[0]: r[-1] + 1] = m[r[0]: r[-1] + 1] @ d

    parts = [r for r in np.array_split(np.arange(m.shape[0]), threads) if r.size]
    list(pool.map(rows, parts))


def _correction(inv: RegularisedInverse, caps: Sequence[Capacitance], z: np.ndarray) -> np.ndarray:
    """``K_J^-1 (A z)`` for each column: ``z - A^-1 U^T C^-1 U z`` (one product with A^-1)."""
    w = np.empty_like(z)
    for k, cap in enumerate(caps):
        w[:, k] = cap.u.T @ cap.solve(cap.u @ z[:, k])
    return z - inv.times(w)


def solve_batch(
    inv: RegularisedInverse,
    caps: Sequence[Capacitance | None],
    rhs: np.ndarray,
    residual: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray | None]],
    *,
    tol: float,
    max_refinements: int,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Solve ``K_J(p_k) u_k = b_k`` for a batch, with iterative refinement.

    Parameters
    ----------
    inv : RegularisedInverse
    caps : sequence of Capacitance or None, length m
        None marks a singular set (its column is NaN).
    rhs : ndarray, shape (n_j, m)
        ``b_k`` [N].
    residual : callable
        ``residual(u (n_j, q), columns (q,)) -> (r (n_j, q), aux (n_a, q) or None)``: the
        residual ``b - K_J u`` of the given columns, and optional per-column data computed on
        the way (returned for the final iterate of each column).
    tol : float
        Relative residual ``|r| / |b|`` to reach.
    max_refinements : int
        Refinement steps after the first solve.

    Returns
    -------
    u : ndarray, shape (n_j, m)
        NaN columns where singular or not converged.
    aux : ndarray, shape (n_a, m) or None
    """
    m = rhs.shape[1]
    u = np.full((inv.n, m), np.nan)
    active = np.array([k for k, c in enumerate(caps) if c is not None], dtype=np.int64)
    aux_all = None
    if active.size == 0:
        return u, aux_all
    b_norm = np.linalg.norm(rhs, axis=0)
    u[:, active] = _correction(inv, [caps[k] for k in active], inv.times(rhs[:, active]))
    for step in range(max_refinements + 1):
        r, aux = residual(u[:, active], active)
        if aux is not None and aux_all is None:
            aux_all = np.full((aux.shape[0], m), np.nan)
        done = np.linalg.norm(r, axis=0) <= tol * b_norm[active]
        if aux is not None:
            aux_all[:, active[done]] = aux[:, done]
        active, r = active[~done], r[:, ~done]
        if active.size == 0:
            break
        if step == max_refinements:
            u[:, active] = np.nan
            break
        u[:, active] += _correction(inv, [caps[k] for k in active], inv.times(r))
    return u, aux_all
