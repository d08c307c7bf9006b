"""Static condensation of a sparse symmetric positive definite system onto a few of its DOFs.

A system ``K u = f`` split into the DOFs J (few: an interface) and R (the rest),

    [K_JJ  K_JR] [u_J]   [f_J]
    [K_RJ  K_RR] [u_R] = [f_R],

with ``K_RR`` non-singular, is condensed onto J (a Schur complement; Guyan 1965, Przemieniecki
1968 substructuring):

    S_JJ = K_JJ - K_JR K_RR^-1 K_RJ,     g_J = f_J - K_JR K_RR^-1 f_R,
    u_R = K_RR^-1 (f_R - K_RJ u_J).

Two ways to form the dense ``S_JJ`` (``method``):

- ``"solves"``: one sparse factorization of ``K_RR`` and ``n_J`` back-substitutions in blocks
  (any backend of :func:`telewing.fem.linsolve.factorize`); the same back-substitutions give
  ``X K_RR^-1 K_RJ`` for any other rows X (the focus displacements of the rod fast path);
- ``"pardiso"``: PARDISO's partial factorization (:func:`pardiso_schur_complement`, about one
  factorization instead of ``n_J`` solves; MKL only).

The same module gives the contact compliance of :mod:`telewing.contact.condensed`, ``H = G
K^-1 G^T`` for a few rows G: by block solves with a factor of K (:func:`compliance_by_solves`)
or from the Schur complement of K on the columns of G (:func:`compliance_by_schur`: ``K^-1``
restricted to those columns is ``S^-1``). Users: the contact solve on one factorization and the
rod model's fast path (:mod:`telewing.equivalence.fast`); the method is docs/method.md §3 and §5.
"""

from __future__ import annotations

import ctypes
import logging
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from . import mkl
from .dense import symmetrize_inplace
from .linsolve import Factorization, factorize

log = logging.getLogger(__name__)

#: Ways of forming the dense Schur complement.
CONDENSATION_METHODS = ("solves", "pardiso")
#: Right-hand sides per back-substitution block while condensing.
CHUNK_COLUMNS = 256
#: Relative error of the check solve of ``K_RR`` above which it is taken as singular.
SINGULAR_SOLVE_ERROR = 1.0e-6


class SingularRestError(ValueError):
    """``K_RR`` is singular: a part is held neither by constraints nor by the DOFs J."""


@dataclass(eq=False)
class Condensation:
    """A system condensed onto the DOFs J (module docstring).

    Attributes
    ----------
    j, r : int ndarray, shapes (n_j,), (n_r,)
        Row indices of J and of R in the system.
    k_jj : csr_matrix, shape (n_j, n_j)
    k_rj : csr_matrix, shape (n_r, n_j)
    schur : ndarray, shape (n_j, n_j)
        ``S_JJ`` (symmetric). A caller may overwrite it (for example by an inverse) and set the
        attribute to None.
    factor_rr : Factorization or None
        Of ``K_RR``; None when R is empty.
    method : {"solves", "pardiso"}
    """

    j: np.ndarray
    r: np.ndarray
    k_jj: sp.csr_matrix
    k_rj: sp.csr_matrix
    schur: np.ndarray | None
    factor_rr: Factorization | None
    method: str

    @property
    def backend(self) -> str:
        """Sparse solver of ``K_RR`` (``"dense"`` when R is empty)."""
        return self.factor_rr.backend if self.factor_rr is not None else "dense"

    def rest_solution(self, f_r: np.ndarray) -> np.ndarray:
        """``K_RR^-1 f_R``, shape (n_r,) or (n_r, q)."""
        if self.factor_rr is None:
            return np.zeros((0,) + np.shape(f_r)[1:])
        return self.factor_rr.solve(f_r)

    def back_substitute(self, f_r: np.ndarray, u_j: np.ndarray) -> np.ndarray:
        """``u_R = K_RR^-1 (f_R - K_RJ u_J)`` for columns ``u_j`` (n_j, q) -> (n_r, q).

        NaN entries of ``u_j`` (singular parameter sets) count as zero here; the caller marks
        those columns.
        """
        if not self.r.size:
            return np.zeros((0, u_j.shape[1]))
        rhs = np.subtract(f_r[:, None], self.k_rj @ np.nan_to_num(u_j), order="F")
        return self.factor_rr.solve(rhs).reshape(self.r.size, -1)

    def close(self) -> None:
        """Release the sparse factor."""
        if self.factor_rr is not None:
            self.factor_rr.close()


