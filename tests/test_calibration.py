"""The calibration's parameter mapping and score (docs/calibration.md); the calibrated
default wing itself is checked in tests/geometry/test_calibrated_wing.py."""

import dataclasses

import numpy as np
import pytest

from telewing.calibration import (
    ACTUATOR_MATERIALS,
    PARAMETERS,
    TARGETS,
    WingEvaluation,
    calibration_error,
    geometry_from_parameters,
    parameters_of,
)
from telewing.fem.materials import ALUMINIUM, STEEL, TITANIUM
from telewing.geometry.settings import GeometrySettings
from telewing.modal.classes import ModeClasses


def _evaluation(freqs, classes, speed, freq_f, coupled):
    n = len(freqs)
    zeros = np.zeros(n)
    mc = ModeClasses(tuple(classes), zeros, zeros, zeros, zeros, zeros, zeros)
    return WingEvaluation(np.asarray(freqs, float), mc, np.asarray(freqs, float), speed,
                          speed / 295.07, freq_f, tuple(coupled), tuple(coupled), 100.0,
                          (0.1, 0.1), 1.0)


def test_the_published_figures_score_zero_and_misses_score_their_errors():
    exact = _evaluation(TARGETS.frequencies_hz, ("bending", "torsion", "bending", "bending"),
                        TARGETS.flutter_speed_mps, TARGETS.flutter_frequency_hz, (1, 2))
    assert calibration_error(exact) == pytest.approx(0.0, abs=1e-12)
    # 10 % high on the first frequency only: RMS of (0.1, 0, 0, 0, 0, 0)
    f = list(TARGETS.frequencies_hz)
    f[0] *= 1.1
    off = dataclasses.replace(exact, out_of_plane_hz=np.asarray(f))
    assert calibration_error(off) == pytest.approx(0.1 / np.sqrt(6), rel=1e-12)
    # torsion first and bending second: one penalty per wrong class of modes 1-2
    swapped = _evaluation(TARGETS.frequencies_hz, ("torsion", "bending", "bending", "bending"),
                          TARGETS.flutter_speed_mps, TARGETS.flutter_frequency_hz, (1, 2))
    assert calibration_error(swapped) == pytest.approx(2.0, abs=1e-12)
    # another coupled pair: one penalty, unless the flutter point is not weighted
    other = dataclasses.replace(exact, coupled_out_of_plane=(1, 3))
    assert calibration_error(other) == pytest.approx(1.0, abs=1e-12)
    assert calibration_error(other, flutter_weight=0.0) == pytest.approx(0.0, abs=1e-12)
    # no flutter in the speed range: the two flutter terms count as 100 % errors
    none = dataclasses.replace(exact, flutter_speed_mps=float("nan"),
                               flutter_frequency_hz=float("nan"), coupled_out_of_plane=())
    assert calibration_error(none) == pytest.approx(np.sqrt(2 / 6) + 1.0, rel=1e-12)


def test_parameters_map_to_geometry_in_si_and_back():
    values = {"middle_half_height_mm": 30.0, "actuator_width_mm": 70.0,
              "actuator_x_center_over_c": 0.28, "front_spar_x_over_c": 0.12,
              "rear_spar_x_over_c": 0.5, "skin_thickness_mm": 2.5, "spar_thickness_mm": 4.0,
              "rib_thickness_mm": 1.5, "actuator_material": 1.7}
    g = geometry_from_parameters(values)
    assert g.middle_part_z_min_m == pytest.approx(-0.030) and g.middle_part_z_max_m == 0.030
    assert g.actuator_width_m == pytest.approx(0.070)
    assert g.skin_thickness_m == pytest.approx(0.0025)
    assert g.actuator_material == TITANIUM
    back = parameters_of(g)
    assert back == pytest.approx({**values, "actuator_material": 1.0})
    assert ACTUATOR_MATERIALS == (ALUMINIUM, TITANIUM, STEEL)
    assert {p.name for p in PARAMETERS} == set(values)
    for p in PARAMETERS:
        assert p.low < p.high and p.why


def test_impossible_combinations_and_unknown_names_are_errors():
    with pytest.raises(ValueError, match="must lie strictly between the spars"):
        geometry_from_parameters({"front_spar_x_over_c": 0.29, "actuator_width_mm": 100.0})
    with pytest.raises(ValueError, match="unknown calibration parameter 'chord_mm'"):
        geometry_from_parameters({"chord_mm": 900.0})
    assert geometry_from_parameters({}) == GeometrySettings()
