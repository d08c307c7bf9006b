"""Parameter sensitivity of the fitness (the article's sensitivity study, docs/method.md §5).

Two scans with batched evaluations: F over a grid of (h, alpha) at a fixed E, and F over E at
fixed (h, alpha). The evaluations go through the same batch objective as the identification
(for example :meth:`telewing.equivalence.fast.FastRodModel.fitness`), in chunks of
``batch_size`` parameter sets.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


def _evaluate_chunked(fitness_batch: Callable[[np.ndarray], np.ndarray], params: np.ndarray,
                      batch_size: int) -> np.ndarray:
    out = np.empty(params.shape[0])
    for start in range(0, params.shape[0], batch_size):
        chunk = params[start:start + batch_size]
        f = np.asarray(fitness_batch(chunk), dtype=float)
        if f.shape != (chunk.shape[0],):
            raise ValueError(f"fitness_batch must return shape ({chunk.shape[0]},), got {f.shape}")
        out[start:start + chunk.shape[0]] = f
    return out


@dataclass(frozen=True)
class GapCoefficientScan:
    """Fitness over a (h, alpha) grid at fixed E.

    Attributes
    ----------
    youngs_modulus_pa : float
        E [Pa].
    gap_m : ndarray, shape (n_h,)
        h values [m].
    length_coefficient : ndarray, shape (n_alpha,)
        alpha values [-].
    fitness : ndarray, shape (n_h, n_alpha)
        F (NaN where the rod model is singular).
    """

    youngs_modulus_pa: float
    gap_m: np.ndarray
    length_coefficient: np.ndarray
    fitness: np.ndarray


@dataclass(frozen=True)
class ModulusScan:
    """Fitness over E at fixed (h, alpha).

    Attributes
    ----------
    youngs_modulus_pa : ndarray, shape (n_e,)  [Pa]
    gap_m : float  [m]
    length_coefficient : float
    fitness : ndarray, shape (n_e,)
    """

    youngs_modulus_pa: np.ndarray
    gap_m: float
    length_coefficient: float
    fitness: np.ndarray


def scan_gap_and_coefficient(
    fitness_batch: Callable[[np.ndarray], np.ndarray],
    youngs_modulus_pa: float,
    gap_m,
    length_coefficient,
    *,
    batch_size: int = 50,
) -> GapCoefficientScan:
    """F(E, h, alpha) over the grid ``gap_m x length_coefficient`` at fixed E.

    Parameters
    ----------
    fitness_batch : callable
        ``fitness_batch(params (n, 3)) -> (n,)``, columns E [Pa], h [m], alpha [-].
    youngs_modulus_pa : float
        E [Pa].
    gap_m : array_like, shape (n_h,)
        h values [m].
    length_coefficient : array_like, shape (n_alpha,)
        alpha values.
    batch_size : int
        Parameter sets per call of ``fitness_batch``.

    Returns
    -------
    GapCoefficientScan
    """
    h = np.asarray(gap_m, dtype=float).ravel()
    a = np.asarray(length_coefficient, dtype=float).ravel()
    hh, aa = np.meshgrid(h, a, indexing="ij")
    params = np.column_stack([np.full(hh.size, float(youngs_modulus_pa)), hh.ravel(), aa.ravel()])
    f = _evaluate_chunked(fitness_batch, params, batch_size).reshape(hh.shape)
    return GapCoefficientScan(float(youngs_modulus_pa), h, a, f)


def scan_modulus(
    fitness_batch: Callable[[np.ndarray], np.ndarray],
    youngs_modulus_pa,
    gap_m: float,
    length_coefficient: float,
    *,
    batch_size: int = 50,
) -> ModulusScan:
    """F(E, h, alpha) over ``youngs_modulus_pa`` at fixed (h, alpha).

    Parameters
    ----------
    fitness_batch : callable
        As in :func:`scan_gap_and_coefficient`.
    youngs_modulus_pa : array_like, shape (n_e,)
        E values [Pa] (typically ``np.geomspace``).
    gap_m : float
        h [m].
    length_coefficient : float
        alpha.
    batch_size : int

    Returns
    -------
    ModulusScan
    """
    e = np.asarray(youngs_modulus_pa, dtype=float).ravel()
    params = np.column_stack([e, np.full(e.size, gap_m), np.full(e.size, length_coefficient)])
    return ModulusScan(e, float(gap_m), float(length_coefficient),
                       _evaluate_chunked(fitness_batch, params, batch_size))
