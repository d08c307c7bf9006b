"""The flutter methods' common interface (telewing.flutter.methods) and the damping of a root."""

import dataclasses
import warnings

import numpy as np
import pytest

from telewing.aero.piston import PistonTheoryValidityWarning
from telewing.config import FlutterConfig
from telewing.flutter import (
    FLUTTER_METHODS,
    FlutterMethod,
    FlutterResult,
    RootsAt,
    flutter_method,
    is_real_root,
    root_damping_g,
    solve_p_method,
    solve_pk,
)
from telewing.flutter.pmethod import structural_start
from telewing.flutter.results import REAL_ROOT_TOLERANCE

SPEEDS = np.linspace(200.0, 1400.0, 13)
#: PK against p-method roots, relative to max |p|. The PK iteration stops when its secant step
#: is below 1e-10 |p| (and converges superlinearly, so what is left is smaller than the last
#: step); the p-method's eigenvalues are exact to round-off (n eps ||A||). Ten times the PK
#: stopping tolerance bounds the difference of two correct answers (measured: 2e-15).
ROOT_TOLERANCE = 1e-9


@pytest.fixture(scope="module")
def small_model(models):
    """Three plate modes, quasi-steady piston theory on both faces, thickness and 2 deg (so K_a
    is not symmetric and C_a is not zero); both methods' sweeps."""
    system = models.plate_system(thickness=0.05, aoa_rad=np.deg2rad(2.0), panels=(6, 6),
                                 n_grid=(8, 8), m_max=3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PistonTheoryValidityWarning)
        sweeps = {name: m.solve(system, SPEEDS) for name, m in FLUTTER_METHODS.items()}
    return system, sweeps


def test_the_registry_names_both_methods_and_the_settings_accept_them():
    assert tuple(FLUTTER_METHODS) == ("pk", "p")
    assert all(isinstance(m, FlutterMethod) and m.name == name
               for name, m in FLUTTER_METHODS.items())
    assert flutter_method("pk").solve is solve_pk and flutter_method("p").solve is solve_p_method
    assert flutter_method("p").quasi_steady_only and not flutter_method("pk").quasi_steady_only
    method = next(f for f in dataclasses.fields(FlutterConfig) if f.name == "method")
    assert tuple(method.metadata["choices"]) == tuple(FLUTTER_METHODS)
    with pytest.raises(ValueError, match=r"one of \('pk', 'p'\); got 'k'"):
        flutter_method("k")
    with pytest.raises(TypeError):  # the registry is read-only
        FLUTTER_METHODS["k"] = FLUTTER_METHODS["pk"]


def test_sweeps_carry_the_method_name_and_unknown_options_are_errors(small_model):
    system, sweeps = small_model
    for name, result in sweeps.items():
        assert isinstance(result, FlutterResult) and result.method == name
        assert result.eigenvalues.shape == (SPEEDS.size, system.n_modes)
    with pytest.raises(TypeError):
        flutter_method("p").solve(system, SPEEDS, tolerance=1e-10, warn=False)


def test_both_methods_return_one_type_and_equal_roots(small_model):
    """From the same previous roots, both one-speed steps give the same branches; with
    quasi-steady aerodynamics D(p) is a polynomial and its roots are the state matrix's
    eigenvalues."""
    system, sweeps = small_model
    p = sweeps["p"]
    for i in range(1, SPEEDS.size):
        previous = p.at_speed(i - 1)
        a = flutter_method("pk").roots_at(system, SPEEDS[i], previous)
        b = flutter_method("p").roots_at(system, SPEEDS[i], previous)
        for at in (a, b):
            assert type(at) is RootsAt
            assert at.roots.shape == at.converged.shape == at.iterations.shape == (3,)
            assert at.vectors.shape == at.stiffness_hh.shape == (3, 3)
        assert a.converged.all() and b.converged.all() and not b.iterations.any()
        assert np.max(np.abs(a.roots - b.roots)) < ROOT_TOLERANCE * np.abs(b.roots).max()
        assert np.array_equal(a.stiffness_hh, b.stiffness_hh)  # K + K_a, the same matrix
    # and the sweeps agree root by root
    scale = np.abs(p.eigenvalues).max()
    assert np.max(np.abs(sweeps["pk"].eigenvalues - p.eigenvalues)) < ROOT_TOLERANCE * scale


def test_one_speed_steps_reproduce_the_sweeps(small_model):
    """A sweep is its one-speed steps: continuing from speed i - 1 (the PK method from its
    linear extrapolation) gives speed i's roots exactly, as the refinement relies on."""
    system, sweeps = small_model
    p, pk = sweeps["p"], sweeps["pk"]
    start = structural_start(system)
    assert np.array_equal(flutter_method("p").roots_at(system, SPEEDS[0], start).roots,
                          p.eigenvalues[0])
    assert np.array_equal(flutter_method("pk").roots_at(system, SPEEDS[0], start).roots,
                          pk.eigenvalues[0])
    for i in range(2, SPEEDS.size):
        at = flutter_method("p").roots_at(system, SPEEDS[i], p.at_speed(i - 1))
        assert np.array_equal(at.roots, p.eigenvalues[i])
        assert np.array_equal(at.vectors, p.eigenvectors[i])
        t = (SPEEDS[i] - SPEEDS[i - 1]) / (SPEEDS[i - 1] - SPEEDS[i - 2])
        guess = pk.eigenvalues[i - 1] + t * (pk.eigenvalues[i - 1] - pk.eigenvalues[i - 2])
        at = flutter_method("pk").roots_at(system, float(SPEEDS[i]), pk.at_speed(i - 1), guess)
        assert np.array_equal(at.roots, pk.eigenvalues[i])
        assert np.array_equal(at.iterations, pk.iterations[i])


def test_damping_of_a_root_and_the_real_root_rule():
    omega, g = 30.0, np.array([-0.2, 0.0, 0.05])
    p = omega * (g / 2 + 1j)
    assert np.allclose(root_damping_g(p), g, rtol=1e-15, atol=0.0)
    assert root_damping_g(p).shape == (3,) and np.ndim(root_damping_g(p[0])) == 0
    # real: Im p == 0 (both methods snap |Im p| <= 1e-10 |p| to the axis), p == 0, and
    # |Im p| <= REAL_ROOT_TOLERANCE |p| (1e-8); just above the tolerance g is 2 Re p / Im p
    size, tol = 5.0, REAL_ROOT_TOLERANCE
    near = np.array([-size + 0j, 0j, size * (-1 + 0.5 * tol * 1j), size * (1 + tol * 1j),
                     size * (-1 + 2 * tol * 1j)])
    assert is_real_root(near).tolist() == [True, True, True, True, False]
    g_near = root_damping_g(near)
    assert np.isnan(g_near[:4]).all()
    assert g_near[4] == 2.0 * near[4].real / near[4].imag
    # a sweep's V-g data use the same rule
    res = FlutterResult("p", np.array([1.0]), np.array([0.1]), near[None, :],
                        np.ones((1, 5, 5), complex), np.ones((1, 5), bool),
                        np.zeros((1, 5), int), np.ones(1), 1.0, 10.0)
    assert np.array_equal(res.damping_g, root_damping_g(near)[None, :], equal_nan=True)
    assert np.array_equal(res.is_real, is_real_root(near)[None, :])
    assert res.frequency_hz[0, :4].tolist() == [0.0] * 4
