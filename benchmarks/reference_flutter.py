"""The contact reference's own flutter boundary: flutter at 20 km, 0 deg on the modes of the
contact reference model itself (linearised about its loaded state) at every extension.

The study's flutter speeds use the rod model of each morph state; this benchmark gives the
boundary the rods stand in for, so that a difference between presets can be split into the
structure's own mesh dependence and the equivalence's (docs/study.md, "The contact
reference's own flutter boundary"). One contact solve and one modal solution per extension
(:func:`telewing.calibration.evaluate_wing`); prints one line per extension. Writes nothing.

Run:  python benchmarks/reference_flutter.py [--preset coarse|medium|paper]
      [--extensions 1000 1250 1500 1750 2000] [--aoa 0]
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace

from telewing.calibration import TARGETS, evaluate_wing
from telewing.config import Config


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="coarse", choices=("coarse", "medium", "paper"))
    ap.add_argument("--extensions", type=float, nargs="+",
                    default=[1000.0, 1250.0, 1500.0, 1750.0, 2000.0], help="[mm]")
    ap.add_argument("--aoa", type=float, default=0.0, help="angle of attack [deg]")
    args = ap.parse_args(argv)
    config = Config()
    targets = replace(TARGETS, aoa_rad=math.radians(args.aoa))
    print(f"preset {args.preset}, flutter at {targets.altitude_m / 1e3:g} km, {args.aoa:g} deg "
          f"on the contact reference's modes (loaded base state)", flush=True)
    for e_mm in args.extensions:
        ev = evaluate_wing(config.geometry, args.preset, flutter=config.flutter,
                           targets=targets, extension_m=1e-3 * e_mm)
        print(f"e = {e_mm:g} mm: V_f = {ev.flutter_speed_mps:.1f} m/s, Mach "
              f"{ev.flutter_mach:.3f}, {ev.flutter_frequency_hz:.2f} Hz, coupled modes "
              f"{' '.join(map(str, ev.coupled_modes))}; out-of-plane modes "
              f"{', '.join(f'{f:.3f}' for f in ev.out_of_plane_hz[:4])} Hz; contact closed "
              f"{ev.closed_fraction[0]:.1%} / {ev.closed_fraction[1]:.1%} "
              f"({ev.seconds:.1f} s)", flush=True)
    return 0


if __name__ == "__main__":
    t0 = time.perf_counter()
    code = main()
    print(f"total {time.perf_counter() - t0:.1f} s")
    raise SystemExit(code)
