"""The identification stage's choice of how many out-of-plane wing modes to correlate."""

import numpy as np
import pytest

from telewing.modal.classes import ModeClasses
from telewing.study.stages import _correlation_count


def _classes(*names):
    z = np.zeros(len(names))
    return ModeClasses(tuple(names), z, z, z, z, z, z)


def test_all_asked_modes_are_correlated_when_both_models_have_them():
    ref = _classes("bending", "torsion", "panel", "bending", "torsion")
    eq = _classes("bending", "actuator-local", "torsion", "bending", "in-plane", "bending")
    assert _correlation_count(3, ref, eq, 6) == (3, ())


def test_fewer_out_of_plane_modes_are_correlated_with_a_note():
    ref = _classes("bending", "torsion", "panel", "bending")
    eq = _classes("bending", "actuator-local", "in-plane", "torsion")
    n, notes = _correlation_count(4, ref, eq, 4)
    assert n == 2
    assert notes == ("correlation: 2 out-of-plane wing modes compared instead of 4: the "
                     "reference has 3 and the equivalent model 2 out-of-plane wing modes among "
                     "their 4 modes (raise [modes] n_modes)",)


def test_no_out_of_plane_mode_is_an_error():
    ref = _classes("bending", "torsion")
    eq = _classes("in-plane", "panel")
    with pytest.raises(RuntimeError, match="nothing to compare: the reference has 2 and the "
                                           "equivalent model 0"):
        _correlation_count(2, ref, eq, 2)
