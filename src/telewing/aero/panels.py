"""Flat aerodynamic panels for piston theory.

:func:`build_panels` covers the wing's rectangular planform on its plane of symmetry (z = 0):
chordwise from the leading edge at ``x_le_m`` over one chord, spanwise over a given interval (for
the telescopic wing, the part of the span outside the fuselage, docs/method.md §7).
:func:`build_trapezoid_panels` covers a :class:`TrapezoidPlanform`, four corner points as on a
CAERO5 / CAERO1 with both chords along the flow +x in a plane z = const (sweep and taper): each
spanwise strip is a trapezoid whose chordwise divisions are the same fractions of the local
chord (docs/structure.md, "[model.aero]"); on a rectangle it gives :func:`build_panels`' panels.
Each panel carries the local airfoil slopes that set the steady state about which piston theory
is linearised.

Panel numbering: ``k = i_span * n_chord + i_chord``, chordwise fastest, leading edge first,
spanwise from the smaller y.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .airfoil import Naca4


@dataclass(frozen=True)
class AeroPanels:
    """A set of flat quadrilateral aerodynamic panels in a plane z = const (z = 0 for the wing).

    Attributes
    ----------
    corners_m : ndarray, shape (n_panels, 4, 3)
        Corner coordinates [m], counter-clockwise seen from +z (normal +z): (x0, y0), (x1, y0),
        (x1', y1), (x0', y1) with y0 < y1, the edges 1-2 and 4-3 along +x (the flow); x0' = x0,
        x1' = x1 on a rectangle (:func:`build_panels`), shifted by the sweep and scaled by the
        taper on a trapezoid (:func:`build_trapezoid_panels`).
    centroids_m : ndarray, shape (n_panels, 3)
        Panel area centroids [m]: the points where displacement and slope are taken and the
        panel force acts.
    areas_m2 : ndarray, shape (n_panels,)
        Panel areas [m^2].
    chord_fraction : ndarray, shape (n_panels,)
        Chordwise station x/c of the centroid on the local chord through it.
    thickness_slope : ndarray, shape (n_panels,)
        Airfoil half-thickness slope g' = d(y_t)/dx at the panel (dimensionless).
    camber_slope : ndarray, shape (n_panels,)
        Mean-line slope d(y_c)/dx at the panel (dimensionless).
    n_span, n_chord : int
        Panel counts spanwise and chordwise.
    """

    corners_m: np.ndarray
    centroids_m: np.ndarray
    areas_m2: np.ndarray
    chord_fraction: np.ndarray
    thickness_slope: np.ndarray
    camber_slope: np.ndarray
    n_span: int
    n_chord: int

    @property
    def n_panels(self) -> int:
        return self.areas_m2.size


def chordwise_stations(n_chord: int, spacing="cosine") -> np.ndarray:
    """Chordwise panel edges as fractions of the chord, from 0 (leading edge) to 1.

    Parameters
    ----------
    n_chord : int
        Number of chordwise panels (>= 1).
    spacing : {"cosine", "uniform"} or array_like, shape (n_chord + 1,)
        ``"cosine"`` (default): half-cosine spacing x_i / c = 1 - cos(pi i / (2 n)), dense at the
        leading edge where the thickness slope varies fastest, coarse at the trailing edge.
        ``"uniform"``: equal panels. An array gives the edges directly (increasing, 0 to 1).

    Returns
    -------
    ndarray, shape (n_chord + 1,)
    """
    if int(n_chord) < 1:
        raise ValueError(f"n_chord must be >= 1; got {n_chord}")
    i = np.arange(n_chord + 1) / n_chord
    if isinstance(spacing, str):
        if spacing == "cosine":
            edges = 1.0 - np.cos(0.5 * np.pi * i)
        elif spacing == "uniform":
            edges = i
        else:
            raise ValueError(f"spacing must be 'cosine', 'uniform' or an array; got {spacing!r}")
        edges[-1] = 1.0
        return edges
    edges = np.asarray(spacing, dtype=float)
    if (edges.shape != (n_chord + 1,) or edges[0] != 0.0 or edges[-1] != 1.0
            or np.any(np.diff(edges) <= 0.0)):
        raise ValueError("spacing array must increase from 0 to 1 with n_chord + 1 entries")
    return edges


AirfoilSlopes = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class WingPlanform:
    """The rectangular planform that carries the panels (the exposed wing).

    Attributes
    ----------
    span_start_m, span_end_m : float
        Spanwise interval [m] of the exposed wing (for the telescopic wing at extension e:
        [max(e - 3, 0), e] in metres, docs/method.md §2-7).
    chord_m : float
        Chord [m].
    x_le_m : float
        Leading-edge x [m].
    airfoil : str
        NACA 4-digit code (default ``"0012"``).
    """

    span_start_m: float
    span_end_m: float
    chord_m: float
    x_le_m: float = 0.0
    airfoil: str = "0012"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.span_start_m) and np.isfinite(self.span_end_m)
                and self.span_end_m > self.span_start_m):
            raise ValueError(
                f"span interval must have span_end_m > span_start_m; got "
                f"[{self.span_start_m}, {self.span_end_m}]")
        if not self.chord_m > 0.0:
            raise ValueError(f"chord_m must be > 0; got {self.chord_m}")
        Naca4.from_code(self.airfoil)

    def panels(self, n_span: int = 40, n_chord: int = 15, spacing="cosine",
               slopes: str = "mean") -> AeroPanels:
        """The panels of this planform (see :func:`build_panels`)."""
        return build_panels(self.span_start_m, self.span_end_m, self.chord_m, self.airfoil,
                            n_span, n_chord, spacing, self.x_le_m, slopes)


def build_panels(
    span_start_m: float,
    span_end_m: float,
    chord_m: float,
    airfoil: Naca4 | str | AirfoilSlopes = "0012",
    n_span: int = 40,
    n_chord: int = 15,
    spacing="cosine",
    x_le_m: float = 0.0,
    slopes: str = "mean",
) -> AeroPanels:
    """Panels on z = 0 over ``span_start_m <= y <= span_end_m`` and one chord.

    Parameters
    ----------
    span_start_m, span_end_m : float
        Spanwise interval [m] (uniform spanwise panels), ``span_end_m > span_start_m``.
    chord_m : float
        Chord [m], > 0.
    airfoil : Naca4, str or callable
        The section: a :class:`~telewing.aero.airfoil.Naca4`, a 4-digit code (default ``"0012"``)
        or a callable ``f(x_c) -> (thickness_slope, camber_slope)`` evaluated at the centroids.
    n_span, n_chord : int
        Panel counts (defaults 40 x 15, docs/method.md §7).
    spacing : see :func:`chordwise_stations`
    x_le_m : float
        Leading-edge x [m].
    slopes : {"mean", "centroid"}
        ``"mean"`` (default): the slopes of a NACA section are the mean over the panel's chordwise
        extent, (y(x1) - y(x0)) / (x1 - x0), i.e. the slope of the panel's chord line; this equals
        the centroid slope to O(dx^2) and stays finite on the leading-edge panel, where the
        thickness slope has an integrable 1/sqrt(x) singularity. ``"centroid"``: the analytic slope
        at the centroid. A callable airfoil is always evaluated at the centroids.

    Returns
    -------
    AeroPanels
    """
    if not np.isfinite(span_start_m) or not np.isfinite(span_end_m) or span_end_m <= span_start_m:
        raise ValueError(
            f"span interval must have span_end_m > span_start_m; got [{span_start_m}, {span_end_m}]"
        )
    if not chord_m > 0.0:
        raise ValueError(f"chord_m must be > 0; got {chord_m}")
    if int(n_span) < 1:
        raise ValueError(f"n_span must be >= 1; got {n_span}")
    if slopes not in ("mean", "centroid"):
        raise ValueError(f"slopes must be 'mean' or 'centroid'; got {slopes!r}")
    n_span, n_chord = int(n_span), int(n_chord)
    xc = chordwise_stations(n_chord, spacing)
    y_edges = np.linspace(span_start_m, span_end_m, n_span + 1)
    x_edges = x_le_m + chord_m * xc

    iy, ix = np.meshgrid(np.arange(n_span), np.arange(n_chord), indexing="ij")
    iy, ix = iy.ravel(), ix.ravel()
    x0, x1 = x_edges[ix], x_edges[ix + 1]
    y0, y1 = y_edges[iy], y_edges[iy + 1]
    zeros = np.zeros_like(x0)
    corners = np.stack(
        [np.stack([x0, y0, zeros], -1), np.stack([x1, y0, zeros], -1),
         np.stack([x1, y1, zeros], -1), np.stack([x0, y1, zeros], -1)], axis=1)
    centroids = corners.mean(axis=1)
    areas = (x1 - x0) * (y1 - y0)
    frac = 0.5 * (xc[ix] + xc[ix + 1])
    g_thick, g_camber = _section_slopes(airfoil, xc, ix, frac, slopes)
    return AeroPanels(
        corners_m=corners,
        centroids_m=centroids,
        areas_m2=areas,
        chord_fraction=frac,
        thickness_slope=g_thick,
        camber_slope=g_camber,
        n_span=n_span,
        n_chord=n_chord,
    )


def _section_slopes(airfoil, xc: np.ndarray, ix: np.ndarray, frac: np.ndarray,
                    slopes: str) -> tuple[np.ndarray, np.ndarray]:
    """Thickness and camber slopes (n_panels,) of the panels with chordwise index ``ix``
    between the chord fractions ``xc`` (n_chord + 1,), centroid fractions ``frac`` (see
    :func:`build_panels`, ``airfoil`` and ``slopes``)."""
    if isinstance(airfoil, str):
        airfoil = Naca4.from_code(airfoil)
    if isinstance(airfoil, Naca4):
        if slopes == "mean":
            strip_t = np.diff(airfoil.half_thickness(xc)) / np.diff(xc)
            strip_c = np.diff(airfoil.camber(xc)) / np.diff(xc)
            g_thick, g_camber = strip_t[ix], strip_c[ix]
        else:
            g_thick = airfoil.half_thickness_slope(frac)
            g_camber = airfoil.camber_slope(frac)
    else:
        g_thick, g_camber = (np.broadcast_to(np.asarray(v, dtype=float), frac.shape).copy()
                             for v in airfoil(frac))
    return np.asarray(g_thick, dtype=float), np.asarray(g_camber, dtype=float)


#: Tolerance of the planform checks of :class:`TrapezoidPlanform` (chords along x, one plane,
#: non-zero lengths) and of :meth:`TrapezoidPlanform.contains` [m].
PLANFORM_TOL_M = 1e-9

#: The corner points' order, named in the planform's messages.
CORNER_ORDER = ("points 1-4 as on a CAERO5: 1 leading edge root, 2 trailing edge root, "
                "3 trailing edge tip, 4 leading edge tip")


def _mm(value: float) -> str:
    return f"{1e3 * float(value):.9g}"


def planform_problems(corners_m, tol_m: float = PLANFORM_TOL_M) -> list[str]:
    """The rules a planform's corner points break (empty when it is a valid trapezoid).

    The rules (docs/structure.md, "[model.aero]"): the four points lie in one plane z = const
    (no dihedral or twist); the root chord 1-2 and the tip chord 4-3 run along +x, the flow
    (equal y), with positive lengths; the two chords lie at different y. A planform that keeps
    them is a convex trapezoid, so it cannot cross itself: a chord of negative length is what
    points out of order give (the outline 1-2-3-4 then crosses itself when one chord is
    reversed).

    Parameters
    ----------
    corners_m : array_like, shape (4, 3)
        Points 1-4 [m] (1 leading edge root, 2 trailing edge root, 3 trailing edge tip, 4
        leading edge tip).
    tol_m : float
        Absolute tolerance [m] of "equal" and "positive".

    Returns
    -------
    list of str
        One sentence per broken rule, lengths in mm.
    """
    c = np.asarray(corners_m, dtype=float)
    if c.shape != (4, 3):
        return [f"the planform needs 4 points [x, y, z]; got shape {c.shape}"]
    if not np.all(np.isfinite(c)):
        return ["the corner points must be finite"]
    problems = []
    if np.ptp(c[:, 2]) > tol_m:
        problems.append("the four points must lie in one plane z = const (dihedral and twist "
                        "are not supported): z of points 1-4 = "
                        f"[{', '.join(_mm(z) for z in c[:, 2])}] mm")
    lengths = {}
    for name, i, j in (("root chord 1-2", 0, 1), ("tip chord 4-3", 3, 2)):
        dy = c[j, 1] - c[i, 1]
        if abs(dy) > tol_m:
            problems.append(f"the {name} must run along +x, the flow (y{j + 1} = y{i + 1}): "
                            f"y{j + 1} - y{i + 1} = {_mm(dy)} mm")
        lengths[name] = length = c[j, 0] - c[i, 0]
        if length <= tol_m:
            why = ("zero" if abs(length) <= tol_m else
                   f"negative: point {j + 1} lies ahead of point {i + 1}")
            problems.append(f"the {name} must have a positive length along +x (point {j + 1} "
                            f"aft of point {i + 1}): x{j + 1} - x{i + 1} = {_mm(length)} mm "
                            f"({why})")
    reversed_ = [k for k, v in lengths.items() if v < -tol_m]
    if len(reversed_) == 1:
        problems.append(f"with the {reversed_[0]} reversed the outline 1-2-3-4 crosses itself "
                        f"(edges 2-3 and 4-1 intersect): the points are out of order")
    if abs(c[3, 1] - c[0, 1]) <= tol_m:
        problems.append(f"the tip chord 4-3 must lie at another y than the root chord 1-2: "
                        f"y4 - y1 = {_mm(c[3, 1] - c[0, 1])} mm (no span)")
    return problems


@dataclass(frozen=True, eq=False)
class TrapezoidPlanform:
    """A planform with both chords along the flow +x in a plane z = const (CAERO5 / CAERO1).

    The root chord runs from point 1 to point 2 at y = y1, the tip chord from point 4 to point 3
    at y = y4; between them the leading edge and the chord vary linearly with y, which allows
    sweep (x4 != x1) and taper (x3 - x4 != x2 - x1). y4 may be below y1 (a surface along -y).

    Attributes
    ----------
    corners_m : ndarray, shape (4, 3)
        Points 1-4 [m]: 1 leading edge root, 2 trailing edge root, 3 trailing edge tip, 4 leading
        edge tip (read-only copy).

    Raises
    ------
    ValueError
        For points that break a rule of :func:`planform_problems`, naming the points (mm) and
        every rule broken.
    """

    corners_m: np.ndarray

    def __post_init__(self) -> None:
        c = np.array(self.corners_m, dtype=float)
        problems = planform_problems(c)
        if problems:
            shown = (np.round(1e3 * c, 9).tolist() if c.shape == (4, 3) else
                     np.asarray(self.corners_m).tolist())
            raise ValueError(f"corners {shown} mm ({CORNER_ORDER}): " + "; ".join(problems))
        c.setflags(write=False)
        object.__setattr__(self, "corners_m", c)

    @property
    def root_y_m(self) -> float:
        """y of the root chord (points 1, 2) [m]."""
        return float(self.corners_m[0, 1])

    @property
    def tip_y_m(self) -> float:
        """y of the tip chord (points 4, 3) [m]."""
        return float(self.corners_m[3, 1])

    @property
    def z_m(self) -> float:
        """z of the plane [m] (point 1's)."""
        return float(self.corners_m[0, 2])

    @property
    def root_chord_m(self) -> float:
        """x2 - x1 [m], > 0."""
        return float(self.corners_m[1, 0] - self.corners_m[0, 0])

    @property
    def tip_chord_m(self) -> float:
        """x3 - x4 [m], > 0."""
        return float(self.corners_m[2, 0] - self.corners_m[3, 0])

    @property
    def sweep_m(self) -> float:
        """Leading-edge offset x4 - x1 of the tip against the root [m] (0: unswept)."""
        return float(self.corners_m[3, 0] - self.corners_m[0, 0])

    @property
    def span_m(self) -> float:
        """|y4 - y1| [m], > 0."""
        return abs(self.tip_y_m - self.root_y_m)

    @property
    def area_m2(self) -> float:
        """(root chord + tip chord) span / 2 [m^2]."""
        return 0.5 * (self.root_chord_m + self.tip_chord_m) * self.span_m

    def leading_edge_and_chord(self, y_m) -> tuple[np.ndarray, np.ndarray]:
        """Leading-edge x [m] and chord [m] at spanwise stations ``y_m`` (shape (n,)), linear in
        y between the root and the tip (extrapolated outside)."""
        c = self.corners_m
        s = (np.asarray(y_m, dtype=float) - self.root_y_m) / (self.tip_y_m - self.root_y_m)
        x_le = c[0, 0] + s * (c[3, 0] - c[0, 0])
        chord = self.root_chord_m + s * (self.tip_chord_m - self.root_chord_m)
        return x_le, chord

    def contains(self, points_m, tol_m: float = PLANFORM_TOL_M) -> np.ndarray:
        """Which points lie over the planform (their (x, y) within ``tol_m`` [m] of it).

        Parameters
        ----------
        points_m : array_like, shape (n, 2 or 3)
            Points [m]; z is not used.
        tol_m : float
            Tolerance [m], in y and, at the point's y, in x.

        Returns
        -------
        ndarray of bool, shape (n,)
        """
        xy = np.asarray(points_m, dtype=float)[:, :2]
        lo, hi = sorted((self.root_y_m, self.tip_y_m))
        y = np.clip(xy[:, 1], lo, hi)
        x_le, chord = self.leading_edge_and_chord(y)
        return ((xy[:, 1] >= lo - tol_m) & (xy[:, 1] <= hi + tol_m)
                & (xy[:, 0] >= x_le - tol_m) & (xy[:, 0] <= x_le + chord + tol_m))


def build_trapezoid_panels(
    planform: TrapezoidPlanform,
    airfoil: Naca4 | str | AirfoilSlopes = "0012",
    n_span: int = 40,
    n_chord: int = 15,
    spacing="cosine",
    span_fractions=None,
    slopes: str = "mean",
) -> AeroPanels:
    """Panels over a trapezoidal planform: spanwise strips, chordwise fractions of the local chord.

    Strip edges are lines y = const; on each the chordwise panel edges are
    x = x_le(y) + c(y) x_i / c (the fractions of :func:`chordwise_stations`), so every panel
    is a trapezoid with its two parallel sides along the flow +x and every panel of a chordwise
    row spans the same fractions [x_i, x_i+1] of the local chord. Vectorised over all panels.

    Per panel (what piston theory and the spline need,
    :func:`telewing.aero.gaf.piston_aerodynamics`):

    - area: the exact trapezoid area (l0 + l1) (y1 - y0) / 2 of the side lengths l0, l1 at y0,
      y1, so the areas sum to the planform's (c_root + c_tip) span / 2;
    - centroid: the area centroid (the vertex mean moved along the line joining the sides'
      midpoints by (l1 - l0) / (6 (l0 + l1)) of it), so that the one-point rule of the panel
      sums integrates every linear field exactly; it lies on the chord fraction
      (x_i + x_i+1) / 2 of the local chord through it, which is ``chord_fraction``;
    - normal: +z (corners counter-clockwise seen from +z), the panel in the planform's plane;
    - slopes: the section is streamwise and scales with the local chord (constant t/c), so the
      thickness and camber slopes along x at a chord fraction are the section's, as on the
      rectangle (``slopes`` as in :func:`build_panels`).

    On a rectangle (no sweep, no taper) with uniform spanwise strips the corners (x, y),
    centroids, areas and slopes equal :func:`build_panels`' bit for bit (z is the plane's).

    Parameters
    ----------
    planform : TrapezoidPlanform
    airfoil : Naca4, str or callable
        As in :func:`build_panels`.
    n_span, n_chord : int
        Panel counts (>= 1); ``n_span`` is ignored when ``span_fractions`` is given.
    spacing : see :func:`chordwise_stations`
    span_fractions : array_like, shape (n_span + 1,), optional
        Strip edges as fractions of the span from the root chord (0) to the tip chord (1),
        increasing (a CAERO5's LSPAN, :attr:`telewing.io.nastran.AeroStrips.span_fractions`);
        default ``n_span`` equal strips.
    slopes : {"mean", "centroid"}
        As in :func:`build_panels`.

    Returns
    -------
    AeroPanels
        Strips numbered from the smaller y.
    """
    if slopes not in ("mean", "centroid"):
        raise ValueError(f"slopes must be 'mean' or 'centroid'; got {slopes!r}")
    lo, hi = sorted((planform.root_y_m, planform.tip_y_m))
    if span_fractions is None:
        if int(n_span) < 1:
            raise ValueError(f"n_span must be >= 1; got {n_span}")
        n_span = int(n_span)
        y_edges = np.linspace(lo, hi, n_span + 1)
    else:
        f = np.asarray(span_fractions, dtype=float)
        if (f.ndim != 1 or f.size < 2 or f[0] != 0.0 or f[-1] != 1.0
                or np.any(np.diff(f) <= 0.0)):
            raise ValueError(f"span_fractions must increase from 0 to 1 with at least 2 "
                             f"entries; got {f.tolist()}")
        n_span = f.size - 1
        y_edges = planform.root_y_m + f * (planform.tip_y_m - planform.root_y_m)
        if planform.tip_y_m < planform.root_y_m:
            y_edges = y_edges[::-1].copy()
        y_edges[[0, -1]] = lo, hi
    n_chord = int(n_chord)
    xc = chordwise_stations(n_chord, spacing)
    x_le, chord = planform.leading_edge_and_chord(y_edges)
    x_nodes = x_le[:, None] + chord[:, None] * xc[None, :]   # (n_span + 1, n_chord + 1)

    iy, ix = np.meshgrid(np.arange(n_span), np.arange(n_chord), indexing="ij")
    iy, ix = iy.ravel(), ix.ravel()
    x0, x1 = x_nodes[iy, ix], x_nodes[iy, ix + 1]            # along y0
    x0b, x1b = x_nodes[iy + 1, ix], x_nodes[iy + 1, ix + 1]  # along y1
    y0, y1 = y_edges[iy], y_edges[iy + 1]
    z = np.full_like(x0, planform.z_m)
    corners = np.stack(
        [np.stack([x0, y0, z], -1), np.stack([x1, y0, z], -1),
         np.stack([x1b, y1, z], -1), np.stack([x0b, y1, z], -1)], axis=1)
    l0, l1, height = x1 - x0, x1b - x0b, y1 - y0
    areas = 0.5 * (l0 + l1) * height
    centroids = corners.mean(axis=1)
    shift = (l1 - l0) / (6.0 * (l0 + l1))         # exactly 0 on a rectangle
    centroids[:, 0] += shift * (0.5 * (x0b + x1b) - 0.5 * (x0 + x1))
    centroids[:, 1] += shift * height
    frac = 0.5 * (xc[ix] + xc[ix + 1])
    g_thick, g_camber = _section_slopes(airfoil, xc, ix, frac, slopes)
    return AeroPanels(
        corners_m=corners,
        centroids_m=centroids,
        areas_m2=areas,
        chord_fraction=frac,
        thickness_slope=g_thick,
        camber_slope=g_camber,
        n_span=n_span,
        n_chord=n_chord,
    )
