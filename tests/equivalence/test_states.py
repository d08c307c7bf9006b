"""The identified rods at another morph state against that state's contact reference
(docs/equivalence.md, "Every morph state")."""

import numpy as np
import pytest

from telewing.equivalence.rods import RodParameters
from telewing.equivalence.states import ACCURACY_BOUNDS, AccuracyBounds, correlate_state
from telewing.geometry.settings import preset
from telewing.geometry.wing_mesh import build_wing_mesh

#: The default identification on the calibrated coarse wing (relative_error, 50 x 50, seed 0).
IDENTIFIED = RodParameters(263193.8179e6, 1.0e-3, 7.816068378)


@pytest.fixture(scope="module")
def wing():
    return build_wing_mesh(preset("coarse"))


@pytest.fixture(scope="module")
def at_2000(wing):
    return correlate_state(wing, 2.0, IDENTIFIED)


def test_rods_identified_at_1000_mm_against_the_reference_at_2000_mm(at_2000):
    """Measured (calibrated coarse wing, loaded base state at e = 2000 mm, contact closed
    4.0 % / 21.8 %): 128 rods; static error 0.38 %; frequencies 3.246 / 22.873 / 28.010 /
    77.967 Hz against 3.244 / 21.886 / 29.066 / 78.175 Hz (-0.07 / -4.32 / +3.77 / +0.27 %);
    paired MAC >= 0.9994, off-pair 0.056. Torsion and second bending miss the 1 % bound."""
    sc = at_2000
    c = sc.correlation
    assert sc.extension_m == 2.0 and sc.base_state == "loaded" and sc.n_rods == 128
    np.testing.assert_allclose(sc.closed_fraction, [0.040, 0.218], atol=0.002)
    assert c.reference_classes == ("bending", "torsion", "bending", "bending")
    np.testing.assert_allclose(c.reference_hz, [3.246, 22.873, 28.010, 77.967], rtol=1e-3)
    np.testing.assert_allclose(c.modal.relative_error, [-0.0007, -0.0432, 0.0377, 0.0027],
                               atol=0.002)
    assert c.modal.pairing.min_paired_mac > 0.999
    assert c.static.max_abs_error == pytest.approx(0.00375, abs=5e-4)
    assert sc.misses == ("frequency error -4.32 % (pair 2) beyond 1 %",)


def test_bounds_name_every_figure_they_miss(at_2000):
    c = at_2000.correlation
    assert ACCURACY_BOUNDS.misses(c) == at_2000.misses
    strict = AccuracyBounds(max_static_error=1e-4, max_frequency_error=1e-4,
                            min_paired_mac=0.99999, max_off_pair_mac=1e-9)
    misses = strict.misses(c)
    assert [m.split()[0] for m in misses] == ["static", "frequency", "paired", "off-pair"]
    loose = AccuracyBounds(max_static_error=1.0, max_frequency_error=1.0, min_paired_mac=0.0,
                           max_off_pair_mac=1.0)
    assert loose.misses(c) == ()


def test_a_state_s_stored_modes_give_the_same_check(wing, at_2000):
    """The study passes the morph state's stored modes (node translations and classes) instead
    of solving the rod model's modes again; the correlation is the same."""
    from telewing.config import Config
    from telewing.equivalence.correlation import ModeTranslations
    from telewing.study.settings import StateSettings
    from telewing.study.stages import state_stage

    state = state_stage(wing, 2.0, IDENTIFIED, StateSettings.of(Config()))
    stored = correlate_state(wing, 2.0, IDENTIFIED,
                             eq_modes=ModeTranslations(state.frequencies_hz,
                                                       state.mode_shapes_m),
                             eq_classes=state.classes)
    a, b = stored.correlation, at_2000.correlation
    assert stored.misses == at_2000.misses and stored.n_rods == at_2000.n_rods
    np.testing.assert_array_equal(a.equivalent_mode_index, b.equivalent_mode_index)
    np.testing.assert_allclose(a.equivalent_hz, b.equivalent_hz, rtol=1e-9)
    np.testing.assert_allclose(a.modal.mac, b.modal.mac, atol=1e-9)
    # the contact reference is solved again in each call (measured: 1.2e-7 apart)
    assert a.static.max_abs_error == pytest.approx(b.static.max_abs_error, rel=1e-6)
    with pytest.raises(ValueError, match="eq_modes and eq_classes go together"):
        correlate_state(wing, 2.0, IDENTIFIED, eq_classes=state.classes)
