"""Sparse direct solvers behind one small interface.

Backends, in the order ``"auto"`` tries them:

- ``"pardiso"``: Intel MKL PARDISO through pypardiso, using the symmetric matrix types
  (2 = symmetric positive definite, -2 = symmetric indefinite) on the upper triangle. We drive
  pypardiso's ctypes handle directly for the solve phase (:func:`telewing.fem.mkl.
  solve_with_factor`) because its public ``solve`` hashes the
  whole matrix on every call (about a second per solve at a million DOFs) and its private
  ``_call_pardiso`` re-converts the index arrays to one-based int32 on every call; both would
  weigh on the Lanczos iteration. The factorization itself is pypardiso's, with the parameters
  of :data:`PARDISO_IPARM` set explicitly: MKL's defaults (``iparm[0] = 0``) switch on two
  steps of iterative refinement in every solve, which triples the cost of a solve without
  improving its residual on our matrices (measurements: docs/contact.md);
  ``iparm[7] = 0`` still refines automatically when pivots had to be perturbed.
- ``"cholmod"``: SuiteSparse CHOLMOD through scikit-sparse (positive definite only), if installed.
- ``"scipy"``: SuperLU from scipy (always available; slow and memory-hungry on large models).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import mkl

log = logging.getLogger(__name__)

BACKENDS = ("pardiso", "cholmod", "scipy")

#: PARDISO parameters (zero-based index -> value; all others 0). Intel oneMKL Developer
#: Reference, "pardiso iparm parameter".
PARDISO_IPARM = {
    0: 1,  # the values below are given, not MKL's defaults
    1: 3,  # parallel (OpenMP) nested dissection ordering (METIS); MKL's default here too
    7: 0,  # no iterative refinement unless pivots were perturbed (MKL's default does two);
    #        factorize(refinement_steps=...) overrides it
    9: 8,  # pivot perturbation 1e-8 (symmetric indefinite only)
}


@dataclass
class Factorization:
    """A factorized square sparse matrix; ``solve(b)`` for b of shape (n,) or (n, k)."""

    backend: str
    n: int
    _solve: object = field(repr=False)
    _close: object = field(default=None, repr=False)
    _closed: bool = field(default=False, repr=False)

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self._closed:
            raise RuntimeError(f"solve with a closed {self.backend} factorization (its memory "
                               "was released)")
        b = np.asarray(b, dtype=float)
        if b.shape[0] != self.n:
            raise ValueError(f"right-hand side has {b.shape[0]} rows, matrix has {self.n}")
        return self._solve(b)

    def close(self) -> None:
        """Release the factor's memory (PARDISO keeps it outside Python); ``solve`` raises
        afterwards."""
        self._closed = True
        if self._close is not None:
            self._close()
            self._close = None

    def __del__(self):  # pragma: no cover - finaliser
        try:
            self.close()
        except Exception:
            pass


def available_backends() -> list[str]:
    """Backends importable in this environment, in preference order."""
    out = []
    if mkl.pardiso_available():
        out.append("pardiso")
    try:
        from sksparse import cholmod  # noqa: F401

        out.append("cholmod")
    except Exception:
        pass
    out.append("scipy")
    return out


def factorize(
    a: sp.spmatrix, *, positive_definite: bool = True, backend: str = "auto",
    refinement_steps: int = 0,
) -> Factorization:
    """Factorize a symmetric sparse matrix.

    Parameters
    ----------
    a : sparse matrix, shape (n, n)
        Symmetric (both triangles stored).
    positive_definite : bool
        True for SPD matrices (stiffness with enough constraints, ``K - sigma M`` with sigma < 0);
        False for symmetric indefinite ones.
    backend : {"auto", "pardiso", "cholmod", "scipy"}
    refinement_steps : int, >= 0
        PARDISO only: iterative refinement steps in every solve (each costs one more solve).
        0 for repeated solves (Lanczos, block solves); a single static solve can afford 2.

    Returns
    -------
    Factorization
    """
    if backend == "auto":
        avail = available_backends()
        if not positive_definite and "cholmod" in avail:
            avail.remove("cholmod")
        backend = avail[0]
    if backend not in BACKENDS:
        raise ValueError(f"solver backend must be one of {('auto', *BACKENDS)}, got {backend!r}")
    a = sp.csr_matrix(a, dtype=float)
    log.debug("factorize %d x %d (%d stored entries) with %s, %s", a.shape[0], a.shape[1],
              a.nnz, backend, "SPD" if positive_definite else "symmetric indefinite")
    if backend == "pardiso":
        return _pardiso(a, positive_definite, refinement_steps)
    if backend == "cholmod":
        return _cholmod(a)
    return _scipy(a)


def _pardiso(a: sp.csr_matrix, positive_definite: bool, refinement_steps: int) -> Factorization:
    upper = sp.triu(a, format="csr")
    upper.sort_indices()
    solver = mkl.pardiso_solver(2 if positive_definite else -2)
    for i, value in PARDISO_IPARM.items():
        solver.iparm[i] = value
    solver.iparm[7] = refinement_steps
    solver.factorize(upper)
    solve = mkl.solve_with_factor(solver, upper)

    def close() -> None:
        # Phase -1, all of the handle's memory: each Factorization owns its handle. Phase 0
        # releases only L and U and keeps the analysis data, a leak of every factorization
        # (measured, docs/fem.md "Solvers": a process that solved the coarse rod model
        # eight times held 1.38 GiB instead of 0.31 GiB).
        solver.free_memory(everything=True)

    return Factorization("pardiso", a.shape[0], solve, close)


def _cholmod(a: sp.csr_matrix) -> Factorization:
    from sksparse.cholmod import cholesky

    factor = cholesky(a.tocsc())
    return Factorization("cholmod", a.shape[0], factor.solve_A if hasattr(factor, "solve_A")
                         else factor)


def _scipy(a: sp.csr_matrix) -> Factorization:
    lu = spla.splu(a.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                   options={"SymmetricMode": True})
    return Factorization("scipy", a.shape[0], lu.solve)
