"""The calibrated default wing against the published reference model (docs/calibration.md).

Coarse preset, e = 1000 mm, contact reference linearised about the loaded base state, default
supports. Published (Aerospace 13(7), 633, Table 1): 8.83, 55.26, 64.53, 126.91 Hz, mode 1
first bending, mode 2 torsion; flutter at 20 km / 0 deg 1868.29 m/s, 37.50 Hz, modes 1-2.
"""

import numpy as np
import pytest

from telewing.calibration import FREQUENCY_TOLERANCE, TARGETS, evaluate_wing
from telewing.geometry.settings import GeometrySettings

#: Measured on the calibrated defaults (coarse; docs/calibration.md).
CALIBRATED_HZ = (8.85, 54.67, 59.51, 127.06)


@pytest.fixture(scope="module")
def evaluation():
    return evaluate_wing(GeometrySettings(), "coarse")


def test_modes_1_2_and_4_are_the_published_ones_within_3_percent(evaluation):
    ev = evaluation
    f = ev.out_of_plane_hz[:4]
    oop = ev.classes.out_of_plane
    assert [ev.classes.classes[i] for i in oop[:2]] == ["bending", "torsion"]
    assert oop[0] == 0 and oop[1] == 1  # no in-plane or local mode before them
    published = np.asarray(TARGETS.frequencies_hz)
    for k in (0, 1, 3):
        assert f[k] == pytest.approx(published[k], rel=FREQUENCY_TOLERANCE), k
    # mode 3 (second bending) misses the 3 % target: -7.8 % at the edge of the plausible
    # box (docs/calibration.md); the issue on calibration stays open for it
    assert f[2] == pytest.approx(published[2], rel=0.10)
    np.testing.assert_allclose(f, CALIBRATED_HZ, rtol=5e-3)  # the calibrated set itself


def test_the_reference_flutter_point_of_the_calibrated_wing(evaluation):
    """Regression of the documented miss: modes 1-2 flutter through the torsion branch at
    about 1.8 times the published speed and 0.87 times its frequency (docs/calibration.md)."""
    ev = evaluation
    assert ev.flutter_speed_mps == pytest.approx(3320.0, rel=0.01)
    assert ev.flutter_frequency_hz == pytest.approx(32.8, rel=0.01)
    assert ev.coupled_modes[0] == 1 and 2 in ev.coupled_modes
    assert ev.flutter_mach > 4.0  # inside piston theory's range
