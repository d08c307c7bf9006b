"""A user's trapezoidal planform (docs/structure.md, "[model.aero]"): four corner points with both
chords along the flow +X, sweep and taper, the panels' geometry against independent formulas,
a rectangle's panels as before, the errors of bad corners, and piston theory on a swept
planform against a numpy quadrature of piston theory over it (the sweep of a streamwise-sheared
typical section leaves its flutter speed unchanged)."""

import copy
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import brentq

from telewing.aero.airfoil import Naca4
from telewing.aero.gaf import piston_aerodynamics
from telewing.aero.panels import (
    TrapezoidPlanform,
    build_panels,
    build_trapezoid_panels,
    chordwise_stations,
)
from telewing.aero.piston import PistonTheory
from telewing.config import ConfigError
from telewing.fem.modal import ModalSolution
from telewing.flutter import (
    ModalBasis,
    find_flutter_points,
    flutter_method,
    flutter_system,
    refine_flutter_points,
    typical_section,
    typical_section_boundary,
)
from telewing.io.nastran import AeroStrips
from telewing.structure import build_structure, load_structure_settings, model_settings_from_toml
from telewing.structure.flutter import (
    aero_panels,
    air_state,
    planform_corners,
    spline_points,
    structure_flutter,
)

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sliding_plate"


def flat(xc):
    """A flat plate's slopes at the chord stations ``xc``."""
    return 0.0 * xc, 0.0 * xc


@pytest.fixture(scope="module")
def parts():
    from telewing.io.nastran import read_bulk_data

    settings = load_structure_settings(EXAMPLE / "study.toml")
    return read_bulk_data(settings.bdf_path, settings.units), settings


def with_corners(parts, corners_mm, **aero):
    """The example structure with another planform (corners in mm) and ``[model.aero]`` keys."""
    bulk, settings = parts
    a = replace(settings.aero, corners_m=1e-3 * np.asarray(corners_mm, float), **aero)
    return build_structure(bulk, replace(settings, aero=a))


# --- geometry --------------------------------------------------------------------------------


def shoelace(corners):
    """Area and area centroid (x, y) of planar polygons (n, k, 2+), independent of the builder
    (about each polygon's first corner, against round-off)."""
    origin = corners[:, :1, :2]
    x, y = corners[..., 0] - origin[..., 0], corners[..., 1] - origin[..., 1]
    xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
    cross = x * yn - xn * y
    area = 0.5 * cross.sum(axis=1)
    cx = ((x + xn) * cross).sum(axis=1) / (6.0 * area)
    cy = ((y + yn) * cross).sum(axis=1) / (6.0 * area)
    return area, np.column_stack([cx, cy]) + origin[:, 0]


PLANFORMS = {  # corners [m]: root LE, root TE, tip TE, tip LE
    "swept_tapered": [[0.1, 0.2, 0.05], [0.9, 0.2, 0.05], [1.3, 1.7, 0.05], [0.8, 1.7, 0.05]],
    "forward_swept_along_minus_y": [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.2, -1.0, 0.0],
                                    [-0.4, -1.0, 0.0]],
    "inverse_taper": [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.9, 0.6, 0.0], [0.1, 0.6, 0.0]],
}


@pytest.mark.parametrize("name", sorted(PLANFORMS))
@pytest.mark.parametrize("spacing, n_span, n_chord, fractions", [
    ("cosine", 7, 9, None), ("uniform", 3, 4, None), ("uniform", 1, 1, None),
    ("cosine", None, 5, [0.0, 0.1, 0.45, 0.5, 1.0])])
