import pytest

from telewing.geometry import build_wing_mesh, preset


@pytest.fixture(scope="session")
def coarse_wing():
    """The built-in wing with the coarse preset, meshed once per test session."""
    return build_wing_mesh(preset("coarse"))
