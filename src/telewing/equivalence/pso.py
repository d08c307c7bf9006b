"""Global-best particle swarm optimisation, vectorised over the swarm (docs/method.md §5).

The update is the classical one with an inertia weight (Kennedy & Eberhart 1995; Shi & Eberhart
1998), per particle i and dimension d, with r1, r2 drawn uniform in [0, 1) for every particle,
dimension and iteration:

    v <- w v + c1 r1 (p_best - x) + c2 r2 (g_best - x),      x <- x + v.

Settings (defaults): w = 0.7298, c1 = c2 = 1.49618 — the Clerc-Kennedy constriction values
(Clerc & Kennedy 2002, chi = 0.7298 for phi = 4.1, written in inertia form as in Eberhart &
Shi 2000), constant over the run (no adaptation). Population 50, 50 iterations.

- Initialisation: positions uniform in the box; velocities ``(U(lower, upper) - x0) / 2``
  (the "half-diff" rule of Standard PSO 2007, Bratton & Kennedy 2007).
- Iterations: iteration 1 evaluates the initial swarm; each further iteration moves the whole
  swarm once and evaluates it, so ``n_iterations`` iterations cost
  ``n_particles * n_iterations`` evaluations (2500 for 50 x 50).
- Bounds, the setting ``walls`` (Robinson & Rahmat-Samii 2004):

  - ``"absorbing"`` (default): a coordinate that leaves the box is clamped onto the violated
    bound and its velocity component set to zero;
  - ``"reflecting"``: the coordinate is mirrored back into the box at the violated bound
    (``x <- 2 lower - x`` or ``2 upper - x``; clamped if it overshoots by more than the box's
    width) and its velocity component reversed. A swarm whose best lies on a corner of the
    box keeps searching the inside instead of settling on the corner
    (docs/equivalence.md, "Repeatability").
- Personal and global bests are updated after every evaluation (synchronous gbest PSO);
  non-finite objective values count as the worst possible value.
- The objective is called once per iteration with the whole swarm, ``objective(X (n, d)) ->
  (n,)``; the search maximises it. A ``numpy.random.Generator`` seeded from ``seed`` makes a run
  repeatable.
- Checkpoints: after every iteration the whole state of the swarm (:class:`SwarmState`:
  positions, velocities, personal bests, global best, histories and the generator's
  ``bit_generator.state``) can be handed to ``on_state``; ``maximize(..., start=state)``
  continues from it and gives bit for bit the result of the uninterrupted run
  (docs/equivalence.md). Nothing is written here: the caller stores the state.

Why not pymoo's PSO (checked: ``pymoo.algorithms.soo.nonconvex.pso``, pymoo 0.6): even with
``adaptive=False`` and ``pertube_best=False`` it clamps every velocity to 20 % of the box
(``max_velocity_rate``), redraws r1, r2 up to 20 times for particles that leave the box and then
re-initialises them at random, initialises by Latin hypercube sampling, and draws its random
numbers from numpy's global state. That is not the update of docs/method.md §5, and pymoo is not a
dependency of telewing, so this module implements the stated algorithm in a few vectorised lines.

References
----------
J. Kennedy, R. Eberhart, Particle swarm optimization, Proc. ICNN'95, 1995.
Y. Shi, R. Eberhart, A modified particle swarm optimizer, IEEE ICEC, 1998.
M. Clerc, J. Kennedy, The particle swarm — explosion, stability, and convergence in a
multidimensional complex space, IEEE Trans. Evol. Comput. 6(1), 2002.
D. Bratton, J. Kennedy, Defining a standard for particle swarm optimization, IEEE SIS, 2007.
J. Robinson, Y. Rahmat-Samii, Particle swarm optimization in electromagnetics, IEEE Trans.
Antennas Propag. 52(2), 2004.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

log = logging.getLogger(__name__)

#: How the swarm's bounds are enforced (see the module notes), and what each does (files).
WALLS = {
    "absorbing": "a coordinate that leaves the box is clamped onto the bound, its velocity "
                 "component set to zero",
    "reflecting": "a coordinate that leaves the box is mirrored back into it at the bound, its "
                  "velocity component reversed",
}


@dataclass(frozen=True)
class PSOSettings:
    """Settings of the particle swarm.

    Attributes
    ----------
    n_particles : int
        Swarm size (default 50).
    n_iterations : int
        Evaluated iterations including the initial swarm (default 50).
    inertia : float
        w (default 0.7298).
    cognitive : float
        c1 (default 1.49618).
    social : float
        c2 (default 1.49618).
    seed : int
        Seed of the ``numpy.random.Generator`` (default 0).
    walls : {"absorbing", "reflecting"}
        How the bounds are enforced (see the module notes; default ``"absorbing"``).
    """

    n_particles: int = 50
    n_iterations: int = 50
    inertia: float = 0.7298
    cognitive: float = 1.49618
    social: float = 1.49618
    seed: int = 0
    walls: str = "absorbing"

    def __post_init__(self) -> None:
        if self.n_particles < 1 or self.n_iterations < 1:
            raise ValueError("PSO: n_particles and n_iterations must be >= 1")
        if not (0.0 <= self.inertia < 1.0):
            raise ValueError(f"PSO: inertia w must be in [0, 1), got {self.inertia}")
        if self.cognitive < 0.0 or self.social < 0.0:
            raise ValueError("PSO: c1 and c2 must be >= 0")
        if self.walls not in WALLS:
            raise ValueError(f"PSO: walls must be one of {tuple(WALLS)}, got {self.walls!r}")


@dataclass(frozen=True)
class PSOResult:
    """Outcome of a swarm run (positions in the search space of the objective).

    Attributes
    ----------
    best_position : ndarray, shape (n_dims,)
    best_value : float
        Largest objective value found.
    history_best : ndarray, shape (n_iterations,)
        Best value found up to and including each iteration (the convergence curve).
    history_mean : ndarray, shape (n_iterations,)
        Mean finite objective value of the swarm in each iteration.
    positions : ndarray, shape (n_iterations, n_particles, n_dims)
        Every evaluated position.
    values : ndarray, shape (n_iterations, n_particles)
        Every objective value (``-inf`` where it was not finite).
    settings : PSOSettings
    n_evaluations : int
    """

    best_position: np.ndarray
    best_value: float
    history_best: np.ndarray
    history_mean: np.ndarray
    positions: np.ndarray
    values: np.ndarray
    settings: PSOSettings
    n_evaluations: int


@dataclass(frozen=True, eq=False)
class SwarmState:
    """The whole state of a swarm after a completed iteration (a checkpoint).

    ``maximize(..., start=state)`` continues with iteration ``iteration + 1`` and returns
    exactly (bit for bit) the result of the run that was never interrupted: the update reads
    only these arrays and the random generator, whose stream continues from ``rng_state``.

    Attributes
    ----------
    settings : PSOSettings
        The run's settings (a start state must be resumed with equal settings).
    lower, upper : ndarray, shape (n_dims,)
        Box bounds of the run, in the search space of the objective.
    iteration : int
        Completed iterations k, 1 <= k <= ``settings.n_iterations`` (1: the initial swarm
        evaluated).
    x : ndarray, shape (n_particles, n_dims)
        Positions evaluated in iteration k.
    v : ndarray, shape (n_particles, n_dims)
        Velocities that moved the swarm to ``x`` (zero on a clamped coordinate with absorbing
        walls, reversed on a reflected one).
    best_x : ndarray, shape (n_particles, n_dims)
        Personal best position of every particle.
    best_f : ndarray, shape (n_particles,)
        Objective value at ``best_x`` (``-inf`` where never finite).
    global_best : int
        Index of the particle holding the global best (``argmax(best_f)``).
    history_best, history_mean : ndarray, shape (k,)
        Best value up to each iteration and mean finite value of each iteration.
    positions : ndarray, shape (k, n_particles, n_dims)
    values : ndarray, shape (k, n_particles)
        Every evaluated position and value so far.
    rng_state : dict
        ``numpy.random.Generator.bit_generator.state`` after iteration k (PCG64).
    """

    settings: PSOSettings
    lower: np.ndarray
    upper: np.ndarray
    iteration: int
    x: np.ndarray
    v: np.ndarray
    best_x: np.ndarray
    best_f: np.ndarray
    global_best: int
    history_best: np.ndarray
    history_mean: np.ndarray
    positions: np.ndarray
    values: np.ndarray
    rng_state: dict

    @property
    def best_position(self) -> np.ndarray:
        """Global best position so far, shape (n_dims,)."""
        return self.best_x[self.global_best].copy()

    @property
    def best_value(self) -> float:
        """Global best value so far."""
        return float(self.best_f[self.global_best])

    def fits(self, settings: PSOSettings, lower, upper) -> bool:
        """Whether this state belongs to a run with these settings and bounds (and is whole:
        every array of the shape its settings give)."""
        lo = np.asarray(lower, dtype=float).ravel()
        hi = np.asarray(upper, dtype=float).ravel()
        n, d, k = settings.n_particles, lo.size, self.iteration
        shapes = ((self.x, (n, d)), (self.v, (n, d)), (self.best_x, (n, d)),
                  (self.best_f, (n,)), (self.history_best, (k,)), (self.history_mean, (k,)),
                  (self.positions, (k, n, d)), (self.values, (k, n)))
        return (self.settings == settings and np.array_equal(self.lower, lo)
                and np.array_equal(self.upper, hi)
                and 1 <= k <= settings.n_iterations and 0 <= self.global_best < n
                and all(np.shape(a) == s for a, s in shapes)
                and isinstance(self.rng_state, dict)
                and self.rng_state.get("bit_generator") == "PCG64")


def _evaluate(objective, x: np.ndarray) -> np.ndarray:
    f = np.asarray(objective(x), dtype=float)
    if f.shape != (x.shape[0],):
        raise ValueError(f"PSO: objective must return shape ({x.shape[0]},), got {f.shape}")
    return np.where(np.isfinite(f), f, -np.inf)


def maximize(
    objective: Callable[[np.ndarray], np.ndarray],
    lower,
    upper,
    settings: PSOSettings | None = None,
    callback: Callable[[int, float, np.ndarray], None] | None = None,
    *,
    start: SwarmState | None = None,
    on_state: Callable[[SwarmState], None] | None = None,
) -> PSOResult:
    """Maximise ``objective`` over the box ``[lower, upper]`` by global-best PSO.

    Parameters
    ----------
    objective : callable
        ``objective(X) -> values`` with X of shape (n_particles, n_dims), values (n_particles,);
        called once per iteration with the whole swarm.
    lower, upper : array_like, shape (n_dims,)
        Box bounds (``lower < upper``).
    settings : PSOSettings, optional
        Default ``PSOSettings()`` (50 particles, 50 iterations).
    callback : callable, optional
        ``callback(iteration, best_value, best_position)`` after every iteration (1-based), for
        progress reporting; nothing is printed here.
    start : SwarmState, optional
        Continue a run from this checkpoint (its settings and bounds must equal these):
        iterations ``start.iteration + 1`` to ``n_iterations`` are run, and the result is that
        of the uninterrupted run, bit for bit. ``callback`` and ``on_state`` are called for the
        new iterations only.
    on_state : callable, optional
        ``on_state(state)`` with the :class:`SwarmState` after every iteration, before
        ``callback`` (so an exception raised by ``callback``, e.g. a Ctrl-C, leaves the
        iteration's checkpoint with the caller). The state's arrays are copies.

    Returns
    -------
    PSOResult

    Raises
    ------
    ValueError
        If ``start`` does not fit the settings and bounds (:meth:`SwarmState.fits`).
    """
    lo = np.asarray(lower, dtype=float).ravel()
    hi = np.asarray(upper, dtype=float).ravel()
    if lo.shape != hi.shape or not np.all(hi > lo):
        raise ValueError("PSO: bounds must have equal shapes with upper > lower")
    s = PSOSettings() if settings is None else settings
    rng = np.random.default_rng(s.seed)
    n, d = s.n_particles, lo.size
    positions = np.empty((s.n_iterations, n, d))
    values = np.empty((s.n_iterations, n))
    hist_best = np.empty(s.n_iterations)
    hist_mean = np.empty(s.n_iterations)
    if start is None:
        x = rng.uniform(lo, hi, size=(n, d))
        v = 0.5 * (rng.uniform(lo, hi, size=(n, d)) - x)
        p_x, p_f = x.copy(), np.full(n, -np.inf)
        g, first = 0, 0
    else:
        if not start.fits(s, lo, hi):
            raise ValueError("PSO: the start state belongs to a run with other settings, "
                             "bounds or shapes")
        first = start.iteration
        rng.bit_generator.state = start.rng_state
        x, v = start.x.copy(), start.v.copy()
        p_x, p_f = start.best_x.copy(), start.best_f.copy()
        g = int(start.global_best)
        positions[:first], values[:first] = start.positions, start.values
        hist_best[:first], hist_mean[:first] = start.history_best, start.history_mean
    for it in range(first, s.n_iterations):
        if it:
            r1 = rng.random((n, d))
            r2 = rng.random((n, d))
            v = s.inertia * v + s.cognitive * r1 * (p_x - x) + s.social * r2 * (p_x[g] - x)
            x = x + v
            out = (x < lo) | (x > hi)
            if s.walls == "reflecting":
                x = np.where(x < lo, 2.0 * lo - x, np.where(x > hi, 2.0 * hi - x, x))
                v[out] = -v[out]
            else:
                v[out] = 0.0
            x = np.clip(x, lo, hi)
        f = _evaluate(objective, x)
        better = f > p_f
        p_x[better], p_f[better] = x[better], f[better]
        g = int(np.argmax(p_f))
        positions[it], values[it] = x, f
        hist_best[it] = p_f[g]
        finite = np.isfinite(f)
        hist_mean[it] = f[finite].mean() if finite.any() else -np.inf
        if on_state is not None:
            k = it + 1
            on_state(SwarmState(
                settings=s, lower=lo.copy(), upper=hi.copy(), iteration=k, x=x.copy(),
                v=v.copy(), best_x=p_x.copy(), best_f=p_f.copy(), global_best=g,
                history_best=hist_best[:k].copy(), history_mean=hist_mean[:k].copy(),
                positions=positions[:k].copy(), values=values[:k].copy(),
                rng_state=rng.bit_generator.state))
        log.debug("swarm iteration %d/%d: best %.10g at %s, %d of %d finite", it + 1,
                  s.n_iterations, p_f[g], p_x[g], int(finite.sum()), n)
        if callback is not None:
            callback(it + 1, float(p_f[g]), p_x[g].copy())
    return PSOResult(
        best_position=p_x[g].copy(), best_value=float(p_f[g]), history_best=hist_best,
        history_mean=hist_mean, positions=positions, values=values, settings=s,
        n_evaluations=n * s.n_iterations,
    )
