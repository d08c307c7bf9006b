"""The contact reference's flutter point (telewing.study.reference_flutter): settings from the
configuration and a clear error when the flutter equation needs more modes than were kept.
The point itself is tested against an independent path in tests/study/test_study.py."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from telewing.config import Config
from telewing.equivalence.correlation import ModeTranslations
from telewing.study.reference_flutter import ReferenceFlutterSettings, reference_flutter_point


def test_settings_read_the_reference_condition_and_the_flutter_settings():
    config = Config()
    s = ReferenceFlutterSettings.of(config)
    assert s.altitude_m == config.study.reference_altitude_m
    assert s.aoa_rad == config.study.reference_aoa_rad
    assert s.aero.n_modes == config.flutter.n_modes
    assert s.point.hump_peak_g == config.flutter.hump_peak_g
    assert s.planform.span_m == config.geometry.span_m
    assert math.isclose(s.altitude_m, 20_000.0)


def test_too_few_modes_is_an_error_naming_the_extension_and_the_count():
    settings = ReferenceFlutterSettings.of(Config())
    n = settings.aero.n_modes - 1
    modes = ModeTranslations(np.arange(1.0, n + 1), np.zeros((n, 4, 3)))
    with pytest.raises(RuntimeError, match=rf"1500 mm: the contact reference has {n} modes, "
                                           rf"the flutter stage needs {n + 1}"):
        reference_flutter_point(SimpleNamespace(extension_m=1.5), modes, settings)