def test_trapezoid_panels_tile_the_planform(name, spacing, n_span, n_chord, fractions):
    c = np.array(PLANFORMS[name])
    planform = TrapezoidPlanform(c)
    p = build_trapezoid_panels(planform, "2412", n_span, n_chord, spacing,
                               span_fractions=fractions)
    root, tip = c[1, 0] - c[0, 0], c[2, 0] - c[3, 0]
    exact = 0.5 * (root + tip) * abs(c[3, 1] - c[0, 1])
    assert planform.area_m2 == pytest.approx(exact, rel=1e-15)
    assert p.areas_m2.sum() == pytest.approx(exact, rel=1e-13)
    # each panel: its corners' shoelace area (positive: counter-clockwise from +z, normal +z)
    # and area centroid, independent of the builder's trapezoid formulas
    area, centroid = shoelace(p.corners_m)
    np.testing.assert_allclose(p.areas_m2, area, rtol=1e-12)
    np.testing.assert_allclose(p.centroids_m[:, :2], centroid, rtol=0, atol=1e-14)
    assert np.all(p.corners_m[..., 2] == c[0, 2]) and np.all(p.centroids_m[:, 2] == c[0, 2])
    # edges 1-2 and 4-3 of every panel along +x; strips ascend in y
    assert np.all(p.corners_m[:, 0, 1] == p.corners_m[:, 1, 1])
    assert np.all(p.corners_m[:, 3, 1] == p.corners_m[:, 2, 1])
    assert np.all(p.corners_m[:, 2, 1] > p.corners_m[:, 1, 1])
    # the centroid sits on the panel's mid chord fraction of the local chord through it
    lo, hi = sorted((c[0, 1], c[3, 1]))
    s = (p.centroids_m[:, 1] - c[0, 1]) / (c[3, 1] - c[0, 1])
    x_le = c[0, 0] + s * (c[3, 0] - c[0, 0])
    local = root + s * (tip - root)
    np.testing.assert_allclose((p.centroids_m[:, 0] - x_le) / local, p.chord_fraction,
                               rtol=0, atol=1e-13)
    # strip edges: uniform in y, or the fractions from the root chord
    y_edges = np.unique(p.corners_m[..., 1])
    want = (np.linspace(lo, hi, n_span + 1) if fractions is None else
            np.sort(c[0, 1] + np.asarray(fractions) * (c[3, 1] - c[0, 1])))
    np.testing.assert_allclose(y_edges, want, rtol=0, atol=1e-15)
    # chordwise: the stations' fractions of the local chord at every strip edge, and the
    # section's mean slopes over them (the section is streamwise and scales with the chord)
    xc = chordwise_stations(n_chord, spacing)
    foil = Naca4.from_code("2412")
    k = np.arange(p.n_panels) % n_chord
    np.testing.assert_allclose(p.chord_fraction, 0.5 * (xc[k] + xc[k + 1]), rtol=0, atol=0)
    np.testing.assert_allclose(p.thickness_slope,
                               (np.diff(foil.half_thickness(xc)) / np.diff(xc))[k], rtol=1e-15)
    np.testing.assert_allclose(p.camber_slope,
                               (np.diff(foil.camber(xc)) / np.diff(xc))[k], rtol=1e-15)
    for corner, station in ((0, xc[k]), (1, xc[k + 1]), (2, xc[k + 1]), (3, xc[k])):
        y = p.corners_m[:, corner, 1]
        s = (y - c[0, 1]) / (c[3, 1] - c[0, 1])
        x = c[0, 0] + s * (c[3, 0] - c[0, 0]) + (root + s * (tip - root)) * station
        np.testing.assert_allclose(p.corners_m[:, corner, 0], x, rtol=0, atol=1e-15)


def test_a_swept_planform_is_the_rectangle_sheared_by_the_sweep():
    """Sweep d: every node moves by d (y - y_root) / span along x; areas and slopes stay."""
    rect = np.array([[0.2, 0.5, 0.0], [0.7, 0.5, 0.0], [0.7, 1.7, 0.0], [0.2, 1.7, 0.0]])
    d = 0.45

    def shear(points):
        out = np.array(points, dtype=float)
        out[..., 0] += d * (out[..., 1] - 0.5) / 1.2
        return out

    a = build_trapezoid_panels(TrapezoidPlanform(rect), "0012", 6, 8, "cosine")
    b = build_trapezoid_panels(TrapezoidPlanform(shear(rect)), "0012", 6, 8, "cosine")
    np.testing.assert_allclose(b.corners_m, shear(a.corners_m), rtol=0, atol=1e-15)
    np.testing.assert_allclose(b.centroids_m, shear(a.centroids_m), rtol=0, atol=1e-15)
    np.testing.assert_allclose(b.areas_m2, a.areas_m2, rtol=1e-14)
    for field in ("chord_fraction", "thickness_slope", "camber_slope"):
        assert np.array_equal(getattr(b, field), getattr(a, field))


@pytest.mark.parametrize("corners_mm, airfoil, spacing, position", [
    ([[0, 0, 0], [200, 0, 0], [200, 300, 0], [0, 300, 0]], "flat", "cosine", 0.0),
    ([[0, 0, 0], [200, 0, 0], [200, 300, 0], [0, 300, 0]], "2412", "uniform", 0.08),
    ([[10, 300, 0], [210, 300, 0], [210, 0, 0], [10, 0, 0]], "0012", "cosine", 0.04)])
