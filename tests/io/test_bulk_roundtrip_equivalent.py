"""The round trip of the built-in wing's rod-equivalent model (docs/bulk_data.md, "Round trip"):
the coarse wing at the reference extension with fixed rod parameters (E = 7412.85 MPa,
h = 0.25 mm, alpha = 4.14), written by telewing's deck writer (offset rod ends as extra GRIDs
tied by MPCs) with its face and node sets, read back by read_bulk_data: the same continuum K and
M (node order mapped by GRID id), the same reduced K and M with the rods, the same first 10
natural frequencies and the same face sets."""

import numpy as np
import pytest

from telewing.config import Config
from telewing.equivalence.rods import RodParameters
from telewing.equivalence.wing import build_equivalent_model, equivalent_modes
from telewing.fem.assembly import assemble
from telewing.fem.constraints import build_reduction
from telewing.fem.mesh import Mesh
from telewing.fem.modal import solve_modes
from telewing.geometry.wing_mesh import build_wing_mesh
from telewing.io.nastran import equivalent_structure

from .bulk_decks import dof_permutation, relative_difference, write_and_read

pytestmark = pytest.mark.optional("pynastran")

N_MODES = 10
PARAMETERS = RodParameters(7412.85e6, 0.25e-3, 4.14)


@pytest.fixture(scope="module")
def round_trip(tmp_path_factory):
    config = Config()
    wing = build_wing_mesh(config.wing_settings()).at_extension(config.geometry.extension_min_m)
    eq = build_equivalent_model(wing, PARAMETERS, config.supports.support_settings(),
                                area_m2=config.identification.rod_area_m2)
    model = equivalent_structure(eq)
    path = tmp_path_factory.mktemp("bulk") / "equivalent.bdf"
    bulk, written = write_and_read(path, model, N_MODES, wing.mesh.node_sets, wing.face_sets)
    return wing, eq, model, bulk, written


def test_equivalent_continuum_and_rods(round_trip):
    wing, eq, model, bulk, _ = round_trip
    n_offset = bulk.mesh.n_nodes - wing.mesh.n_nodes
    assert eq.n_rods > 0 and n_offset > 0  # offset rod ends: extra GRIDs after the nodes
    rods = [b for b in bulk.mesh.blocks if b.kind == "rod2"]
    assert sum(b.n_elements for b in rods) == eq.n_rods
    np.testing.assert_allclose(np.concatenate([b.area_m2 for b in rods]),
                               eq.area_m2, rtol=1e-12)
    assert all(b.material.youngs_modulus_pa == pytest.approx(PARAMETERS.youngs_modulus_pa,
                                                             rel=1e-12) for b in rods)
    # the continuum alone (the rods' blocks left out) against telewing's continuum
    continuum = Mesh(bulk.mesh.nodes_m, tuple(b for b in bulk.mesh.blocks if b.kind != "rod2"))
    dofmap = bulk.dof_map()
    perm = dof_permutation(eq.dofmap, model.node_grid_ids, bulk, dofmap)
    k, m = assemble(continuum, dofmap)
    k0, m0 = assemble(eq.mesh, eq.dofmap)
    dk = relative_difference(k[perm][:, perm], k0)
    dm = relative_difference(m[perm][:, perm], m0)
    assert dk < 1e-12 and dm < 1e-12, (dk, dm)


def test_equivalent_reduced_matrices_and_frequencies(round_trip):
    wing, eq, model, bulk, _ = round_trip
    dofmap = bulk.dof_map()
    k, m = assemble(bulk.mesh, dofmap)
    prescribed, rows = bulk.supports(dofmap, spc_id=100, mpc_id=200)
    red = build_reduction(dofmap.n_dofs, [prescribed], [rows])
    red0 = eq.reduction()
    # the unknowns are telewing's: every free DOF of the deck is one of the model's nodes
    perm = dof_permutation(eq.dofmap, model.node_grid_ids, bulk, dofmap)
    assert np.array_equal(np.sort(perm[red0.free_dofs]), red.free_dofs)
    order = np.searchsorted(red.free_dofs, perm[red0.free_dofs])
    for a, b, what in ((k, eq.k, "K"), (m, eq.m, "M")):
        got = red.reduce_matrix(a)[order][:, order]
        diff = relative_difference(got, red0.reduce_matrix(b))
        assert diff < 1e-12, (what, diff)
    f0 = equivalent_modes(eq, N_MODES).frequencies_hz
    f1 = solve_modes(k, m, red, N_MODES).frequencies_hz
    assert 5.0 < f0[0] < f0[-1] < 500.0
    np.testing.assert_allclose(f1, f0, rtol=1e-9)


def test_equivalent_face_sets(round_trip):
    wing, _, model, bulk, written = round_trip
    grid = model.node_grid_ids
    for name, key in written.face_sets.items():
        a, b = wing.face_sets[name], bulk.face_sets[key]
        np.testing.assert_array_equal(bulk.grid_ids[b.quads], grid[a.quads], err_msg=name)
        np.testing.assert_array_equal(bulk.grid_ids[b.triangles], grid[a.triangles],
                                      err_msg=name)
    assert len(written.face_sets) == len(wing.face_sets) == 8
