"""The round trip of the built-in wing's contact reference model (docs/bulk_data.md, "Round
trip"): the coarse wing at the reference extension (Config()'s extension_min) with its supports
and the touching state's contact rows, written by telewing's deck writer with its face and node
sets (SET1, BSURF, BSURFS), read back by read_bulk_data: the same K and M (node order mapped by
GRID id), the same supports, the same first 10 natural frequencies and the same sets."""

import numpy as np
import pytest

from telewing.config import Config
from telewing.contact.reference import build_reference_model
from telewing.contact.rows import all_contact_rows
from telewing.fem.assembly import assemble
from telewing.fem.constraints import LinearConstraints, build_reduction
from telewing.fem.modal import solve_modes
from telewing.geometry.wing_mesh import build_wing_mesh
from telewing.io.nastran import StructuralModel

from .bulk_decks import dof_permutation, relative_difference, write_and_read

pytestmark = pytest.mark.optional("pynastran")

N_MODES = 10


@pytest.fixture(scope="module")
def round_trip(tmp_path_factory):
    config = Config()
    wing = build_wing_mesh(config.wing_settings()).at_extension(config.geometry.extension_min_m)
    ref = build_reference_model(wing, config.supports.support_settings())
    contact = all_contact_rows(list(ref.couplings.values()), ref.dofmap)
    assert np.abs(contact.rhs).max() < 1e-18  # touching: homogeneous rows, as the deck needs
    constraints = (*ref.supports.constraints,
                   LinearConstraints(contact.matrix, contact.slave_dofs))
    model = StructuralModel(wing.mesh, ref.dofmap, tuple(ref.supports.prescribed), constraints)
    path = tmp_path_factory.mktemp("bulk") / "reference.bdf"
    bulk, written = write_and_read(path, model, N_MODES, wing.mesh.node_sets, wing.face_sets)
    return wing, ref, model, bulk, written


def test_reference_stiffness_and_mass(round_trip):
    wing, ref, model, bulk, _ = round_trip
    assert bulk.mesh.n_nodes == wing.mesh.n_nodes
    assert sum(b.n_elements for b in bulk.mesh.blocks) == \
        sum(b.n_elements for b in wing.mesh.blocks)
    dofmap = bulk.dof_map()
    assert dofmap.n_dofs == ref.dofmap.n_dofs
    perm = dof_permutation(ref.dofmap, model.node_grid_ids, bulk, dofmap)
    k, m = assemble(bulk.mesh, dofmap)
    dk = relative_difference(k[perm][:, perm], ref.k)
    dm = relative_difference(m[perm][:, perm], ref.m)
    assert dk < 1e-12 and dm < 1e-12, (dk, dm)  # measured 4.1e-13, 4.1e-13


def test_reference_supports_and_frequencies(round_trip):
    wing, ref, model, bulk, _ = round_trip
    dofmap = bulk.dof_map()
    perm = dof_permutation(ref.dofmap, model.node_grid_ids, bulk, dofmap)
    k, m = assemble(bulk.mesh, dofmap)
    prescribed, rows = bulk.supports(dofmap, spc_id=100, mpc_id=200)
    red = build_reduction(dofmap.n_dofs, [prescribed], [rows])
    red0 = build_reduction(ref.dofmap.n_dofs, model.prescribed, model.constraints)
    # the same unknowns: the free DOFs map onto each other
    assert np.array_equal(np.sort(perm[red0.free_dofs]), red.free_dofs)
    assert rows.n_rows == sum(c.n_rows for c in model.constraints)
    f0 = solve_modes(ref.k, ref.m, red0, N_MODES).frequencies_hz
    f1 = solve_modes(k, m, red, N_MODES).frequencies_hz
    assert 5.0 < f0[0] < f0[-1] < 500.0
    np.testing.assert_allclose(f1, f0, rtol=1e-9)  # measured 1.6e-10


def test_reference_face_and_node_sets(round_trip):
    wing, _, model, bulk, written = round_trip
    grid = model.node_grid_ids
    assert set(written.face_sets) == set(wing.face_sets)
    cards = {key.split()[0] for key in written.face_sets.values()}
    assert cards == {"BSURF", "BSURFS"}  # the lower skin's shells, the solids' faces
    for name, key in written.face_sets.items():
        a, b = wing.face_sets[name], bulk.face_sets[key]
        assert a.n_faces > 0
        # the same faces, the same node order (so the same outward normals)
        np.testing.assert_array_equal(bulk.grid_ids[b.quads], grid[a.quads], err_msg=name)
        np.testing.assert_array_equal(bulk.grid_ids[b.triangles], grid[a.triangles],
                                      err_msg=name)
        np.testing.assert_allclose(b.quad_normals, a.quad_normals, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(b.triangle_normals, a.triangle_normals, atol=1e-12)
    assert set(written.node_sets) == set(wing.mesh.node_sets)
    for name, key in written.node_sets.items():
        np.testing.assert_array_equal(bulk.grid_ids[bulk.mesh.node_sets[key]],
                                      grid[wing.mesh.node_sets[name]], err_msg=name)