def test_a_rectangle_as_corners_gives_the_panels_of_the_rectangle_builder(
        parts, corners_mm, airfoil, spacing, position):
    """The rectangle's panels are those of the code before trapezoids (build_panels over
    [min y, max y] with the root chord, which the wing still uses), bit for bit, and those of
    an independent recomputation; only z is now the plane's (0 here)."""
    bulk, settings = parts
    a = replace(settings.aero, corners_m=1e-3 * np.asarray(corners_mm, float), airfoil=airfoil,
                n_span=5, n_chord=7)
    s = build_structure(bulk, replace(settings, aero=a, flutter=replace(
        settings.flutter, chordwise_spacing=spacing)))
    got = aero_panels(s, position)
    c = 1e-3 * np.asarray(corners_mm, float) + [0.0, position, 0.0]
    y0, y1 = sorted((c[0, 1], c[3, 1]))
    foil = flat if airfoil == "flat" else airfoil
    old = build_panels(y0, y1, c[1, 0] - c[0, 0], foil, 5, 7, spacing, x_le_m=c[0, 0])
    for field in ("corners_m", "centroids_m", "areas_m2", "chord_fraction", "thickness_slope",
                  "camber_slope"):
        assert np.array_equal(getattr(got, field), getattr(old, field)), field
    assert (got.n_span, got.n_chord) == (5, 7)
    # independent: x edges x_le + c x_i, y edges uniform, centroids the rectangles' centres
    xc = chordwise_stations(7, spacing)
    xe, ye = c[0, 0] + (c[1, 0] - c[0, 0]) * xc, np.linspace(y0, y1, 6)
    i, k = np.divmod(np.arange(35), 7)
    np.testing.assert_allclose(got.centroids_m[:, 0], 0.5 * (xe[k] + xe[k + 1]), atol=1e-16)
    np.testing.assert_allclose(got.centroids_m[:, 1], 0.5 * (ye[i] + ye[i + 1]), atol=1e-16)
    np.testing.assert_allclose(got.areas_m2, np.diff(xe)[k] * np.diff(ye)[i], rtol=1e-14)
    if airfoil != "flat":
        foil = Naca4.from_code(airfoil)
        np.testing.assert_allclose(got.thickness_slope,
                                   (np.diff(foil.half_thickness(xc)) / np.diff(xc))[k])


def test_spline_points_lie_over_the_trapezoid_not_its_bounding_box(parts):
    """Leading edge swept from x = 0 at the root to 100 mm at the tip (x_le = y / 3), trailing
    edge straight at 200 mm: the plate's 20 mm grid nodes with 3 x >= y (edge nodes included)."""
    s = with_corners(parts, [[0, 0, 0], [200, 0, 0], [200, 300, 0], [100, 300, 0]])
    for position_mm in (0, 80):
        state = s.at_position(1e-3 * position_mm)
        nodes = spline_points(state)
        shells = np.intersect1d(s.shell_nodes(), s.moving_nodes)
        x_mm, y_mm = np.round(1e3 * state.mesh.nodes_m[shells, :2]).T
        y_mm = y_mm - position_mm  # the planform moves with the plate
        inside = (y_mm >= 0) & (y_mm <= 300) & (3 * x_mm >= y_mm) & (x_mm <= 200)
        box = (y_mm >= 0) & (y_mm <= 300)
        np.testing.assert_array_equal(nodes, shells[inside])
        assert box.sum() == 16 * 11 and inside.sum() == box.sum() - 45  # the box's corner out


# --- errors --------------------------------------------------------------------------------


@pytest.fixture()
def table():
    with (EXAMPLE / "study.toml").open("rb") as fh:
        return tomllib.load(fh)["model"]


CAERO5_ORDER = r"\(points 1-4 as on a CAERO5: 1 leading edge root, 2 trailing edge root, 3 " \
               r"trailing edge tip, 4 leading edge tip\): "


