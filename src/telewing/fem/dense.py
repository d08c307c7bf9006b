"""Dense symmetric positive definite algebra of large order, through MKL when available.

The interface matrices of the rod identification reach order 21,000 on the paper mesh. Two
reasons not to leave them to scipy.linalg alone:

- the OpenBLAS bundled with scipy's wheels crashed (segmentation fault in its threaded
  ``dpotrf``) on a 21,024 x 21,024 matrix on this machine — a known class of OpenBLAS faults at
  large orders (OpenMathLib/OpenBLAS issues #352, #2562);
- MKL, already loaded for PARDISO (through pypardiso), is about three times faster here:
  ``dpotrf`` of order 21,024 in 22.9 s (135 GFlop/s) against about 46 GFlop/s for OpenBLAS.

So from :data:`MKL_FROM` on, the factorizations, inverses and matrix products below call MKL's
LAPACK / BLAS through ctypes (Fortran interface, LP64); below it, and without MKL, scipy and
numpy serve. A symmetric matrix in C order is its own transpose in Fortran order, so the
LAPACK calls work on the caller's buffer directly.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from . import mkl

#: Orders from which MKL (if available) does the work.
MKL_FROM = 1500
#: Ratio smallest / largest pivot of a Cholesky factor below which the factored matrix is
#: treated as singular (a mechanism). The pivots are the squared diagonal of the factor.
SINGULAR_PIVOT_RATIO = 1.0e-12

_I32 = ctypes.c_int32
_PD = ctypes.POINTER(ctypes.c_double)


def _mkl():
    """MKL's runtime library (the one pypardiso loads), or None."""
    return mkl.runtime()


def mkl_available() -> bool:
    """True if MKL's LAPACK can be called."""
    return _mkl() is not None


def _use_mkl(n: int) -> bool:
    return n >= MKL_FROM and _mkl() is not None


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(_PD)


