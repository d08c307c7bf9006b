"""Would another static criterion rank the rod sets as their modes do? Other regions, and a
second, torsional load case.

    python benchmarks/probe_static_criteria.py [--preset paper] E_MPa,h_mm,alpha ...

The identification fits the static case of 1 Pa on the lower skin (a bending load) on the
focus region (the external segment, docs/method.md §5). On the paper mesh it prefers rod sets
whose torsion is 2.5-3.7 % soft to the sets that meet every accuracy bound
(docs/equivalence.md, "On the paper mesh: yes, but not where the static criterion looks").
For every given set this probe prints the default criterion (``relative_error``: one minus
the relative error norm of the node translations) and the maximum error (normalised by the
region's largest reference displacement)

- of the 1 Pa case on several regions: the focus region (the method's), the whole wing
  (every part but the middle one), the upper and lower actuator parts (the wing side of the
  interfaces), the middle part, and every node;
- of a torsional case on the focus region: the lower-skin pressure +1 Pa ahead of the
  actuator's centre line and -1 Pa behind it (no net lift).

The rod model is one linear model of one interface state, so the reference of the torsional
case is the contact reference linearised about the 1 Pa solution's contact state (its closed
points tied along the normal, the open ones free: the modes' base state, docs/contact.md).
For the 1 Pa load that linear solve reproduces the contact solution; the probe prints the
difference as a check. Writes nothing.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _default_case import default_case

from telewing.contact.solve import contact_reduction
from telewing.equivalence.fitness import relative_error_fitness
from telewing.equivalence.rods import RodParameters
from telewing.equivalence.wing import build_equivalent_model
from telewing.fem.loads import pressure_load
from telewing.fem.static import solve_static
from telewing.study.settings import IdentificationStageSettings


def regions(mesh) -> dict[str, np.ndarray]:
    """Node sets compared: name -> int ndarray of node indices."""
    s = mesh.node_sets
    return {"focus": s["focus"], "wing": s["wing"],
            "actuator upper+lower": np.union1d(s["actuator_upper"], s["actuator_lower"]),
            "middle": s["actuator_middle"], "all": np.arange(mesh.n_nodes)}


def torsional_load(model, dofmap, x_axis_m: float, pressure_pa: float = 1.0) -> np.ndarray:
    """Lower-skin pressure +p ahead of X = ``x_axis_m`` and -p behind it (pushing up ahead,
    down behind) [N], shape (n_dofs,)."""
    nodes = model.mesh.nodes_m
    f = np.zeros(dofmap.n_dofs)
    for faces in model.face_sets["lower_skin"].arrays():
        if len(faces):
            x = nodes[faces, 0].mean(axis=1)
            f += pressure_load(nodes, dofmap, faces,
                               np.where(x < x_axis_m, pressure_pa, -pressure_pa))
    return f


def scores(u_ref: np.ndarray, u_eq: np.ndarray, dofs: np.ndarray) -> str:
    """Criterion and maximum error of the translations ``dofs`` (3 per node)."""
    ur, ue = u_ref[dofs], u_eq[dofs]
    err = np.linalg.norm((ue - ur).reshape(-1, 3), axis=1)
    scale = np.linalg.norm(ur.reshape(-1, 3), axis=1).max()
    return f"F {float(relative_error_fitness(ur, ue)):.6f} max {100 * err.max() / scale:.2f} %"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="paper", choices=("coarse", "medium", "paper"))
    ap.add_argument("sets", nargs="+", metavar="E_MPa,h_mm,alpha")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    case = default_case(args.preset)
    ref, model, rs = case.reference, case.model, case.reference_settings
    geo = case.config.wing_settings().geometry
    x_axis = geo.actuator_x_center_over_c * geo.chord_m
    loads = np.column_stack([ref.lower_skin_pressure(rs.pressure_pa),
                             torsional_load(model, ref.dofmap, x_axis, rs.pressure_pa)])
    red = contact_reduction(ref.dofmap, list(ref.couplings.values()),
                            [s.closed for s in case.static.interfaces], ref.supports.prescribed,
                            ref.supports.constraints)
    u_ref = solve_static(ref.k, loads, red).u
    check = np.abs(u_ref[:, 0] - case.static.u).max() / np.abs(case.static.u).max()
    u_ref[:, 0] = case.static.u  # the method's reference of the 1 Pa case
    dofs = {name: ref.dofmap.dofs(nodes) for name, nodes in regions(model.mesh).items()}
    print(f"preset {args.preset}: reference {time.perf_counter() - t0:.1f} s; linearised 1 Pa "
          f"case against the contact solution: {check:.1e} (largest difference / largest "
          f"displacement); torsional case about X = {1e3 * x_axis:.0f} mm; regions "
          + ", ".join(f"{k} {v.size // 3} nodes" for k, v in dofs.items()), flush=True)
    st = IdentificationStageSettings.of(case.config).state
    supports = rs.supports
    del case, ref  # K of the contact model (GBs at paper size) is not needed any more
    for text in args.sets:
        e, h, a = map(float, text.split(","))
        t = time.perf_counter()
        eq = build_equivalent_model(model, RodParameters(1e6 * e, 1e-3 * h, a), supports,
                                    area_m2=st.area_m2, wing_side_move=st.wing_side_move)
        f_eq = np.column_stack([eq.lower_skin_pressure(rs.pressure_pa),
                                torsional_load(model, eq.dofmap, x_axis, rs.pressure_pa)])
        u_eq = solve_static(eq.k, f_eq, eq.reduction()).u
        cells = "; ".join(f"{name} {scores(u_ref[:, 0], u_eq[:, 0], d)}"
                          for name, d in dofs.items())
        print(f"E {e:g} MPa, h {h:g} mm, alpha {a:g} ({eq.n_rods} rods, "
              f"{time.perf_counter() - t:.1f} s):\n  1 Pa case: {cells}\n  torsional case: "
              f"focus {scores(u_ref[:, 1], u_eq[:, 1], dofs['focus'])}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