@pytest.mark.parametrize("corners, rule", [
    ([[0, 0, 0], [200, 10, 0], [200, 300, 0], [0, 300, 0]],
     r"the root chord 1-2 must run along \+x, the flow \(y2 = y1\): y2 - y1 = 10 mm"),
    ([[0, 0, 0], [200, 0, 0], [230, 290, 0], [50, 300, 0]],
     r"the tip chord 4-3 must run along \+x, the flow \(y3 = y4\): y3 - y4 = -10 mm"),
    ([[0, 0, 0], [0, 0, 0], [200, 300, 0], [0, 300, 0]],
     r"the root chord 1-2 must have a positive length along \+x \(point 2 aft of point 1\): "
     r"x2 - x1 = 0 mm \(zero\)"),
    ([[0, 0, 0], [200, 0, 0], [0, 300, 0], [200, 300, 0]],
     r"the tip chord 4-3 must have a positive length along \+x \(point 3 aft of point 4\): "
     r"x3 - x4 = -200 mm \(negative: point 3 lies ahead of point 4\); with the tip chord 4-3 "
     r"reversed the outline 1-2-3-4 crosses itself \(edges 2-3 and 4-1 intersect\)"),
    ([[0, 0, 0], [200, 0, 0], [200, 300, 50], [0, 300, 50]],
     r"the four points must lie in one plane z = const \(dihedral and twist are not "
     r"supported\): z of points 1-4 = \[0, 0, 50, 50\] mm"),
    ([[0, 0, 0], [200, 0, 0], [250, 0, 0], [50, 0, 0]],
     r"the tip chord 4-3 must lie at another y than the root chord 1-2: y4 - y1 = 0 mm"),
])
def test_bad_corners_are_config_errors_naming_the_corners_and_the_rule(table, corners, rule):
    t = copy.deepcopy(table)
    t["aero"]["corners_mm"] = corners
    shown = str([[float(v) for v in p] for p in corners]).replace("[", r"\[").replace("]", r"\]")
    with pytest.raises(ConfigError, match=rf"^\[model.aero\] corners_mm: corners {shown} mm "
                                          rf"{CAERO5_ORDER}.*{rule}"):
        model_settings_from_toml(t, EXAMPLE)


def test_swept_tapered_corners_are_read(table):
    t = copy.deepcopy(table)
    t["aero"]["corners_mm"] = [[0, 0, 5], [200, 0, 5], [260, 300, 5], [120, 300, 5]]
    s = model_settings_from_toml(t, EXAMPLE)
    np.testing.assert_allclose(s.aero.corners_m[2], [0.26, 0.3, 0.005], rtol=1e-15)


def deck_strips(corners_m, fractions, eid=7):
    return AeroStrips(eid=eid, pid=1, corners_m=np.asarray(corners_m, float),
                      span_fractions=np.asarray(fractions, float), theory=0,
                      thickness=np.zeros(0), paero=None)


def test_the_decks_caero5_is_a_trapezoid_with_its_lspan_strips(parts):
    bulk, settings = parts
    use_deck = replace(settings.aero, corners_m=None, use_deck=True, n_span=None)
    swept = [[0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.2, 0.3, 0.0], [0.05, 0.3, 0.0]]
    fractions = [0.0, 0.25, 0.6, 1.0]  # an AEFACT LSPAN
    s = build_structure(replace(bulk, aero=(deck_strips(swept, fractions),)),
                        replace(settings, aero=use_deck))
    np.testing.assert_allclose(planform_corners(s, 0.04), np.array(swept) + [0, 0.04, 0],
                               rtol=0, atol=1e-16)
    p = aero_panels(s, 0.0)
    assert (p.n_span, p.n_chord) == (3, 8)
    np.testing.assert_allclose(np.unique(p.corners_m[..., 1]), 0.3 * np.array(fractions),
                               atol=1e-16)
    assert p.areas_m2.sum() == pytest.approx(0.5 * (0.2 + 0.15) * 0.3, rel=1e-13)
    # n_span given: uniform strips over the CAERO5
    s = build_structure(replace(bulk, aero=(deck_strips(swept, fractions),)),
                        replace(settings, aero=replace(use_deck, n_span=4)))
    assert aero_panels(s, 0.0).n_span == 4
    # a CAERO5 with dihedral: the error names the CAERO5, the points and the rule
    dihedral = [[0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.2, 0.3, 0.03], [0.0, 0.3, 0.03]]
    s = build_structure(replace(bulk, aero=(deck_strips(dihedral, [0, 1], eid=9),)),
                        replace(settings, aero=use_deck))
    with pytest.raises(ConfigError, match=r"^\[model.aero\] use_deck: CAERO5 9: corners "
                                          r"\[\[0.0, 0.0, 0.0\], .*\] mm .*one plane z = const "
                                          r"\(dihedral and twist are not supported\): z of "
                                          r"points 1-4 = \[0, 0, 30, 30\] mm"):
        aero_panels(s, 0.0)
    bad = build_structure(replace(bulk, aero=(deck_strips(swept, [0.0, 0.7, 0.5, 1.0]),)),
                          replace(settings, aero=use_deck))
    with pytest.raises(ConfigError, match=r"CAERO5 7 strips \(NSPAN or the AEFACT of LSPAN\): "
                                          r"span_fractions must increase from 0 to 1"):
        aero_panels(bad, 0.0)