def factor_checked(k: sp.csr_matrix, backend: str = "auto") -> Factorization:
    """Factorize the SPD matrix ``k`` and check one solve (a random vector, seed 0).

    Raises
    ------
    SingularRestError
        If the solve's relative error exceeds :data:`SINGULAR_SOLVE_ERROR` (the message gives
        it): the matrix is singular to working precision.
    """
    fac = factorize(k, positive_definite=True, backend=backend)
    w = np.random.default_rng(0).standard_normal(k.shape[0])
    err = np.linalg.norm(fac.solve(k @ w) - w) / np.linalg.norm(w)
    if not err < SINGULAR_SOLVE_ERROR:
        fac.close()
        raise SingularRestError(f"solve error {err:.1e}")
    return fac


def condense(
    k: sp.csr_matrix,
    j: np.ndarray,
    *,
    method: str = "solves",
    backend: str = "auto",
    chunk_size: int = CHUNK_COLUMNS,
    other_rows: sp.csr_matrix | None = None,
    other_dense: np.ndarray | None = None,
) -> Condensation:
    """Condense the SPD system ``k`` onto the sorted DOFs ``j`` (module docstring).

    Parameters
    ----------
    k : csr_matrix, shape (n, n)
        Symmetric, both triangles stored; ``K_RR`` must be positive definite.
    j : int ndarray, shape (n_j,)
        Sorted, distinct rows of J.
    method : {"solves", "pardiso"}
    backend : str
        Sparse solver of ``K_RR`` (:func:`telewing.fem.linsolve.factorize`).
    chunk_size : int
        Right-hand sides per back-substitution block (``"solves"``).
    other_rows, other_dense : csr_matrix (m, n_r) and ndarray (m, n_j), optional
        ``"solves"`` only: ``other_dense -= other_rows K_RR^-1 K_RJ`` is updated in place from
        the same back-substitutions (for example the focus rows of ``u = ... + Q u_J``).

    Returns
    -------
    Condensation

    Raises
    ------
    SingularRestError
        If ``K_RR`` is singular.
    """
    if method not in CONDENSATION_METHODS:
        raise ValueError(f"condensation method must be one of {CONDENSATION_METHODS}, "
                         f"got {method!r}")
    if method == "pardiso" and other_rows is not None:
        raise ValueError('condensation: other rows need method="solves" (they are formed from '
                         "the same back-substitutions)")
    j = np.asarray(j, dtype=np.int64)
    is_j = np.zeros(k.shape[0], dtype=bool)
    is_j[j] = True
    r = np.nonzero(~is_j)[0]
    k_rows_r = k[r]
    k_rr = k_rows_r[:, r].tocsr()
    k_rj = k_rows_r[:, j].tocsr()
    k_jj = k[j][:, j].tocsr()
    del k_rows_r
    if method == "pardiso" and r.size:  # before K_RR's own factor: lower peak
        schur = pardiso_schur_complement(k, j)
    else:
        schur = k_jj.toarray()
    del k  # a temporary of the caller's is freed before K_RR is factored (paper: ~1 GiB)
    fac = factor_checked(k_rr, backend) if r.size else None
    if fac is not None and method == "solves":
        for start in range(0, j.size, chunk_size):
            cols = slice(start, min(start + chunk_size, j.size))
            x = fac.solve(k_rj[:, cols].toarray()).reshape(r.size, -1)
            schur[:, cols] -= k_rj.T @ x
            if other_rows is not None:
                other_dense[:, cols] -= other_rows @ x
    if method == "solves":  # PARDISO's Schur complement comes back symmetrised
        symmetrize_inplace(schur)
    log.debug("condensed onto %d of %d DOFs by %s", j.size, j.size + r.size, method)
    return Condensation(j, r, k_jj, k_rj, schur, fac, method)


def compliance_by_solves(fac: Factorization, g: sp.csr_matrix, block: int) -> np.ndarray:
    """``H = G K^-1 G^T`` (dense, symmetrised) by block solves with the factor of K (any
    backend); ``g`` (m, n), ``block`` right-hand sides per solve."""
    m = g.shape[0]
    g_t = g.T.tocsc()
    out = np.empty((m, m))
    for start in range(0, m, block):
        stop = min(start + block, m)
        out[:, start:stop] = g @ fac.solve(g_t[:, start:stop].toarray())
    return 0.5 * (out + out.T)


