"""Can any rod set of the search box meet the accuracy bounds? The rod model's static error,
frequencies and MAC over a grid of (E, h, alpha), against the contact reference at the
identified extension.

The swarm maximises a static criterion only (docs/equivalence.md, "Fitness"); the bounds of
issue 14 are also on the modes. This benchmark separates the two questions "does the swarm
find the best static fit" and "does any parameter set of the rule fit both": it evaluates
the exact rod model (assembled, its own modes, :func:`telewing.study.stages.
identification_stage` with ``method = "given"``) at

- for every (h, alpha) of the grid, the E of the best static fit (the fitness of the study's
  criterion on a fine log grid of E, on the fast path), and
- every (E, h, alpha) of a coarse grid (``--moduli``), whatever its static fit,

and prints, per point, the rods, the static error and the frequency errors and MAC of the
first four out-of-plane wing modes, then the points that meet every bound and the best
compromises. Writes nothing unless ``--out FILE`` (a JSON list, rewritten atomically after
every point, so an interrupted scan keeps what it computed and ``--out`` of an earlier run
resumes it).

Run:  python benchmarks/modal_landscape.py [--preset coarse] [--gaps 0.05 0.1 0.2 0.4 0.7 1]
      [--alphas 1 1.5 2 3 4.5 6 8 10] [--moduli 1e2 1e3 1e4 1e5 1e6] [--out scan.json]
      [--grid-only] [--points E_MPa,h_mm,alpha ...]

Figures: docs/equivalence.md ("Is the bound reachable").
"""

from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace

import numpy as np

from telewing.config import Config
from telewing.contact.reference import contact_layout
from telewing.equivalence.rods import RodParameters
from telewing.equivalence.states import ACCURACY_BOUNDS
from telewing.equivalence.wing import prepare_wing_fitness
from telewing.study.settings import IdentificationStageSettings, ReferenceSettings
from telewing.study.stages import identification_stage, mesh_stage, reference_stage


def _best_static_modulus(fitness, gaps_m, alphas, moduli_pa):
    """E [Pa] of the best fitness on the grid ``moduli_pa`` for every (h, alpha): dict."""
    best = {}
    for h in gaps_m:
        for a in alphas:
            p = np.column_stack([moduli_pa, np.full_like(moduli_pa, h),
                                 np.full_like(moduli_pa, a)])
            f = np.nan_to_num(fitness(p), nan=-np.inf)
            best[(h, a)] = float(moduli_pa[int(np.argmax(f))])
    return best


def _write_atomic(path: str, rows: list) -> None:
    tmp = f"{path}.tmp"
    with open(tmp, "w") as fh:
        json.dump(rows, fh, indent=1)
    os.replace(tmp, path)


