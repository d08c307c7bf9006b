"""Identification of the rod parameters (E, h, alpha) by particle swarm (docs/method.md §5).

The swarm searches the box

    log10(E / Pa) in [log10 1e7, log10 1e12]  (E from 10 MPa to 1000 GPa, on a log scale),
    h in [0.05, 1] mm,   alpha in [1, 10],

and maximises the fitness F(E, h, alpha) of :mod:`telewing.equivalence.fitness`. E spans five
decades, so it is searched as ``log10 E`` (uniform sampling and moves per decade); h and alpha
are searched linearly. The objective is called with the whole swarm at once (one batch per
iteration), for example :meth:`telewing.equivalence.fast.FastRodModel.fitness`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from .pso import PSOResult, PSOSettings, SwarmState, maximize
from .rods import RodParameters


@dataclass(frozen=True)
class ParameterBounds:
    """Search bounds of the rod parameters (SI units; docs/method.md §5 defaults).

    Attributes
    ----------
    youngs_modulus_pa : (float, float)
        E range [Pa] (default 10 MPa to 1000 GPa), searched as log10 E.
    gap_m : (float, float)
        h range [m] (default 0.05 to 1 mm).
    length_coefficient : (float, float)
        alpha range [-] (default 1 to 10).
    """

    youngs_modulus_pa: tuple[float, float] = (1.0e7, 1.0e12)
    gap_m: tuple[float, float] = (5.0e-5, 1.0e-3)
    length_coefficient: tuple[float, float] = (1.0, 10.0)

    def __post_init__(self) -> None:
        for name, (a, b) in self.__dict__.items():
            if not (0.0 < a < b and np.isfinite(b)):
                raise ValueError(f"bounds {name}: need 0 < lower < upper, got ({a}, {b})")
        if self.length_coefficient[0] < 1.0:
            raise ValueError("bounds length_coefficient: alpha must be >= 1")

    def search_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the search space (log10 E, h, alpha), each shape (3,)."""
        e, h, a = self.youngs_modulus_pa, self.gap_m, self.length_coefficient
        return (np.array([np.log10(e[0]), h[0], a[0]]),
                np.array([np.log10(e[1]), h[1], a[1]]))


#: A parameter lies on a bound when it is within this share of its range of the bound (of the
#: log10 range for E, the space the swarm searches).
BOUND_TOLERANCE = 1e-3


def bound_notes(parameters, bounds: ParameterBounds,
                tolerance: float = BOUND_TOLERANCE) -> tuple[str, ...]:
    """Warnings for identified parameters that lie on a bound of the search box.

    A swarm that ends on a bound found the best point of the box, not necessarily an optimum:
    the fitness may still rise beyond it (docs/equivalence.md).

    Parameters
    ----------
    parameters : RodParameters
        ``youngs_modulus_pa`` [Pa], ``gap_m`` [m], ``length_coefficient`` [-].
    bounds : ParameterBounds
    tolerance : float
        Share of each range (log10 range for E) within which a value counts as on the bound.

    Returns
    -------
    tuple of str
        One message per parameter on a bound, in engineering units (MPa, mm); empty if none.
    """
    rows = (("E", np.log10(parameters.youngs_modulus_pa), np.log10(bounds.youngs_modulus_pa),
             parameters.youngs_modulus_pa, bounds.youngs_modulus_pa, 1e-6, "MPa"),
            ("h", parameters.gap_m, bounds.gap_m, parameters.gap_m, bounds.gap_m, 1e3, "mm"),
            ("alpha", parameters.length_coefficient, bounds.length_coefficient,
             parameters.length_coefficient, bounds.length_coefficient, 1.0, ""))
    out = []
    for name, x, (lo, hi), value, (vlo, vhi), scale, unit in rows:
        span = hi - lo
        for side, edge, vedge in (("lower", lo, vlo), ("upper", hi, vhi)):
            if abs(x - edge) <= tolerance * span:
                u = f" {unit}" if unit else ""
                out.append(f"identification: {name} = {value * scale:.6g}{u} lies on the "
                           f"{side} bound of the search box ({vedge * scale:.6g}{u}); the "
                           f"fitness may rise beyond it, so the rods are the box's best, "
                           f"not an optimum")
    return tuple(out)


#: The swarm has not settled when the shortfall ``1 - F`` of its best fell by more than
#: STALL_TOLERANCE (a share of it) over the last STALL_WINDOW share of its iterations
#: (docs/equivalence.md, "Particle swarm"). Measured on the wing (50 x 50): the study's coarse
#: seed 0 last moved by 6e-8 at iteration 35 (0 % over iterations 40-50); medium seeds 1 and
#: 2 fell by 64 % and 8 % there, and other seeds then found other rod sets.
STALL_WINDOW = 0.2
STALL_TOLERANCE = 0.01


