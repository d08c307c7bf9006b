"""Flutter and divergence points of a flutter sweep.

A flutter crossing is a speed interval [V_k, V_k+1] over which a branch's damping g goes from
<= 0 to > 0 (from below); its speed is the linear interpolation of g = 0, and the frequency is
interpolated the same way. Every crossing of every branch is reported; which one is the flutter
point is said below (humps). "No flutter up to the highest speed" is a valid answer (no
crossing). Values of |g| at or below ``g_tolerance`` count as zero, so that the round-off
damping of undamped roots is not taken for crossings.

Each crossing is followed along its branch on the speed grid until the branch is stable again
(g <= 0; a real root with Re p <= 0): it is a ``"hump"`` when that happens within the sweep
(the speed where g returns to zero is interpolated like the crossing) and ``"unstable"`` when the
branch stays unstable up to the highest speed; its peak damping is the largest sampled g in
between. The flutter point (the reported flutter speed) is the lowest crossing that stays
unstable or whose hump peaks above ``hump_peak_g`` (default :data:`HUMP_PEAK_G` = 0.01): a hump
whose g never exceeds the structural damping of a real structure (0.01-0.03) is not a flutter
mechanism; such humps are kept in the crossings and flagged, never dropped (docs/aero_flutter.md,
"Crossings and humps").

Static divergence (a real root crossing zero, det(K + K_a) changing sign from positive) is
reported separately, interpolated linearly in the scaled determinant of
:attr:`FlutterResult.stiffness_determinant`.

Both can be refined between the bracketing speeds (:func:`refine_flutter_points`), continuing
the branches from the lower bracket by the solver's own one-speed step: a clean sign change of g
by Brent's method on the branch's g; a g that rises from (numerically) zero, as at the frequency
coalescence of an undamped system where g grows like a square root, by bisection on the number of
unstable roots (to within the speed where g exceeds ``g_tolerance``); the divergence speed by
Brent's method on the determinant. This makes the answer independent of the speed step.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq

from .methods import flutter_method
from .results import FlutterResult, RootsAt, reference_logdet, root_damping_g, stiffness_determinant
from .system import AeroelasticSystem

#: Default peak damping g above which a hump counts as flutter (docs/aero_flutter.md, "Crossings
#: and humps"): the low end of the structural damping g = 0.01-0.03 of built-up structures.
HUMP_PEAK_G = 0.01
#: Kinds of a crossing: the branch is stable again within the sweep, or stays unstable.
CROSSING_KINDS = ("hump", "unstable")


@dataclass(frozen=True)
class FlutterPoints:
    """Flutter crossings (sorted by speed, lowest first) and divergence speeds of one sweep.

    Attributes
    ----------
    speed_mps : ndarray, shape (n_crossings,)
        Interpolated speeds where g crosses zero from below [m/s].
    mach : ndarray, shape (n_crossings,)
    frequency_hz : ndarray, shape (n_crossings,)
        Interpolated frequency of the crossing branch [Hz].
    mode : ndarray of int, shape (n_crossings,)
        Branch (0-based structural mode it starts from).
    participation : ndarray, shape (n_crossings, n_modes)
        |q_i| / max |q| of the branch's modal vector at the speed nearest the crossing.
    bracket : ndarray of int, shape (n_crossings,)
        Index k of the sweep speeds V_k, V_k+1 that bracket the crossing.
    divergence_speed_mps : ndarray, shape (n_divergence,)
        Speeds where det(K + K_a) changes sign from positive [m/s].
    max_speed_mps : float
        Highest speed of the sweep (the answer is "no flutter below it" when no crossing counts
        as flutter).
    sound_speed_mps : float
    participation_threshold : float
        Modes with participation >= this count as participating.
    kind : ndarray of str, shape (n_crossings,), optional
        ``"hump"`` (the branch is stable again, g <= 0, within the sweep) or ``"unstable"``
        (unstable up to ``max_speed_mps``). Default: every crossing ``"unstable"``.
    peak_g : ndarray, shape (n_crossings,), optional
        Largest sampled damping g of the branch between the crossing and its return (or the
        end of the sweep) [-]. Default NaN.
    return_speed_mps : ndarray, shape (n_crossings,), optional
        Speed where a hump's g is back at zero, interpolated on the grid [m/s]; NaN for
        ``"unstable"``. Default NaN.
    hump_peak_g : float
        A hump counts as flutter only when ``peak_g > hump_peak_g`` [-] (docs/aero_flutter.md).
    """

    speed_mps: np.ndarray
    mach: np.ndarray
    frequency_hz: np.ndarray
    mode: np.ndarray
    participation: np.ndarray
    bracket: np.ndarray
    divergence_speed_mps: np.ndarray
    max_speed_mps: float
    sound_speed_mps: float
    participation_threshold: float = 0.1
    kind: np.ndarray | None = None
    peak_g: np.ndarray | None = None
    return_speed_mps: np.ndarray | None = None
    hump_peak_g: float = HUMP_PEAK_G

    def __post_init__(self) -> None:
        n = np.asarray(self.speed_mps).size
        kind = ["unstable"] * n if self.kind is None else self.kind
        object.__setattr__(self, "kind", np.asarray(kind, dtype=str).reshape(n))
        for name in ("peak_g", "return_speed_mps"):
            value = getattr(self, name)
            object.__setattr__(self, name, np.full(n, np.nan) if value is None
                               else np.asarray(value, dtype=float).reshape(n))
        bad = set(self.kind.tolist()) - set(CROSSING_KINDS)
        if bad:
            raise ValueError(f"kind must be one of {CROSSING_KINDS}; got {sorted(bad)}")
        if not self.hump_peak_g >= 0.0:
            raise ValueError(f"hump_peak_g must be >= 0; got {self.hump_peak_g}")

    @property
    def is_flutter(self) -> np.ndarray:
        """Crossings that count as flutter, shape (n_crossings,): ``"unstable"`` ones and humps
        with ``peak_g > hump_peak_g``."""
        hump = self.kind == "hump"
        with np.errstate(invalid="ignore"):
            high = np.asarray(self.peak_g, dtype=float) > self.hump_peak_g
        return ~hump | high

    @property
    def flagged_humps(self) -> np.ndarray:
        """Indices of the humps whose peak g does not exceed ``hump_peak_g`` (listed, not taken
        as flutter), shape (n_flagged,)."""
        return np.flatnonzero((self.kind == "hump") & ~self.is_flutter)

    @property
    def n_humps(self) -> int:
        """Number of crossings of kind ``"hump"`` (above and below the threshold)."""
        return int(np.count_nonzero(self.kind == "hump"))

    @property
    def flutter_index(self) -> int | None:
        """Index of the flutter point among the crossings (the lowest that counts as flutter),
        or None."""
        hits = np.flatnonzero(self.is_flutter)
        return int(hits[0]) if hits.size else None

    @property
    def has_flutter(self) -> bool:
        return self.flutter_index is not None

    @property
    def flutter_speed_mps(self) -> float | None:
        """The flutter speed [m/s] (:attr:`flutter_index`), or None when no crossing below the
        maximum speed counts as flutter."""
        c = self.flutter_index
        return None if c is None else float(self.speed_mps[c])

    @property
    def flutter_mach(self) -> float | None:
        c = self.flutter_index
        return None if c is None else float(self.mach[c])

    @property
    def flutter_frequency_hz(self) -> float | None:
        c = self.flutter_index
        return None if c is None else float(self.frequency_hz[c])

    @property
    def flutter_mode(self) -> int | None:
        c = self.flutter_index
        return None if c is None else int(self.mode[c])

    def participating_modes(self, crossing: int | None = None) -> tuple[int, ...]:
        """0-based modes with participation >= the threshold in a crossing (default: the
        flutter point), largest first; () without it."""
        if crossing is None:
            crossing = self.flutter_index
        if crossing is None or crossing >= self.speed_mps.size:
            return ()
        part = self.participation[crossing]
        order = np.argsort(-part, kind="stable")
        return tuple(int(i) for i in order if part[i] >= self.participation_threshold)


def _unstable_samples(result: FlutterResult, g: np.ndarray, g_tolerance: float) -> np.ndarray:
    """Unstable roots, shape (n_speeds, n_modes): g > 0, or a real root with Re p > 0."""
    p = result.eigenvalues
    real_up = p.real > g_tolerance * np.maximum(np.abs(p), 1e-300)
    with np.errstate(invalid="ignore"):
        return np.where(np.isfinite(g), g > 0.0, real_up)


def crossing_episodes(result: FlutterResult, mode: np.ndarray, bracket: np.ndarray,
                      g_tolerance: float = 1e-9) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Kind, peak damping and return speed of crossings, followed on the speed grid.

    Crossing c of branch ``mode[c]`` in ``[V_k, V_k+1]`` (k = ``bracket[c]``) is unstable at
    V_k+1; it returns at the first later speed where the branch is stable (g <= 0 after the
    tolerance, or a real root with Re p <= 0).

    Parameters
    ----------
    result : FlutterResult
    mode, bracket : ndarray of int, shape (n_crossings,)
    g_tolerance : float
        |g| <= g_tolerance counts as zero.

    Returns
    -------
    kind : ndarray of str, shape (n_crossings,)
        ``"hump"`` (stable again within the sweep) or ``"unstable"``.
    peak_g : ndarray, shape (n_crossings,)
        Largest finite g of the branch from V_k+1 up to the return (exclusive) or the end [-].
    return_speed_mps : ndarray, shape (n_crossings,)
        Interpolated speed of g = 0 between the last unstable and the first stable speed (the
        stable speed itself when its root is real) [m/s]; NaN for ``"unstable"``.
    """
    v = result.speeds_mps
    g = np.where(np.abs(result.damping_g) <= g_tolerance, 0.0, result.damping_g)
    unstable = _unstable_samples(result, g, g_tolerance)
    n = mode.size
    kind = np.full(n, "unstable", dtype="<U8")
    peak = np.full(n, np.nan)
    back = np.full(n, np.nan)
    for c, (j, k) in enumerate(zip(np.asarray(mode, int), np.asarray(bracket, int),
                                   strict=True)):
        stable = np.flatnonzero(~unstable[k + 2:, j])
        end = v.size if stable.size == 0 else k + 2 + int(stable[0])
        inside = g[k + 1:end, j]
        peak[c] = np.nanmax(inside) if np.isfinite(inside).any() else np.nan
        if stable.size:
            kind[c] = "hump"
            g0, g1 = g[end - 1, j], g[end, j]
            if np.isfinite(g0) and np.isfinite(g1) and g0 > g1:
                back[c] = v[end - 1] + g0 / (g0 - g1) * (v[end] - v[end - 1])
            else:
                back[c] = v[end]
    return kind, peak, back


