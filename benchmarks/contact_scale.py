"""Contact reference model at the paper size: static solve (1 Pa) and the 20 lowest modes.

Meshes the telescopic wing at the ``paper`` preset (about 1.04 M DOFs), places it at
e = 1000 mm (the largest overlap), assembles it, pairs the two contact interfaces (dual
mortar), solves the static reference case with the condensed active set (one factorization,
iterations in the space of the contact rows: :mod:`telewing.contact.condensed`) and the 20
lowest modes about the loaded state (the static solution's contact state; ``--base-state
touching`` for every overlap point closed), with the class of every mode (docs/modal.md).
Prints the time of every stage and of every active-set iteration, what the augmentation of the
condensed solve did, and the peak memory. Target: static + modes under 6 minutes, under 16 GB.

Run:  python benchmarks/contact_scale.py [--preset paper] [--extension 1000] [--modes 20]
                                         [--base-state loaded|touching]
"""

from __future__ import annotations

import argparse
import resource
import time

from telewing.contact.reference import reference_modes, reference_static
from telewing.contact.staged import build_reference_model_timed
from telewing.geometry import build_wing_mesh, preset
from telewing.modal.classes import wing_mode_classes


def _peak_rss_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="paper")
    parser.add_argument("--extension", type=float, default=1000.0, metavar="MM")
    parser.add_argument("--modes", type=int, default=20)
    parser.add_argument("--base-state", choices=("loaded", "touching"), default="loaded")
    args = parser.parse_args()

    t0 = time.perf_counter()
    model = build_wing_mesh(preset(args.preset)).at_extension(1e-3 * args.extension)
    t_mesh = time.perf_counter() - t0
    print(f"mesh ({args.preset}, e = {args.extension:g} mm): {model.mesh.n_nodes} nodes, "
          f"{sum(b.n_elements for b in model.mesh.blocks)} elements, {t_mesh:.1f} s", flush=True)

    ref, t_build = build_reference_model_timed(model)
    n_s = sum(c.slave_nodes.size for c in ref.couplings.values())
    print(f"assembly of K and M: {ref.dofmap.n_dofs} DOFs, {t_build['assembly']:.1f} s")
    print(f"pairing (mortar, 2 interfaces): {n_s} slave nodes, {t_build['pairing']:.1f} s")
    print(f"supports: {t_build['supports']:.1f} s   peak RSS so far {_peak_rss_gb():.2f} GiB",
          flush=True)

    t1 = time.perf_counter()
    sol = reference_static(ref, nodes_m=ref.model.mesh.nodes_m)
    t_static = time.perf_counter() - t1
    tm = sol.timings_s
    print(f"static setup: reduction {tm['reduction']:.1f} s, factorization of K_0 "
          f"{tm['factorization']:.1f} s ({sol.backend}), contact compliance "
          f"{tm['compliance']:.1f} s")
    for i, ((n_closed, n_changed), dt) in enumerate(zip(sol.history, tm["iterations"],
                                                        strict=True)):
        print(f"  active-set iteration {i + 1:2d}: {n_closed:5d} closed, {n_changed:5d} changed, "
              f"{dt:.2f} s")
    closed = ", ".join(f"{name} {100 * st.closed.mean():.1f} %" for name, st in
                       zip(ref.couplings, sol.interfaces, strict=True))
    print(f"static total: {t_static:.1f} s, {len(sol.history)} iterations, "
          f"converged {sol.converged}; closed fraction: {closed}   peak RSS "
          f"{_peak_rss_gb():.2f} GiB", flush=True)
    for note in sol.notes:
        print(f"  {note}")

    t2 = time.perf_counter()
    modes = reference_modes(ref, args.modes, sol if args.base_state == "loaded" else None)
    t_modes = time.perf_counter() - t2
    print(f"{args.modes} modes ({args.base_state} state, {modes.backend}): {t_modes:.1f} s, "
          f"converged {modes.converged}")
    classes = wing_mode_classes(ref.model.mesh, ref.dofmap, ref.m, modes.phi).classes
    print("  frequencies [Hz]: " + ", ".join(f"{f:.3f} {c}" for f, c in
                                             zip(modes.frequencies_hz, classes, strict=True)))
    print(f"static + modes: {t_static + t_modes:.1f} s (target < 360 s); with mesh, assembly "
          f"and pairing {time.perf_counter() - t0:.1f} s")
    print(f"peak memory (max RSS): {_peak_rss_gb():.2f} GiB (target < 16 GB)")


if __name__ == "__main__":
    main()
