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
import mmap
import sys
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


def uses_mkl(n: int) -> bool:
    """True if the functions here hand a matrix of order ``n`` to MKL (:data:`MKL_FROM` on,
    MKL available): :func:`spd_inverse_single` needs it."""
    return _use_mkl(n)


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


def _inverse_in_lower(a: np.ndarray) -> np.ndarray | None:
    """MKL's ``dpotrf`` and ``dpotri`` on LAPACK's lower triangle of the C-contiguous ``a``
    (C's upper one, diagonal included; the other triangle is not touched): the triangle then
    holds the inverse's. Returns the factor's pivots (squared diagonal), or None if the
    matrix is not positive definite."""
    n = a.shape[0]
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
    return pivots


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
        pivots = _inverse_in_lower(a)
        if pivots is None:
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


def spd_inverse_single(a: np.ndarray, add_rows: np.ndarray, add_cols: np.ndarray,
                       add_values: np.ndarray, keep_rows: np.ndarray, block: int = 2048,
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """float32 inverse of ``a + B`` beside the symmetric ``a``, which is left as it was.

    ``spd_inverse_inplace`` on a copy would hold ``a``, the float64 copy and (briefly) the
    float32 inverse: 9.5 GiB at order 25,232, the peak of the paper identification's set-up.
    Here the inverse is formed in one triangle of ``a`` itself: ``B`` is added to the C-upper
    triangle (LAPACK's lower one), ``dpotrf`` and ``dpotri`` overwrite only that triangle, the
    float32 inverse is read off it, and the upper triangle is then restored from the untouched
    lower one, the diagonal from a copy. Only ``a`` and the float32 inverse are held (7.1 GiB
    there). The float32 values equal those of the float64 inverse rounded, bit for bit.

    Parameters
    ----------
    a : ndarray, shape (n, n), float64, C-contiguous
        Symmetric; unchanged on return (also when ``a + B`` is not positive definite).
    add_rows, add_cols, add_values : ndarrays, shape (n_b,)
        ``B`` as COO triplets holding both triangles of the symmetric ``B``, no duplicates.
    keep_rows : int ndarray, shape (n_k,)
        Rows of the inverse also returned in float64.

    Returns
    -------
    (inverse, rows, pivots) or None
        float32 ``(a + B)^-1`` (n, n); its rows ``keep_rows`` in float64 (n_k, n); the
        factor's pivots (squared diagonal, (n,)). None if ``a + B`` is not positive definite.
    """
    n, lda = _check_square(a)
    if lda != n or not _use_mkl(n):
        raise ValueError("spd_inverse_single: expected a C-contiguous matrix of order "
                         f">= {MKL_FROM} and MKL")
    diag = a.diagonal().copy()
    upper = add_rows <= add_cols
    a[add_rows[upper], add_cols[upper]] += add_values[upper]
    try:
        pivots = _inverse_in_lower(a)
        if pivots is None:
            return None
        keep_rows = np.asarray(keep_rows, dtype=np.int64)
        rows = np.array([np.concatenate([a[:k, k], a[k, k:]]) for k in keep_rows]
                        ).reshape(keep_rows.size, n)
        out = np.empty((n, n), dtype=np.float32)
        for i in range(0, n, block):
            ii = slice(i, min(i + block, n))
            d = a[ii, ii]
            out[ii, ii] = np.triu(d) + np.triu(d, 1).T
            for j in range(i + block, n, block):
                jj = slice(j, min(j + block, n))
                out[ii, jj] = a[ii, jj]
                out[jj, ii] = a[ii, jj].T
        return out, rows, pivots
    finally:  # the upper triangle back from the lower one, the diagonal from its copy
        for i in range(0, n, block):
            ii = slice(i, min(i + block, n))
            d = a[ii, ii]
            up = np.triu_indices(d.shape[0], 1)
            d[up] = d.T[up]
            for j in range(i + block, n, block):
                jj = slice(j, min(j + block, n))
                a[ii, jj] = a[jj, ii].T
        a[np.diag_indices(n)] = diag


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


#: Columns of the right-hand side from which :func:`symmetric_matmul` forms ``(b^T a)^T``
#: instead of ``a b``: MKL's dgemm on a 25,232 x 25,232 matrix took 1.7-2.1 s for 14-50
#: columns and 0.76-1.57 s the transposed way (0.6-1.0 s both for 8-12 columns), measured on
#: the development machine (docs/equivalence.md, "Products with the interface matrices").
TRANSPOSED_FROM = 12


def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` for dense matrices (m, k) x (k, q); MKL's dgemm for large float64 ``a``.

    A float32 ``a`` (a single-precision copy, :func:`single_copy`) multiplies ``b`` rounded to
    float32 and returns float64: half the memory traffic of the float64 product, which is what
    limits a product with few columns (numpy's sgemm: 0.47 s for 20 columns at order 25,232,
    against 1.9 s for MKL's dgemm in float64).
    """
    if a.dtype == np.float32:
        return (a @ np.asarray(b, dtype=np.float32)).astype(float)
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


def symmetric_matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` for a symmetric float64 ``a`` (n, n) and ``b`` (n, q); from
    :data:`TRANSPOSED_FROM` columns on, as ``(b^T a)^T`` with MKL (the faster kernel there)."""
    if not (b.ndim == 2 and b.shape[1] >= TRANSPOSED_FROM and a.dtype == np.float64
            and _use_mkl(a.shape[0])):
        return matmul(a, b)
    a = np.ascontiguousarray(a)
    n = a.shape[0]
    if a.shape != (n, n) or b.shape[0] != n:
        raise ValueError(f"symmetric_matmul: shapes {a.shape} and {b.shape} do not match")
    bt = np.ascontiguousarray(b.T, dtype=float)
    q = bt.shape[0]
    ct = np.empty((q, n))
    row_major, no_trans = 101, 111
    d = ctypes.c_double
    _mkl().cblas_dgemm(ctypes.c_int(row_major), ctypes.c_int(no_trans), ctypes.c_int(no_trans),
                       ctypes.c_int(q), ctypes.c_int(n), ctypes.c_int(n), d(1.0), _ptr(bt),
                       ctypes.c_int(n), _ptr(a), ctypes.c_int(n), d(0.0), _ptr(ct),
                       ctypes.c_int(n))
    return ct.T


def single_copy(a: np.ndarray, block: int = 2048) -> np.ndarray:
    """float32 copy of ``a`` (n, k), converted by blocks of rows (no float64 temporary)."""
    out = np.empty(a.shape, dtype=np.float32)
    for i in range(0, a.shape[0], block):
        out[i: i + block] = a[i: i + block]
    return out


_MADV_DONTNEED = 4  # Linux <sys/mman.h>


def _madvise():
    """libc's ``madvise`` on Linux, else None."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        fn = ctypes.CDLL(None, use_errno=True).madvise
    except (OSError, AttributeError):
        return None
    fn.argtypes = (ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int)
    fn.restype = ctypes.c_int
    return fn


def to_single_inplace(a: np.ndarray, block: int = 256) -> np.ndarray:
    """``a`` (n, k) in float32, in the first half of ``a``'s own buffer; ``a`` is destroyed.

    Converting into a new array would hold the float64 and the float32 copies at once (7.6 GB
    at the paper interface, order 25,232: the peak of the identification's set-up). Here the
    rows are converted in increasing order into the first half of the buffer (a block whose
    target overlaps its own source goes through a copy), and on Linux the pages of the second
    half are returned to the system (``madvise(MADV_DONTNEED)``), so the resident memory drops
    to that of the float32 array. Elsewhere the second half stays allocated.

    Parameters
    ----------
    a : ndarray, shape (n, k), float64, C-contiguous, owning its data

    Returns
    -------
    ndarray, shape (n, k), float32: a view into ``a``'s buffer (keeps it alive)
    """
    if a.dtype != np.float64 or not a.flags.c_contiguous or a.base is not None:
        return single_copy(a)
    n, k = a.shape
    flat = a.reshape(-1)
    out = flat.view(np.float32)[: n * k].reshape(n, k)
    for r0 in range(0, n, block):
        r1 = min(r0 + block, n)
        src = a[r0:r1]
        out[r0:r1] = src.copy() if r1 > 2 * r0 else src
    madvise = _madvise()
    if madvise is not None:
        page = mmap.PAGESIZE
        start = a.ctypes.data + 4 * n * k
        first = -(-start // page) * page
        end = (a.ctypes.data + 8 * n * k) // page * page
        if end > first:
            madvise(first, end - first, _MADV_DONTNEED)  # on failure the pages stay: no harm
    return out
