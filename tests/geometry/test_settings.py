"""Settings: ranges, impossible geometry, presets, and the generated settings table."""

import dataclasses
import re
from pathlib import Path

import pytest

from telewing.geometry.layout import build_layout
from telewing.geometry.settings import (
    PRESETS,
    GeometrySettings,
    MeshSettings,
    WingSettings,
    preset,
    settings_table,
)

DOCS = Path(__file__).resolve().parents[2] / "docs" / "geometry.md"


def test_defaults_are_the_calibrated_case():
    """The article's dimensions and the calibrated values (docs/calibration.md)."""
    g = GeometrySettings()
    assert (g.naca_designation, g.chord_m, g.span_m) == ("0012", 1.0, 3.0)
    assert g.segments_m == {"internal": (0.0, 1.0), "telescopic": (1.0, 2.0),
                            "external": (2.0, 3.0)}
    assert g.actuator_x_range_m == pytest.approx((0.234, 0.306))
    assert (g.front_spar_x_over_c, g.rear_spar_x_over_c) == (0.11, 0.46)
    assert (g.middle_part_z_min_m, g.middle_part_z_max_m) == (-0.0315, 0.0315)
    assert g.skin_material.youngs_modulus_pa == 71e9 and g.actuator_material.density_kgm3 == 4430
    assert g.actuator_material.name == "titanium"
    assert (g.skin_thickness_m, g.spar_thickness_m, g.rib_thickness_m) == (0.0024, 0.0039,
                                                                             0.0013)


@pytest.mark.parametrize("e_mm, overlap_mm", [(1000, 2000), (1500, 1500), (2000, 1000)])
def test_overlap_length(e_mm, overlap_mm):
    assert GeometrySettings().overlap_length_m(e_mm / 1e3) == pytest.approx(overlap_mm / 1e3)


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"middle_part_z_max_m": 0.07}, r"actuator is taller than the airfoil"),
        ({"middle_part_z_min_m": -0.065}, r"actuator is taller than the airfoil"),
        ({"naca_designation": "0003"}, r"actuator is taller than the airfoil"),
        ({"rib_pitch_m": 3.5}, r"rib_pitch_m = 3.5 m is larger than the span"),
        ({"skin_thickness_m": -0.001}, r"skin_thickness_m = -0.001 m is outside .*\(0, inf\)"),
        ({"spar_thickness_m": 0.0}, r"spar_thickness_m"),
        ({"rib_thickness_m": 0.05}, r"rib_thickness_m"),
        ({"front_spar_x_over_c": 0.7}, r"front_spar_x_over_c"),
        ({"actuator_x_center_over_c": 0.12}, r"must lie strictly between the spars"),
        ({"actuator_width_m": 0.0}, r"actuator_width_m"),
        ({"extension_max_m": 3.5}, r"extension_max_m"),
        ({"extension_min_m": 2.5}, r"extension_min_m"),
        ({"extension_min_m": 0.5}, r"hit the full ribs"),
        ({"actuator_length_m": 3.5}, r"actuator_length_m"),
        ({"extension_max_m": 3.0}, r"no contact overlap at extension 3"),
        ({"chord_m": float("nan")}, r"chord_m"),
        ({"naca_designation": "12"}, r"4 digits"),
    ],
)
def test_impossible_geometry_is_a_clear_error(changes, message):
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(GeometrySettings(), **changes)


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"shell_element_size_m": -0.01}, r"shell_element_size_m"),
        ({"skin_elements": "hex"}, r"skin_elements = 'hex'; allowed: quad or tri"),
        ({"gmsh_threads": 4}, r"gmsh_threads"),
    ],
)
def test_bad_mesh_settings(changes, message):
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(MeshSettings(), **changes)


def test_element_size_larger_than_the_chord():
    with pytest.raises(ValueError, match="span_element_size_m = 2 m; allowed"):
        WingSettings(mesh=MeshSettings(span_element_size_m=2.0))


def test_matching_contact_meshes_are_refused():
    # wing side: 60 mm / 4 = 15 mm across, 250 mm / 7 = 35.714 mm along; same for the middle
    mesh = MeshSettings(middle_element_size_m=0.015, middle_span_element_size_m=2.0 / 56)
    with pytest.raises(ValueError, match="contact meshes must not match"):
        build_layout(WingSettings(mesh=mesh))


def test_presets():
    assert set(PRESETS) == {"coarse", "medium", "paper"}
    sizes = [PRESETS[n].shell_element_size_m for n in ("coarse", "medium", "paper")]
    assert sizes == sorted(sizes, reverse=True)
    assert preset("paper").mesh.skin_elements == "tri"
    with pytest.raises(ValueError, match="unknown mesh preset 'fine'"):
        preset("fine")


def test_every_setting_is_documented_with_unit_and_range():
    text = DOCS.read_text()
    for cls in (GeometrySettings, MeshSettings):
        for name, unit, _default, allowed, description in settings_table(cls):
            assert unit and allowed and description, name
            row = re.search(rf"^\| `{name}` \|.*$", text, flags=re.M)
            assert row, f"{name} missing from docs/geometry.md"
            assert allowed in row.group(0), f"{name}: range {allowed} not in its docs row"
