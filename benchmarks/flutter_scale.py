"""Flutter stage at the default size (docs/method.md §7): 20 modes, 600 panels (40 x 15),
200 speeds, PK method.

A synthetic cantilever-wing modal basis (clamped-free beam bending shapes times rigid chordwise
heave and pitch, a 1 m chord, 2 m exposed span, NACA 0012) at 20 km, Mach 1 to 20. Prints the
set-up time (panels, spline, generalised matrices) and the PK and p-method sweep times; the issue's
target is under 2 s for the PK sweep.

Run:  python benchmarks/flutter_scale.py
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from telewing.aero.panels import build_panels
from telewing.aero.piston import PistonTheoryValidityWarning
from telewing.flutter import (
    ModalBasis,
    find_flutter_points,
    flutter_system,
    refine_flutter_points,
    solve_p_method,
    solve_pk,
)

BETA_L = np.array([1.8751, 4.6941, 7.8548, 10.9955, 14.1372, 17.2788, 20.4204, 23.5619,
                   26.7035, 29.8451])


def cantilever_shape(eta: np.ndarray, beta_l: float) -> np.ndarray:
    """Clamped-free Euler-Bernoulli mode at eta = y / L (normalised to 2 at the tip)."""
    b = beta_l * eta
    sigma = (np.cosh(beta_l) + np.cos(beta_l)) / (np.sinh(beta_l) + np.sin(beta_l))
    return np.cosh(b) - np.cos(b) - sigma * (np.sinh(b) - np.sin(b))


def wing_basis(n_modes: int = 20) -> ModalBasis:
    chord, span = 1.0, 2.0
    x, y = np.meshgrid(np.linspace(0, chord, 9), np.linspace(0, span, 41), indexing="ij")
    pts = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    eta = pts[:, 1] / span
    shapes, freqs = [], []
    for i, bl in enumerate(BETA_L[: n_modes // 2]):
        bend = cantilever_shape(eta, bl)
        shapes += [0.05 * bend, 0.05 * bend * (pts[:, 0] - 0.4) * 2.0]
        freqs += [8.0 * (bl / BETA_L[0]) ** 2, 40.0 * (2 * i + 1)]
    order = np.argsort(freqs)
    return ModalBasis(pts, np.column_stack(shapes)[:, order], np.array(freqs)[order])


def main() -> None:
    t0 = time.perf_counter()
    basis = wing_basis()
    panels = build_panels(0.0, 2.0, 1.0, "0012", n_span=40, n_chord=15)
    system = flutter_system(basis, panels, 20000.0, np.deg2rad(2.0))
    speeds = np.linspace(1.0, 20.0, 200) * system.sound_speed_mps
    t1 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PistonTheoryValidityWarning)
        pk = solve_pk(system, speeds)
        t2 = time.perf_counter()
        p = solve_p_method(system, speeds)
        t3 = time.perf_counter()
    points = refine_flutter_points(find_flutter_points(pk), pk, system)
    t4 = time.perf_counter()
    print(f"{basis.n_modes} modes, {panels.n_panels} panels, {speeds.size} speeds")
    print(f"set-up (panels, spline, matrices): {t1 - t0:.3f} s")
    print(f"PK sweep:  {t2 - t1:.3f} s (target < 2 s), all converged: {pk.converged.all()}, "
          f"max iterations {pk.iterations.max()}")
    print(f"p sweep:   {t3 - t2:.3f} s")
    print(f"refinement of {points.speed_mps.size} crossing(s): {t4 - t3:.3f} s")
    print(f"max |p_PK - p_p| / max |p|: "
          f"{np.abs(pk.eigenvalues - p.eigenvalues).max() / np.abs(p.eigenvalues).max():.2e}")
    if points.has_flutter:
        print(f"flutter: {points.flutter_speed_mps:.1f} m/s, Mach {points.flutter_mach:.3f}, "
              f"{points.flutter_frequency_hz:.2f} Hz")


if __name__ == "__main__":
    main()
