"""Flat aerodynamic panels on the wing's plane of symmetry (z = 0) for piston theory.

The panels cover a rectangular planform (no sweep, no taper): chordwise from the leading edge at
``x_le_m`` over one chord, spanwise over a given interval (for the telescopic wing, the part of the
span outside the fuselage, docs/method.md §7). Each panel carries the local airfoil slopes that
set the steady state about which piston theory is linearised.

Panel numbering: ``k = i_span * n_chord + i_chord``, chordwise fastest, leading edge first.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .airfoil import Naca4


@dataclass(frozen=True)
class AeroPanels:
    """A set of flat quadrilateral aerodynamic panels in the plane z = 0.

    Attributes
    ----------
    corners_m : ndarray, shape (n_panels, 4, 3)
        Corner coordinates [m], counter-clockwise seen from +z (normal +z): (x0, y0), (x1, y0),
        (x1, y1), (x0, y1).
    centroids_m : ndarray, shape (n_panels, 3)
        Panel centroids [m]: the points where displacement and slope are taken and the panel
        force acts.
    areas_m2 : ndarray, shape (n_panels,)
        Panel areas [m^2].
    chord_fraction : ndarray, shape (n_panels,)
        Chordwise station x/c of the centroid.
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
    return AeroPanels(
        corners_m=corners,
        centroids_m=centroids,
        areas_m2=areas,
        chord_fraction=frac,
        thickness_slope=np.asarray(g_thick, dtype=float),
        camber_slope=np.asarray(g_camber, dtype=float),
        n_span=n_span,
        n_chord=n_chord,
    )