def compliance_by_schur(k: sp.csr_matrix, g: sp.csr_matrix) -> np.ndarray:
    """``H = G_c S^-1 G_c^T`` from the Schur complement ``S`` of K on the columns c of ``g``
    (``K^-1`` restricted to c is ``S^-1``); PARDISO only. ``g`` (m, n) -> H (m, m)."""
    cols = np.unique(g.indices)
    s = pardiso_schur_complement(k, cols)
    chol = sla.cholesky(s, lower=True, overwrite_a=True, check_finite=False)
    g_c = g[:, cols].toarray()
    y = sla.solve_triangular(chol, g_c.T, lower=True, overwrite_b=True, check_finite=False)
    del chol
    out = y.T @ y
    return 0.5 * (out + out.T)


def pardiso_schur_complement(a: sp.spmatrix, dofs: np.ndarray) -> np.ndarray:
    """Dense Schur complement ``A_cc - A_ci A_ii^-1 A_ic`` of the SPD matrix ``a`` onto
    ``dofs`` by PARDISO's partial factorization.

    ``iparm[35] = 1``: the rows of c are ordered last, the factorization stops before them and
    their updated block is returned dense (Intel oneMKL Developer Reference, "pardiso iparm
    parameter"; the method is the partial multifrontal factorization of Duff & Reid 1983). Its
    cost is about one factorization of A, where forming it by solves takes |c| right-hand sides.
    PARDISO is driven through its ctypes entry point (:func:`telewing.fem.mkl.pardiso_function`)
    so that the permutation array that marks c can be passed.

    Parameters
    ----------
    a : sparse matrix, shape (n, n)
        Symmetric positive definite (both triangles stored).
    dofs : int ndarray, shape (m,)
        Sorted, distinct row indices of c.

    Returns
    -------
    ndarray, shape (m, m)
        Rows and columns in the order of ``dofs``.

    Raises
    ------
    RuntimeError
        If PARDISO reports an error (code in the message; -4: zero pivot, A_ii not SPD).
    """
    dofs = np.asarray(dofs, dtype=np.int64)
    if np.any(np.diff(dofs) <= 0):
        raise ValueError("schur_complement: dofs must be sorted and distinct")
    upper = sp.triu(sp.csr_matrix(a, dtype=float), format="coo")
    n = upper.shape[0]
    diag = np.arange(n)  # PARDISO needs every diagonal entry stored, even zero ones (-3)
    upper = sp.csr_matrix((np.r_[upper.data, np.zeros(n)], (np.r_[upper.row, diag],
                                                             np.r_[upper.col, diag])),
                          shape=upper.shape)
    upper.sort_indices()
    m = dofs.size
    lib, pt_ctype = mkl.pardiso_function()
    pt = np.zeros(64, dtype=np.int64)
    iparm = np.zeros(64, dtype=np.int32)
    iparm[0] = 1  # non-default parameters follow
    iparm[1] = 2  # nested dissection (METIS) ordering
    iparm[9] = 8  # pivot perturbation 1e-8 (not used for SPD)
    iparm[34] = 1  # zero-based indices
    iparm[35] = 1  # Schur complement of the rows marked in perm, returned dense in x
    perm = np.zeros(n, dtype=np.int32)
    perm[dofs] = 1
    ia = upper.indptr.astype(np.int32)
    ja = upper.indices.astype(np.int32)
    data = upper.data
    dummy = np.zeros(1)
    out = np.zeros(m * m)
    error = ctypes.c_int32(0)

    def ptr(x, kind):
        return x.ctypes.data_as(ctypes.POINTER(kind))

    def call(phase: int, x: np.ndarray) -> None:
        lib(ptr(pt, pt_ctype), ctypes.byref(ctypes.c_int32(1)),
            ctypes.byref(ctypes.c_int32(1)), ctypes.byref(ctypes.c_int32(2)),
            ctypes.byref(ctypes.c_int32(phase)), ctypes.byref(ctypes.c_int32(n)),
            ptr(data, ctypes.c_double), ptr(ia, ctypes.c_int32), ptr(ja, ctypes.c_int32),
            ptr(perm, ctypes.c_int32), ctypes.byref(ctypes.c_int32(1)),
            ptr(iparm, ctypes.c_int32), ctypes.byref(ctypes.c_int32(0)),
            ptr(dummy, ctypes.c_double), ptr(x, ctypes.c_double), ctypes.byref(error))

    try:
        call(12, out)  # analysis + factorization of A_ii + Schur block
        if error.value != 0:
            raise RuntimeError(f"PARDISO Schur complement failed (error {error.value})")
    finally:
        code = error.value
        call(-1, dummy)  # release all internal memory
        error.value = code
    return symmetrize_inplace(out.reshape(m, m))
