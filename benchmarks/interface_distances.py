"""How far apart are the two meshes of each contact interface? Nearest partners and facing nodes.

    python benchmarks/interface_distances.py [--presets coarse medium paper] [--extension 1000]

The article's rule builds a rod for every pair with ``l <= alpha h`` (docs/equivalence.md,
"Rods"); a rod between nodes a distance ``d`` apart in the interface's plane is inclined by
``atan(d / h)`` from the normal, and its tangential stiffness (the resistance to the
frictionless sliding) is ``(d / h)^2`` times its normal stiffness. This benchmark prints, per
preset and interface, at the extension given:

- the in-plane distance from every wing-side overlap node to its nearest middle-part node
  (median, mean, largest) and the inclination of that rod at h = 1 mm, the largest gap of the
  search box: the "nearest partner" second rule of issue 14 in numbers;
- the wing-side nodes that have a middle-part node at the same in-plane position (within
  1 micrometre): the only pairs that alpha = 1 connects, with their chordwise and spanwise
  positions.

Writes nothing. Figures: docs/equivalence.md ("The nearest partner, measured").
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.spatial import cKDTree

from telewing.equivalence.wing import wing_rod_interfaces
from telewing.geometry import build_wing_mesh, preset

FACING_M = 1e-6  # in-plane distance below which two nodes count as facing [m]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", nargs="+", default=["coarse", "medium", "paper"],
                    choices=("coarse", "medium", "paper"))
    ap.add_argument("--extension", type=float, default=1000.0, help="e [mm]")
    args = ap.parse_args(argv)
    for name in args.presets:
        model = build_wing_mesh(preset(name)).at_extension(1e-3 * args.extension)
        x = model.mesh.nodes_m
        for itf in wing_rod_interfaces(model):
            w, m = x[itf.wing_nodes, :2], x[itf.middle_nodes, :2]
            d, _ = cKDTree(m).query(w)
            d_mm = 1e3 * d
            facing = d < FACING_M
            print(f"{name} {itf.name} (e = {args.extension:g} mm): {w.shape[0]} wing-side, "
                  f"{m.shape[0]} middle-part overlap nodes; nearest partner in the plane: "
                  f"median {np.median(d_mm):.2f} mm, mean {d_mm.mean():.2f} mm, largest "
                  f"{d_mm.max():.2f} mm; inclination at h = 1 mm: median "
                  f"{np.degrees(np.arctan(np.median(d_mm))):.0f} deg (tangential / normal "
                  f"stiffness {np.median(d_mm) ** 2:.1f})")
            xs = np.unique(np.round(1e3 * w[facing, 0], 1))
            ys = np.unique(np.round(1e3 * w[facing, 1], 1))
            print(f"  facing nodes: {int(facing.sum())}, at X = {xs.tolist()} mm, "
                  f"Y = {ys.tolist()} mm")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
