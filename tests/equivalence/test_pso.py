"""Global-best particle swarm on standard 3-D test functions (issue 5 verification)."""

import numpy as np
import pytest

from telewing.equivalence.pso import PSOSettings, maximize


def sphere(x):
    return np.sum(x**2, axis=1)


def rosenbrock(x):
    return np.sum(100.0 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1.0 - x[:, :-1]) ** 2, axis=1)


def rastrigin(x):
    return 10.0 * x.shape[1] + np.sum(x**2 - 10.0 * np.cos(2.0 * np.pi * x), axis=1)


def _minimize(fn, half_width, settings):
    lo, hi = -half_width * np.ones(3), half_width * np.ones(3)
    run = maximize(lambda x: -fn(x), lo, hi, settings)
    return run, -run.best_value


def test_sphere_with_the_default_50_by_50_swarm():
    run, best = _minimize(sphere, 5.12, PSOSettings(seed=3))
    assert best < 1e-4
    np.testing.assert_allclose(run.best_position, 0.0, atol=1e-2)
    assert run.n_evaluations == 2500 and run.history_best.shape == (50,)
    assert np.all(np.diff(run.history_best) >= 0.0)  # the best never gets worse


def test_rosenbrock_valley_minimum():
    run, best = _minimize(rosenbrock, 2.048, PSOSettings(n_iterations=300, seed=0))
    assert best < 1e-2
    np.testing.assert_allclose(run.best_position, 1.0, atol=0.2)


def test_rastrigin_global_minimum_for_most_seeds():
    # gbest PSO can stall in one of Rastrigin's local minima (value ~1); measured: 8 of 10 seeds
    # reach the global one with 50 particles x 200 iterations
    hits = 0
    for seed in range(10):
        run, best = _minimize(rastrigin, 5.12, PSOSettings(n_iterations=200, seed=seed))
        hits += best < 1e-2 and np.all(np.abs(run.best_position) < 1e-2)
    assert hits >= 7


def test_same_seed_same_run_other_seed_other_run():
    s = PSOSettings(n_particles=20, n_iterations=15, seed=42)
    a, _ = _minimize(rastrigin, 5.12, s)
    b, _ = _minimize(rastrigin, 5.12, s)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.history_best, b.history_best)
    c, _ = _minimize(rastrigin, 5.12, PSOSettings(n_particles=20, n_iterations=15, seed=43))
    assert not np.array_equal(a.positions, c.positions)


def test_bounds_hold_and_an_optimum_outside_the_box_is_found_on_its_bound():
    target = np.array([3.0, -0.5, 0.25])  # x0 = 3 lies outside [-1, 2]
    lo, hi = np.array([-1.0, -1.0, -1.0]), np.array([2.0, 1.0, 1.0])
    calls = []

    def objective(x):
        calls.append(x.shape)
        return -np.sum((x - target) ** 2, axis=1)

    seen = []
    run = maximize(objective, lo, hi, PSOSettings(n_particles=30, n_iterations=60, seed=1),
                   callback=lambda it, best, x: seen.append((it, best)))
    assert np.all(run.positions >= lo) and np.all(run.positions <= hi)
    assert run.best_position[0] == 2.0  # clamped exactly onto the bound
    np.testing.assert_allclose(run.best_position[1:], target[1:], atol=1e-4)
    assert calls == [(30, 3)] * 60  # the whole swarm per call, once per iteration
    assert [s[0] for s in seen] == list(range(1, 61))
    np.testing.assert_array_equal([s[1] for s in seen], run.history_best)


def test_non_finite_values_count_as_worst_and_bad_settings_are_rejected():
    def objective(x):
        f = -np.sum(x**2, axis=1)
        return np.where(x[:, 0] < 0.0, np.nan, f)  # the left half is "singular"

    run = maximize(objective, [-1, -1], [1, 1], PSOSettings(n_particles=20, n_iterations=30))
    assert run.best_position[0] >= 0.0 and np.isfinite(run.best_value)
    with pytest.raises(ValueError):
        PSOSettings(inertia=1.2)
    with pytest.raises(ValueError, match="shape"):
        maximize(lambda x: np.zeros(3), [0, 0], [1, 1], PSOSettings(n_particles=5))


def test_reflecting_walls_mirror_back_into_the_box_and_reverse_the_velocity():
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    target = np.array([1.0, 1.0])  # the optimum is the box's corner

    def objective(x):
        return -np.sum((x - target) ** 2, axis=1)

    states = []
    s = PSOSettings(n_particles=20, n_iterations=40, seed=5, walls="reflecting")
    run = maximize(objective, lo, hi, s, on_state=states.append)
    assert np.all(run.positions >= lo) and np.all(run.positions <= hi)
    # the corner is approached from inside, not sat on: no particle is ever exactly on it
    on_corner = np.all(run.positions == hi, axis=2)
    assert not on_corner.any()
    np.testing.assert_allclose(run.best_position, target, atol=5e-2)
    # one move by hand: where x + v left the box, x is mirrored and v reversed
    a, b = states[9], states[10]
    rng = np.random.default_rng()
    rng.bit_generator.state = a.rng_state
    r1, r2 = rng.random((20, 2)), rng.random((20, 2))
    v = s.inertia * a.v + s.cognitive * r1 * (a.best_x - a.x) + s.social * r2 * (
        a.best_x[a.global_best] - a.x)
    x = a.x + v
    out = (x < lo) | (x > hi)
    assert out.any()
    np.testing.assert_allclose(b.v[out], -v[out], rtol=1e-12, atol=0)
    mirrored = np.where(x > hi, 2 * hi - x, np.where(x < lo, 2 * lo - x, x))
    np.testing.assert_allclose(b.x, np.clip(mirrored, lo, hi), rtol=1e-12, atol=1e-15)
    resumed = maximize(objective, lo, hi, s, start=states[9])
    np.testing.assert_array_equal(resumed.positions, run.positions)
    # absorbing walls on the same problem settle on the corner exactly
    flat = maximize(objective, lo, hi, PSOSettings(n_particles=20, n_iterations=40, seed=5))
    assert np.all(flat.positions == hi, axis=2).any()
    with pytest.raises(ValueError, match="walls"):
        PSOSettings(walls="periodic")
