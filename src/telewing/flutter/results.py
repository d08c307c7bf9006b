"""Results of a flutter sweep: the tracked roots per speed and per mode (V-g and V-f data)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: A root is real (non-oscillatory) when |Im p| <= REAL_ROOT_TOLERANCE * |p|.
REAL_ROOT_TOLERANCE = 1e-8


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
        """Real (non-oscillatory) roots, shape (n_speeds, n_modes)."""
        p = self.eigenvalues
        return np.abs(p.imag) <= REAL_ROOT_TOLERANCE * np.maximum(np.abs(p), 1e-300)

    @property
    def damping_g(self) -> np.ndarray:
        """g = 2 Re p / Im p (Nastran's damping, twice the transient decay rate coefficient),
        shape (n_speeds, n_modes); NaN for real roots."""
        p = self.eigenvalues
        with np.errstate(divide="ignore", invalid="ignore"):
            g = 2.0 * p.real / p.imag
        return np.where(self.is_real, np.nan, g)

    @property
    def frequency_hz(self) -> np.ndarray:
        """Im p / (2 pi) [Hz], shape (n_speeds, n_modes); 0 for real roots."""
        return np.where(self.is_real, 0.0, self.eigenvalues.imag / (2.0 * np.pi))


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
