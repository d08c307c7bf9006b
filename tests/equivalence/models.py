"""Small two-body models for the equivalence tests (SI units).

``two_layer_cantilever``: a lower bar (the "middle part", clamped at x = 0) and an upper bar (the
"wing side") resting on it through a frictionless, non-matching interface; the upper bar is held
by a mean-ux lock on its x = 0 face (an RBE3-like multipoint constraint) and a chordwise limiter
(uy of its contact nodes tied to the lower bar's face), as in docs/method.md §2, and loaded by a
pressure on its top face that bends both bars.
"""

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from telewing.contact.mortar import mortar_coupling
from telewing.contact.solve import solve_contact
from telewing.fem.assembly import assemble
from telewing.fem.constraints import LinearConstraints, fix, tie_nodes_to_faces
from telewing.fem.dofs import build_dof_map
from telewing.fem.loads import pressure_load
from telewing.fem.materials import IsotropicMaterial
from telewing.fem.mesh import ElementBlock, Mesh
from telewing.fem.structured import box_hexes, grid_quads

MM = 1e-3
STEEL = IsotropicMaterial(206e9, 0.3, 7850.0, "steel")
ALU = IsotropicMaterial(71e9, 0.33, 2800.0, "aluminium")


@dataclass
class TwoLayer:
    mesh: Mesh
    dofmap: object
    k: object
    m: object
    f: np.ndarray
    prescribed: list
    constraints: list
    faces: dict
    grids: dict
    focus_nodes: np.ndarray
    coupling: object


def mean_lock(dofmap, nodes, component):
    """One row: the mean of ``component`` over ``nodes`` is zero (slave: the first node)."""
    d = dofmap.dofs(nodes, [component])
    c = sp.csr_matrix((np.full(d.size, 1.0 / d.size), (np.zeros(d.size, int), d)),
                      shape=(1, dofmap.n_dofs))
    return LinearConstraints(c, d[:1])


def two_layer_cantilever(n_lower=(10, 2, 2), n_upper=(7, 3, 2), length_mm=20.0, width_mm=4.0,
                         thick_mm=2.0, pressure_pa=1e5):
    lin = lambda n, a, b: np.linspace(a * MM, b * MM, n + 1)  # noqa: E731
    L, W, T = length_mm, width_mm, thick_mm
    nl, hl, gl = box_hexes(lin(n_lower[0], 0, L), lin(n_lower[1], 0, W), lin(n_lower[2], 0, T))
    nu, hu, gu = box_hexes(lin(n_upper[0], 0, L), lin(n_upper[1], 0, W),
                           lin(n_upper[2], T, 2 * T), offset=nl.shape[0])
    mesh = Mesh(np.concatenate([nl, nu]), (ElementBlock("hex8", hl, STEEL, name="middle"),
                                           ElementBlock("hex8", hu, ALU, name="wing")),
                {"middle": gl.ravel(), "wing": gu.ravel()})
    faces = {"lower_top": grid_quads(gl[:, :, -1]),
             "upper_bottom": grid_quads(gu[:, :, 0], flip=True),
             "upper_top": grid_quads(gu[:, :, -1])}
    dm = build_dof_map(mesh)
    k, m = assemble(mesh, dm)
    prescribed = [fix(dm, gl[0].ravel(), (0, 1, 2))]
    constraints = [
        mean_lock(dm, gu[0].ravel(), 0),
        tie_nodes_to_faces(mesh.nodes_m, dm, gu[:, :, 0].ravel(), faces["lower_top"],
                           components=(1,)),
    ]
    f = pressure_load(mesh.nodes_m, dm, faces["upper_top"], pressure_pa)
    x = mesh.nodes_m[gu.ravel(), 0]
    focus = gu.ravel()[x >= 0.5 * L * MM - 1e-12]
    cpl = mortar_coupling(mesh.nodes_m, faces["upper_bottom"], faces["lower_top"])
    return TwoLayer(mesh, dm, k, m, f, prescribed, constraints, faces,
                    {"lower": gl, "upper": gu}, focus, cpl)


def contact_reference(model: TwoLayer):
    return solve_contact(model.k, model.f, model.dofmap, [model.coupling], model.prescribed,
                         model.constraints)
