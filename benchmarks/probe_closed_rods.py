"""Probe of a second candidate set for the rod rule: only the static reference's closed points.

    python benchmarks/probe_closed_rods.py [--preset coarse] [--seed 0]
        [--given E_MPa,h_mm,alpha ...]

The article's rule builds a rod for every pair of overlap nodes with ``l <= alpha h``
(docs/equivalence.md "Rods"). In the loaded base state the contact is closed at 10-19 % of the
overlap's contact points only (two bands near the ends of the overlap), and the modal
reference ties exactly those points along the normal. This probe keeps the article's pairing
rule but offers it only the nodes of that state:

- wing side: the slave nodes of the mortar pairing that are closed in the static reference;
- middle part: the master nodes in the support of those closed rows (the nodes whose faces
  carry the closed points' mortar weights).

It runs the 50 x 50 swarm of the default identification on these candidates (or evaluates
``--given`` parameter sets), builds the rod model, solves its modes and correlates it with the
reference exactly as the study does (the first four out-of-plane wing modes, the accuracy
bounds of docs/equivalence.md). It writes nothing. Figures: docs/equivalence.md ("A second
candidate set, probed: the closed points").

The probe is of the identified extension only: at another morph state the candidates would be
the closed points of that state's own contact solve.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np
from _default_case import default_case

from telewing.contact.reference import contact_layout, reference_modes
from telewing.equivalence.rods import RodParameters
from telewing.equivalence.states import ACCURACY_BOUNDS
from telewing.equivalence.wing import (
    build_equivalent_model,
    correlate,
    equivalent_modes,
    identify_wing,
    prepare_wing_fitness,
    wing_rod_interfaces,
)
from telewing.modal.classes import wing_mode_classes
from telewing.study.settings import IdentificationStageSettings
from telewing.study.stages import equivalent_classes


def closed_interfaces(layout, static, move):
    """The wing's rod interfaces restricted to the closed points of ``static`` and the middle
    part's nodes that carry their mortar weights; tuple of RodInterface."""
    out = []
    for itf, state in zip(wing_rod_interfaces(layout.model, move), static.interfaces,
                          strict=True):
        c = layout.couplings[itf.name]
        rows = np.nonzero(state.closed)[0]
        middle = c.master_nodes[np.unique(c.m[rows].indices)]
        out.append(replace(itf, wing_nodes=np.intersect1d(itf.wing_nodes, c.slave_nodes[rows]),
                           middle_nodes=np.intersect1d(itf.middle_nodes, middle)))
    return tuple(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="coarse", choices=("coarse", "medium", "paper"))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--given", nargs="*", default=[],
                    help="parameter sets E_MPa,h_mm,alpha to evaluate instead of the swarm")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    case = default_case(args.preset)
    config, rs, model, ref, static = (case.config, case.reference_settings, case.model,
                                      case.reference, case.static)
    ref_modes = reference_modes(ref, rs.n_modes, base_state=static)
    ref_classes = wing_mode_classes(model.mesh, ref.dofmap, ref.m, ref_modes.phi)
    layout = contact_layout(model, rs.supports)
    del case, ref  # K and M of the contact model (GBs at paper size) are not needed any more
    base = IdentificationStageSettings.of(config)
    st = base.state
    interfaces = closed_interfaces(layout, static, st.wing_side_move)
    print(f"preset {args.preset}: reference {time.perf_counter() - t0:.1f} s", flush=True)
    for itf, s in zip(interfaces, static.interfaces, strict=True):
        print(f"  {itf.name}: {np.count_nonzero(s.closed)} of {s.closed.size} contact points "
              f"closed; candidates {itf.wing_nodes.size} wing-side, {itf.middle_nodes.size} "
              f"middle-part nodes", flush=True)
    if args.given:
        sets = [RodParameters(1e6 * e, 1e-3 * h, a)
                for e, h, a in (map(float, g.split(",")) for g in args.given)]
    else:
        swarm = replace(base.swarm, pso=replace(base.swarm.pso, seed=args.seed))
        t = time.perf_counter()
        fit = prepare_wing_fitness(layout, static.u, swarm, interfaces=interfaces)
        print(f"  fast path: {time.perf_counter() - t:.1f} s", flush=True)

        def progress(it, best, p):
            if it % 10 == 0 or it == swarm.pso.n_iterations:
                print(f"  iteration {it}: F = {best:.6f} at E {p.youngs_modulus_pa / 1e6:.5g} "
                      f"MPa, h {1e3 * p.gap_m:.3g} mm, alpha {p.length_coefficient:.3g}",
                      flush=True)

        res = identify_wing(layout, static.u, swarm, progress, fitness=fit)
        fit.fast.close()
        print(f"  swarm: {time.perf_counter() - t:.1f} s", flush=True)
        sets = [res.parameters]
    for p in sets:
        t = time.perf_counter()
        eq = build_equivalent_model(model, p, rs.supports, area_m2=st.area_m2,
                                    wing_side_move=st.wing_side_move, interfaces=interfaces)
        if eq.n_rods == 0:
            print(f"E {p.youngs_modulus_pa / 1e6:.5g} MPa, h {1e3 * p.gap_m:.3g} mm, alpha "
                  f"{p.length_coefficient:.3g}: no rod")
            continue
        modes = equivalent_modes(eq, st.n_modes)
        corr = correlate(layout, static.u, ref_modes, eq, base.n_correlation_modes,
                         pressure_pa=base.pressure_pa, eq_modes=modes, ref_classes=ref_classes,
                         eq_classes=equivalent_classes(model, eq, modes), measure=base.fitness)
        s = corr.summary()
        fe = " / ".join(f"{100 * x:+.2f}" for x in corr.modal.relative_error)
        print(f"E {p.youngs_modulus_pa / 1e6:.5g} MPa, h {1e3 * p.gap_m:.3g} mm, alpha "
              f"{p.length_coefficient:.3g}: {eq.n_rods} rods, F {corr.fitness:.6f}, static "
              f"{s['max_static_error_percent']:.2f} %, frequencies {fe} %, paired MAC "
              f"{' / '.join(f'{m:.3f}' for m in corr.modal.pairing.paired_mac)}, off-pair "
              f"{s['max_off_pair_mac']:.3f} ({time.perf_counter() - t:.1f} s)")
        for miss in ACCURACY_BOUNDS.misses(corr):
            print(f"    misses: {miss}")
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
