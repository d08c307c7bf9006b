"""Where a swarm iteration's time goes on the large-interface route (issue 14).

The preset's wing at e = 1000 mm is prepared as the identification does it (contact reference,
then the fast path with ``output="solve"``: PARDISO Schur complement, float32 ``A^-1``, deflated
PCG with the soft modes, Woodbury for the sets PCG leaves). One batch of random parameter sets
in the default search box (the swarm's first iteration; seed 0, as
``benchmarks/identify_scale.py``) then goes through the production path with timers around
the products with ``S_JJ`` and ``A^-1``, the PCG chunks and the Woodbury groups. Printed: the
set-up, the peak memory, every PCG chunk and Woodbury group (sets, rods, seconds) and the
split of the batch's time.

Run:  python benchmarks/profile_interface.py [--preset coarse|medium|paper] [--batch 50]
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

import telewing.equivalence.fast as fast
import telewing.equivalence.woodbury as woodbury
from telewing.contact.reference import build_reference_model, reference_static
from telewing.equivalence.pso import PSOSettings
from telewing.equivalence.wing import IdentificationSettings, prepare_wing_fitness
from telewing.geometry.settings import preset
from telewing.geometry.wing_mesh import build_wing_mesh


def _peak_rss_gib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2


class _Timers:
    """Wraps the module-level product functions and the solver's two groups with timers."""

    def __init__(self, schur: np.ndarray, ainv: np.ndarray) -> None:
        self.schur, self.ainv = schur, ainv
        self.seconds = {"S_JJ products": 0.0, "A^-1 products": 0.0, "PCG": 0.0, "Woodbury": 0.0}
        self.calls = {"S_JJ products": 0, "A^-1 products": 0}
        self.columns = {"S_JJ products": 0, "A^-1 products": 0}

    def _product(self, inner):
        def timed(a, x):
            t = time.perf_counter()
            out = inner(a, x)
            key = ("S_JJ products" if a is self.schur else
                   "A^-1 products" if a is self.ainv else None)
            if key is not None:
                self.seconds[key] += time.perf_counter() - t
                self.calls[key] += 1
                self.columns[key] += x.shape[1]
            return out
        return timed

    def install(self) -> None:
        fast.symmetric_matmul = self._product(fast.symmetric_matmul)
        fast.matmul = self._product(fast.matmul)
        woodbury.matmul = self._product(woodbury.matmul)
        chunk, group = fast.WoodburyUpdate._krylov_chunk, fast.WoodburyUpdate._woodbury_group
        timers = self

        def krylov_chunk(solver, model, rods, cols, *args):
            t = time.perf_counter()
            left = chunk(solver, model, rods, cols, *args)
            dt = time.perf_counter() - t
            timers.seconds["PCG"] += dt
            print(f"  PCG chunk of {len(cols)} sets: {dt:.1f} s, left for Woodbury "
                  f"{[int(c) for c in left]}", flush=True)
            return left

        def woodbury_group(solver, model, rods, cols, *args):
            t = time.perf_counter()
            group(solver, model, rods, cols, *args)
            dt = time.perf_counter() - t
            timers.seconds["Woodbury"] += dt
            print(f"  Woodbury group {[int(c) for c in cols]} "
                  f"({[rods[c].k.size for c in cols]} rods): {dt:.1f} s", flush=True)

        fast.WoodburyUpdate._krylov_chunk = krylov_chunk
        fast.WoodburyUpdate._woodbury_group = woodbury_group


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="paper", choices=("coarse", "medium", "paper"))
    ap.add_argument("--batch", type=int, default=50)
    args = ap.parse_args()

    t = time.perf_counter()
    model = build_wing_mesh(preset(args.preset)).at_extension(1.0)
    ref = build_reference_model(model)
    u = reference_static(ref).u
    print(f"preset {args.preset}: mesh and contact reference {time.perf_counter() - t:.1f} s",
          flush=True)
    settings = IdentificationSettings(pso=PSOSettings(n_particles=args.batch), output="solve")
    fit = prepare_wing_fitness(ref, u, settings)
    del ref
    fm = fit.fast
    solver = fm._solver
    print(f"fast path: n_J = {fm.n_interface_dofs}, set-up {fit.setup_s:.1f} s, A^-1 "
          f"{solver.inverse.ainv.dtype}, peak RSS {_peak_rss_gib():.2f} GiB", flush=True)

    rng = np.random.default_rng(0)
    b = settings.bounds
    params = np.column_stack([
        10.0 ** rng.uniform(*np.log10(b.youngs_modulus_pa), args.batch),
        rng.uniform(*b.gap_m, args.batch), rng.uniform(*b.length_coefficient, args.batch)])
    n_rods = np.array([fm.rod_rows(h, a)[1].size for _, h, a in params])
    print(f"batch: {args.batch} sets, rods per set median {int(np.median(n_rods))}, "
          f"max {n_rods.max()}", flush=True)
    timers = _Timers(fm._system.cond.schur, solver.inverse.ainv)
    timers.install()
    t = time.perf_counter()
    f = fit(params)
    total = time.perf_counter() - t
    print(f"batch {total:.1f} s ({int(np.isnan(f).sum())} singular), peak RSS "
          f"{_peak_rss_gib():.2f} GiB")
    for key, s in timers.seconds.items():
        extra = (f" in {timers.calls[key]} products of {timers.columns[key]} columns"
                 if key in timers.calls else "")
        print(f"  {key:14s} {s:7.1f} s{extra}")


if __name__ == "__main__":
    main()