# --- piston theory on swept planforms --------------------------------------------------------


def gauss_over(planform, n=6):
    """Gauss-Legendre points (n^2, 2) and weights (n^2,) [m^2] over a trapezoid: x = x_le(eta)
    + c(eta) xi, y = y_root + eta (y_tip - y_root), dA = c(eta) |span| d xi d eta (exact for
    polynomials of degree < 2 n - 1 in xi and < 2 n - 2 in eta)."""
    t, w = np.polynomial.legendre.leggauss(n)
    t, w = 0.5 * (t + 1.0), 0.5 * w
    xi, eta = (g.ravel() for g in np.meshgrid(t, t, indexing="ij"))
    weight = np.outer(w, w).ravel()
    c = planform.corners_m
    x_le = c[0, 0] + eta * (c[3, 0] - c[0, 0])
    chord = (c[1, 0] - c[0, 0]) + eta * ((c[2, 0] - c[3, 0]) - (c[1, 0] - c[0, 0]))
    y = c[0, 1] + eta * (c[3, 1] - c[0, 1])
    return np.column_stack([x_le + chord * xi, y]), weight * chord * abs(c[3, 1] - c[0, 1])


def grid_over(planform, n_chord, n_span):
    """Structural points on a grid of chord fractions and span fractions over the planform."""
    c = planform.corners_m
    xi, eta = (g.ravel() for g in np.meshgrid(np.linspace(0, 1, n_chord),
                                              np.linspace(0, 1, n_span), indexing="ij"))
    x_le = c[0, 0] + eta * (c[3, 0] - c[0, 0])
    chord = (c[1, 0] - c[0, 0]) + eta * ((c[2, 0] - c[3, 0]) - (c[1, 0] - c[0, 0]))
    return np.column_stack([x_le + chord * xi, c[0, 1] + eta * (c[3, 1] - c[0, 1]),
                            np.zeros(xi.size)])


def test_piston_matrices_of_a_swept_tapered_planform_against_quadrature():
    """Linear fields 1, x, y (the spline reproduces them exactly): the panels' K_a is the
    quadrature's to round-off (linear integrands and the area centroids; the vertex means
    would be off on tapered panels), C_a (quadratic integrands) converges as 1 / n^2."""
    planform = TrapezoidPlanform(PLANFORMS["swept_tapered"])
    pts = grid_over(planform, 6, 5)

    def fields(xy):
        return np.column_stack([np.ones(len(xy)), xy[:, 0] - 0.5, xy[:, 1] - 1.0])

    slopes = np.array([0.0, 1.0, 0.0])  # d/dx of the fields
    q, wq = gauss_over(planform)
    k_ref = (fields(q) * wq[:, None]).T @ np.tile(slopes, (wq.size, 1))  # int w_i dw_j/dx dA
    c_ref = (fields(q) * wq[:, None]).T @ fields(q)                        # int w_i w_j dA
    rho, a, u = 0.3, 300.0, 1500.0
    errors = []
    for n in (8, 16):
        panels = build_trapezoid_panels(planform, flat, n, n, "uniform")
        aero = piston_aerodynamics(panels, pts, fields(pts), theory=PistonTheory(faces="both"))
        k_a, c_a = aero.matrices(rho, a, u)
        np.testing.assert_allclose(k_a / (2 * rho * a * u), k_ref, rtol=1e-11, atol=1e-11)
        errors.append(np.abs(c_a / (2 * rho * a) - c_ref).max() / np.abs(c_ref).max())
        vertex = panels.corners_m.mean(axis=1)[:, :2]
        vertex_k = (fields(vertex) * panels.areas_m2[:, None]).T @ np.tile(slopes,
                                                                           (len(vertex), 1))
        assert np.abs(vertex_k - k_ref).max() > 1e-6  # the centroid, not the vertex mean
    assert errors[0] < 3e-3 and 3.9 < errors[0] / errors[1] < 4.1  # 2.93e-3, 7.32e-4