def stall_notes(history_best, window: float = STALL_WINDOW,
                tolerance: float = STALL_TOLERANCE) -> tuple[str, ...]:
    """A warning when the swarm's best fitness was still rising at the end of its iterations.

    A fixed number of iterations is the swarm's only stopping rule (docs/method.md §5); a
    best value that still rose over the last iterations means the budget ended the search,
    not the swarm's convergence.

    Parameters
    ----------
    history_best : array_like, shape (n_iterations,)
        Best fitness F per iteration (the convergence curve; F <= 1, 1 is best).
    window : float
        Share of the iterations looked at, counted back from the last (at least one).
    tolerance : float
        Fall of ``1 - F`` over that window, as a share of its value at the window's start,
        above which the swarm counts as not settled.

    Returns
    -------
    tuple of str
        One message, or empty (settled, a single iteration, or values that are not finite).
    """
    h = np.asarray(history_best, dtype=float)
    k = max(1, int(round(window * h.size)))
    if h.size <= k:
        return ()
    before, after = 1.0 - h[-1 - k], 1.0 - h[-1]
    if not (np.isfinite(before) and np.isfinite(after)) or before <= 0.0 \
            or before - after <= tolerance * before:
        return ()
    return (f"identification: the best fitness still rose in the last {k} of {h.size} "
            f"iterations (1 - F from {before:.4g} to {after:.4g}, "
            f"{100.0 * (before - after) / before:.0f} % lower): the swarm has not settled, "
            f"and more iterations ([identification] n_iterations) or another seed may find "
            f"other rods (docs/equivalence.md, 'Repeatability')",)


def identification_notes(result: IdentificationResult) -> tuple[str, ...]:
    """The warnings on a swarm's result: parameters on a bound of the box
    (:func:`bound_notes`) and a swarm that had not settled (:func:`stall_notes`)."""
    return bound_notes(result.parameters, result.bounds) + stall_notes(result.swarm.history_best)


def to_parameters(x: np.ndarray) -> np.ndarray:
    """Search points (n, 3) = (log10 E, h, alpha) -> parameters (n, 3) = (E [Pa], h, alpha)."""
    x = np.atleast_2d(np.asarray(x, dtype=float))
    return np.column_stack([10.0 ** x[:, 0], x[:, 1], x[:, 2]])


@dataclass(frozen=True)
class IdentificationResult:
    """Identified rod parameters and the swarm run behind them.

    Attributes
    ----------
    parameters : RodParameters
    fitness : float
        F at ``parameters``.
    swarm : PSOResult
        The run in the search space (log10 E, h, alpha); ``swarm.history_best`` is the
        convergence curve of F.
    bounds : ParameterBounds
    timings_s : mapping of str to float
        Wall times [s] (and counts) of the stages, filled by the caller (e.g.
        :func:`telewing.equivalence.wing.identify_wing`); empty by default.
    """

    parameters: RodParameters
    fitness: float
    swarm: PSOResult
    bounds: ParameterBounds
    timings_s: Mapping[str, float] = field(default_factory=dict)

    @property
    def history(self) -> np.ndarray:
        """Best fitness per iteration (the convergence curve), shape (n_iterations,)."""
        return self.swarm.history_best


def identify(
    fitness_batch: Callable[[np.ndarray], np.ndarray],
    bounds: ParameterBounds | None = None,
    settings: PSOSettings | None = None,
    callback: Callable[[int, float, RodParameters], None] | None = None,
    *,
    start: SwarmState | None = None,
    on_state: Callable[[SwarmState], None] | None = None,
) -> IdentificationResult:
    """Identify (E, h, alpha) by maximising the fitness with the particle swarm.

    Parameters
    ----------
    fitness_batch : callable
        ``fitness_batch(params (n, 3)) -> (n,)`` with columns E [Pa], h [m], alpha [-]; NaN
        (a singular rod model) counts as the worst value.
    bounds : ParameterBounds, optional
        Default: docs/method.md §5 bounds.
    settings : PSOSettings, optional
        Swarm settings (population, iterations, w, c1, c2, seed); default 50 x 50.
    callback : callable, optional
        ``callback(iteration, best_fitness, best_parameters)`` after every iteration.
    start : SwarmState, optional
        Checkpoint of an interrupted run with the same bounds and settings (search space
        (log10 E, h, alpha)) to continue from; the result equals the uninterrupted run's
        (:func:`telewing.equivalence.pso.maximize`, docs/equivalence.md).
    on_state : callable, optional
        ``on_state(state)`` with the swarm's :class:`~telewing.equivalence.pso.SwarmState`
        after every iteration, before ``callback`` (for the caller to store as a checkpoint).

    Returns
    -------
    IdentificationResult
    """
    bounds = ParameterBounds() if bounds is None else bounds
    settings = PSOSettings() if settings is None else settings
    lo, hi = bounds.search_box()
    cb = None
    if callback is not None:
        def cb(it, best, x):
            callback(it, best, RodParameters.from_array(to_parameters(x)[0]))
    run = maximize(lambda x: fitness_batch(to_parameters(x)), lo, hi, settings, cb,
                   start=start, on_state=on_state)
    best = RodParameters.from_array(to_parameters(run.best_position)[0])
    return IdentificationResult(parameters=best, fitness=run.best_value, swarm=run,
                                bounds=bounds)