def _check_square(a: np.ndarray) -> tuple[int, int]:
    """Order and leading dimension (row stride in elements) of a square block with contiguous
    rows: a C-contiguous matrix or a square sub-block ``m[:k, :k]`` of one."""
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.dtype != np.float64:
        raise ValueError(f"expected a square float64 matrix, got {a.dtype} {a.shape}")
    n = int(a.shape[0])
    if n > 1 and not (a.strides[1] == 8 and a.strides[0] >= 8 * n and a.strides[0] % 8 == 0):
        raise ValueError("expected a C-contiguous matrix (or a square block of one)")
    return n, (int(a.strides[0]) // 8 if n > 1 else 1)


@dataclass(frozen=True, eq=False)
class SpdFactor:
    """Cholesky factor of a symmetric positive definite matrix; ``solve(b)`` for (n,) or (n, k).

    Attributes
    ----------
    n : int
    pivots : ndarray, shape (n,)
        Squared diagonal of the factor (the pivots of ``L D L^T`` with unit L).
    backend : {"mkl", "scipy"}
    """

    n: int
    pivots: np.ndarray
    backend: str
    _buffer: object
    _lda: int = 0

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.asarray(b, dtype=float)
        if self.backend == "scipy":
            return sla.cho_solve(self._buffer, b, check_finite=False)
        x = np.array(b, order="F", copy=True)
        nrhs = 1 if x.ndim == 1 else x.shape[1]
        info = _I32(0)
        _mkl().dpotrs_(ctypes.c_char_p(b"L"), ctypes.byref(_I32(self.n)),
                       ctypes.byref(_I32(nrhs)), _ptr(self._buffer), ctypes.byref(_I32(self._lda)),
                       _ptr(x), ctypes.byref(_I32(self.n)), ctypes.byref(info))
        return np.ascontiguousarray(x)


def spd_factor(a: np.ndarray, overwrite: bool = False) -> SpdFactor | None:
    """Cholesky factorization of the symmetric matrix ``a`` (n, n); None if not positive definite.

    ``overwrite=True`` lets the factorization use ``a``'s memory (its contents are then lost);
    ``a`` may be a square block ``m[:k, :k]`` of a C-contiguous matrix.
    """
    n, lda = _check_square(a)
    if not _use_mkl(n):
        try:
            c = sla.cho_factor(a, lower=True, overwrite_a=overwrite, check_finite=False)
        except np.linalg.LinAlgError:
            return None
        return SpdFactor(n, np.diag(c[0]) ** 2, "scipy", c)
    if not overwrite:
        a, lda = a.copy(), n
    info = _I32(0)
    _mkl().dpotrf_(ctypes.c_char_p(b"L"), ctypes.byref(_I32(n)), _ptr(a),
                   ctypes.byref(_I32(lda)), ctypes.byref(info))
    if info.value != 0:
        return None
    return SpdFactor(n, np.diag(a) ** 2, "mkl", a, lda)


def spd_inverse_inplace(a: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Overwrite the symmetric positive definite ``a`` (n, n) with its inverse.

    Returns
    -------
    (a, pivots) or None
        ``a`` now holding the symmetric inverse and the factor's pivots (squared diagonal), or
        None (``a`` destroyed) if ``a`` is not positive definite.
    """
    n, lda = _check_square(a)
    if lda != n:
        raise ValueError("spd_inverse_inplace: expected a C-contiguous matrix")
    if _use_mkl(n):
        lib, info = _mkl(), _I32(0)
        args = (ctypes.c_char_p(b"L"), ctypes.byref(_I32(n)), _ptr(a), ctypes.byref(_I32(n)),
                ctypes.byref(info))
        lib.dpotrf_(*args)
        if info.value != 0:
            return None
        pivots = np.diag(a) ** 2
        lib.dpotri_(*args)
        if info.value != 0:  # pragma: no cover - potrf succeeded, potri cannot fail
            return None
    else:
        fac = spd_factor(a, overwrite=True)
        if fac is None:
            return None
        pivots = fac.pivots
        a[...] = sla.cho_solve(fac._buffer, np.eye(n), check_finite=False)
        return symmetrize_inplace(a), pivots
    # Fortran's lower triangle is C's upper one: mirror it onto the lower triangle.
    _mirror_upper_to_lower(a)
    return a, pivots


def symmetrize_inplace(a: np.ndarray, block: int = 2048) -> np.ndarray:
    """``a <- (a + a^T) / 2`` by blocks, without an n x n temporary; returns ``a``."""
    n = a.shape[0]
    for i in range(0, n, block):
        ii = slice(i, min(i + block, n))
        d = a[ii, ii]
        d[...] = 0.5 * (d + d.T)
        for j in range(i + block, n, block):
            jj = slice(j, min(j + block, n))
            avg = 0.5 * (a[ii, jj] + a[jj, ii].T)
            a[ii, jj] = avg
            a[jj, ii] = avg.T
    return a


def _mirror_upper_to_lower(a: np.ndarray, block: int = 2048) -> None:
    """Copy the upper triangle of ``a`` (C order) onto its lower triangle, in place."""
    n = a.shape[0]
    for i in range(0, n, block):
        ii = slice(i, min(i + block, n))
        d = a[ii, ii]
        low = np.tril_indices(d.shape[0], -1)
        d[low] = d.T[low]
        for j in range(i + block, n, block):
            jj = slice(j, min(j + block, n))
            a[jj, ii] = a[ii, jj].T


def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` for dense float64 matrices (m, k) x (k, q); MKL's dgemm for large ``a``."""
    if not (a.ndim == 2 and b.ndim == 2 and _use_mkl(max(a.shape))):
        return a @ b
    a = np.ascontiguousarray(a, dtype=float)
    b = np.ascontiguousarray(b, dtype=float)
    m, k = a.shape
    if b.shape[0] != k:
        raise ValueError(f"matmul: shapes {a.shape} and {b.shape} do not match")
    q = b.shape[1]
    c = np.empty((m, q))
    if m and q:
        row_major, no_trans = 101, 111
        d = ctypes.c_double
        _mkl().cblas_dgemm(ctypes.c_int(row_major), ctypes.c_int(no_trans),
                           ctypes.c_int(no_trans), ctypes.c_int(m), ctypes.c_int(q),
                           ctypes.c_int(k), d(1.0), _ptr(a), ctypes.c_int(k), _ptr(b),
                           ctypes.c_int(q), d(0.0), _ptr(c), ctypes.c_int(q))
    return c
