"""The gmsh mesh of the built-in wing (coarse preset): size, parts, geometry, conformity, order."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from telewing.geometry import GeometrySettings, build_wing_mesh, preset
from telewing.geometry.quality import mesh_quality

# the article's section and span; the calibrated positions and thicknesses (docs/calibration.md)
C, SPAN, T = 1.0, 3.0, 0.12
_G = GeometrySettings()
XA0, XA1 = _G.actuator_x_range_m
ZMIN, ZMAX = _G.middle_part_z_min_m, _G.middle_part_z_max_m
XS0, XS1 = _G.front_spar_x_over_c * C, _G.rear_spar_x_over_c * C
T_SKIN, T_SPAR, T_RIB = _G.skin_thickness_m, _G.spar_thickness_m, _G.rib_thickness_m
WIDTH = _G.actuator_width_m


def z_upper(x):
    """NACA 0012, closed trailing edge, written out independently of telewing.geometry.naca."""
    xi = x / C
    return 5 * T * C * (0.2969 * np.sqrt(xi) - 0.1260 * xi - 0.3516 * xi**2 + 0.2843 * xi**3
                        - 0.1036 * xi**4)


def arc(x0, x1, n=200001):
    s = np.linspace(0, 1, n)
    x = x0 + (x1 - x0) * (s**2 if x0 == 0 else s)
    return float(np.hypot(np.diff(x), np.diff(z_upper(x))).sum())


def integral(f, x0, x1, n=20001):
    x = np.linspace(x0, x1, n)
    return float(np.trapezoid(f(x), x))


def area(mesh, part):
    total = 0.0
    for b in mesh.blocks:
        if b.name == part:
            xyz = mesh.nodes_m[b.connectivity]
            if b.kind == "quad4_shell":
                a = 0.5 * np.cross(xyz[:, 2] - xyz[:, 0], xyz[:, 3] - xyz[:, 1])
            else:
                a = 0.5 * np.cross(xyz[:, 1] - xyz[:, 0], xyz[:, 2] - xyz[:, 0])
            total += np.linalg.norm(a, axis=1).sum()
    return total


def hex_volume(mesh, part):
    """Trilinear hexahedron volumes by 2x2x2 Gauss quadrature of det J (exact)."""
    (b,) = [b for b in mesh.blocks if b.name == part]
    assert b.kind == "hex8"
    xyz = mesh.nodes_m[b.connectivity]
    s = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                  [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], float)
    g = 1 / np.sqrt(3)
    vol = 0.0
    for p in np.array(np.meshgrid([-g, g], [-g, g], [-g, g])).reshape(3, -1).T:
        dn = np.empty((8, 3))
        for k in range(3):
            others = [j for j in range(3) if j != k]
            dn[:, k] = s[:, k] / 8 * np.prod(1 + s[:, others] * p[others], axis=1)
        jac = np.einsum("eni,nj->eij", xyz, dn)
        vol += np.linalg.det(jac).sum()
    return vol


def test_coarse_preset_is_small_and_fast(coarse_wing):
    assert coarse_wing.mesh.n_nodes <= 15_000
    assert coarse_wing.meshing_seconds < 30.0
    assert coarse_wing.parts == ("upper_skin", "lower_skin", "front_spar", "rear_spar", "ribs",
                                 "actuator_upper", "actuator_middle", "actuator_lower")


def test_element_kinds_per_part(coarse_wing):
    kinds = {}
    for b in coarse_wing.mesh.blocks:
        kinds.setdefault(b.name, {})[b.kind] = b.n_elements
    for part in ("upper_skin", "lower_skin", "front_spar", "rear_spar"):
        assert set(kinds[part]) == {"quad4_shell"}
    for part in ("actuator_upper", "actuator_middle", "actuator_lower"):
        assert set(kinds[part]) == {"hex8"}
    ribs = kinds["ribs"]
    assert ribs["quad4_shell"] > 0.7 * sum(ribs.values())  # quad-dominant


def test_shell_areas_against_analytic(coarse_wing):
    mesh = coarse_wing.mesh
    skin = arc(0.0, C) * SPAN
    assert area(mesh, "upper_skin") == pytest.approx(skin, rel=0.01)
    assert area(mesh, "lower_skin") == pytest.approx(skin, rel=0.01)
    assert area(mesh, "front_spar") == pytest.approx(2 * z_upper(XS0) * SPAN, rel=0.01)
    assert area(mesh, "rear_spar") == pytest.approx(2 * z_upper(XS1) * SPAN, rel=0.01)
    section = integral(lambda x: 2 * z_upper(x), 0.0, C)
    cutout = integral(lambda x: 2 * z_upper(x), XA0, XA1)
    n_ribs, n_cut = 13, 9  # y = 0, 0.25, ..., 3.0; cut out for y <= 2.0
    assert area(mesh, "ribs") == pytest.approx(n_ribs * section - n_cut * cutout, rel=0.01)


def test_actuator_volumes_against_analytic(coarse_wing):
    mesh = coarse_wing.mesh
    v_up = 2.0 * integral(lambda x: z_upper(x) - ZMAX, XA0, XA1)
    v_low = 2.0 * integral(lambda x: ZMIN + z_upper(x), XA0, XA1)
    assert hex_volume(mesh, "actuator_upper") == pytest.approx(v_up, rel=0.01)
    assert hex_volume(mesh, "actuator_lower") == pytest.approx(v_low, rel=0.01)
    assert hex_volume(mesh, "actuator_middle") == pytest.approx(WIDTH * (ZMAX - ZMIN) * 2.0,
                                                                 rel=1e-9)


def test_shell_nodes_lie_on_the_mid_surface(coarse_wing):
    mesh = coarse_wing.mesh
    x, z = mesh.nodes_m[mesh.node_sets["upper_skin"]][:, [0, 2]].T
    assert np.max(np.abs(z - z_upper(x))) < 2e-5
    x, z = mesh.nodes_m[mesh.node_sets["lower_skin"]][:, [0, 2]].T
    assert np.max(np.abs(z + z_upper(x))) < 2e-5


def test_junctions_are_conforming(coarse_wing):
    mesh, lay = coarse_wing.mesh, coarse_wing.layout
    sets = mesh.node_sets
    wing_xyz = mesh.nodes_m[: coarse_wing.n_wing_nodes]
    assert not cKDTree(wing_xyz).query_pairs(1e-9)  # no coincident, unshared nodes
    n_span = sum(n - 1 for n in lay.span_counts) + 1  # nodes along one spanwise line
    for spar in ("front_spar", "rear_spar"):
        for skin in ("upper_skin", "lower_skin"):
            assert len(np.intersect1d(sets[spar], sets[skin])) == n_span
    n_act = sum(n - 1 for n, a in zip(lay.span_counts, lay.actuator_bay, strict=True) if a) + 1
    top = np.intersect1d(sets["actuator_upper"], sets["upper_skin"])
    assert len(top) == lay.chord_counts[2] * n_act
    # every rib node on the contour is a skin node
    rib = mesh.nodes_m[sets["ribs"]]
    on_contour = np.abs(np.abs(rib[:, 2]) - z_upper(rib[:, 0])) < 2e-5
    skins = np.union1d(sets["upper_skin"], sets["lower_skin"])
    assert np.all(np.isin(sets["ribs"][on_contour], skins))
    assert np.intersect1d(sets["ribs"], sets["front_spar"]).size == 13 * lay.spar_counts[0]
    # the cut-out ribs share their cut edges with the upper and lower actuator parts
    assert np.intersect1d(sets["ribs"], sets["actuator_upper"]).size > 0


def test_middle_part_is_a_separate_mesh(coarse_wing):
    n_wing = coarse_wing.n_wing_nodes
    for b in coarse_wing.mesh.blocks:
        if b.name == "actuator_middle":
            assert b.connectivity.min() >= n_wing
        else:
            assert b.connectivity.max() < n_wing


def test_orientation_of_shells_and_solids(coarse_wing):
    mesh = coarse_wing.mesh
    want = {"upper_skin": 2, "lower_skin": 2, "front_spar": 0, "rear_spar": 0, "ribs": 1}
    for b in mesh.blocks:
        if b.name not in want:
            continue
        xyz = mesh.nodes_m[b.connectivity]
        if b.kind == "quad4_shell":
            n = np.cross(xyz[:, 2] - xyz[:, 0], xyz[:, 3] - xyz[:, 1])
        else:
            n = np.cross(xyz[:, 1] - xyz[:, 0], xyz[:, 2] - xyz[:, 0])
        comp = n[:, want[b.name]]
        if b.name == "lower_skin":
            comp = -comp
        assert np.all(comp > 0), b.name
    for q in mesh_quality(mesh):
        if q.part.startswith("actuator"):
            assert q.min_scaled_jacobian > 0.99  # positive, near-rectangular hexahedra


def test_quality_report(coarse_wing):
    report = {q.part: q for q in mesh_quality(coarse_wing.mesh)}
    assert set(report) == set(coarse_wing.parts)
    for part, q in report.items():
        assert q.n_elements > 0 and q.n_nodes > 0
        assert q.min_scaled_jacobian > (0.3 if part == "ribs" else 0.99), part
        assert q.max_aspect_ratio < 5.0, part


def test_same_settings_give_the_same_mesh(coarse_wing):
    again = build_wing_mesh(preset("coarse"))
    np.testing.assert_array_equal(again.mesh.nodes_m, coarse_wing.mesh.nodes_m)
    for a, b in zip(again.mesh.blocks, coarse_wing.mesh.blocks, strict=True):
        assert (a.name, a.kind) == (b.name, b.kind)
        np.testing.assert_array_equal(a.connectivity, b.connectivity)
    for name, fs in coarse_wing.face_sets.items():
        np.testing.assert_array_equal(again.face_sets[name].quads, fs.quads)
