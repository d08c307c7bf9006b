"""Dense Schur complement of a sparse SPD matrix onto a few of its DOFs (MKL PARDISO).

``S = A_cc - A_ci A_ii^-1 A_ic`` for a small set c of rows/columns, computed by PARDISO's
partial factorization (``iparm[35] = 1``: the rows of c are ordered last, the factorization
stops before them and their updated block is returned dense). Its cost is about that of one
factorization of A, where forming the same matrix by solves would take |c| right-hand sides
(Intel oneMKL Developer Reference, "pardiso iparm parameter", iparm[35]; the method is the
partial/multifrontal factorization of Duff & Reid 1983).

PARDISO is driven through ctypes with its own handle (:func:`telewing.fem.mkl.pardiso_function`)
so that the permutation array that marks c can be passed.
"""

from __future__ import annotations

import ctypes

import numpy as np
import scipy.sparse as sp

from ..fem import mkl
from ..fem.dense import symmetrize_inplace
from ..fem.mkl import pardiso_available  # noqa: F401  (re-exported)


def schur_complement(a: sp.spmatrix, dofs: np.ndarray) -> np.ndarray:
    """Dense Schur complement of the SPD matrix ``a`` onto ``dofs``.

    Parameters
    ----------
    a : sparse matrix, shape (n, n)
        Symmetric positive definite (both triangles stored).
    dofs : int ndarray, shape (m,)
        Sorted, distinct row indices of c.

    Returns
    -------
    ndarray, shape (m, m)
        ``A_cc - A_ci A_ii^-1 A_ic``, rows and columns in the order of ``dofs``.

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
