"""Meshing the telescopic wing at the published size: time and peak memory.

Run:  python benchmarks/mesh_scale.py [--preset paper]      (target: under 60 s)
"""

from __future__ import annotations

import argparse
import resource
import time

from telewing.geometry.settings import preset
from telewing.geometry.wing_mesh import build_wing_mesh


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="paper", choices=("coarse", "medium", "paper"))
    args = ap.parse_args()
    t = time.perf_counter()
    wing = build_wing_mesh(preset(args.preset))
    total = time.perf_counter() - t
    mesh = wing.mesh
    n_el = sum(b.n_elements for b in mesh.blocks)
    print(f"preset {args.preset}: {mesh.n_nodes} nodes, {n_el} elements")
    print(f"gmsh meshing: {wing.meshing_seconds:.1f} s; total build: {total:.1f} s")
    peak_gb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2
    print(f"peak memory (max RSS): {peak_gb:.2f} GiB")


if __name__ == "__main__":
    main()
