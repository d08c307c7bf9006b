"""Morph states: translation with the extension, contact overlap, named sets."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from telewing.fem.dofs import build_dof_map
from telewing.fem.loads import pressure_load
from telewing.geometry import FACE_SETS

PAIRS = (("contact_upper_wing", "contact_upper_middle"),
         ("contact_lower_wing", "contact_lower_middle"))


@pytest.mark.parametrize("e_mm, overlap_mm", [(1000, 2000), (1500, 1500), (2000, 1000)])
def test_contact_overlap_length(coarse_wing, e_mm, overlap_mm):
    model = coarse_wing.at_extension(e_mm / 1e3)
    assert model.overlap_length_m == pytest.approx(overlap_mm / 1e3, abs=1e-12)
    y = model.mesh.nodes_m[:, 1]
    for wing_side, middle_side in PAIRS:
        yw, ym = y[model.face_sets[wing_side].nodes], y[model.face_sets[middle_side].nodes]
        measured = min(yw.max(), ym.max()) - max(yw.min(), ym.min())
        assert measured == pytest.approx(overlap_mm / 1e3, abs=1e-9)


@pytest.mark.parametrize("e_mm", [1000, 1500, 2000])
def test_contact_surfaces_have_no_node_correspondence(coarse_wing, e_mm):
    model = coarse_wing.at_extension(e_mm / 1e3)
    xyz = model.mesh.nodes_m
    lo, hi = model.overlap_range_m
    for wing_side, middle_side in PAIRS:
        wing = model.face_sets[wing_side].nodes
        wing = wing[(xyz[wing, 1] >= lo - 1e-9) & (xyz[wing, 1] <= hi + 1e-9)]
        dist, _ = cKDTree(xyz[model.face_sets[middle_side].nodes]).query(xyz[wing])
        partnered = np.mean(dist < 1e-9)  # 1e-6 mm
        assert partnered < 0.05, (wing_side, partnered)  # measured 1-1.4 %: the corners
        # the two surfaces are coplanar: same z
        assert np.ptp(xyz[np.union1d(wing, model.face_sets[middle_side].nodes), 2]) < 1e-12


def test_mesh_does_not_change_with_extension(coarse_wing):
    a, b = coarse_wing.at_extension(1.0), coarse_wing.at_extension(1.75)
    n = coarse_wing.n_wing_nodes
    assert np.abs(b.mesh.nodes_m[:n] - a.mesh.nodes_m[:n] - [0.0, 0.75, 0.0]).max() < 1e-12
    np.testing.assert_array_equal(b.mesh.nodes_m[n:], a.mesh.nodes_m[n:])
    for ba, bb in zip(a.mesh.blocks, b.mesh.blocks, strict=True):
        assert ba.connectivity is bb.connectivity
    assert a.face_sets is b.face_sets
    # the wing occupies Y in [e - span, e]
    for model, e in ((a, 1.0), (b, 1.75)):
        y = model.mesh.nodes_m[:n, 1]
        assert (y.min(), y.max()) == pytest.approx((e - 3.0, e))


@pytest.mark.parametrize("e_mm", [1000, 2000])
def test_every_named_set_is_non_empty(coarse_wing, e_mm):
    model = coarse_wing.at_extension(e_mm / 1e3)
    assert set(model.face_sets) == set(FACE_SETS)
    for name, faces in model.face_sets.items():
        assert faces.n_faces > 0 and faces.nodes.size > 0, name
    for name, nodes in model.mesh.node_sets.items():
        assert nodes.size > 0, name


def test_named_sets_are_where_the_spec_puts_them(coarse_wing):
    model = coarse_wing.at_extension(1.5)
    xyz, sets, fs = model.mesh.nodes_m, model.mesh.node_sets, model.face_sets
    n = model.n_wing_nodes
    np.testing.assert_allclose(xyz[sets["clamp"], 1], -2.0)
    assert np.all(sets["clamp"] >= n)
    y_local = xyz[:n, 1] - model.wing_offset_m
    assert np.array_equal(sets["focus"], np.flatnonzero(y_local >= 2.0 - 1e-9))
    assert np.array_equal(sets["outside_fuselage"], np.flatnonzero(xyz[:n, 1] >= -1e-9))
    assert np.all(np.isin(sets["outside_fuselage_upper_skin"], sets["upper_skin"]))
    np.testing.assert_allclose(xyz[sets["spanwise_lock"], 1], model.wing_offset_m)
    assert np.all(np.isin(sets["spanwise_lock"],
                          np.union1d(sets["actuator_upper"], sets["actuator_lower"])))
    z_max = coarse_wing.settings.geometry.middle_part_z_max_m
    z_min = coarse_wing.settings.geometry.middle_part_z_min_m
    for name, z, normal in (("contact_upper_wing", z_max, -1),
                            ("contact_upper_middle", z_max, 1),
                            ("contact_lower_middle", z_min, -1),
                            ("contact_lower_wing", z_min, 1)):
        np.testing.assert_allclose(xyz[fs[name].nodes, 2], z, atol=1e-12)
        assert np.abs(fs[name].quad_normals - [0, 0, normal]).max() < 1e-12
    assert np.abs(fs["inner_end_upper"].quad_normals - [0, -1, 0]).max() < 1e-12
    wing_contact = np.union1d(fs["contact_upper_wing"].nodes, fs["contact_lower_wing"].nodes)
    assert np.array_equal(sets["chordwise_limiter_wing"], wing_contact)
    more = coarse_wing.at_extension(2.0).mesh.node_sets["outside_fuselage"]
    assert more.size > sets["outside_fuselage"].size


def test_unit_pressure_on_the_lower_skin_pushes_up(coarse_wing):
    model = coarse_wing.at_extension(1.0)
    dm = build_dof_map(model.mesh)
    f = sum(pressure_load(model.mesh.nodes_m, dm, a, 1.0)
            for a in model.face_sets["lower_skin"].arrays())
    force = [f[dm.index[:, c]].sum() for c in range(3)]
    # the outward normals integrate to the planform: F = p * chord * span, upward
    np.testing.assert_allclose(force, [0.0, 0.0, 3.0], atol=1e-9)


@pytest.mark.parametrize("e_mm", [999.0, 2000.5, -5.0])
def test_extension_outside_the_range_is_an_error(coarse_wing, e_mm):
    with pytest.raises(ValueError, match=r"extension = .* mm is outside the allowed range"):
        coarse_wing.at_extension(e_mm / 1e3)
