"""Check 3 of issue 18 in full: the rod-equivalent telescopic wing in NASTRAN-95 on telewing's
assembled matrices (docs/nastran.md, "Check 3").

The coarse wing at e = 1000 mm with the default study's rods (E = 263,194 MPa, h = 1 mm,
alpha = 7.816), the default [flutter] settings (10 modes, 40 x 15 cosine panels, both faces,
third-order piston theory, all 928 exposed upper-skin nodes as spline points), 20 km, 0 deg.
NASTRAN-95 reads telewing's K and M (61,920 g-set rows, INPUTT4 tape), applies the deck's SPC1 /
MPC cards (50,214 free DOFs, as telewing), extracts the modes with FEER, splines the modes to
CAERO5 strips on telewing's panels and solves the flutter equation with the K method at three
Mach numbers around telewing's flutter Mach (matched point). Prints the modes, the flutter
points and the differences, and the wall times (NASTRAN-95 about 15 minutes: FEER 11, the
spline of 928 points 4.5).

``--structure modal`` runs the exact modal reduction onto the spline points instead (the CI
test's route, minutes instead of a quarter of an hour with all 928 points); ``--spline-points N``
thins the spline points in both codes; ``--modes-only`` stops after the modes (APP DISP).

Run:  python benchmarks/nastran95_wing.py [--structure matrices|modal] [--spline-points N]
                                          [--modes-only] [--folder DIR]
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
import time
from pathlib import Path

from telewing.verification import nastran95_cases as cases


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--structure", choices=("matrices", "modal"), default="matrices")
    parser.add_argument("--spline-points", type=int, default=None,
                        help="[flutter] spline_max_points in both codes (default: the config's)")
    parser.add_argument("--modes-only", action="store_true")
    parser.add_argument("--folder", type=Path, default=None,
                        help="keep the deck, tape and output here (default: a temporary folder)")
    args = parser.parse_args()
    case = dataclasses.replace(cases.CHECK3, structure=args.structure)
    if args.spline_points is not None:
        config = case.config
        case = dataclasses.replace(case, config=dataclasses.replace(
            config, flutter=dataclasses.replace(config.flutter,
                                                spline_max_points=args.spline_points)))
    with tempfile.TemporaryDirectory(prefix="nastran95_wing_") as tmp:
        folder = args.folder or Path(tmp)
        t0 = time.perf_counter()
        r = cases.compare_wing_with_nastran95(case, folder, flutter=not args.modes_only)
        total = time.perf_counter() - t0
    ours = r.telewing
    print(f"check 3: wing e = {1e3 * case.extension_m:g} mm, structure {case.structure!r}, "
          f"{ours.spline_nodes.size} spline points, {case.n_modes} flutter modes")
    n = min(ours.frequencies_hz.size, r.nastran_frequencies_hz.size, case.n_modes)
    print("mode  telewing [Hz]  NASTRAN-95 [Hz]  difference")
    for i in range(n):
        f, g = ours.frequencies_hz[i], r.nastran_frequencies_hz[i]
        print(f"{i + 1:4d}  {f:13.6f}  {g:15.6f}  {f / g - 1.0:+.2e}")
    if r.matched is not None:
        a = r.matched.velocity / r.matched.mach
        m = r.matched
        print("flutter at 20 km, 0 deg           Mach     V [m/s]   f [Hz]")
        print(f"NASTRAN-95, K method, matched  {m.mach:8.4f}  {m.velocity:9.2f}  "
              f"{m.frequency_hz:7.3f}")
        for name, p in (("telewing, same strips, p-method", ours.strips),
                        ("telewing, flutter stage (PK)  ", ours.panels)):
            print(f"{name} {p.mach:8.4f}  {p.speed_mps:9.2f}  {p.frequency_hz:7.3f}   "
                  f"dV {p.speed_mps / m.velocity - 1.0:+.3%}  "
                  f"df {p.frequency_hz / m.frequency_hz - 1.0:+.3%}")
        print("NASTRAN-95 crossings (lowest per Mach):")
        seen = set()
        for c in r.crossings:
            if c.mach not in seen:
                seen.add(c.mach)
                print(f"  Mach {c.mach:.4f}: V {c.velocity:.2f} m/s (M a = {c.mach * a:.2f}), "
                      f"{c.frequency_hz:.3f} Hz, k = {c.kfreq:.5f}")
        print(f"coupled modes (flutter stage): {' '.join(map(str, ours.coupled_modes))}")
    print(f"wall time: NASTRAN-95 {r.wall_time_s:.1f} s, telewing {ours.seconds:.1f} s, "
          f"total {total:.1f} s")


if __name__ == "__main__":
    main()
