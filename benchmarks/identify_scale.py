"""Identification at scale: set-up, per-evaluation cost and the full 50 x 50 swarm of the
telescopic wing's rod parameters at a mesh preset (issue 5's performance benchmark).

Stages timed: meshing, contact reference (assembly, static 1 Pa case), the fast path's one-time
set-up (interface condensation; Woodbury inverse), the per-evaluation cost on a batch of random
parameter sets over the default search box (docs/method.md §5), and the full swarm. Prints the
figures; writes nothing.

Run:  python benchmarks/identify_scale.py [--preset coarse|medium|paper] [--population N]
      [--iterations N] [--update woodbury|schur] [--no-swarm]
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from telewing.contact.reference import build_reference_model, reference_static
from telewing.equivalence.pso import PSOSettings
from telewing.equivalence.wing import IdentificationSettings, identify_wing, prepare_wing_fitness
from telewing.geometry.settings import preset
from telewing.geometry.wing_mesh import build_wing_mesh


def _peak_rss_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="medium", choices=("coarse", "medium", "paper"))
    ap.add_argument("--population", type=int, default=50)
    ap.add_argument("--iterations", type=int, default=50)
    ap.add_argument("--update", default="woodbury", choices=("woodbury", "schur"))
    ap.add_argument("--batch", type=int, default=50, help="random sets for the per-eval timing")
    ap.add_argument("--no-swarm", action="store_true", help="time set-up and evaluations only")
    args = ap.parse_args()

    t_all = time.perf_counter()
    t = time.perf_counter()
    wing = build_wing_mesh(preset(args.preset))
    model = wing.at_extension(1.0)
    t_mesh = time.perf_counter() - t
    t = time.perf_counter()
    ref = build_reference_model(model)
    static = reference_static(ref)
    t_ref = time.perf_counter() - t
    print(f"preset {args.preset}: {model.mesh.n_nodes} nodes, {ref.dofmap.n_dofs} DOFs; "
          f"mesh {t_mesh:.1f} s, contact reference {t_ref:.1f} s "
          f"(closed {[f'{s.closed.mean():.1%}' for s in static.interfaces]})", flush=True)

    settings = IdentificationSettings(
        pso=PSOSettings(n_particles=args.population, n_iterations=args.iterations),
        update=args.update)
    fit = prepare_wing_fitness(ref, static.u, settings)
    fast = fit.fast
    print(f"fast path (update {fast.update}, condensation {fast.condensation}, output "
          f"{fast.output}): {fast.n_interface_dofs} interface DOFs, {fast.output_dofs.size} "
          f"focus DOFs, set-up {fit.setup_s:.1f} s, peak RSS {_peak_rss_gb():.2f} GiB", flush=True)

    rng = np.random.default_rng(0)
    b = settings.bounds
    params = np.column_stack([
        10.0 ** rng.uniform(*np.log10(b.youngs_modulus_pa), args.batch),
        rng.uniform(*b.gap_m, args.batch), rng.uniform(*b.length_coefficient, args.batch)])
    n_rods = np.array([fast.rod_rows(h, a)[1].size for _, h, a in params])
    t = time.perf_counter()
    f = fit(params)
    per_eval = (time.perf_counter() - t) / args.batch
    print(f"per evaluation: {1e3 * per_eval:.2f} ms (batch of {args.batch} random sets, "
          f"{int(np.isnan(f).sum())} singular; rods per set median {np.median(n_rods):.0f}, "
          f"max {n_rods.max()}), peak RSS {_peak_rss_gb():.2f} GiB", flush=True)
    if args.no_swarm:
        return
    t_swarm = time.perf_counter()

    def progress(it, best, p):
        print(f"  iteration {it:3d}: best F = {best:.9f} at E = {1e-6 * p.youngs_modulus_pa:.6g} "
              f"MPa, h = {1e3 * p.gap_m:.4g} mm, alpha = {p.length_coefficient:.4g} "
              f"({time.perf_counter() - t_swarm:.0f} s)", flush=True)

    res = identify_wing(ref, static.u, settings, progress, fitness=fit)
    p = res.parameters
    print(f"swarm {args.population} x {args.iterations}: {res.timings_s['swarm_s']:.1f} s "
          f"({1e3 * res.timings_s['per_evaluation_s']:.2f} ms per evaluation); "
          f"E = {1e-6 * p.youngs_modulus_pa:.6g} MPa, h = {1e3 * p.gap_m:.4g} mm, "
          f"alpha = {p.length_coefficient:.4g}, F = {res.fitness:.9f}")
    print(f"total {time.perf_counter() - t_all:.1f} s, peak RSS {_peak_rss_gb():.2f} GiB")


if __name__ == "__main__":
    main()