def find_flutter_points(result: FlutterResult, g_tolerance: float = 1e-9,
                        participation_threshold: float = 0.1,
                        hump_peak_g: float = HUMP_PEAK_G) -> FlutterPoints:
    """All flutter crossings, their kinds (hump or unstable) and divergence speeds of a sweep.

    Parameters
    ----------
    result : FlutterResult
    g_tolerance : float
        |g| <= g_tolerance counts as zero.
    participation_threshold : float
        Threshold of :meth:`FlutterPoints.participating_modes`.
    hump_peak_g : float
        A hump (the branch is stable again within the sweep) counts as flutter only when its
        peak g exceeds this [-] (docs/aero_flutter.md, "Crossings and humps").

    Returns
    -------
    FlutterPoints
        Every crossing from below of every branch, lowest first, with its kind, peak g and
        return speed; the flutter point is :attr:`FlutterPoints.flutter_index`.
    """
    v = result.speeds_mps
    g = result.damping_g
    g = np.where(np.abs(g) <= g_tolerance, 0.0, g)
    f = result.frequency_hz
    n_modes = result.n_modes
    g0, g1 = g[:-1], g[1:]
    with np.errstate(invalid="ignore"):
        up = np.isfinite(g0) & np.isfinite(g1) & (g0 <= 0.0) & (g1 > 0.0)
    modes, brackets = np.nonzero(up.T)  # branch by branch, as the speeds go
    t = -g0[brackets, modes] / (g1[brackets, modes] - g0[brackets, modes])
    speeds = v[brackets] + t * (v[brackets + 1] - v[brackets])
    freqs = f[brackets, modes] + t * (f[brackets + 1, modes] - f[brackets, modes])
    vec = np.abs(result.eigenvectors[brackets + (t >= 0.5), :, modes])  # (n_crossings, n_modes)
    parts = vec / np.maximum(vec.max(axis=1, keepdims=True), 1e-300) if vec.size \
        else np.zeros((0, n_modes))
    order = np.argsort(speeds, kind="stable")
    modes, brackets = modes[order].astype(np.int64), brackets[order].astype(np.int64)
    kind, peak, back = crossing_episodes(result, modes, brackets, g_tolerance)
    speeds = speeds[order]
    det = result.stiffness_determinant
    diverge = []
    for k in range(v.size - 1):
        if det[k] > 0.0 >= det[k + 1]:
            t_d = det[k] / (det[k] - det[k + 1])
            diverge.append(v[k] + t_d * (v[k + 1] - v[k]))
    return FlutterPoints(
        speed_mps=speeds,
        mach=speeds / result.sound_speed_mps,
        frequency_hz=freqs[order],
        mode=modes,
        participation=parts[order].reshape(-1, n_modes),
        bracket=brackets,
        divergence_speed_mps=np.asarray(diverge, dtype=float),
        max_speed_mps=float(v[-1]),
        sound_speed_mps=result.sound_speed_mps,
        participation_threshold=participation_threshold,
        kind=kind,
        peak_g=peak,
        return_speed_mps=back,
        hump_peak_g=hump_peak_g,
    )


