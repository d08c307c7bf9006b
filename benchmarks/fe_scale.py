"""FE core at the paper size: assembly, factorization and 20 modes of a ~1.1 M-DOF model.

The model is a mixed shell-and-solid wing box of the published size class: a closed
rectangular shell tube (quadrilaterals, with a band of triangles) of 1000 x 120 mm section and
3000 mm span, and a solid steel bar (hexahedra, with a band of wedges) inside it, tied to the
upper and lower skins by shape-function MPCs. Clamped at the root (Y = 0). Prints the figures
that the README's performance section quotes.

Run:  python benchmarks/fe_scale.py [--size MM]     (default element size 6.3 mm -> ~1.1 M DOFs)
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from telewing.fem.assembly import assemble
from telewing.fem.constraints import build_reduction, fix_existing, tie_nodes_to_faces
from telewing.fem.dofs import build_dof_map
from telewing.fem.linsolve import factorize
from telewing.fem.materials import ALUMINIUM, STEEL
from telewing.fem.mesh import ElementBlock, Mesh
from telewing.fem.modal import solve_modes


def _grid_quads(ni: int, nj: int, closed_i: bool) -> np.ndarray:
    """Quads of a structured (ni x nj) node grid, node id = i * nj + j; i periodic if closed."""
    idx = np.arange(ni * nj).reshape(ni, nj)
    i_next = np.roll(idx, -1, axis=0) if closed_i else idx[1:]
    a = idx if closed_i else idx[:-1]
    return np.stack([a[:, :-1], i_next[:, :-1], i_next[:, 1:], a[:, 1:]], axis=-1).reshape(-1, 4)


def wing_box(size_m: float) -> tuple[Mesh, dict]:
    chord, height, span = 1.0, 0.12, 3.0
    # --- shell tube: perimeter parametrised counter-clockwise around the section
    n_w, n_h = round(chord / size_m), max(round(height / size_m), 2)
    xs = np.linspace(0, chord, n_w + 1)
    zs = np.linspace(-height / 2, height / 2, n_h + 1)
    perim = np.concatenate([
        np.stack([xs[:-1], np.full(n_w, -height / 2)], 1),
        np.stack([np.full(n_h, chord), zs[:-1]], 1),
        np.stack([xs[::-1][:-1], np.full(n_w, height / 2)], 1),
        np.stack([np.zeros(n_h), zs[::-1][:-1]], 1),
    ])
    n_s = round(span / size_m)
    ys = np.linspace(0, span, n_s + 1)
    n_p = perim.shape[0]
    shell_nodes = np.stack(
        [np.repeat(perim[:, 0], n_s + 1), np.tile(ys, n_p), np.repeat(perim[:, 1], n_s + 1)], 1
    )
    quads = _grid_quads(n_p, n_s + 1, closed_i=True)
    # a band of quads split into triangles (mixed mesh, as in the wing)
    band = (quads[:, 0] // (n_s + 1) >= n_w // 2) & (quads[:, 0] // (n_s + 1) < n_w // 2 + 8)
    tris = np.concatenate([quads[band][:, [0, 1, 2]], quads[band][:, [0, 2, 3]]])
    quads = quads[~band]
    # --- solid bar centred at 30 % chord, 60 mm wide, full box height
    hs = 0.010
    bx = np.linspace(0.27, 0.33, round(0.06 / hs) + 1)
    bz = np.linspace(-height / 2, height / 2, round(height / hs) + 1)
    by = np.linspace(0, span, round(span / hs) + 1)
    gx, gy, gz = np.meshgrid(bx, by, bz, indexing="ij")
    solid_nodes = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], 1)
    nx, ny, nz = len(bx), len(by), len(bz)
    sid = np.arange(nx * ny * nz).reshape(nx, ny, nz) + shell_nodes.shape[0]
    c = [sid[:-1, :-1, :-1], sid[1:, :-1, :-1], sid[1:, 1:, :-1], sid[:-1, 1:, :-1],
         sid[:-1, :-1, 1:], sid[1:, :-1, 1:], sid[1:, 1:, 1:], sid[:-1, 1:, 1:]]
    hexes = np.stack(c, -1).reshape(-1, 8)
    # hexes of the outboard tenth become two wedges each (split along the x-y diagonal)
    outboard = np.stack([x[:, -(ny // 10):, :] for x in c], -1).reshape(-1, 8)
    is_out = np.isin(hexes[:, 0], outboard[:, 0])
    h = hexes[is_out]
    wedges = np.concatenate([h[:, [0, 1, 2, 4, 5, 6]], h[:, [0, 2, 3, 4, 6, 7]]])
    hexes = hexes[~is_out]
    nodes = np.concatenate([shell_nodes, solid_nodes])
    blocks = (
        ElementBlock("quad4_shell", quads, ALUMINIUM, thickness_m=0.002, name="skin"),
        ElementBlock("tri3_shell", tris, ALUMINIUM, thickness_m=0.002, name="skin_tri"),
        ElementBlock("hex8", hexes, STEEL, name="bar"),
        ElementBlock("wedge6", wedges, STEEL, name="bar_wedge"),
    )
    top_bottom = np.abs(np.abs(solid_nodes[:, 2]) - height / 2) < 1e-9
    sets = {
        "root": np.nonzero(nodes[:, 1] < 1e-9)[0],
        "tied": (np.nonzero(top_bottom)[0] + shell_nodes.shape[0]),
    }
    faces = {"skin_quads": quads}
    return Mesh(nodes, blocks, sets), faces


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=float, default=6.3, help="shell element size [mm]")
    ap.add_argument("--modes", type=int, default=20)
    args = ap.parse_args()

    t = time.perf_counter()
    mesh, faces = wing_box(args.size / 1000.0)
    dm = build_dof_map(mesh)
    counts = ", ".join(f"{b.n_elements} {b.kind}" for b in mesh.blocks)
    print(f"model: {mesh.n_nodes} nodes, {sum(b.n_elements for b in mesh.blocks)} elements "
          f"({counts}), {dm.n_dofs} DOFs  [mesh {time.perf_counter() - t:.1f} s]", flush=True)

    t = time.perf_counter()
    k, m = assemble(mesh, dm)
    t_asm = time.perf_counter() - t
    print(f"assembly of K and M: {t_asm:.1f} s  (nnz {k.nnz:,})", flush=True)

    t = time.perf_counter()
    ties = tie_nodes_to_faces(mesh.nodes_m, dm, mesh.node_sets["tied"], faces["skin_quads"],
                              max_distance_m=1e-6)
    root = mesh.node_sets["root"]
    tied_root = np.isin(mesh.node_sets["tied"], root)
    if tied_root.any():  # tied root nodes are slaves; clamp only the others
        root = np.setdiff1d(root, mesh.node_sets["tied"])
    red = build_reduction(dm.n_dofs, [fix_existing(dm, root)], [ties])
    k_r, m_r = red.reduce_matrix(k), red.reduce_matrix(m)
    print(f"constraints ({ties.n_rows} MPC rows) and reduction: "
          f"{time.perf_counter() - t:.1f} s, {red.n_free} free DOFs", flush=True)

    sigma = -((2 * np.pi * 0.1) ** 2)
    t = time.perf_counter()
    fac = factorize(k_r - sigma * m_r, positive_definite=True)
    t_fac = time.perf_counter() - t
    fac.close()
    print(f"factorization ({fac.backend}): {t_fac:.1f} s", flush=True)

    t = time.perf_counter()
    sol = solve_modes(k, m, red, args.modes)
    t_modes = time.perf_counter() - t
    print(f"{args.modes} modes (factorization included, {sol.backend}): {t_modes:.1f} s; "
          f"f1..f5 = {np.round(sol.frequencies_hz[:5], 2)} Hz", flush=True)
    peak_gb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2
    print(f"peak memory (max RSS): {peak_gb:.1f} GiB")


if __name__ == "__main__":
    main()
