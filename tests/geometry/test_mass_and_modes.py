"""The meshed wing as a finite-element model: mass, and bonded-interface natural modes."""

import numpy as np
import pytest

from telewing.fem.assembly import assemble
from telewing.fem.constraints import build_reduction, fix, tie_nodes_to_faces
from telewing.fem.dofs import build_dof_map
from telewing.fem.modal import solve_modes

from .test_wing_mesh import (
    _G,
    SPAN,
    T_RIB,
    T_SKIN,
    T_SPAR,
    WIDTH,
    XA0,
    XA1,
    XS0,
    XS1,
    ZMAX,
    ZMIN,
    arc,
    integral,
    z_upper,
)


def test_mass_against_areas_times_thickness_times_density(coarse_wing):
    """Rigid translation u: u^T M u is the total mass; compared with an independent estimate."""
    model = coarse_wing.at_extension(1.0)
    dm = build_dof_map(model.mesh)
    _, m = assemble(model.mesh, dm)
    rho_al, rho_act = 2800.0, _G.actuator_material.density_kgm3
    skins = 2 * arc(0.0, 1.0) * SPAN * T_SKIN
    spars = 2 * (z_upper(XS0) + z_upper(XS1)) * SPAN * T_SPAR
    section = integral(lambda x: 2 * z_upper(x), 0.0, 1.0)
    cutout = integral(lambda x: 2 * z_upper(x), XA0, XA1)
    ribs = (13 * section - 9 * cutout) * T_RIB
    actuator = 2.0 * (integral(lambda x: z_upper(x) - ZMAX, XA0, XA1)
                      + integral(lambda x: z_upper(x) + ZMIN, XA0, XA1)) \
        + WIDTH * (ZMAX - ZMIN) * 2.0
    estimate = rho_al * (skins + spars + ribs) + rho_act * actuator
    for c in range(3):
        u = np.zeros(dm.n_dofs)
        u[dm.index[:, c]] = 1.0
        assert u @ (m @ u) == pytest.approx(estimate, rel=0.01)  # measured 127.56 kg


def _bonded_modes(wing, extension_m, n_modes=4):
    """Modes with both interfaces bonded over the overlap, middle part clamped.

    The wing-side contact nodes in the overlap are tied to the middle part's faces (tying the
    middle part's nodes instead leaves the wing's first row free and puts a mesh-dependent hinge
    at the root: 7.15 Hz coarse, 8.64 Hz medium at e = 1000, against 12.95 / 12.60 Hz this way).
    """
    model = wing.at_extension(extension_m)
    mesh = model.mesh
    dm = build_dof_map(mesh)
    k, m = assemble(mesh, dm)
    lo, hi = model.overlap_range_m
    ties = []
    for wing_side, middle_side in (("contact_upper_wing", "contact_upper_middle"),
                                   ("contact_lower_wing", "contact_lower_middle")):
        nodes = model.face_sets[wing_side].nodes
        y = mesh.nodes_m[nodes, 1]
        slaves = nodes[(y >= lo - 1e-9) & (y <= hi + 1e-9)]
        ties.append(tie_nodes_to_faces(mesh.nodes_m, dm, slaves,
                                       model.face_sets[middle_side].quads, max_distance_m=1e-6))
    red = build_reduction(dm.n_dofs, [fix(dm, mesh.node_sets["clamp"])], ties)
    return model, dm, solve_modes(k, m, red, n_modes)


@pytest.mark.slow
@pytest.mark.parametrize("e_m", [1.0, 2.0])
def test_bonded_model_first_mode_is_wing_bending(coarse_wing, e_m):
    model, dm, modes = _bonded_modes(coarse_wing, e_m)
    assert modes.frequencies_hz[0] > 0.5  # measured 12.95 Hz (e = 1000), 1.24 Hz (e = 2000)
    phi = modes.phi[:, 0]
    focus = model.mesh.node_sets["focus"]
    u = np.stack([phi[dm.index[focus, c]] for c in range(3)], axis=1)
    # out-of-plane: vertical displacement dominates the external segment
    assert np.abs(u[:, 2]).max() > 20 * np.abs(u[:, :2]).max()
    # bending, not torsion: at the tip the leading and trailing edges move alike
    xyz = model.mesh.nodes_m[focus]
    tip = np.abs(xyz[:, 1] - xyz[:, 1].max()) < 1e-9
    uz = u[tip, 2]
    assert np.all(uz * uz[0] > 0)
    assert np.ptp(uz) < 0.1 * np.abs(uz).max()