def _line(r: dict) -> str:
    if "error" in r:
        return (f"E {r['E_MPa']:10.4g} MPa h {r['h_mm']:5.3g} mm alpha {r['alpha']:5.3g}: "
                f"{r['error']}")
    fe = " / ".join(f"{x:+6.2f}" for x in r["frequency_errors_percent"])
    return (f"E {r['E_MPa']:10.4g} MPa h {r['h_mm']:5.3g} mm alpha {r['alpha']:5.3g} "
            f"({r['source']:6s}) {r['rods']:4d} rods F {r['F']:.6f}: static "
            f"{r['static_percent']:6.2f} %, frequencies {fe} %, paired MAC min "
            f"{r['min_paired_mac']:.3f}, off-pair {r['max_off_pair_mac']:.3f}, misses "
            f"{len(r['misses'])}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="coarse", choices=("coarse", "medium", "paper"))
    ap.add_argument("--gaps", type=float, nargs="+", default=[0.05, 0.1, 0.2, 0.4, 0.7, 1.0],
                    help="h [mm]")
    ap.add_argument("--alphas", type=float, nargs="+",
                    default=[1.0, 1.5, 2.0, 3.0, 4.5, 6.0, 8.0, 10.0])
    ap.add_argument("--moduli", type=float, nargs="*", default=[1e2, 1e3, 1e4, 1e5, 1e6],
                    help="E [MPa] of the full grid (besides the best static E)")
    ap.add_argument("--out", help="JSON file of the points (resumes a scan)")
    ap.add_argument("--grid-only", action="store_true",
                    help="evaluate the --moduli grid only, without the best static E per "
                         "(h, alpha) (skips the fast path's set-up: minutes and GiBs on paper)")
    ap.add_argument("--points", nargs="*", default=[], metavar="E_MPa,h_mm,alpha",
                    help="further parameter sets, evaluated first")
    args = ap.parse_args(argv)
    config = Config()
    config = replace(config, mesh=replace(config.mesh, preset=args.preset))
    t0 = time.perf_counter()
    wing = mesh_stage(config.wing_settings())
    ref_settings = ReferenceSettings.of(config)
    reference = reference_stage(wing, ref_settings)
    base = IdentificationStageSettings.of(config)
    f_ref = reference.modes.frequencies_hz[reference.classes.out_of_plane[:4]]
    print(f"preset {args.preset}: contact reference {time.perf_counter() - t0:.1f} s; out-of-"
          f"plane modes {np.array2string(f_ref, precision=3)} Hz", flush=True)
    gaps = [1e-3 * h for h in args.gaps]
    points = [(1e6 * e, 1e-3 * h, a, "given")
              for e, h, a in (map(float, g.split(",")) for g in args.points)]
    if not args.grid_only:
        layout = contact_layout(wing.at_extension(reference.extension_m), ref_settings.supports)
        fitness = prepare_wing_fitness(layout, reference.u_m, base.swarm)
        lo, hi = base.swarm.bounds.youngs_modulus_pa
        fine = np.logspace(np.log10(lo), np.log10(hi), 101)
        best = _best_static_modulus(fitness, gaps, args.alphas, fine)
        fitness.fast.close()
        points += [(e, h, a, "static") for (h, a), e in best.items()]
    points += [(1e6 * e, h, a, "grid") for e in args.moduli for h in gaps for a in args.alphas]
    rows = []
    if args.out and os.path.exists(args.out):
        with open(args.out) as fh:
            rows = json.load(fh)
    done = {(r["E_MPa"], r["h_mm"], r["alpha"]) for r in rows}
    print(f"{len(points)} points, {len(rows)} already in {args.out}", flush=True)
    given = replace(base, method="given", swarm=None)
    for i, (e, h, a, source) in enumerate(points):
        key = (1e-6 * e, 1e3 * h, a)
        if key in done:
            continue
        done.add(key)
        row = {"E_MPa": key[0], "h_mm": key[1], "alpha": a, "source": source}
        t = time.perf_counter()
        try:
            res = identification_stage(
                wing, reference, replace(given, given=RodParameters(e, h, a)))
        except (RuntimeError, ValueError, np.linalg.LinAlgError) as exc:
            row["error"] = f"{type(exc).__name__}: {exc}"
        else:
            corr = res.correlation
            s = corr.summary()
            row.update(rods=int(res.reference_state.n_rods), F=float(res.fitness),
                       static_percent=s["max_static_error_percent"],
                       frequency_errors_percent=[100 * float(x)
                                                 for x in corr.modal.relative_error],
                       min_paired_mac=s["min_paired_mac"],
                       max_off_pair_mac=s["max_off_pair_mac"],
                       misses=list(ACCURACY_BOUNDS.misses(corr)))
        row["seconds"] = time.perf_counter() - t
        rows.append(row)
        if args.out:
            _write_atomic(args.out, rows)
        print(f"[{i + 1}/{len(points)}] {_line(row)} ({row['seconds']:.1f} s)", flush=True)
    ok = [r for r in rows if "error" not in r]
    print(f"\n{len(ok)} points evaluated, {len(rows) - len(ok)} failed "
          f"(no rods or a singular model)")
    meet = [r for r in ok if not r["misses"]]
    print(f"points that meet every bound: {len(meet)}")
    for r in meet:
        print("  " + _line(r))

    def worst(r):
        return max(abs(x) for x in r["frequency_errors_percent"])

    for title, subset in (("smallest frequency error, any static error", ok),
                          ("smallest frequency error with static <= 3 %",
                           [r for r in ok if r["static_percent"] <= 3.0])):
        print(f"{title}:")
        for r in sorted(subset, key=worst)[:5]:
            print(f"  {worst(r):5.2f} %  " + _line(r))
    if ok:
        print("best paired MAC: " + _line(max(ok, key=lambda r: r["min_paired_mac"])))
        fit = [r for r in ok if r["static_percent"] <= 3.0]
        if fit:  # E moves the four errors together: a spread above 2 % leaves no E for 1 %
            spread = min(fit, key=lambda r: np.ptp(r["frequency_errors_percent"]))
            print(f"smallest spread of the four frequency errors with static <= 3 %: "
                  f"{np.ptp(spread['frequency_errors_percent']):.2f} points: {_line(spread)}")
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
