"""The PK method in the Nastran form, solved by Hassig's determinant iteration.

At each speed V and for each branch j the flutter determinant

    D(p) = det[M p^2 + B(V, k) p + K(V, k)],   k = Im(p) b / V,   p = omega (g/2 + i),

(M = I, B and K the total modal damping and stiffness of :class:`AeroelasticSystem`, the Nastran
PK form) is driven to zero by the secant method (regula falsi in the complex plane), starting from
the branch's root at the previous speeds (linear extrapolation) or, at the first speed, from the
structural root i omega_j. The aerodynamic matrices are re-evaluated at the k of every iterate, so
frequency-dependent aerodynamics are handled; for quasi-steady aerodynamics (piston theory) D is a
polynomial in p and the converged roots are exactly the eigenvalues of the p-method. The
determinant is evaluated as sign and log-magnitude (no overflow); two branches that converge to
the same root are separated by re-starting the weaker-correlated one from the best-correlated
free eigenvalue of the state matrix at its k (and polishing it by the same iteration).

The damping is g = 2 Re(p) / Im(p) (twice Nastran's transient decay rate coefficient gamma) and the
frequency Im(p) / (2 pi).

References: H. J. Hassig, An approximate true damping solution of the flutter equation by
determinant iteration, J. Aircraft 8 (1971) 885-889; W. P. Rodden and E. H. Johnson, MSC/NASTRAN
Aeroelastic Analysis User's Guide (Version 68), MSC 1994 (flutter solution techniques: the PK
method).
"""

from __future__ import annotations

import numpy as np

from .pmethod import check_speeds, structural_start, upper_roots
from .results import FlutterResult, RootsAt, normalise_vectors, sweep_result
from .system import AeroelasticSystem, state_matrix
from .tracking import correlation


