"""Third-order piston theory: the linearised factor F against the full law (docs/method.md §7)."""

import warnings

import numpy as np
import pytest

from telewing.aero.piston import (
    PistonTheory,
    PistonTheoryValidityWarning,
    check_validity,
    face_pressure,
    law_coefficients,
    net_pressure,
    pressure_factor,
)

GAMMA = 1.4
THICK = np.array([0.08, 0.03, 0.0, -0.02, -0.06])
CAMBER = np.array([0.02, 0.01, 0.0, -0.01, -0.015])
AOA = np.deg2rad(4.0)


def spec_factor(mach, g, a):
    """docs/method.md §7, both faces: F = 1 + (gamma+1)/2 M g' + (gamma+1)/4 M^2 (g'^2 + a0^2)."""
    return 1 + (GAMMA + 1) / 2 * mach * g + (GAMMA + 1) / 4 * mach**2 * (g**2 + a**2)


@pytest.mark.parametrize("mach", [4.0, 6.5, 12.0])
def test_factor_is_the_spec_formula(mach):
    f = pressure_factor(mach, THICK, 0.0 * THICK, AOA)
    assert np.allclose(f, spec_factor(mach, THICK, AOA), rtol=1e-14)
    # camber enters as an incidence a0 = aoa - c'
    f_c = pressure_factor(mach, THICK, CAMBER, AOA)
    assert np.allclose(f_c, spec_factor(mach, THICK, AOA - CAMBER), rtol=1e-14)


@pytest.mark.parametrize("theory", [PistonTheory(), PistonTheory(faces="upper"),
                                    PistonTheory(faces="lower"),
                                    PistonTheory(coefficients="van_dyke")])
@pytest.mark.parametrize("mach", [4.0, 8.0])
def test_factor_against_finite_difference_of_full_law(theory, mach):
    """dp/d(normalwash) of the full third-order law on each face = -(4 q / M) F."""
    q = 3.0e4
    h = 1e-6
    dp = (net_pressure(mach, q, THICK, CAMBER, AOA, h, theory)
          - net_pressure(mach, q, THICK, CAMBER, AOA, -h, theory)) / (2 * h)
    f = pressure_factor(mach, THICK, CAMBER, AOA, theory)
    assert np.allclose(dp, -(4 * q / mach) * f, rtol=1e-8)


def test_full_law_is_the_cubic_piston_expansion():
    """p - p_inf = rho a^2 (s + (gamma+1)/4 s^2 + (gamma+1)/12 s^3), s = M delta (Lighthill)."""
    mach, rho, a = 6.0, 0.09, 295.0
    q = 0.5 * rho * (mach * a) ** 2
    delta = np.linspace(-0.1, 0.1, 7)
    s = mach * delta
    expected = rho * a**2 * (s + (GAMMA + 1) / 4 * s**2 + (GAMMA + 1) / 12 * s**3)
    assert np.allclose(face_pressure(mach, q, delta), expected, rtol=1e-12)


def test_one_face_of_a_flat_plate_is_first_order_piston_theory():
    f = pressure_factor(5.0, np.zeros(3), np.zeros(3), 0.0, PistonTheory(faces="upper"))
    assert np.allclose(f, 0.5)  # dp = -(2 q / M)(w_x + w_t / U)


def test_positive_angle_of_attack_changes_F_as_the_formula_says():
    mach = 7.0
    f0 = pressure_factor(mach, THICK, 0.0 * THICK, 0.0)
    f1 = pressure_factor(mach, THICK, 0.0 * THICK, AOA)
    assert np.allclose(f1 - f0, (GAMMA + 1) / 4 * mach**2 * AOA**2, rtol=1e-12)
    assert np.all(f1 > f0)
    # on one face incidence is linear too: the upper face sees expansion, the lower compression
    up = pressure_factor(mach, 0 * THICK, 0 * THICK, AOA, PistonTheory(faces="upper"))
    low = pressure_factor(mach, 0 * THICK, 0 * THICK, AOA, PistonTheory(faces="lower"))
    assert np.all(up < 0.5) and np.all(low > 0.5)


def test_van_dyke_tends_to_piston_theory_at_high_mach():
    pist = np.array(law_coefficients(40.0))
    vd = np.array(law_coefficients(40.0, PistonTheory(coefficients="van_dyke")))
    assert np.allclose(vd, pist, rtol=2e-3)
    assert law_coefficients(2.0, PistonTheory(coefficients="van_dyke"))[0] == pytest.approx(
        1 / np.sqrt(3.0))
    with pytest.raises(ValueError, match="mach"):
        law_coefficients(0.9, PistonTheory(coefficients="van_dyke"))


def test_validity_warnings_name_the_panels_and_values():
    g = np.array([0.0, 0.01, 0.3, 0.0])
    with pytest.warns(PistonTheoryValidityWarning, match=r"Mach 2 < 4"):
        check_validity(2.0, np.zeros(4), np.zeros(4), 0.0)
    with pytest.warns(PistonTheoryValidityWarning, match=r"1 panel\(s\): 2 \(1\.8\)"):
        check_validity(6.0, g, np.zeros(4), 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_validity(6.0, np.zeros(4), np.zeros(4), 0.0) == []


@pytest.mark.parametrize("bad", [0.0, -2.0, np.nan])
def test_bad_mach_is_an_error(bad):
    with pytest.raises(ValueError, match="mach"):
        pressure_factor(bad, THICK, CAMBER, AOA)


def test_bad_settings_are_errors():
    with pytest.raises(ValueError, match="faces"):
        PistonTheory(faces="top")
    with pytest.raises(ValueError, match="coefficients"):
        PistonTheory(coefficients="newton")
