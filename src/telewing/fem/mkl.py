"""The one module that reaches into Intel MKL and pypardiso's internals.

telewing calls MKL three ways: PARDISO factorizations through pypardiso
(:mod:`telewing.fem.linsolve`), PARDISO's Schur-complement mode (:mod:`telewing.fem.condensation`)
and dense LAPACK / BLAS of large order (:mod:`telewing.fem.dense`). pypardiso's public API covers
the factorization but not the rest, so three private parts of it are used, all of them here:

- the ctypes handle of MKL's ``pardiso`` (``PyPardisoSolver._mkl_pardiso``) with its argument
  types, to solve with a factor without pypardiso's per-call hashing and index conversion, and to
  call the Schur-complement phase with a user permutation;
- the C type of PARDISO's handle array (``PyPardisoSolver._pt_type``);
- the loaded runtime ``PyPardisoSolver.libmkl`` (public, but undocumented), for LAPACK / BLAS.

If a pypardiso release renames them, this module is the only one to change.
"""

from __future__ import annotations

import ctypes
import os
from functools import cache

import numpy as np
import scipy.sparse as sp


def pardiso_available() -> bool:
    """True if MKL PARDISO can be loaded (through pypardiso)."""
    try:
        import pypardiso  # noqa: F401
    except Exception:
        return False
    return True


@cache
def _locate_runtime() -> None:
    """Find MKL's runtime library once per process.

    pypardiso searches the whole of site-packages for ``mkl_rt`` on every solver construction
    (more than a second); its documented ``PYPARDISO_MKL_RT`` variable short-cuts the search.
    """
    if "PYPARDISO_MKL_RT" not in os.environ:
        from pypardiso import PyPardisoSolver

        os.environ["PYPARDISO_MKL_RT"] = PyPardisoSolver().libmkl._name


def pardiso_solver(mtype: int):
    """A new ``pypardiso.PyPardisoSolver`` of matrix type ``mtype`` (2 SPD, -2 symmetric
    indefinite), with MKL's runtime located once per process."""
    from pypardiso import PyPardisoSolver

    _locate_runtime()
    return PyPardisoSolver(mtype=mtype)


@cache
def runtime(names: tuple[str, ...] = ("dpotrf_", "dpotrs_", "dpotri_", "cblas_dgemm")):
    """MKL's runtime library (the ``ctypes.CDLL`` pypardiso loads), or None when pypardiso is
    missing or the library lacks one of ``names``."""
    try:
        lib = pardiso_solver(2).libmkl
        for name in names:
            getattr(lib, name)
    except Exception:
        return None
    return lib


def pardiso_function():
    """MKL's ``pardiso`` entry point as a ctypes function with its argument types set, and the
    ctypes type of the entries of PARDISO's 64-entry handle array ``pt``."""
    solver = pardiso_solver(2)
    return solver._mkl_pardiso, solver._pt_type[0]


def solve_with_factor(solver, upper: sp.csr_matrix):
    """A function ``solve(b) -> x`` running PARDISO's solve phase (33) with the factor that
    ``solver`` (a factorized ``PyPardisoSolver``) holds for the upper triangle ``upper``.

    pypardiso's public ``solve`` hashes the matrix and converts its index arrays on every call;
    here the one-based int32 index arrays are built once. ``b`` is (n,) or (n, n_rhs); x has
    its shape. Raises RuntimeError with PARDISO's error code when the solve fails.
    """
    i32, f64 = ctypes.POINTER(ctypes.c_int32), ctypes.POINTER(ctypes.c_double)
    ia = (upper.indptr + 1).astype(np.int32)
    ja = (upper.indices + 1).astype(np.int32)
    fixed = (solver.pt.ctypes.data_as(ctypes.POINTER(solver._pt_type[0])),
             ctypes.byref(ctypes.c_int32(1)), ctypes.byref(ctypes.c_int32(1)),
             ctypes.byref(ctypes.c_int32(solver.mtype)), ctypes.byref(ctypes.c_int32(33)),
             ctypes.byref(ctypes.c_int32(upper.shape[0])), upper.data.ctypes.data_as(f64),
             ia.ctypes.data_as(i32), ja.ctypes.data_as(i32), solver.perm.ctypes.data_as(i32))

    def solve(b: np.ndarray) -> np.ndarray:
        b = np.asfortranarray(b, dtype=float)
        x = np.empty_like(b, order="F")  # PARDISO writes every entry
        error = ctypes.c_int32(0)
        solver._mkl_pardiso(*fixed, ctypes.byref(ctypes.c_int32(1 if b.ndim == 1 else b.shape[1])),
                            solver.iparm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(0)),
                            b.ctypes.data_as(f64), x.ctypes.data_as(f64), ctypes.byref(error))
        if error.value != 0:
            raise RuntimeError(f"PARDISO solve failed with error {error.value}")
        return np.ascontiguousarray(x)

    # keep the index arrays alive as long as the closure (the pointers in ``fixed`` point at them)
    solve.index_arrays = (ia, ja)
    return solve