class _Determinant:
    """Flutter matrices and determinants of all branches at one speed."""

    def __init__(self, system: AeroelasticSystem, speed: float):
        self.system = system
        self.speed = speed
        self.quasi_steady = bool(getattr(system.aero, "quasi_steady", False))
        self.fixed = system.matrices(speed) if self.quasi_steady else None

    def matrices(self, p: complex) -> tuple[np.ndarray, np.ndarray]:
        if self.fixed is not None:
            return self.fixed
        k = self.system.reduced_frequency(p.imag, self.speed)
        return self.system.matrices(self.speed, k)

    def flutter_matrix(self, p: np.ndarray) -> np.ndarray:
        """D(p) for every root of ``p`` (m,), shape (m, n, n)."""
        n = self.system.n_modes
        eye = np.eye(n)
        if self.fixed is not None:
            damping, stiffness = self.fixed
            q = np.asarray(p, dtype=complex)[:, None, None]
            return q * q * eye + q * damping + stiffness
        out = np.empty((p.size, n, n), dtype=complex)
        for i, pi in enumerate(p):
            damping, stiffness = self.matrices(complex(pi))
            out[i] = (pi * pi) * eye + pi * damping + stiffness
        return out

    def logdet(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.linalg.slogdet(self.flutter_matrix(p))


def _secant(det: _Determinant, start: np.ndarray, scale: float, tolerance: float,
            max_iterations: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Secant iteration on D(p) = 0 for every start value at once.

    Returns the roots (m,), converged flags (m,) and iteration counts (m,).
    """
    p0 = start.astype(complex)
    size = np.maximum(np.abs(p0), scale)
    p1 = p0 + 1e-4 * size * (1.0 + 1.0j) / np.sqrt(2.0)
    s0, l0 = det.logdet(p0)
    s1, l1 = det.logdet(p1)
    done = s1 == 0
    iterations = np.zeros(p0.size, dtype=np.int64)
    for _ in range(max_iterations):
        active = ~done
        if not np.any(active):
            break
        iterations[active] += 1
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            ratio = np.where(s1 != 0, s0 / np.where(s1 != 0, s1, 1) * np.exp(l0 - l1), np.inf)
            step = -(p1 - p0) / (1.0 - ratio)
        step = np.where(np.isfinite(step), step, 0.0)
        # Damp wild steps: a secant step larger than a quarter of the root's size is a jump
        # toward another branch more often than progress.
        limit = 0.25 * np.maximum(np.abs(p1), scale)
        big = np.abs(step) > limit
        step[big] *= limit[big] / np.abs(step[big])
        p2 = np.where(active, p1 + step, p1)
        small = np.abs(step) <= tolerance * np.maximum(np.abs(p1), scale)
        done = done | (active & small)
        moving = active & ~small
        if not np.any(moving):
            p1 = p2
            break
        s2, l2 = s1.copy(), l1.copy()
        s2[moving], l2[moving] = det.logdet(p2[moving])
        p0 = np.where(moving, p1, p0)
        s0 = np.where(moving, s1, s0)
        l0 = np.where(moving, l1, l0)
        p1, s1, l1 = p2, s2, l2
        done = done | (moving & (s1 == 0))
    return p1, done, iterations


def _to_upper(p: np.ndarray) -> np.ndarray:
    """Conjugate roots below the real axis (they come in conjugate pairs); snap real roots."""
    p = np.where(p.imag < 0.0, p.conj(), p)
    tol = 1e-10 * np.maximum(np.abs(p), 1e-300)
    return np.where(np.abs(p.imag) <= tol, p.real + 0j, p)


def _null_vectors(det: _Determinant, p: np.ndarray) -> np.ndarray:
    """Right null vectors of D(p), columns (n, m), normalised.

    Two steps of inverse iteration from a fixed generic vector (D(p) is singular to the root's
    accuracy, so one solve already gives the null direction); the SVD where D(p) is exactly
    singular.
    """
    d = det.flutter_matrix(p)
    n = d.shape[-1]
    start = np.exp(1j * np.arange(1, n + 1)) * (1.0 + 0.1 * np.arange(n))
    try:
        x = np.linalg.solve(d, np.broadcast_to(start, (p.size, n))[..., None])
        x = x / np.linalg.norm(x, axis=1, keepdims=True)
        x = np.linalg.solve(d, x)[..., 0]
        if not np.all(np.isfinite(x)):
            raise np.linalg.LinAlgError("non-finite inverse iteration")
    except np.linalg.LinAlgError:
        _, _, vh = np.linalg.svd(d)
        x = vh[:, -1, :].conj()
    return normalise_vectors(x.T)


def _separate(det: _Determinant, roots, vectors, prev_p, prev_v, scale, tolerance,
              max_iterations, tracking, converged, iterations):
    """Re-solve branches that share a root with another, keeping the best-correlated one."""
    n = roots.size
    same_tol = 1e-6
    for _ in range(n):
        clash = None
        for a in range(n):
            for b in range(a + 1, n):
                if abs(roots[a] - roots[b]) <= same_tol * max(abs(roots[a]), scale):
                    clash = (a, b)
                    break
            if clash:
                break
        if clash is None:
            return
        mac = correlation(prev_p[list(clash)], prev_v[:, list(clash)], roots[list(clash)],
                          vectors[:, list(clash)], tracking)
        loser = clash[0] if mac[0, 0] < mac[1, 1] else clash[1]
        damping, stiffness = det.matrices(complex(prev_p[loser]))
        values, vecs = np.linalg.eig(state_matrix(damping, stiffness))
        cand_p, cand_v = upper_roots(values, vecs, n)
        taken = np.array([np.min(np.abs(c - np.delete(roots, loser))) <= same_tol *
                          max(abs(c), scale) for c in cand_p])
        if np.all(taken):
            converged[loser] = False
            return
        score = correlation(prev_p[[loser]], prev_v[:, [loser]], cand_p,
                            normalise_vectors(cand_v), tracking)[0]
        score[taken] = -1.0
        seed = cand_p[[int(np.argmax(score))]]
        p, ok, it = _secant(det, seed, scale, tolerance, max_iterations)
        p = _to_upper(p)
        roots[loser], converged[loser] = p[0], ok[0]
        iterations[loser] += it[0]
        vectors[:, loser] = _null_vectors(det, p)[:, 0]


def pk_roots_at(system: AeroelasticSystem, speed_mps: float, previous: RootsAt,
                guess: np.ndarray | None = None, tolerance: float = 1e-10,
                max_iterations: int = 60, tracking: str = "mac") -> RootsAt:
    """Roots of the branches at one speed by the determinant iteration.

    Parameters
    ----------
    system : AeroelasticSystem
    speed_mps : float
        Speed [m/s].
    previous : RootsAt
        The branches' roots (n_modes,) and vectors (n_modes, n_modes) at the previous speed (to
        separate clashing branches).
    guess : ndarray of complex, shape (n_modes,), optional
        Start values of the iteration (predicted roots) [1/s]; default ``previous.roots``.
    tolerance, max_iterations, tracking : see :func:`solve_pk`

    Returns
    -------
    RootsAt
        Roots, vectors, convergence and iteration counts per branch, and K + K_a at this speed
        (at k = 0 for frequency-dependent aerodynamics).
    """
    prev_p, prev_v = previous.roots, previous.vectors
    start = prev_p if guess is None else guess
    scale = 1e-6 * max(float(system.omega_rads.max()), 1.0)
    det = _Determinant(system, float(speed_mps))
    p, ok, it = _secant(det, np.asarray(start, dtype=complex), scale, tolerance, max_iterations)
    p = _to_upper(p)
    v = _null_vectors(det, p)
    _separate(det, p, v, prev_p, prev_v, scale, tolerance, max_iterations, tracking, ok, it)
    return RootsAt(roots=p, vectors=v, converged=ok, iterations=it,
                   stiffness_hh=det.matrices(0j)[1])


def solve_pk(system: AeroelasticSystem, speeds_mps, tolerance: float = 1e-10,
             max_iterations: int = 60, tracking: str = "mac", warn: bool = True) -> FlutterResult:
    """Roots of the flutter equation by the PK method over a list of speeds.

    Parameters
    ----------
    system : AeroelasticSystem
    speeds_mps : array_like, shape (n_speeds,)
        Increasing speeds [m/s], >= 0.
    tolerance : float
        Relative convergence tolerance on p of the determinant iteration.
    max_iterations : int
        Iteration limit per root and speed; a root that does not converge is kept with
        ``converged`` False.
    tracking : {"mac", "mac_pole"}
        Correlation used to separate branches that land on the same root.
    warn : bool
        Issue the aerodynamics' validity warnings for the speed range.

    Returns
    -------
    FlutterResult
    """
    speeds = check_speeds(speeds_mps)
    if not tolerance > 0.0:
        raise ValueError(f"tolerance must be > 0; got {tolerance}")
    if int(max_iterations) < 1:
        raise ValueError(f"max_iterations must be >= 1; got {max_iterations}")
    if warn:
        system.check_validity(speeds)
    steps: list[RootsAt] = []
    previous = structural_start(system)
    for i, speed in enumerate(speeds):
        guess = None  # the previous roots: i omega_j at the first speed
        if i >= 2:  # linear extrapolation of each branch
            t = (speed - speeds[i - 1]) / (speeds[i - 1] - speeds[i - 2])
            guess = steps[-1].roots + t * (steps[-1].roots - steps[-2].roots)
        previous = pk_roots_at(system, float(speed), previous, guess, tolerance,
                               int(max_iterations), tracking)
        steps.append(previous)
    return sweep_result("pk", system, speeds, steps)