class _BranchLost(ArithmeticError):
    """Branch j turned into a real root inside a bracket (its damping g is undefined)."""


def refine_flutter_points(points: FlutterPoints, result: FlutterResult,
                          system: AeroelasticSystem, relative_tolerance: float = 1e-10,
                          g_tolerance: float = 1e-9, tracking: str = "mac") -> FlutterPoints:
    """Refine every crossing and divergence speed between its bracketing sweep speeds.

    Parameters
    ----------
    points : FlutterPoints
        From :func:`find_flutter_points` on ``result``.
    result : FlutterResult
        The sweep; its method (``flutter_method(result.method).roots_at``) takes the
        one-speed steps.
    system : AeroelasticSystem
        The system the sweep was run on.
    relative_tolerance : float
        Bisection stops when the bracket is below this fraction of the speed.
    g_tolerance : float
        |g| <= g_tolerance counts as zero (as in :func:`find_flutter_points`).
    tracking : {"mac", "mac_pole"}

    Returns
    -------
    FlutterPoints
        Same crossings (re-sorted by speed) with refined speed, Mach, frequency and
        participation, and refined divergence speeds; their kind, peak g and return speed (on
        the grid) and the threshold ``hump_peak_g`` are kept.
    """
    speeds = np.array(points.speed_mps, dtype=float)
    freqs = np.array(points.frequency_hz, dtype=float)
    parts = np.array(points.participation, dtype=float)
    v = result.speeds_mps

    roots_at = flutter_method(result.method).roots_at

    def step(speed, previous: RootsAt) -> RootsAt:
        return roots_at(system, speed, previous, tracking=tracking)

    def damping(p):
        g = root_damping_g(p)
        return np.where(np.abs(g) <= g_tolerance, 0.0, g)

    def n_unstable(p):
        return int(np.sum(damping(p) > 0.0))

    def raw_damping(p):
        return float(root_damping_g(p))

    rank_in_bracket: dict[int, int] = {}
    for c in np.argsort(speeds, kind="stable"):
        k, j = int(points.bracket[c]), int(points.mode[c])
        rank = rank_in_bracket.get(k, 0)
        rank_in_bracket[k] = rank + 1
        lo, hi = float(v[k]), float(v[k + 1])
        at_k = result.at_speed(k)
        p_k = at_k.roots
        if (raw_damping(p_k[j]) < -g_tolerance
                and raw_damping(result.eigenvalues[k + 1, j]) > g_tolerance):
            # A clean sign change of branch j: Brent's method on its g, continued from V_k.
            # The bracket ends are the sweep's own roots (a one-step continuation from V_k to
            # V_k+1 can land on another root); if inside the bracket branch j cannot be
            # followed (it turns into a real root: g undefined), the crossing is refined by
            # the counting bisection below instead.
            ends = {lo: raw_damping(p_k[j]), hi: raw_damping(result.eigenvalues[k + 1, j])}

            def g_of(speed, j=j, at_k=at_k, ends=ends):
                if speed in ends:
                    return ends[speed]
                g = raw_damping(step(speed, at_k).roots[j])
                if not np.isfinite(g):
                    raise _BranchLost
                return g
            try:
                speed = brentq(g_of, lo, hi, xtol=1e-12 * hi,
                               rtol=max(relative_tolerance, 4e-16))
            except _BranchLost:
                pass
            else:
                at = step(speed, at_k)
                speeds[c], freqs[c] = speed, at.roots[j].imag / (2.0 * np.pi)
                vec = np.abs(at.vectors[:, j])
                parts[c] = vec / max(vec.max(), 1e-300)
                continue
        # Otherwise g rises from (numerically) zero, as at a coalescence of undamped roots:
        # bisection on the number of unstable roots. At a coalescence the two merging roots
        # have the same vector, so which branch label takes the unstable one is arbitrary, but
        # the number of roots with g > 0 is not.
        at_lo, at_hi = at_k, result.at_speed(k + 1)
        target = n_unstable(at_lo.roots) + rank + 1
        while hi - lo > relative_tolerance * hi:
            mid = 0.5 * (lo + hi)
            at_mid = step(mid, at_lo)
            if n_unstable(at_mid.roots) >= target:
                hi, at_hi = mid, at_mid
            else:
                lo, at_lo = mid, at_mid
        g_hi = damping(at_hi.roots)
        new = np.flatnonzero((g_hi > 0.0) & ~(damping(at_lo.roots) > 0.0))
        j_hi = int(new[np.argmin(g_hi[new])]) if new.size else j
        j_lo = int(np.argmin(np.abs(at_lo.roots - at_hi.roots[j_hi])))
        speeds[c] = lo
        freqs[c] = at_lo.roots[j_lo].imag / (2.0 * np.pi)
        vec = np.abs(at_hi.vectors[:, j_hi])
        parts[c] = vec / max(vec.max(), 1e-300)

    ref = reference_logdet(system.omega_rads)

    def det_at(speed):
        return stiffness_determinant(system.matrices(speed)[1], ref)

    diverge = []
    det = result.stiffness_determinant
    for k in range(v.size - 1):
        if det[k] > 0.0 >= det[k + 1]:
            diverge.append(v[k + 1] if det[k + 1] == 0.0 else
                           brentq(det_at, v[k], v[k + 1], xtol=1e-12,
                                  rtol=max(relative_tolerance, 4e-16)))
    order = np.argsort(speeds, kind="stable")
    return replace(points, speed_mps=speeds[order], mach=speeds[order] / points.sound_speed_mps,
                   frequency_hz=freqs[order], mode=points.mode[order],
                   participation=parts[order], bracket=points.bracket[order],
                   divergence_speed_mps=np.asarray(diverge, dtype=float),
                   kind=points.kind[order], peak_g=points.peak_g[order],
                   return_speed_mps=points.return_speed_mps[order])
