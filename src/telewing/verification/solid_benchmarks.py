"""Benchmarks of the solid and rod elements (references in ``references.toml``).

- ``cantilever_beam_solid_1..3``: a slender steel cantilever, L x b x h = 1000 x 30 x 20 mm
  (L/h = 50) along x, clamped at x = 0 (all translations of the root face). Its cross-section is
  a 6 x 4 grid of 5 mm cells whose top and bottom rows are split into triangles (diagonals
  mirrored about the mid-plane), and the cross-section mesh is extruded along x in 50 steps:
  600 hexahedra and 1200 wedges, hexahedra and wedges meeting on quadrilateral faces (the way a
  mixed quad/triangle mesh is extruded by gmsh). The wedges hold the outer fibres, i.e. most of the
  bending energy. The first three bending modes in the x-z plane (identified by their uz share
  of the mode shape) are reported as ``(beta L)^2 = omega sqrt(rho A L^4 / (E I))``,
  ``I = b h^3 / 12``, against Euler-Bernoulli.
- ``solid_patch_*``: the MacNeal-Harder (1985) solid patch test 2: a unit cube of
  7 distorted hexahedra (or the same patch split into 14 wedges), E = 1e6, nu = 0.25, the
  linear field u = 1e-3 (2x + y + z)/2, v = 1e-3 (x + 2y + z)/2, w = 1e-3 (x + y + 2z)/2
  prescribed at the 8 cube corners. The interior nodes must reproduce it, and every Gauss-point
  stress must equal the constant exact stress (sigma_xx = sigma_yy = sigma_zz = 2000,
  tau_yz = tau_xz = tau_xy = 400). Reported: the ratio computed/exact furthest from 1.
- ``rod_chain_discrete_*``: a fixed-free chain of N = 10 equal steel rods along the oblique
  axis (1, 2, 2)/3 (motion kept along the axis by two linear constraints per node), axial
  frequencies as ``omega L / c``, ``c = sqrt(E / rho)``, against the exact solution of the
  discrete consistent-mass chain ``omega_n = (c / l) sqrt(6 (1 - cos t_n) / (2 + cos t_n))``,
  ``t_n = (2n - 1) pi / (2N)``.
- ``rod_bar_continuous_*``: the same chain with N = 200 rods against the continuous fixed-free
  bar ``omega_n L / c = (2n - 1) pi / 2``.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np
import scipy.sparse as sp

from ..fem.assembly import assemble
from ..fem.constraints import LinearConstraints, build_reduction, fix
from ..fem.dofs import build_dof_map
from ..fem.elements import solid_hex8, solid_wedge6
from ..fem.materials import IsotropicMaterial
from ..fem.mesh import ElementBlock, Mesh
from ..fem.modal import solve_modes
from ..fem.static import solve_static

# ---------------------------------------------------------------- slender cantilever beam ----
BEAM_STEEL = IsotropicMaterial(206e9, 0.3, 7850.0, "steel")
BEAM_LENGTH_M, BEAM_WIDTH_M, BEAM_HEIGHT_M = 1.0, 0.030, 0.020
#: Cells along x (length), y (width), z (height).
BEAM_CELLS = (50, 6, 4)


def extruded_beam_mesh(
    length_m: float, width_m: float, height_m: float, cells: tuple[int, int, int],
    material: IsotropicMaterial, wedge_rows: tuple[int, ...],
) -> tuple[Mesh, np.ndarray]:
    """Box beam along x: a y-z grid of quads and triangle pairs extruded along x.

    Parameters
    ----------
    length_m, width_m, height_m : float
        Extent along x, y, z [m].
    cells : (nx, ny, nz)
    material : IsotropicMaterial
    wedge_rows : tuple of int
        Rows k (along z) of cross-section cells split into two triangles (-> wedges); the
        diagonal of a row in the lower half runs from (y_j, z_k) to (y_j+1, z_k+1), mirrored in the
        upper half. The other cells are quads (-> hexahedra).

    Returns
    -------
    mesh : Mesh
        Blocks ``"hex"`` (hex8) and ``"wedge"`` (wedge6), those that are non-empty.
    grid : ndarray of int, shape (nx + 1, ny + 1, nz + 1)
        Node index of each grid point.
    """
    nx, ny, nz = cells
    x, y, z = (np.linspace(0.0, s, n + 1) for s, n in
               ((length_m, nx), (width_m, ny), (height_m, nz)))
    gx, gy, gz = np.meshgrid(x, y, z, indexing="ij")
    nodes = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)
    grid = np.arange(nodes.shape[0]).reshape(gx.shape)
    hexes, wedges = [], []
    for j in range(ny):
        for k in range(nz):
            # cross-section quad, counter-clockwise about +x, at x_i (a) and x_i+1 (b)
            corners = ((0, 0), (1, 0), (1, 1), (0, 1))
            a = [grid[:-1, j + dj, k + dk] for dj, dk in corners]
            b = [grid[1:, j + dj, k + dk] for dj, dk in corners]
            if k not in wedge_rows:
                hexes.append(np.stack(a + b, axis=1))
                continue
            tris = ((0, 1, 2), (0, 2, 3)) if 2 * k < nz else ((0, 1, 3), (1, 2, 3))
            for t in tris:
                wedges.append(np.stack([a[i] for i in t] + [b[i] for i in t], axis=1))
    blocks = []
    if hexes:
        blocks.append(ElementBlock("hex8", np.concatenate(hexes), material, name="hex"))
    if wedges:
        blocks.append(ElementBlock("wedge6", np.concatenate(wedges), material, name="wedge"))
    return Mesh(nodes, blocks, {"root": grid[0].ravel()}), grid


@cache
def cantilever_beam_bending() -> np.ndarray:
    """First three x-z bending frequency parameters (beta L)^2 of the benchmark beam, shape (3,)."""
    nz = BEAM_CELLS[2]
    mesh, _ = extruded_beam_mesh(BEAM_LENGTH_M, BEAM_WIDTH_M, BEAM_HEIGHT_M, BEAM_CELLS,
                                 BEAM_STEEL, wedge_rows=(0, nz - 1))
    dm = build_dof_map(mesh)
    k, m = assemble(mesh, dm)
    reduction = build_reduction(dm.n_dofs, [fix(dm, mesh.node_sets["root"])])
    modes = solve_modes(k, m, reduction, 8)
    phi = dm.nodal_field(modes.phi)[:, :3, :]  # (n_nodes, 3, n_modes)
    uz_share = (phi[:, 2] ** 2).sum(axis=0) / (phi**2).sum(axis=(0, 1))
    bending_z = np.nonzero(uz_share > 0.9)[0][:3]
    if bending_z.size < 3:
        raise RuntimeError("cantilever beam: fewer than three x-z bending modes found")
    area = BEAM_WIDTH_M * BEAM_HEIGHT_M
    inertia = BEAM_WIDTH_M * BEAM_HEIGHT_M**3 / 12.0
    omega = 2.0 * np.pi * modes.frequencies_hz[bending_z]
    return omega * np.sqrt(
        BEAM_STEEL.density_kgm3 * area * BEAM_LENGTH_M**4 / (BEAM_STEEL.youngs_modulus_pa * inertia)
    )


# ------------------------------------------------------------------ MacNeal-Harder patch ----
PATCH_MATERIAL = IsotropicMaterial(1e6, 0.25, 1.0, "patch")
#: Interior nodes of MacNeal & Harder (1985) test 2, node p near cube corner p.
PATCH_INTERIOR = np.array(
    [[0.249, 0.342, 0.192], [0.826, 0.288, 0.288], [0.850, 0.649, 0.263],
     [0.273, 0.750, 0.230], [0.320, 0.186, 0.643], [0.677, 0.305, 0.683],
     [0.788, 0.693, 0.644], [0.165, 0.745, 0.702]]
)
#: Unit-cube corners in hexahedron order.
PATCH_CORNERS = solid_hex8.NODE_XI * 0.5 + 0.5


def patch_exact_displacement(xyz: np.ndarray) -> np.ndarray:
    """MacNeal-Harder patch field u, v, w [length] at points xyz (n, 3), shape (n, 3)."""
    a = np.array([[2.0, 1.0, 1.0], [1.0, 2.0, 1.0], [1.0, 1.0, 2.0]])
    return 0.5e-3 * xyz @ a.T


def patch_exact_stress() -> np.ndarray:
    """Exact constant stress of the patch field, Voigt (xx, yy, zz, yz, xz, xy), shape (6,)."""
    eps = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0]) * 1e-3  # engineering shear strains
    return PATCH_MATERIAL.elasticity_3d() @ eps


def _patch_hexes() -> np.ndarray:
    """The 7 hexahedra (node ids: interior 0-7, corners 8-15), shape (7, 8).

    The centre one, and one between each face of the cube and the facing face of the centre one
    (orientation fixed afterwards by :func:`_orient`).
    """
    faces = ((0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (3, 2, 6, 7), (0, 3, 7, 4), (1, 2, 6, 5))
    hexes = [np.arange(8)] + [np.array([8 + i for i in f] + list(f)) for f in faces]
    return np.array(hexes)


def _patch_wedges() -> np.ndarray:
    """The 14 wedges of the patch split conformingly (node ids as in ``_patch_hexes``).

    Each hexahedron is cut into two wedges between two opposite "cap" faces, whose diagonals
    must agree with the neighbour sharing the face: the centre, bottom and top hexahedra are cut
    between their z faces along the diagonal of local nodes 0-2; the four side hexahedra between
    the faces they share with each other, along the diagonal from the outer corner at z = 0 to the
    interior node above it.
    """
    i, c = np.arange(8), np.arange(8) + 8
    caps = [  # (a, b, c, d) and the opposite face (a', b', c', d'); cut along a-c, a'-c'
        ((i[0], i[1], i[2], i[3]), (i[4], i[5], i[6], i[7])),  # centre
        ((c[0], c[1], c[2], c[3]), (i[0], i[1], i[2], i[3])),  # bottom
        ((i[4], i[5], i[6], i[7]), (c[4], c[5], c[6], c[7])),  # top
        ((c[0], i[0], i[4], c[4]), (c[1], i[1], i[5], c[5])),  # front (y = 0)
        ((c[3], i[3], i[7], c[7]), (c[2], i[2], i[6], c[6])),  # back (y = 1)
        ((c[0], i[0], i[4], c[4]), (c[3], i[3], i[7], c[7])),  # left (x = 0)
        ((c[1], i[1], i[5], c[5]), (c[2], i[2], i[6], c[6])),  # right (x = 1)
    ]
    wedges = []
    for (a, b, cc, d), (a2, b2, c2, d2) in caps:
        wedges += [[a, b, cc, a2, b2, c2], [a, cc, d, a2, c2, d2]]
    return np.array(wedges)


def _orient(conn: np.ndarray, nodes: np.ndarray, dn_centre: np.ndarray, n_face: int) -> np.ndarray:
    """Reverse the face order of elements whose centre Jacobian is negative."""
    jac = np.einsum("ak,eaj->ekj", dn_centre, nodes[conn])
    flip = np.linalg.det(jac) < 0.0
    out = conn.copy()
    order = np.r_[0, np.arange(n_face - 1, 0, -1)]
    out[flip] = conn[flip][:, np.r_[order, order + n_face]]
    return out


@cache
def macneal_harder_patch(kind: str) -> tuple[float, float]:
    """Worst displacement and stress ratios (computed / exact) of the patch test.

    Parameters
    ----------
    kind : {"hex8", "wedge6"}

    Returns
    -------
    displacement_ratio, stress_ratio : float
        Over the 24 interior displacement components and all Gauss-point stress components, the
        ratio computed / exact furthest from 1.
    """
    nodes = np.concatenate([PATCH_INTERIOR, PATCH_CORNERS])
    if kind == "hex8":
        module = solid_hex8
        conn = _orient(_patch_hexes(), nodes, solid_hex8.RULE.dn_centre, 4)
    else:
        module = solid_wedge6
        conn = _orient(_patch_wedges(), nodes, solid_wedge6.RULE.dn_centre, 3)
    mesh = Mesh(nodes, (ElementBlock(kind, conn, PATCH_MATERIAL),))
    dm = build_dof_map(mesh)
    k, _ = assemble(mesh, dm)
    corners = np.arange(8, 16)
    reduction = build_reduction(
        dm.n_dofs, [fix(dm, corners, (0, 1, 2), patch_exact_displacement(nodes[corners]))]
    )
    u = solve_static(k, np.zeros(dm.n_dofs), reduction).u
    u_nodes = dm.nodal_field(u)[:, :3]
    ratio_u = (u_nodes[:8] / patch_exact_displacement(nodes[:8])).ravel()
    _, stress = module.gauss_stresses(nodes[conn], u_nodes[conn].reshape(conn.shape[0], -1),
                                      PATCH_MATERIAL)
    ratio_s = (stress / patch_exact_stress()).ravel()
    return (float(ratio_u[np.argmax(np.abs(ratio_u - 1.0))]),
            float(ratio_s[np.argmax(np.abs(ratio_s - 1.0))]))


# ------------------------------------------------------------------------------ rod chain ----
ROD_STEEL = IsotropicMaterial(206e9, 0.3, 7850.0, "steel")
ROD_AXIS = np.array([1.0, 2.0, 2.0]) / 3.0
ROD_LENGTH_M, ROD_AREA_M2 = 1.0, 1e-4


def rod_chain_frequency_parameters(n_rods: int, n_modes: int) -> np.ndarray:
    """Axial frequency parameters omega L / c of a fixed-free chain of equal rods, shape (n_modes,).

    The chain runs along :data:`ROD_AXIS` from the origin; node 0 is fixed, and every other node
    is kept on the axis by ``u_y = 2 u_x``, ``u_z = 2 u_x`` (linear constraints), since rods have
    neither stiffness nor (docs/method.md §4 mass) inertia across their axis.
    """
    s = np.linspace(0.0, ROD_LENGTH_M, n_rods + 1)
    nodes = s[:, None] * ROD_AXIS[None, :]
    conn = np.stack([np.arange(n_rods), np.arange(1, n_rods + 1)], axis=1)
    mesh = Mesh(nodes, (ElementBlock("rod2", conn, ROD_STEEL, area_m2=ROD_AREA_M2),))
    dm = build_dof_map(mesh)
    k, m = assemble(mesh, dm)
    free = np.arange(1, n_rods + 1)
    ux, uy, uz = (dm.dofs(free, [c]) for c in range(3))
    n = free.size
    rows = np.r_[np.arange(2 * n), np.arange(2 * n)]
    cols = np.r_[uy, uz, ux, ux]
    vals = np.r_[np.ones(2 * n), np.full(n, -ROD_AXIS[1] / ROD_AXIS[0]),
                 np.full(n, -ROD_AXIS[2] / ROD_AXIS[0])]
    on_axis = LinearConstraints(
        sp.csr_matrix((vals, (rows, cols)), shape=(2 * n, dm.n_dofs)), np.r_[uy, uz]
    )
    reduction = build_reduction(dm.n_dofs, [fix(dm, [0])], [on_axis])
    modes = solve_modes(k, m, reduction, n_modes)
    wave_speed = np.sqrt(ROD_STEEL.youngs_modulus_pa / ROD_STEEL.density_kgm3)
    return 2.0 * np.pi * modes.frequencies_hz * ROD_LENGTH_M / wave_speed


@cache
def _discrete_chain() -> np.ndarray:
    return rod_chain_frequency_parameters(10, 10)


@cache
def _fine_chain() -> np.ndarray:
    return rod_chain_frequency_parameters(200, 3)


def _item(func: Callable[[], np.ndarray], i: int) -> Callable[[], float]:
    return lambda: float(func()[i])


CASES: dict[str, Callable[[], float]] = {
    "cantilever_beam_solid_1": _item(cantilever_beam_bending, 0),
    "cantilever_beam_solid_2": _item(cantilever_beam_bending, 1),
    "cantilever_beam_solid_3": _item(cantilever_beam_bending, 2),
    "solid_patch_hex8_displacement": lambda: macneal_harder_patch("hex8")[0],
    "solid_patch_hex8_stress": lambda: macneal_harder_patch("hex8")[1],
    "solid_patch_wedge6_displacement": lambda: macneal_harder_patch("wedge6")[0],
    "solid_patch_wedge6_stress": lambda: macneal_harder_patch("wedge6")[1],
    "rod_chain_discrete_1": _item(_discrete_chain, 0),
    "rod_chain_discrete_5": _item(_discrete_chain, 4),
    "rod_chain_discrete_10": _item(_discrete_chain, 9),
    "rod_bar_continuous_1": _item(_fine_chain, 0),
    "rod_bar_continuous_2": _item(_fine_chain, 1),
    "rod_bar_continuous_3": _item(_fine_chain, 2),
}