SWEEP_M, SPAN_M = 0.4, 0.6


def sheared_section(section, sweep_m):
    """The typical section on a parallelogram: the rectangle [0, 2b] x [0, span] sheared by
    ``sweep_m`` along +x at the tip, the elastic axis swept with it. Its (h, alpha) mode shapes
    are the rectangle's at the unsheared x - sweep y / span."""
    b, s = section.semichord_m, section.span_m
    planform = TrapezoidPlanform([[0, 0, 0], [2 * b, 0, 0], [2 * b + sweep_m, s, 0],
                                  [sweep_m, s, 0]])

    def w_gh(xy):
        x0 = xy[:, 0] - sweep_m * xy[:, 1] / s
        return np.column_stack([-np.ones(len(xy)), -(x0 - section.elastic_axis_x_m)])

    return planform, w_gh


def quadrature_flutter_speed(section, planform, w_gh, sound_mps, damping):
    """The flutter speed of M q'' + C_a q' + (K + K_a) q = 0 in (h, alpha), K_a = 2 rho a U
    int phi_i dphi_j/dx dA and C_a = 2 rho a int phi_i phi_j dA integrated over the planform by
    Gauss quadrature (piston theory, both faces, F = 1): independent of the panels, the spline
    and the flutter solvers. Undamped: the coalescence, where the discriminant of
    det(K + K_a - omega^2 M), quadratic in U, vanishes; damped: where max Re p crosses 0."""
    q, wq = gauss_over(planform)
    phi = w_gh(q)
    dphi = (w_gh(q + [1e-3, 0.0]) - w_gh(q - [1e-3, 0.0])) / 2e-3  # linear: exact
    rho = section.density_kgm3
    k1 = 2.0 * rho * sound_mps * (phi * wq[:, None]).T @ dphi   # K_a per unit U
    c_a = 2.0 * rho * sound_mps * (phi * wq[:, None]).T @ phi
    m, k = section.mass_hh(), section.stiffness_hh()
    if not damping:
        # omega^2 are the eigenvalues of A + U B (A = M^-1 K, B = M^-1 k1): real while
        # tr^2 - 4 det >= 0, with tr = t0 + U t1, det = d0 + U d1 + U^2 d2 (2 x 2)
        a, b = np.linalg.solve(m, k), np.linalg.solve(m, k1)
        t0, t1 = np.trace(a), np.trace(b)
        d0, d2 = np.linalg.det(a), np.linalg.det(b)
        d1 = a[0, 0] * b[1, 1] + a[1, 1] * b[0, 0] - a[0, 1] * b[1, 0] - a[1, 0] * b[0, 1]
        roots = np.roots([t1 ** 2 - 4 * d2, 2 * t0 * t1 - 4 * d1, t0 ** 2 - 4 * d0])
        return min(r.real for r in roots if abs(r.imag) < 1e-9 * abs(r) and r.real > 0)

    def max_real(u):
        inv = np.linalg.inv(m)
        a = np.block([[np.zeros((2, 2)), np.eye(2)], [-inv @ (k + u * k1), -inv @ c_a]])
        return np.linalg.eigvals(a).real.max()

    speeds = np.linspace(10.0, 6000.0, 600)
    g = np.array([max_real(u) for u in speeds])
    i = int(np.flatnonzero(g > 0.0)[0])
    return brentq(max_real, speeds[i - 1], speeds[i], xtol=1e-10)


