"""Topology and node counts of the wing section and span, derived from the settings (no gmsh).

The section (plane y = const) is cut at six chordwise stations: leading edge, front spar,
actuator front face, actuator rear face, rear spar, trailing edge. The span is cut at the rib
stations and at the actuator's end. Every curve of the section and every spanwise line of a bay
gets a node count from its length and the element size of the part it bounds; opposite sides of
every four-sided patch get equal counts, which makes the skins, spars and actuator parts
structured (transfinite) and conforming.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .settings import WingSettings

#: Chordwise station names, leading edge to trailing edge.
STATIONS = ("le", "front_spar", "actuator_front", "actuator_rear", "rear_spar", "te")
#: Index of the chord interval covered by the actuator (between actuator_front and _rear).
ACTUATOR_INTERVAL = 2


def node_count(length_m: float, size_m: float, minimum: int = 2) -> int:
    """Nodes on a line of ``length_m`` [m] for a target element size ``size_m`` [m].

    Elements may exceed the target size by 0.1 % (so that a 60.01 mm arc at 15 mm gets four
    elements, not five).
    """
    return max(minimum, math.ceil(length_m / size_m - 1e-3) + 1)


def _odd(count: int) -> int:
    """``count`` rounded up to an odd number of nodes (an even number of elements)."""
    return count + 1 - count % 2


@dataclass(frozen=True)
class WingLayout:
    """Stations, rib placement and node counts of the wing mesh.

    Attributes
    ----------
    chord_x_m : ndarray, shape (6,)
        Abscissae of the chordwise stations :data:`STATIONS` [m].
    upper_xz_m, lower_xz_m : ndarray, shape (6, 2)
        Surface points of the upper and lower contour at the stations [m].
    span_y_m : ndarray, shape (n_stations,)
        Wing-local y of the section stations [m], from 0 to the span.
    is_rib : ndarray of bool, shape (n_stations,)
        Whether a rib lies at the station.
    rib_cut : ndarray of bool, shape (n_stations,)
        Whether that rib is cut out around the actuator (stations within its length).
    actuator_bay : ndarray of bool, shape (n_stations - 1,)
        Whether the upper and lower actuator parts fill the bay.
    chord_counts : tuple of int
        Nodes per chordwise interval (5 intervals; interval 2 is the actuator's).
    span_counts : tuple of int
        Nodes per spanwise bay.
    spar_counts : tuple of int
        Nodes on the front and rear spar web height (odd: a node at mid-height).
    actuator_counts : tuple of int
        Nodes on the vertical edges of the lower part, the middle slot and the upper part.
    te_count : int
        Nodes on the trailing-edge web height (open trailing edge only).
    middle_counts : tuple of int
        Nodes of the middle part along x, Y and z.
    """

    chord_x_m: np.ndarray
    upper_xz_m: np.ndarray
    lower_xz_m: np.ndarray
    span_y_m: np.ndarray
    is_rib: np.ndarray
    rib_cut: np.ndarray
    actuator_bay: np.ndarray
    chord_counts: tuple[int, ...]
    span_counts: tuple[int, ...]
    spar_counts: tuple[int, int]
    actuator_counts: tuple[int, int, int]
    te_count: int
    middle_counts: tuple[int, int, int]


def span_stations(settings: WingSettings) -> tuple[np.ndarray, np.ndarray]:
    """Wing-local y of the section stations [m] and whether each carries a rib."""
    g = settings.geometry
    n_pitch = math.floor(g.span_m / g.rib_pitch_m + 1e-9)
    ribs = [k * g.rib_pitch_m for k in range(n_pitch + 1)]
    if g.span_m - ribs[-1] > 1e-9:
        ribs.append(g.span_m)
    ys = sorted(set(np.round(ribs + [g.actuator_length_m], 12)))
    ys = np.array(ys, dtype=float)
    ribs_arr = np.array(ribs)
    is_rib = np.array([np.min(np.abs(ribs_arr - y)) < 1e-9 for y in ys])
    return ys, is_rib


def build_layout(settings: WingSettings) -> WingLayout:
    """Stations, rib placement and node counts for ``settings``.

    Raises
    ------
    ValueError
        If the middle part's contact mesh would match the wing side's (equal node spacings in
        both directions), which would defeat the non-matching interfaces of the method.
    """
    g, m = settings.geometry, settings.mesh
    af = g.airfoil
    c = g.chord_m
    xa0, xa1 = g.actuator_x_range_m
    x = np.array([0.0, g.front_spar_x_over_c * c, xa0, xa1, g.rear_spar_x_over_c * c, c])
    upper = np.zeros((6, 2))
    lower = np.zeros((6, 2))
    for k, xk in enumerate(x):
        if k in (0, 5):  # leading and trailing edge: the ends of the camber-line parameter
            upper[k] = np.array(af.upper(xk)).ravel()
            lower[k] = np.array(af.lower(xk)).ravel()
        else:
            upper[k] = xk, float(af.z_at(xk, "upper"))
            lower[k] = xk, float(af.z_at(xk, "lower"))

    # camber-line stations of the surface points (the ends are x = 0 and x = c on both sides)
    st = {side: np.array([0.0, *af.station_at(x[1:5], side), c]) for side in ("upper", "lower")}
    chord_counts = []
    for k in range(5):
        arc = max(af.arc_length(st[side][k], st[side][k + 1], side) for side in st)
        size = m.actuator_element_size_m if k == ACTUATOR_INTERVAL else m.shell_element_size_m
        chord_counts.append(node_count(arc, size))

    ys, is_rib = span_stations(settings)
    bays_mid = 0.5 * (ys[1:] + ys[:-1])
    actuator_bay = bays_mid < g.actuator_length_m
    rib_cut = is_rib & (ys <= g.actuator_length_m + 1e-9)
    span_counts = tuple(node_count(d, m.span_element_size_m) for d in np.diff(ys))

    # an even number of elements on each spar web puts a node at its mid-height, where the
    # chordwise guide of the supports acts (docs/geometry.md)
    spar_counts = tuple(_odd(node_count(upper[k, 1] - lower[k, 1], m.shell_element_size_m))
                        for k in (1, 4))
    h_up = max(upper[2, 1], upper[3, 1]) - g.middle_part_z_max_m
    h_low = g.middle_part_z_min_m - min(lower[2, 1], lower[3, 1])
    h_mid = g.middle_part_z_max_m - g.middle_part_z_min_m
    size = m.actuator_element_size_m
    actuator_counts = (node_count(h_low, size), node_count(h_mid, size), node_count(h_up, size))
    te_count = node_count(float(np.hypot(*(upper[5] - lower[5]))), m.shell_element_size_m)
    middle_counts = (node_count(g.actuator_width_m, m.middle_element_size_m),
                     node_count(g.middle_part_length_m, m.middle_span_element_size_m),
                     node_count(h_mid, m.middle_element_size_m))

    layout = WingLayout(x, upper, lower, ys, is_rib, rib_cut, actuator_bay, tuple(chord_counts),
                        span_counts, spar_counts, actuator_counts, te_count, middle_counts)
    _check_non_matching(layout, settings)
    return layout


def _check_non_matching(layout: WingLayout, settings: WingSettings) -> None:
    g = settings.geometry
    w = g.actuator_width_m
    dx_wing = w / (layout.chord_counts[ACTUATOR_INTERVAL] - 1)
    dx_mid = w / (layout.middle_counts[0] - 1)
    dy = np.diff(layout.span_y_m)[layout.actuator_bay]
    ny = np.asarray(layout.span_counts)[layout.actuator_bay]
    dy_wing = dy / (ny - 1)
    dy_mid = g.middle_part_length_m / (layout.middle_counts[1] - 1)
    if abs(dx_wing - dx_mid) < 1e-9 and np.all(np.abs(dy_wing - dy_mid) < 1e-9):
        raise ValueError(
            "MeshSettings: middle_element_size_m / middle_span_element_size_m give the same node "
            f"spacing ({1e3 * dx_mid:g} mm x {1e3 * dy_mid:g} mm) as the upper and lower parts' "
            "contact faces; the contact meshes must not match: choose different sizes")
