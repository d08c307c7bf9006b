"""Deflated preconditioned conjugate gradients on the condensed interface system, batched.

For rod sets with many rods the Woodbury capacitance (:mod:`.woodbury`) is large (its order is
the rod count: about 10^4 on the paper mesh at long reach, a few seconds of Cholesky each),
while the interface matrix ``K_J = S_JJ + U_r^T diag(k_r) U_r`` differs from the regularised
``A = S_JJ + P`` (whose inverse the Woodbury update forms anyway) mainly in the few directions
where ``S_JJ`` is singular or nearly so (the wing side hangs on the rods). There the system is
solved by conjugate gradients preconditioned with ``M = A^-1`` and deflated with an orthonormal
basis Z of ``A^-1 U_p^T`` — the subspace that contains the null space of ``S_JJ`` (if
``S_JJ v = 0`` then ``A v = P v`` and ``v = k_0 A^-1 U_p^T (U_p v)``).

Deflated PCG of Saad, Yeung, Erhel and Guyomarc'h (SIAM J. Sci. Comput. 21, 2000): start from
``x_0 = Z E^-1 Z^T b`` (``E = Z^T K_J Z``) so that the residual is orthogonal to Z, and keep
the search directions K_J-orthogonal to Z, ``p = z - Z E^-1 (K_J Z)^T z`` with ``z = M r``.

Two things measured on the wing decide the details: Z must be orthonormal (with the raw
``A^-1 U_p^T``, of size ~1e-9 m/N, ``E`` had eigenvalues down to 1e-37 and the iteration
diverged), and the recursive residual stagnates near 1e-7 relative (``S_JJ`` has a condition
number of ~1e16: eigenvalues from 1e-6 to 1.6e10 N/m on the coarse wing) and then drifts away.
So the iteration is restarted from the true residual (``solve``: iterative refinement with
deflated PCG as the inner solver), which reaches the 1e-9 level in 2-3 restarts of 2-20
iterations each for soft and moderately stiff rods. Long, stiff rod sets (for example
E = 1000 GPa, h = 1 mm, alpha = 10) converge slowly; the caller then falls back to the direct
Woodbury solve. Every product with the two ``n_j x n_j`` matrices is done for the whole batch
at once (one matrix-matrix product each per iteration).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

ApplyK = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class DeflatedImage:
    """``K Z`` of one system as deflated PCG uses it: ``E = Z^T K Z`` and ``v -> (K Z)^T v``.

    Kept in this form so that a caller with ``K = S + U^T D U`` (the rods) need not hold the
    ``n x d`` array ``K Z`` per system: ``(K Z)^T v = (S Z)^T v + (U Z)^T D (U v)`` needs only
    the shared ``S Z`` and the system's ``U Z`` (rods x d).

    Attributes
    ----------
    e : ndarray, shape (d, d)
        ``Z^T K Z``.
    transpose_times : callable
        ``v (n,) -> (K Z)^T v (d,)``.
    """

    e: np.ndarray
    transpose_times: Callable[[np.ndarray], np.ndarray]

    @classmethod
    def of(cls, z: np.ndarray, kz: np.ndarray) -> DeflatedImage:
        """From the dense ``K Z`` (n, d)."""
        return cls(z.T @ kz, lambda v: kz.T @ v)


@dataclass(frozen=True)
class DeflatedImages:
    """``K_k Z`` of a batch of systems, with the products for many columns at once: the form
    deflated PCG uses (one matrix product per step for the whole batch instead of a product
    per column).

    Attributes
    ----------
    e : sequence of ndarray, shape (d, d)
        ``Z^T K_k Z`` per system.
    transpose_times : callable
        ``(v (n, q), which (q,) system indices) -> (K_which[j] Z)^T v[:, j]`` stacked, (d, q).
    """

    e: Sequence[np.ndarray]
    transpose_times: Callable[[np.ndarray, np.ndarray], np.ndarray]

    @classmethod
    def of(cls, images: Sequence[DeflatedImage]) -> DeflatedImages:
        """From one :class:`DeflatedImage` per system (a product per column)."""
        images = list(images)

        def times(v, which):
            out = np.empty((images[0].e.shape[0] if images else 0, len(which)))
            for q, c in enumerate(which):
                out[:, q] = images[c].transpose_times(v[:, q])
            return out

        return cls([im.e for im in images], times)

    def subset(self, keep: np.ndarray) -> DeflatedImages:
        """The systems ``keep`` (indices), renumbered from 0."""
        keep = np.asarray(keep, dtype=np.int64)
        return DeflatedImages([self.e[k] for k in keep],
                              lambda v, which: self.transpose_times(v, keep[which]))


def _coarse_solve(e_fac: Sequence, y: np.ndarray, which: np.ndarray) -> np.ndarray:
    """``E_which[j]^-1 y[:, j]`` per column (y (d, q))."""
    out = np.empty_like(y)
    for q, c in enumerate(which):
        out[:, q] = sla.cho_solve(e_fac[c], y[:, q], check_finite=False)
    return out


def _cg(apply_k: ApplyK, apply_m, z: np.ndarray, e_fac: Sequence,
        kz: DeflatedImages, b: np.ndarray, cols: np.ndarray, tol: np.ndarray,
        max_iterations: int) -> np.ndarray:
    """Deflated PCG for the columns ``cols`` of the batch, each to its relative residual
    ``tol`` (q,); returns the iterates (n, q)."""
    def deflate(v, which):  # v - Z E^-1 (K Z)^T v, the products batched over the columns
        return v - z @ _coarse_solve(e_fac, kz.transpose_times(v, which), which)

    n, m = b.shape
    x = z @ _coarse_solve(e_fac, z.T @ b, cols)
    b_norm = np.linalg.norm(b, axis=0)
    pos = np.arange(m)                     # positions in the batch still iterating
    r = b - apply_k(x, cols)
    zr = apply_m(r)
    p = deflate(zr, cols)
    rz = np.einsum("ij,ij->j", r, zr)
    for _ in range(max_iterations):
        w = apply_k(p, cols[pos])
        pw = np.einsum("ij,ij->j", p, w)
        ok = (pw > 0.0) & np.isfinite(pw)
        alpha = np.where(ok, rz / np.where(ok, pw, 1.0), 0.0)
        x[:, pos] += alpha * p
        r -= alpha * w
        keep = ok & (np.linalg.norm(r, axis=0) > tol[pos] * b_norm[pos])
        if not keep.any():
            break
        pos, r, p, rz = pos[keep], r[:, keep], p[:, keep], rz[keep]
        zr = apply_m(r)
        rz_new = np.einsum("ij,ij->j", r, zr)
        p = deflate(zr, cols[pos]) + (rz_new / rz) * p
        rz = rz_new
    return x


def soft_subspace(apply_inverse: Callable[[np.ndarray], np.ndarray], n: int, m: int,
                  passes: int = 3, seed: int = 0) -> np.ndarray:
    """Orthonormal basis of the approximate softest ``m``-dimensional subspace of an SPD ``A``,
    from products with ``A^-1`` only: the randomised range finder with power iterations
    (Halko, Martinsson and Tropp, SIAM Review 53, 2011, algorithm 4.4).

    Deflating these directions removes the largest eigenvalues of the preconditioned rod
    system ``A^-1 K_J = I + A^-1 U^T D U``: its large eigenvalues belong to the directions in
    which A is soft (docs/equivalence.md, "Deflation with the softest interface modes"). The
    basis need not be exact: deflated PCG is exact for any Z, a better Z only needs fewer
    iterations.

    Parameters
    ----------
    apply_inverse : callable
        ``apply_inverse(x (n, m)) -> A^-1 x``.
    n, m : int
        Order of A and size of the subspace (``0 <= m <= n``).
    passes : int
        Power iterations after the first product (each one product with ``m`` columns).
    seed : int
        Seed of the Gaussian start (the basis, hence the iteration counts, repeat exactly).

    Returns
    -------
    ndarray, shape (n, m)
    """
    if not 0 <= m <= n:
        raise ValueError(f"soft_subspace: m must be in [0, {n}], got {m}")
    rng = np.random.default_rng(seed)
    q = np.linalg.qr(apply_inverse(rng.standard_normal((n, m))))[0]
    for _ in range(passes):
        q = np.linalg.qr(apply_inverse(q))[0]
    return q


def solve(
    apply_k: ApplyK,
    apply_m: Callable[[np.ndarray], np.ndarray],
    z: np.ndarray,
    kz: Sequence[np.ndarray | DeflatedImage] | DeflatedImages,
    b: np.ndarray,
    *,
    tol: float,
    inner_tol: float = 1.0e-5,
    max_inner: int = 30,
    max_restarts: int = 3,
    min_progress: float = 1.0e-3,
    margin: float = 0.5,
) -> tuple[np.ndarray, np.ndarray]:
    """Solve ``K_k x_k = b_k`` for a batch of SPD systems that share Z and M.

    Parameters
    ----------
    apply_k : callable
        ``apply_k(x (n, q), columns (q,)) -> K x`` for the given columns of the batch.
    apply_m : callable
        ``apply_m(r (n, q)) -> M r`` (the shared preconditioner).
    z : ndarray, shape (n, d)
        Orthonormal deflation basis.
    kz : sequence of ndarray, shape (n, d), or of DeflatedImage, length m; or DeflatedImages
        ``K_k Z`` per system.
    b : ndarray, shape (n, m)
    tol : float
        Relative true residual ``|b - K x| / |b|`` to reach.
    inner_tol, max_inner : float, int
        Relative residual and iteration limit of each inner deflated PCG. A restart's inner
        solve only reduces its residual to ``margin`` times what the column still needs to
        reach ``tol`` (never below ``inner_tol``): a true residual just above ``tol`` after
        the first solve takes a few steps, not a whole second solve (measured on the paper
        wing, docs/equivalence.md, "Accuracy the swarm needs").
    max_restarts : int
        Inner solves from the true residual (iterative refinement steps).
    min_progress : float
        A column whose true residual has not fallen below ``min_progress |b|`` after the first
        inner solve is given up (it would not converge in the allowed steps).
    margin : float
        Safety factor of a restart's inner tolerance, in (0, 1].

    Returns
    -------
    x : ndarray, shape (n, m)
    converged : bool ndarray, shape (m,)
        False where the tolerance was not reached (also where ``E`` is not positive
        definite, i.e. the rods leave the wing side free); x is then the last iterate.
    """
    n, m = b.shape
    if not isinstance(kz, DeflatedImages):
        kz = DeflatedImages.of([k if isinstance(k, DeflatedImage) else DeflatedImage.of(z, k)
                                for k in kz])
    e_fac: list = []
    for k in range(m):
        try:
            e_fac.append(sla.cho_factor(kz.e[k], lower=True, check_finite=False))
        except (np.linalg.LinAlgError, ValueError):
            e_fac.append(None)
    x = np.zeros((n, m))
    converged = np.zeros(m, dtype=bool)
    active = np.array([k for k in range(m) if e_fac[k] is not None], dtype=np.int64)
    b_norm = np.linalg.norm(b, axis=0)
    for step in range(max_restarts + 1):
        if active.size == 0:
            break
        # x = 0 at the start: its residual is b itself (no product with K)
        r = b[:, active] - apply_k(x[:, active], active) if step else b[:, active].copy()
        norm = np.linalg.norm(r, axis=0)
        done = norm <= tol * b_norm[active]
        converged[active[done]] = True
        keep = ~done & np.isfinite(norm)
        if step >= 1:
            keep &= norm <= min_progress * b_norm[active]
        active, r = active[keep], r[:, keep]
        if step == max_restarts or active.size == 0:
            break
        norm = norm[keep]
        need = np.maximum(inner_tol, margin * tol * b_norm[active] / norm)  # of |r| per column
        x[:, active] += _cg(apply_k, apply_m, z, e_fac, kz, r, active, need, max_inner)
    return x, converged
