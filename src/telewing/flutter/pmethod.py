"""The p-method: eigenvalues of the first-order state matrix at each speed.

For quasi-steady aerodynamics (piston theory) the flutter equation at speed V is the linear
system x' = A(V) x, x = [q; q'], A = [[0, I], [-(K + K_a), -(B + C_a)]]; its 2 n eigenvalues are the
exact roots p, the same that the PK method converges to (which checks the PK iteration). Of the
eigenvalues with Im p >= 0 (one of each conjugate pair, and the real roots) each branch takes the
one that correlates best with its vector at the previous speed (:mod:`telewing.flutter.tracking`);
the branches start from the structural modes.

Reference: D. H. Hodges and G. A. Pierce, Introduction to Structural Dynamics and Aeroelasticity,
2nd ed., Cambridge University Press 2011, chapter 5 (flutter; the p method).
"""

from __future__ import annotations

import numpy as np

from .results import FlutterResult, RootsAt, normalise_vectors, sweep_result
from .system import AeroelasticSystem, state_matrix
from .tracking import assign


def check_speeds(speeds_mps) -> np.ndarray:
    """Validate a speed list: 1-D, finite, >= 0, strictly increasing. Returns a float array."""
    v = np.atleast_1d(np.asarray(speeds_mps, dtype=float))
    if v.ndim != 1 or v.size < 1:
        raise ValueError("speeds_mps must be a non-empty 1-D list of speeds [m/s]")
    if not np.all(np.isfinite(v)) or np.any(v < 0.0):
        raise ValueError(f"speeds_mps must be finite and >= 0; got min {np.nanmin(v)}")
    if np.any(np.diff(v) <= 0.0):
        raise ValueError("speeds_mps must be strictly increasing")
    return v


def structural_start(system: AeroelasticSystem) -> RootsAt:
    """The branches' origin: the structural modes at rest, in vacuum.

    Returns
    -------
    RootsAt
        Roots i omega_j (a zero frequency taken as 1e-6 of the largest, at least 1e-6 rad/s),
        unit vectors, converged, 0 iterations, stiffness K = diag(omega_j^2) [1/s^2].
    """
    omega = system.omega_rads
    scale = max(float(omega.max()), 1.0)
    n = system.n_modes
    return RootsAt(roots=1j * np.where(omega > 0.0, omega, 1e-6 * scale),
                   vectors=np.eye(n, dtype=complex), converged=np.ones(n, dtype=bool),
                   iterations=np.zeros(n, dtype=np.int64), stiffness_hh=np.diag(omega**2))


def upper_roots(values: np.ndarray, vectors: np.ndarray, n: int):
    """Eigenpairs of a real state matrix with Im p >= 0 (real roots snapped to the axis).

    Returns the roots (c,) and their modal (displacement) parts (n, c), c >= n.
    """
    tol = 1e-10 * np.maximum(np.abs(values), 1e-300)
    keep = values.imag >= -tol
    p = values[keep].copy()
    real = np.abs(p.imag) <= tol[keep]
    p[real] = p[real].real
    return p, vectors[:n, keep]


def p_roots_at(system: AeroelasticSystem, speed_mps: float, previous: RootsAt,
               guess: np.ndarray | None = None, tracking: str = "mac") -> RootsAt:
    """Roots of the branches at one speed, tracked from their roots and vectors at another.

    Parameters
    ----------
    system : AeroelasticSystem
        Its aerodynamics must be quasi-steady.
    speed_mps : float
        Speed [m/s].
    previous : RootsAt
        The branches to continue: their roots (n_modes,) and modal vectors (n_modes, n_modes).
    guess : ndarray of complex, shape (n_modes,), optional
        Ignored: the roots are the state matrix's eigenvalues (the argument of the PK method's
        iteration, kept so that both methods have one signature).
    tracking : {"mac", "mac_pole"}
        Correlation used for mode tracking.

    Returns
    -------
    RootsAt
        Roots, vectors, ``converged`` all True, ``iterations`` all 0, K + K_a at this speed.
    """
    damping, stiffness = system.matrices(speed_mps)
    values, vectors = np.linalg.eig(state_matrix(damping, stiffness))
    n = system.n_modes
    cand_p, cand_v = upper_roots(values, vectors, n)
    cand_v = normalise_vectors(cand_v)
    take = assign(previous.roots, previous.vectors, cand_p, cand_v, tracking)
    return RootsAt(roots=cand_p[take], vectors=cand_v[:, take], converged=np.ones(n, dtype=bool),
                   iterations=np.zeros(n, dtype=np.int64), stiffness_hh=stiffness)


def solve_p_method(system: AeroelasticSystem, speeds_mps, tracking: str = "mac",
                   warn: bool = True) -> FlutterResult:
    """Roots of the flutter equation by the p-method over a list of speeds.

    Parameters
    ----------
    system : AeroelasticSystem
        Its aerodynamics must be quasi-steady.
    speeds_mps : array_like, shape (n_speeds,)
        Increasing speeds [m/s], >= 0.
    tracking : {"mac", "mac_pole"}
        Correlation used for mode tracking.
    warn : bool
        Issue the aerodynamics' validity warnings for the speed range.

    Returns
    -------
    FlutterResult
    """
    if not getattr(system.aero, "quasi_steady", False):
        raise ValueError("the p-method needs quasi-steady aerodynamics; use the PK method")
    speeds = check_speeds(speeds_mps)
    if warn:
        system.check_validity(speeds)
    steps = []
    previous = structural_start(system)
    for speed in speeds:
        previous = p_roots_at(system, speed, previous, tracking=tracking)
        steps.append(previous)
    return sweep_result("p", system, speeds, steps)