@pytest.mark.parametrize("damping, tolerance", [(False, 1e-9), (True, 2e-6)])
def test_sweep_leaves_the_flutter_of_a_sheared_typical_section_unchanged(damping, tolerance):
    """Strip piston theory in the flow direction sees only dw/dx along +x and the area: shearing
    the planform and the modes streamwise (the elastic axis swept with the planform) keeps every
    generalised force, so the swept section flutters at the rectangle's closed-form speed. The
    telewing chain on the parallelogram (grid points, trapezoid panels, spline, piston theory,
    p-method, refinement) against the quadrature over the parallelogram and the closed form;
    with damping the panels' centroid rule leaves 1 / (n^2 (1 + 3 a^2)) in the pitch damping
    (as on the rectangle, tests/flutter/test_typical_section.py)."""
    sound = 300.0
    sec = typical_section(0.5, 0.15, 0.2, 0.25, 0.5, 50.0, 50.0, density_kgm3=0.0889,
                          span_m=SPAN_M)
    closed = typical_section_boundary(sec, sound, include_damping=damping).flutter_speed_mps
    planform, w_gh = sheared_section(sec, SWEEP_M)
    quad = quadrature_flutter_speed(sec, planform, w_gh, sound, damping)
    rect_quad = quadrature_flutter_speed(sec, *sheared_section(sec, 0.0), sound, damping)
    assert quad == pytest.approx(closed, rel=1e-9) and rect_quad == pytest.approx(quad, rel=1e-12)

    pts = grid_over(planform, 5, 3)
    basis = ModalBasis.from_matrices(pts, w_gh(pts), sec.mass_hh(), sec.stiffness_hh())
    panels = build_trapezoid_panels(planform, flat, 2, 200, "uniform")
    system = flutter_system(basis, panels, theory=PistonTheory(faces="both",
                                                               include_damping=damping),
                            density_kgm3=sec.density_kgm3, sound_speed_mps=sound)
    result = flutter_method("p").solve(system, np.linspace(10.0, 6000.0, 120), warn=False)
    points = refine_flutter_points(find_flutter_points(result), result, system)
    assert points.flutter_speed_mps == pytest.approx(quad, rel=tolerance)
    assert set(points.participating_modes()) == {0, 1}


def test_the_user_path_flutters_a_swept_planform_like_the_quadrature(parts):
    """structure_flutter on the example plate with a swept parallelogram over it (root chord
    0-100 mm, tip chord 100-200 mm at 300 mm: 18.4 deg of sweep) and the sheared section's two
    modes as the plate's u_z: the spline points over the parallelogram, its panels, the air at
    12 km and the method of [model.flutter] give the quadrature's undamped flutter speed."""
    bulk, settings = parts
    corners = [[0, 0, 0], [100, 0, 0], [200, 300, 0], [100, 300, 0]]
    flutter = replace(settings.flutter, aero_damping=False, chordwise_spacing="uniform")
    probe = build_structure(bulk, replace(settings, aero=replace(
        settings.aero, corners_m=1e-3 * np.asarray(corners, float), n_chord=4, n_span=3),
        flutter=flutter))
    air = air_state(probe)
    sec = typical_section(0.05, 0.15, 0.2, 0.25, 0.5, 50.0, 40.0,
                          density_kgm3=air.density_kgm3, span_m=0.3)
    planform, w_gh = sheared_section(sec, 0.1)
    assert np.allclose(planform.corners_m, 1e-3 * np.asarray(corners, float))
    quad = quadrature_flutter_speed(sec, planform, w_gh, air.sound_speed_mps, False)
    s = build_structure(bulk, replace(probe.settings, flutter=replace(
        flutter, speed_min_mps=0.5 * quad, speed_max_mps=1.5 * quad, n_speeds=21)))
    state = s.at_position(0.0)
    omega2, x_hh = scipy.linalg.eigh(sec.stiffness_hh(), sec.mass_hh())  # x^T M x = I
    phi = np.zeros((state.dofmap.n_dofs, 2))
    nodes = np.arange(state.mesh.nodes_m.shape[0])
    phi[state.dofmap.index[nodes, 2]] = w_gh(state.mesh.nodes_m[nodes, :2]) @ x_hh
    modes = ModalSolution(np.sqrt(omega2) / (2 * np.pi), omega2, phi, 0, True, "dense")
    f = structure_flutter(state, modes)
    shells = np.intersect1d(s.shell_nodes(), s.moving_nodes)
    x_mm, y_mm = np.round(1e3 * state.mesh.nodes_m[shells, :2]).T
    over = (y_mm >= 0) & (y_mm <= 300) & (3 * x_mm >= y_mm) & (3 * x_mm <= y_mm + 300)
    got = f.basis.points_m[np.lexsort(f.basis.points_m[:, :2].T)]
    want = state.mesh.nodes_m[shells[over]]
    np.testing.assert_array_equal(got, want[np.lexsort(want[:, :2].T)])
    assert f.panels.areas_m2.sum() == pytest.approx(0.1 * 0.3, rel=1e-13)
    assert f.points.flutter_speed_mps == pytest.approx(quad, rel=1e-9)
