"""Lowest natural modes of ``K x = omega^2 M x`` (shift-invert Lanczos on one factorization)."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .constraints import Reduction
from .linsolve import factorize

log = logging.getLogger(__name__)

#: Below this many free DOFs the dense generalized eigensolver is used (exact, fast when small).
DENSE_LIMIT = 600


@dataclass(frozen=True)
class ModalSolution:
    """Natural modes, ascending.

    Attributes
    ----------
    frequencies_hz : ndarray, shape (n_modes,)
        Natural frequencies [Hz]; ``sign(lambda) sqrt(|lambda|) / 2 pi`` so that numerically
        negative rigid-body eigenvalues show as small negative numbers.
    eigenvalues : ndarray, shape (n_modes,)
        ``omega^2`` [rad^2/s^2].
    phi : ndarray, shape (n_dofs, n_modes)
        Mode shapes on all DOFs, mass-normalised: ``phi^T M phi = I``.
    n_rigid_body_modes : int
        Modes with ``|f| < rigid_body_hz``.
    converged : bool
        False if the eigensolver stopped before all requested modes converged; then only the
        converged ones are returned.
    backend : str
        Sparse direct solver used for the shift-invert factorization (or ``"dense"``).
    """

    frequencies_hz: np.ndarray
    eigenvalues: np.ndarray
    phi: np.ndarray
    n_rigid_body_modes: int
    converged: bool
    backend: str

    @property
    def n_modes(self) -> int:
        return int(self.frequencies_hz.shape[0])


def solve_modes(
    k: sp.spmatrix,
    m: sp.spmatrix,
    reduction: Reduction,
    n_modes: int,
    *,
    shift_hz: float = 0.1,
    rigid_body_hz: float = 1e-2,
    backend: str = "auto",
    tol: float = 1e-10,
) -> ModalSolution:
    """Lowest ``n_modes`` natural modes of the constrained structure.

    Shift-invert Lanczos (ARPACK ``eigsh`` mode 3) about ``sigma = -(2 pi shift_hz)^2``: the
    negative shift keeps ``K - sigma M`` positive definite even with rigid-body modes, so one
    Cholesky-type factorization serves the whole iteration. Homogeneous constraints only
    (prescribed values are ignored: modes are about the constrained state).

    Parameters
    ----------
    k, m : sparse matrices, shape (n_dofs, n_dofs)
        Stiffness [N/m] and mass [kg].
    reduction : Reduction
    n_modes : int, >= 1
    shift_hz : float, > 0
        Magnitude of the (negative) spectral shift [Hz].
    rigid_body_hz : float
        Modes below this frequency are counted as rigid-body modes [Hz].
    backend : str
        See :func:`telewing.fem.linsolve.factorize`.
    tol : float
        ARPACK relative accuracy of the eigenvalues.
    """
    if n_modes < 1:
        raise ValueError(f"n_modes must be >= 1, got {n_modes}")
    if shift_hz <= 0:
        raise ValueError(f"shift_hz must be > 0, got {shift_hz}")
    k_r = reduction.reduce_matrix(k)
    m_r = reduction.reduce_matrix(m)
    n_free = k_r.shape[0]
    if n_modes > n_free:
        raise ValueError(f"n_modes must be <= the number of free DOFs ({n_free}), got {n_modes}")
    converged = True
    sigma = -((2.0 * np.pi * shift_hz) ** 2)
    if n_free <= DENSE_LIMIT or n_modes >= n_free - 1:
        # Shifted and inverted as in the sparse path: M x = mu (K - sigma M) x with
        # lambda = sigma + 1 / mu. The positive definite matrix is K - sigma M, not M, which
        # keeps the dense solve accurate when M is badly conditioned (thin-shell rotary inertia).
        a = (k_r - sigma * m_r).toarray()
        mu, vec = sla.eigh(
            m_r.toarray(), a, subset_by_index=(n_free - n_modes, n_free - 1), driver="gvx"
        )
        lam = sigma + 1.0 / mu
        used = "dense"
    else:
        fac = factorize(k_r - sigma * m_r, positive_definite=True, backend=backend)
        used = fac.backend
        op = spla.LinearOperator((n_free, n_free), matvec=fac.solve, dtype=float)
        try:
            lam, vec = spla.eigsh(
                k_r, k=n_modes, M=m_r, sigma=sigma, which="LM", OPinv=op, tol=tol,
                ncv=min(n_free, max(2 * n_modes + 1, 20)),
            )
        except spla.ArpackNoConvergence as exc:
            lam, vec = exc.eigenvalues, exc.eigenvectors
            converged = False
        finally:
            fac.close()
    log.debug("%d modes of %d free DOFs by %s%s", n_modes, n_free, used,
              "" if converged else " (Lanczos did not converge; the converged ones returned)")
    order = np.argsort(lam)
    lam, vec = lam[order], vec[:, order]
    gen_mass = np.einsum("ij,ij->j", vec, m_r @ vec)
    vec = vec / np.sqrt(gen_mass)
    freq = np.sign(lam) * np.sqrt(np.abs(lam)) / (2.0 * np.pi)
    return ModalSolution(
        frequencies_hz=freq,
        eigenvalues=lam,
        phi=reduction.expand(vec, homogeneous=True),
        n_rigid_body_modes=int(np.sum(np.abs(freq) < rigid_body_hz)),
        converged=converged,
        backend=used,
    )
