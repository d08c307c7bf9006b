"""Calibrate the default wing against the published reference model (docs/calibration.md).

    python benchmarks/calibrate.py sensitivity [--preset coarse] [--base FILE.json]
    python benchmarks/calibrate.py search [--preset coarse] [--particles 12] [--iterations 10]
                                          [--seed 0] [--workers 2] [--out calibration.json]
    python benchmarks/calibrate.py check [--preset coarse] [--base FILE.json] [--extension MM]

``sensitivity`` changes each free value by +-10 % about the base set (the defaults, or a JSON
file of values in file units; the actuator's metal is replaced by its neighbours in the list
aluminium, titanium, steel) and prints the change of each of the four out-of-plane
frequencies and of the flutter point. ``search`` runs a particle swarm over the plausible
ranges (``telewing.calibration.PARAMETERS``) on the score
``telewing.calibration.calibration_error``, one progress line per evaluation, and writes the
best set. ``check`` evaluates one set and prints its figures.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

if "--workers" in sys.argv and sys.argv[sys.argv.index("--workers") + 1] != "1":
    # one thread per worker process: the workers share the machine's cores
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ[var] = "1"

from concurrent.futures import ProcessPoolExecutor  # noqa: E402

import numpy as np  # noqa: E402

from telewing.calibration import (  # noqa: E402
    ACTUATOR_MATERIALS,
    PARAMETERS,
    TARGETS,
    calibration_error,
    evaluate_wing,
    geometry_from_parameters,
    parameters_of,
)
from telewing.equivalence.pso import PSOSettings, maximize  # noqa: E402
from telewing.geometry.settings import GeometrySettings  # noqa: E402


def _evaluate(args):
    values, preset, with_flutter, extension_m = (*args, True, None)[:4]
    try:
        ev = evaluate_wing(geometry_from_parameters(values), preset, with_flutter=with_flutter,
                           extension_m=extension_m)
    except ValueError as exc:  # a combination that is no wing
        return values, None, str(exc)
    return values, ev, ""


def _line(values, ev, error: str) -> str:
    v = " ".join(f"{values[p.name]:.4g}" for p in PARAMETERS)
    if ev is None:
        return f"[{v}] infeasible: {error[:90]}"
    f = " ".join(f"{x:.2f}" for x in ev.out_of_plane_hz[:4])
    cls = ",".join(ev.classes.classes[i][0] for i in ev.classes.out_of_plane[:4])
    return (f"[{v}] f = {f} Hz ({cls}) flutter {ev.flutter_speed_mps:.0f} m/s "
            f"{ev.flutter_frequency_hz:.1f} Hz modes {ev.coupled_out_of_plane} "
            f"score {calibration_error(ev):.4f} frequencies only "
            f"{calibration_error(ev, flutter_weight=0.0):.4f} ({ev.seconds:.1f} s)")


def _base(path: str | None) -> dict[str, float]:
    if path is None:
        return parameters_of(GeometrySettings())
    with open(path) as fh:
        data = json.load(fh)
    return dict(data.get("values", data))


def sensitivity(args) -> None:
    base = _base(args.base)
    runs = [(dict(base), args.preset)]
    labels = []
    for p in PARAMETERS:
        for sign in (+1, -1):
            v = dict(base)
            if p.name == "actuator_material":  # a choice: the neighbouring metals instead
                k = int(base[p.name]) + sign
                if not 0 <= k < len(ACTUATOR_MATERIALS):
                    continue
                v[p.name] = float(k)
                labels.append((p.name, ACTUATOR_MATERIALS[k].name))
            else:
                v[p.name] = base[p.name] * (1.0 + 0.1 * sign)
                labels.append((p.name, f"{10 * sign:+d} %"))
            runs.append((v, args.preset))
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(_evaluate, runs))
    _, ev0, err0 = results[0]
    if ev0 is None:
        raise SystemExit(f"base set infeasible: {err0}")
    print(f"base ({args.preset}): {_line(*results[0])}")
    head = "parameter                     change  " + "  ".join(f"  df{i + 1} %" for i in range(4))
    print(head + "   dV_f %   df_f %")
    f0 = ev0.out_of_plane_hz[:4]
    for (name, change), (_, ev, err) in zip(labels, results[1:], strict=True):
        if ev is None:
            print(f"{name:26s} {change:>9s}  infeasible ({err[:60]})")
            continue
        df = 100 * (ev.out_of_plane_hz[:4] / f0 - 1)
        dv = 100 * (ev.flutter_speed_mps / ev0.flutter_speed_mps - 1)
        dff = 100 * (ev.flutter_frequency_hz / ev0.flutter_frequency_hz - 1)
        print(f"{name:26s} {change:>9s}  " + "  ".join(f"{x:+7.2f}" for x in df)
              + f"  {dv:+7.2f}  {dff:+7.2f}")


def search(args) -> None:
    lo = np.array([p.low for p in PARAMETERS])
    hi = np.array([p.high for p in PARAMETERS])
    best = {"score": np.inf}
    count = [0]
    total = args.particles * args.iterations
    t0 = time.perf_counter()

    with ProcessPoolExecutor(args.workers) as pool:
        def objective(x: np.ndarray) -> np.ndarray:
            runs = [({p.name: float(xi[k]) for k, p in enumerate(PARAMETERS)}, args.preset,
                     args.flutter_weight > 0.0) for xi in x]
            out = np.full(x.shape[0], -np.inf)
            for i, (values, ev, err) in enumerate(pool.map(_evaluate, runs)):
                count[0] += 1
                print(f"{count[0]:4d}/{total} {_line(values, ev, err)}", flush=True)
                if ev is None:
                    continue
                score = calibration_error(ev, flutter_weight=args.flutter_weight)
                out[i] = -score
                if score < best["score"]:
                    best.update(score=score, values=values, evaluation=_record(ev))
            return out

        result = maximize(objective, lo, hi, PSOSettings(args.particles, args.iterations,
                                                         seed=args.seed),
                          callback=lambda it, f, x: print(
                              f"iteration {it}: best score {-f:.4f} "
                              f"({time.perf_counter() - t0:.0f} s)", flush=True))
    record = {"preset": args.preset, "seed": args.seed, "flutter_weight": args.flutter_weight,
              "particles": args.particles,
              "iterations": args.iterations, "score": best["score"],
              "values": best.get("values"), "evaluation": best.get("evaluation"),
              "history_best_score": [-float(v) for v in result.history_best],
              "seconds": time.perf_counter() - t0}
    tmp = args.out + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(record, fh, indent=2)
    os.replace(tmp, args.out)
    print(f"best score {best['score']:.4f}: {best.get('values')}; wrote {args.out}")


def _record(ev) -> dict:
    return {"out_of_plane_hz": [float(f) for f in ev.out_of_plane_hz[:4]],
            "classes": [ev.classes.classes[i] for i in ev.classes.out_of_plane[:4]],
            "flutter_speed_mps": ev.flutter_speed_mps, "flutter_mach": ev.flutter_mach,
            "flutter_frequency_hz": ev.flutter_frequency_hz,
            "coupled_out_of_plane": list(ev.coupled_out_of_plane), "mass_kg": ev.mass_kg}


def check(args) -> None:
    values = _base(args.base)
    e_m = None if args.extension is None else 1e-3 * args.extension
    _, ev, err = _evaluate((values, args.preset, True, e_m))
    where = f"{args.preset}, e = {args.extension or 1e3 * TARGETS.extension_m:g} mm"
    print(f"{where}: {_line(values, ev, err)}")
    if ev is not None:
        for r in ev.classes.rows(ev.frequencies_hz):
            print(f"  mode {r['mode']:2d} {r['frequency_hz']:8.2f} Hz {r['class']:15s} "
                  f"normal {r['normal_fraction']:.3f} torsion {r['torsion_fraction']:.3f} "
                  f"local {r['local_fraction']:.3f}")
        print(f"  flutter Mach {ev.flutter_mach:.2f}; coupled modes {ev.coupled_modes} (all "
              f"modes), {ev.coupled_out_of_plane} (out-of-plane); closed fraction "
              f"{', '.join(f'{100 * c:.1f} %' for c in ev.closed_fraction)}; "
              f"mass {ev.mass_kg:.1f} kg; {ev.seconds:.1f} s")
        print(f"  targets (e = 1000 mm): {TARGETS.frequencies_hz} Hz, flutter "
              f"{TARGETS.flutter_speed_mps} m/s, Mach {TARGETS.flutter_mach}, "
              f"{TARGETS.flutter_frequency_hz} Hz, modes {TARGETS.coupled_modes}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("task", choices=("sensitivity", "search", "check"))
    ap.add_argument("--preset", default="coarse")
    ap.add_argument("--base", default=None, help="JSON of values in file units")
    ap.add_argument("--particles", type=int, default=12)
    ap.add_argument("--iterations", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="calibration.json")
    ap.add_argument("--extension", type=float, default=None, metavar="MM",
                    help="check: extension length (default 1000 mm)")
    ap.add_argument("--flutter-weight", type=float, default=1.0,
                    help="weight of the flutter point in the score; 0 fits the frequencies "
                         "only and skips the flutter solve")
    args = ap.parse_args()
    {"sensitivity": sensitivity, "search": search, "check": check}[args.task](args)


if __name__ == "__main__":
    main()
