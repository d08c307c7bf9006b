"""Results of a flutter sweep: the tracked roots per speed and per mode (V-g and V-f data), the
roots of one speed step (:class:`RootsAt`), and the damping of a root (:func:`root_damping_g`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .system import AeroelasticSystem

#: A root is real (non-oscillatory) when |Im p| <= REAL_ROOT_TOLERANCE * |p|: :func:`is_real_root`.
REAL_ROOT_TOLERANCE = 1e-8


def is_real_root(p) -> np.ndarray:
    """Whether roots are real (non-oscillatory): |Im p| <= REAL_ROOT_TOLERANCE |p|.

    The one rule for a real root of the flutter chain: the sweep's V-g data, the flutter
    crossings and their refinement all use it (docs/aero_flutter.md, "Flutter methods"). Both
    methods snap roots with |Im p| <= 1e-10 |p| onto the real axis; a root whose frequency is
    still below 1e-8 of |p| counts as real too (its g, |g| ~ 2e8 or more, would say nothing
    but round-off). p = 0 is real.

    Parameters
    ----------
    p : complex or array_like of complex, any shape
        Roots p = sigma + i omega [1/s].

    Returns
    -------
    ndarray of bool, the shape of ``p``
    """
    p = np.asarray(p, dtype=complex)
    return np.abs(p.imag) <= REAL_ROOT_TOLERANCE * np.maximum(np.abs(p), 1e-300)


def root_damping_g(p) -> np.ndarray:
    """Damping g = 2 Re p / Im p of roots p = omega (g/2 + i); NaN for a real root.

    g is Nastran's damping, twice the transient decay rate coefficient gamma; g > 0 is
    unstable. A real root (:func:`is_real_root`) has no frequency and g is undefined (NaN).

    Parameters
    ----------
    p : complex or array_like of complex, any shape
        Roots [1/s] with Im p >= 0.

    Returns
    -------
    ndarray of float, the shape of ``p`` (0-d for a scalar) [-]
    """
    p = np.asarray(p, dtype=complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = 2.0 * p.real / p.imag
    return np.where(is_real_root(p), np.nan, g)


@dataclass(frozen=True)
class FlutterResult:
    """Tracked roots p = omega (g/2 + i) of the flutter equation over a list of speeds.

    Branch j is the root that continues structural mode j from the first speed on, not the j-th
    by frequency order: the PK method continues each branch from its extrapolated root and
    separates two branches that land on one root by eigenvector correlation; the p-method
    assigns roots by complex MAC (docs/method.md §7).

    Attributes
    ----------
    method : str
        ``"pk"`` or ``"p"``.
    speeds_mps : ndarray, shape (n_speeds,)
        True air speeds [m/s], increasing.
    mach : ndarray, shape (n_speeds,)
        Mach numbers V / a.
    eigenvalues : ndarray of complex, shape (n_speeds, n_modes)
        Roots p [1/s] with Im p >= 0: p = sigma + i omega.
    eigenvectors : ndarray of complex, shape (n_speeds, n_modes, n_modes)
        ``eigenvectors[i, :, j]``: modal-coordinate vector of branch j at speed i (unit norm,
        largest component real and positive).
    converged : ndarray of bool, shape (n_speeds, n_modes)
        Whether the root's iteration converged (always True for the p-method).
    iterations : ndarray of int, shape (n_speeds, n_modes)
        Iterations used (0 for the p-method).
    stiffness_determinant : ndarray, shape (n_speeds,)
        sign(det(K + K_a)) |det(K + K_a) / det(K)|^(1/n): changes sign where a real root crosses
        zero (static divergence).
    density_kgm3, sound_speed_mps : float
        Flight condition.
    altitude_m : float
        Geometric altitude [m] (NaN if not given).
    """

    method: str
    speeds_mps: np.ndarray
    mach: np.ndarray
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray
    stiffness_determinant: np.ndarray
    density_kgm3: float
    sound_speed_mps: float
    altitude_m: float = float("nan")

    @property
    def n_modes(self) -> int:
        return self.eigenvalues.shape[1]

    @property
    def is_real(self) -> np.ndarray:
        """Real (non-oscillatory) roots (:func:`is_real_root`), shape (n_speeds, n_modes)."""
        return is_real_root(self.eigenvalues)

    @property
    def damping_g(self) -> np.ndarray:
        """g = 2 Re p / Im p (:func:`root_damping_g`), shape (n_speeds, n_modes); NaN for real
        roots."""
        return root_damping_g(self.eigenvalues)

    @property
    def frequency_hz(self) -> np.ndarray:
        """Im p / (2 pi) [Hz], shape (n_speeds, n_modes); 0 for real roots."""
        return np.where(self.is_real, 0.0, self.eigenvalues.imag / (2.0 * np.pi))

    def at_speed(self, i: int) -> RootsAt:
        """The roots at speed ``i`` as a :class:`RootsAt`, to continue the sweep from there.

        A sweep keeps det(K + K_a), not the matrix: ``stiffness_hh`` is None.
        """
        return RootsAt(roots=self.eigenvalues[i], vectors=self.eigenvectors[i],
                       converged=self.converged[i], iterations=self.iterations[i],
                       stiffness_hh=None)


@dataclass(frozen=True)
class RootsAt:
    """The branches' roots at one speed: what a flutter method's one-speed step returns.

    The same type for every method (:mod:`telewing.flutter.methods`); it is also the state a
    step continues from (``previous``).

    Attributes
    ----------
    roots : ndarray of complex, shape (n_modes,)
        Root p [1/s] of each branch, Im p >= 0; branch j continues structural mode j.
    vectors : ndarray of complex, shape (n_modes, n_modes)
        ``vectors[:, j]``: modal-coordinate vector of branch j (unit norm, largest component
        real and positive).
    converged : ndarray of bool, shape (n_modes,)
        Whether each root's iteration converged (always True for the p-method).
    iterations : ndarray of int, shape (n_modes,)
        Iterations used per root (0 for the p-method).
    stiffness_hh : ndarray, shape (n_modes, n_modes), or None
        K + K_a at this speed [1/s^2] (at k = 0 for frequency-dependent aerodynamics), for
        :attr:`FlutterResult.stiffness_determinant`; None when taken from a sweep
        (:meth:`FlutterResult.at_speed`).
    """

    roots: np.ndarray
    vectors: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray
    stiffness_hh: np.ndarray | None


def normalise_vectors(vectors: np.ndarray) -> np.ndarray:
    """Columns scaled to unit norm with their largest-magnitude component real positive."""
    v = np.asarray(vectors, dtype=complex)
    norms = np.linalg.norm(v, axis=0)
    norms = np.where(norms > 0.0, norms, 1.0)
    peak = v[np.argmax(np.abs(v), axis=0), np.arange(v.shape[1])]
    phase = np.where(np.abs(peak) > 0.0, peak / np.where(np.abs(peak) > 0, np.abs(peak), 1), 1.0)
    return v / (norms * phase)


def stiffness_determinant(stiffness_hh: np.ndarray, reference_logdet: float) -> float:
    """sign(det K) exp((log|det K| - reference_logdet) / n) (see FlutterResult)."""
    sign, logdet = np.linalg.slogdet(stiffness_hh)
    if sign == 0:
        return 0.0
    return float(sign * np.exp((logdet - reference_logdet) / stiffness_hh.shape[0]))


def reference_logdet(omega_rads: np.ndarray) -> float:
    """log det(K_hh) of the structure, with zero frequencies counted as 1 rad/s."""
    omega = np.where(omega_rads > 0.0, omega_rads, 1.0)
    return float(np.sum(np.log(omega**2)))


def sweep_result(method: str, system: AeroelasticSystem, speeds_mps: np.ndarray,
                 steps: list[RootsAt]) -> FlutterResult:
    """The :class:`FlutterResult` of a sweep from its one-speed steps.

    Parameters
    ----------
    method : str
        Name of the flutter method (``"pk"`` or ``"p"``).
    system : AeroelasticSystem
    speeds_mps : ndarray, shape (n_speeds,)
        The checked speeds [m/s].
    steps : list of RootsAt, length n_speeds
        The roots at each speed.

    Returns
    -------
    FlutterResult
    """
    ref = reference_logdet(system.omega_rads)
    return FlutterResult(
        method=method,
        speeds_mps=speeds_mps,
        mach=system.mach(speeds_mps),
        eigenvalues=np.array([s.roots for s in steps], dtype=complex),
        eigenvectors=np.array([s.vectors for s in steps], dtype=complex),
        converged=np.array([s.converged for s in steps], dtype=bool),
        iterations=np.array([s.iterations for s in steps], dtype=np.int64),
        stiffness_determinant=np.array([stiffness_determinant(s.stiffness_hh, ref)
                                        for s in steps], dtype=float),
        density_kgm3=system.density_kgm3,
        sound_speed_mps=system.sound_speed_mps,
        altitude_m=system.altitude_m,
    )
