"""Repeatability of the identification: the default 50 x 50 swarm with several seeds on one
prepared fast path, and the rod model of each seed against the contact reference.

Issue 14 asks that three seeds give frequencies within 0.5 % of each other. The contact
reference (static case and loaded-state modes) and the fast path's set-up are computed once;
then per seed the swarm, the rod model's modes and the correlation
(:func:`telewing.study.stages.identification_stage`). Prints one line per seed and the spread
of every correlated frequency over the seeds, (max - min) / mean. Writes nothing.

Run:  python benchmarks/identify_seeds.py [--preset coarse|medium|paper] [--seeds 0 1 2]
      [--population 50] [--iterations 50] [--walls absorbing|reflecting]

Measured figures are in docs/equivalence.md ("Repeatability: three seeds").
"""

from __future__ import annotations

import argparse
import resource
import time
from dataclasses import replace

import numpy as np

from telewing.config import Config
from telewing.contact.reference import contact_layout
from telewing.equivalence.pso import WALLS
from telewing.equivalence.wing import prepare_wing_fitness
from telewing.study.settings import IdentificationStageSettings, ReferenceSettings
from telewing.study.stages import identification_stage, mesh_stage, reference_stage


def _peak_gib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="coarse", choices=("coarse", "medium", "paper"))
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--population", type=int, default=50)
    ap.add_argument("--iterations", type=int, default=50)
    ap.add_argument("--walls", default="absorbing", choices=tuple(WALLS))
    args = ap.parse_args(argv)
    config = Config()
    config = replace(config, mesh=replace(config.mesh, preset=args.preset),
                     identification=replace(config.identification,
                                            n_particles=args.population,
                                            n_iterations=args.iterations,
                                            walls=args.walls))
    t0 = time.perf_counter()
    wing = mesh_stage(config.wing_settings())
    ref_settings = ReferenceSettings.of(config)
    reference = reference_stage(wing, ref_settings)
    f_ref = reference.modes.frequencies_hz[reference.classes.out_of_plane[:4]]
    print(f"preset {args.preset}: {wing.mesh.n_nodes} nodes; contact reference "
          f"{time.perf_counter() - t0:.1f} s, out-of-plane modes "
          f"{np.array2string(f_ref, precision=3)} Hz, peak {_peak_gib():.2f} GiB", flush=True)
    base = IdentificationStageSettings.of(config)
    layout = contact_layout(wing.at_extension(reference.extension_m), ref_settings.supports)
    t = time.perf_counter()
    fitness = prepare_wing_fitness(layout, reference.u_m, base.swarm)
    print(f"fast path set-up {time.perf_counter() - t:.1f} s, peak {_peak_gib():.2f} GiB",
          flush=True)
    frequencies = []
    for seed in args.seeds:
        settings = replace(base, swarm=replace(base.swarm,
                                               pso=replace(base.swarm.pso, seed=seed)))
        t = time.perf_counter()
        ident = identification_stage(wing, reference, settings, fitness=fitness)
        p, corr = ident.parameters, ident.correlation
        s = corr.summary()
        frequencies.append(corr.equivalent_hz)
        print(f"seed {seed}: F = {ident.fitness:.9f}, E = {1e-6 * p.youngs_modulus_pa:.6g} MPa, "
              f"h = {1e3 * p.gap_m:.4g} mm, alpha = {p.length_coefficient:.4g}, "
              f"{ident.reference_state.n_rods} rods; static {s['max_static_error_percent']:.3f} %, "
              f"frequencies {np.array2string(corr.equivalent_hz, precision=4)} Hz (errors "
              f"{np.array2string(100 * corr.modal.relative_error, precision=2)} %), paired MAC "
              f"min {s['min_paired_mac']:.4f}, off-pair max {s['max_off_pair_mac']:.4f} "
              f"({time.perf_counter() - t:.1f} s)", flush=True)
    fitness.fast.close()
    f = np.array(frequencies)
    spread = (f.max(axis=0) - f.min(axis=0)) / f.mean(axis=0)
    print(f"spread over seeds {args.seeds}: {np.array2string(100 * spread, precision=3)} % "
          f"(largest {100 * spread.max():.3f} %; issue 14 asks at most 0.5 %); total "
          f"{time.perf_counter() - t0:.1f} s, peak {_peak_gib():.2f} GiB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
