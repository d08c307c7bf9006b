"""How much the PCG tolerance of the large-interface route moves the fitness, and what it costs.

Prepares the wing's fast fitness at a preset on the large-interface route (``output="solve"``:
PARDISO Schur complement, deflated PCG with the float32 preconditioner, Woodbury fallback), and
evaluates one batch of 50 sets - the coarse optimum, the box corner, seed 2's coarse optimum
and 47 random ones in the default search box (seed 1) - with the PCG solved to a relative
interface residual of 1e-8, 1e-5 and 1e-6. Prints per tolerance the batch time and the column
products with ``S_JJ``, and the largest and median fitness change against 1e-8
(docs/equivalence.md, "Accuracy the swarm needs").

Run:  python benchmarks/probe_swarm_tolerance.py [--preset coarse|medium|paper]
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from telewing.contact.reference import build_reference_model, reference_static
from telewing.equivalence import fast as fastmod
from telewing.equivalence.wing import IdentificationSettings, prepare_wing_fitness
from telewing.geometry.settings import preset
from telewing.geometry.wing_mesh import build_wing_mesh

TOLERANCES = (1e-8, 1e-5, 1e-6)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="coarse", choices=("coarse", "medium", "paper"))
    args = parser.parse_args(argv)
    wing = build_wing_mesh(preset(args.preset)).at_extension(1.0)
    ref = build_reference_model(wing)
    static = reference_static(ref)
    settings = IdentificationSettings(output="solve")
    fit = prepare_wing_fitness(ref, static.u, settings)
    print(f"preset {args.preset}: n_J = {fit.fast.n_interface_dofs}, set-up {fit.setup_s:.1f} s",
          flush=True)
    rng = np.random.default_rng(1)
    b = settings.bounds
    params = np.column_stack([10.0 ** rng.uniform(*np.log10(b.youngs_modulus_pa), 50),
                              rng.uniform(*b.gap_m, 50), rng.uniform(*b.length_coefficient, 50)])
    params[:3] = [[263e9, 1e-3, 7.82], [1e12, 1e-3, 10.0], [122e9, 0.971e-3, 8.33]]
    columns = [0]
    product = fastmod.symmetric_matmul

    def counted(a, x):  # the products with S_JJ (the only symmetric_matmul of the route)
        columns[0] += x.shape[1]
        return product(a, x)

    fastmod.symmetric_matmul = counted
    f = {}
    for tol in TOLERANCES:
        at = replace(fit, fast=replace(fit.fast, _solver=replace(fit.fast._solver,
                                                                 krylov_tol=tol)))
        columns[0] = 0
        t = time.perf_counter()
        f[tol] = np.asarray(at(params))
        print(f"tolerance {tol:g}: batch {time.perf_counter() - t:.1f} s, "
              f"{columns[0]} column products with S_JJ", flush=True)
    for tol in TOLERANCES[1:]:
        d = np.abs(f[tol] - f[TOLERANCES[0]])
        print(f"tolerance {tol:g}: fitness change max {d.max():.2e}, median {np.median(d):.2e}; "
              f"best set the same: {np.argmax(f[tol]) == np.argmax(f[TOLERANCES[0]])}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
