"""Infinite plate spline (Harder and Desmarais) from structural points to aerodynamic points.

The interpolant of the vertical displacement over the plane (x, y) is

    w(x, y) = a0 + a1 x + a2 y + sum_i F_i r_i^2 ln r_i^2,   r_i^2 = (x - x_i)^2 + (y - y_i)^2,

with w(x_i, y_i) = w_i at the n_s source points and sum F_i = sum F_i x_i = sum F_i y_i = 0 (the
deflection of an infinite plate under point forces F_i; the constant 1 / (16 pi D) is absorbed in
F_i). It reproduces every linear field exactly. The transfer is linear in the source values:
w_j = G_w w_s and dw/dx_j = G_x w_s, with the slope differentiated analytically,
d(r^2 ln r^2)/dx = 2 (x - x_i)(ln r^2 + 1). Forces at the aerodynamic points go back to the
structural points by the transpose, f_s = G_w^T f_j, so the virtual work is the same on both
sides: f_s . dw_s = f_j . (G_w dw_s).

References: R. L. Harder and R. N. Desmarais, Interpolation using surface splines, J. Aircraft 9
(1972) 189-191; MSC Nastran Aeroelastic Analysis User's Guide, "Splining" (SPLINE1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

#: Two source points closer than this fraction of the point cloud's size are coincident.
COINCIDENT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class SplineMatrices:
    """Linear transfer from source (structural) to target (aerodynamic) points.

    Attributes
    ----------
    g_w : ndarray, shape (n_targets, n_sources)
        Displacement transfer: w_j = g_w @ w_s.
    g_x : ndarray, shape (n_targets, n_sources)
        Chordwise-slope transfer [1/m]: (dw/dx)_j = g_x @ w_s.
    """

    g_w: np.ndarray
    g_x: np.ndarray


def _kernel(dx: np.ndarray, dy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """r^2 ln r^2 and its x-derivative, both 0 at r = 0."""
    r2 = dx * dx + dy * dy
    with np.errstate(divide="ignore", invalid="ignore"):
        log_r2 = np.where(r2 > 0.0, np.log(np.where(r2 > 0.0, r2, 1.0)), 0.0)
    return r2 * log_r2, np.where(r2 > 0.0, 2.0 * dx * (log_r2 + 1.0), 0.0)


def _as_xy(points, name: str) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3) or pts.shape[0] < 1:
        raise ValueError(f"{name} must have shape (n, 2) or (n, 3); got {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ValueError(f"{name} must be finite")
    return pts[:, :2]


def infinite_plate_spline(source_points_m, target_points_m) -> SplineMatrices:
    """Transfer matrices of the infinite plate spline (only x and y of the points are used).

    Parameters
    ----------
    source_points_m : array_like, shape (n_sources, 2 or 3)
        Structural points [m]; at least 3, not all on one line, no two at the same (x, y).
    target_points_m : array_like, shape (n_targets, 2 or 3)
        Aerodynamic points [m] (for example the panel centroids).

    Returns
    -------
    SplineMatrices

    Raises
    ------
    ValueError
        For coincident source points (for example upper and lower skin nodes sharing x and y:
        merge them first, :func:`telewing.flutter.basis.merge_coincident_points`) or collinear
        ones.

    Notes
    -----
    The coordinates are centred and scaled by the cloud size before the solve; the interpolant is
    invariant to that (a scale changes r^2 ln r^2 only by a multiple of r^2, which the side
    conditions reduce to a constant). The symmetric indefinite system
    [[A, P], [P^T, 0]] [F; a] = [w; 0] is solved once, for the rows of the targets'
    interpolation (memory (n + 3)^2 + 2 (n + 3) n_targets; cost O(n^3), so keep the sources to
    a few thousand points: :func:`spread_subset`).
    """
    src = _as_xy(source_points_m, "source_points_m")
    tgt = _as_xy(target_points_m, "target_points_m")
    n = src.shape[0]
    if n < 3:
        raise ValueError(f"source_points_m needs at least 3 points; got {n}")
    centre = src.mean(axis=0)
    scale = float(np.max(np.ptp(src, axis=0)))
    if scale <= 0.0:
        raise ValueError("source_points_m are all at the same (x, y)")
    s = (src - centre) / scale
    t = (tgt - centre) / scale

    dx = s[:, None, 0] - s[None, :, 0]
    dy = s[:, None, 1] - s[None, :, 1]
    r2 = dx * dx + dy * dy
    np.fill_diagonal(r2, np.inf)
    close = np.argwhere(r2 < COINCIDENT_TOLERANCE**2)
    if close.size:
        i, j = close[0]
        raise ValueError(
            f"source_points_m {i} and {j} coincide in (x, y) at {src[i]} m "
            f"({close.shape[0] // 2} coincident pair(s)); merge them before splining")
    poly = np.column_stack([np.ones(n), s])
    if np.linalg.matrix_rank(poly) < 3:
        raise ValueError("source_points_m are collinear in (x, y); the spline needs a plane")

    a_ss, _ = _kernel(dx, dy)
    system = np.zeros((n + 3, n + 3))
    system[:n, :n] = a_ss
    system[:n, n:] = poly
    system[n:, :n] = poly.T
    tx = t[:, None, 0] - s[None, :, 0]
    ty = t[:, None, 1] - s[None, :, 1]
    phi, dphi_dx = _kernel(tx, ty)
    ones = np.ones((t.shape[0], 1))
    basis_w = np.hstack([phi, ones, t])
    basis_x = np.hstack([dphi_dx, np.zeros_like(ones), ones, np.zeros_like(ones)])
    # G = B S^-1 [I; 0] with S symmetric: solve S X = B^T for the targets' rows (2 n_targets
    # right-hand sides) instead of forming S^-1 [I; 0] (n_sources of them, and a second
    # (n + 3)^2 array). LU with partial pivoting, not the symmetric-indefinite (Bunch-Kaufman)
    # factorization that S's symmetry would allow: LAPACK's blocked getrf runs 3.7 times
    # faster than sysv at the paper preset's 7,384 unknowns (6.0 s against 22.3 s on 2 cores),
    # at the same backward stability.
    x = scipy.linalg.solve(system, np.vstack([basis_w, basis_x]).T, assume_a="gen",
                           overwrite_a=True)  # (n + 3, 2 n_targets)
    m = t.shape[0]
    return SplineMatrices(g_w=x[:n, :m].T.copy(), g_x=x[:n, m:].T / scale)


def spread_subset(points_m, max_points: int) -> np.ndarray:
    """Indices of at most about ``max_points`` points spread evenly over the (x, y) cloud.

    The bounding box is cut into square cells of area ``area / max_points``; in every occupied
    cell the point closest to the cell's centre is kept. Deterministic; all points are kept when
    there are no more than ``max_points``. Used to thin a fine structural mesh to a spline cloud
    of a size the dense spline solve can afford (the modes are smooth on that scale).

    Parameters
    ----------
    points_m : array_like, shape (n, 2 or 3)
        Points [m] (only x and y are used).
    max_points : int, >= 3

    Returns
    -------
    ndarray of int, shape (k,)
        Sorted indices into ``points_m``; ``k <= n``.
    """
    xy = _as_xy(points_m, "points_m")
    n = xy.shape[0]
    if max_points < 3:
        raise ValueError(f"max_points must be >= 3, got {max_points}")
    if n <= max_points:
        return np.arange(n)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    extent = np.maximum(hi - lo, 1e-12)
    cell = float(np.sqrt(extent[0] * extent[1] / max_points))
    while True:
        ij = np.floor((xy - lo) / cell).astype(np.int64)
        ncols = int(ij[:, 1].max()) + 1
        cell_id = ij[:, 0] * ncols + ij[:, 1]
        centre = lo + (ij + 0.5) * cell
        d2 = np.sum((xy - centre) ** 2, axis=1)
        order = np.lexsort((d2, cell_id))
        first = np.r_[True, cell_id[order][1:] != cell_id[order][:-1]]
        keep = np.sort(order[first])
        if keep.size <= max_points:
            return keep
        cell *= 1.05  # a thin cloud in a wide box occupies more cells than its area suggests
