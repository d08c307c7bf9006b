"""The unit systems of the bulk data reader (docs/bulk_data.md, "Units"): the factors against the
definitions of the units, and one physical plate (shells, a rod, a point mass, a clamp) written
in every system giving the same SI mesh, stiffness, mass and natural frequencies."""

import numpy as np
import pytest
import scipy.sparse as sp

from telewing.fem.assembly import assemble
from telewing.fem.constraints import build_reduction
from telewing.fem.modal import solve_modes
from telewing.io.nastran import UNIT_ALIASES, UNIT_SYSTEMS, read_bulk_data

from .bulk_decks import UNITS_SI, plate_cards, write_deck

pytestmark = pytest.mark.optional("pynastran")


def test_unit_table_against_the_definitions():
    assert set(UNIT_SYSTEMS) == set(UNITS_SI) and UNIT_ALIASES == {"SI": "m-kg-s-N-Pa"}
    for name, values in UNITS_SI.items():
        u = UNIT_SYSTEMS[name]
        got = (u.length_m, u.mass_kg, u.time_s, u.force_n, u.stress_pa)
        np.testing.assert_allclose(got, values, rtol=1e-14, err_msg=name)
    us = UNIT_SYSTEMS["in-lbf-s"]
    assert us.density_kgm3 == pytest.approx(175.12683524647636 / 0.0254**3, rel=1e-14)
    assert UNIT_SYSTEMS["mm-t-s-N-MPa"].density_kgm3 == pytest.approx(1e12, rel=1e-14)


def solve(path, units):
    model = read_bulk_data(path, units)
    dofmap = model.dof_map()
    k, m = assemble(model.mesh, dofmap)
    m = m + model.point_mass_matrix(dofmap)
    pre, lc = model.supports(dofmap, spc_id=1)
    modes = solve_modes(k, m, build_reduction(dofmap.n_dofs, [pre], [lc]), 6)
    return model, k, m, modes.frequencies_hz


@pytest.mark.parametrize("geometry, systems", [
    ("m-kg-s-N-Pa", ("mm-t-s-N-MPa", "mm-kg-ms-kN-GPa", "SI")),
    ("in-lbf-s", ("m-kg-s-N-Pa",)),
])
def test_the_same_plate_in_every_unit_system(tmp_path, geometry, systems):
    """The plate's coordinates are exact in both systems of a pair (bulk_decks.plate_cards),
    so differences would be the reader's unit factors: none beyond round-off is allowed."""
    base = solve(write_deck(tmp_path / "base.bdf", plate_cards(geometry, geometry)), geometry)
    model0, k0, m0, f0 = base
    # the physical values in SI, as the reader gives them
    mat = model0.mesh.blocks[0].material
    assert (mat.youngs_modulus_pa, mat.poisson_ratio) == pytest.approx((71e9, 0.33), rel=1e-14)
    assert mat.density_kgm3 == pytest.approx(2800.0, rel=1e-14)
    assert model0.mesh.blocks[1].area_m2[0] == pytest.approx(4e-5, rel=1e-14)
    assert model0.point_masses.mass_kg[0] == pytest.approx(0.05, rel=1e-14)
    assert 10.0 < f0[0] < f0[-1] < 1000.0
    for units in systems:
        model, k, m, f = solve(write_deck(tmp_path / f"{units}.bdf",
                                          plate_cards(units, geometry)), units)
        np.testing.assert_array_equal(model.grid_ids, model0.grid_ids)
        np.testing.assert_allclose(model.mesh.nodes_m, model0.mesh.nodes_m, rtol=1e-12,
                                   atol=0.0)
        np.testing.assert_allclose(model.mesh.blocks[0].thickness_m,
                                   model0.mesh.blocks[0].thickness_m, rtol=1e-12)
        for a, b, what in ((k, k0, "K"), (m, m0, "M")):
            assert sp.linalg.norm(a - b) / sp.linalg.norm(b) < 1e-12, (units, what)
        np.testing.assert_allclose(f, f0, rtol=1e-12, err_msg=units)
