"""Constraints of the bulk data reader (docs/bulk_data.md, "Constraints"): SPC / SPC1 / SPCADD
and GRID PS as prescribed DOFs (values in SI), MPC / MPCADD rows (coefficients per SI unit),
RBE2 against hand-derived rows and a rigid motion, RBE3 as the average of a symmetric pattern and
the exact reproduction of a rigid motion, and the errors of DOFs telewing does not have."""

import numpy as np
import pytest

from telewing.fem.constraints import build_reduction
from telewing.io.nastran import read_bulk_data

from .bulk_decks import card, write_deck

pytestmark = pytest.mark.optional("pynastran")


def deck(*extra):
    """A square shell (GRIDs 1-4 at z = 3, nodes with rotations), a hex beside it (GRIDs 11-18,
    translations only), element-less GRIDs 100 (origin), 101 (5, 0, 0) and 200 (centre of the
    square); SI."""
    square = [(1.0, 2.0), (2.0, 2.0), (2.0, 3.0), (1.0, 3.0)]
    cards = [card("GRID", g, None, x, y, 3.0) for g, (x, y) in enumerate(square, start=1)]
    cube = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1),
            (0, 1, 1)]
    cards += [card("GRID", 11 + k, None, 10.0 + x, float(y), float(z))
              for k, (x, y, z) in enumerate(cube)]
    cards += [card("GRID", 100, None, 0.0, 0.0, 0.0), card("GRID", 101, None, 5.0, 0.0, 0.0),
              card("GRID", 200, None, 1.5, 2.5, 3.0),
              card("CQUAD4", 1, 1, 1, 2, 3, 4), card("PSHELL", 1, 1, 0.01, 1, None, 1),
              card("CHEXA", 2, 2, *range(11, 19)), card("PSOLID", 2, 1),
              card("MAT1", 1, 70e9, None, 0.3, 2700.0), *extra]
    return cards


def read(tmp_path, cards, units="SI"):
    return read_bulk_data(write_deck(tmp_path / "deck.bdf", cards), units)


def rows_of(model, lc, dofmap):
    """Each constraint row as {(GRID, component): coefficient}, the slave's coefficient 1."""
    node, comp = dofmap.node_of_dof()
    out = []
    mat = lc.matrix.tocsr()
    for r in range(lc.n_rows):
        cols = mat.indices[mat.indptr[r]:mat.indptr[r + 1]]
        vals = mat.data[mat.indptr[r]:mat.indptr[r + 1]]
        out.append({(int(model.grid_ids[node[c]]), int(comp[c])): float(v)
                    for c, v in zip(cols, vals, strict=True)})
    return out


def assert_row(row, expected, atol=1e-15):
    """A row equals the expected coefficients; entries of either missing from the other are 0."""
    for key in set(row) | set(expected):
        assert row.get(key, 0.0) == pytest.approx(expected.get(key, 0.0), abs=atol), key


def test_spc_spc1_spcadd_and_grid_ps(tmp_path):
    cards = deck(card("SPC", 1, 1, 3, 2.0, 1, 4, 0.1), card("SPC1", 2, 123, 11, "THRU", 13),
                 card("SPCADD", 10, 1, 2), card("GRID", 300, None, 0.0, 0.0, 0.0, None, 3),
                 card("CONM2", 9, 300, None, 1.0))
    model = read(tmp_path, cards, units="mm-t-s-N-MPa")
    dofmap = model.dof_map()
    pre, _ = model.supports(dofmap, spc_id=10)
    node, comp = dofmap.node_of_dof()
    got = {(int(model.grid_ids[node[d]]), int(comp[d])): v
           for d, v in zip(pre.dofs, pre.values, strict=True)}
    # SPC values: a translation in mm -> m, a rotation in rad; GRID PS = 3 always applied
    assert got == pytest.approx({(1, 2): 2e-3, (1, 3): 0.1, (300, 2): 0.0,
                                 **{(g, c): 0.0 for g in (11, 12, 13) for c in (0, 1, 2)}},
                                rel=1e-15)
    only, _ = model.supports(dofmap, spc_id=1)
    assert only.dofs.size == 3  # the SPC's two DOFs and GRID 300's PS
    none, _ = model.supports(dofmap)
    assert none.dofs.size == 1
    with pytest.raises(ValueError, match=r"SPC set 99 is not in the deck; defined: \[1, 2\] "
                                         r"\(SPCADD: \[10\]\)"):
        model.supports(dofmap, spc_id=99)


def test_spc_on_dofs_telewing_does_not_have(tmp_path):
    # a zero rotation of a solid node is dropped (Nastran's AUTOSPC would do the same) ...
    model = read(tmp_path, deck(card("SPC1", 1, 123456, 11)))
    pre, _ = model.supports(model.dof_map(), spc_id=1)
    assert pre.dofs.size == 3
    # ... an enforced one is an error, and so is the same DOF with two values
    model = read(tmp_path, deck(card("SPC", 1, 11, 4, 0.1)))
    with pytest.raises(ValueError, match="SPC set 1: enforced value 0.1 on GRID 11 rx"):
        model.supports(model.dof_map(), spc_id=1)
    model = read(tmp_path, deck(card("SPC", 1, 1, 3, 2.0), card("SPC", 2, 1, 3, 3.0),
                                card("SPCADD", 3, 1, 2)))
    with pytest.raises(ValueError, match="GRID 1 uz is prescribed twice with different values"):
        model.supports(model.dof_map(), spc_id=3)


def test_mpc_coefficients_per_si_unit(tmp_path):
    # 2 u1z - u2z + 0.5 theta_3x = 0 with u in mm: 2000 u1z - 1000 u2z + 0.5 theta = 0 in m
    cards = deck(card("MPC", 5, 1, 3, 2.0, 2, 3, -1.0, None, None, 3, 4, 0.5),
                 card("MPC", 6, 2, 1, 1.0, 1, 1, -1.0), card("MPCADD", 7, 5, 6))
    model = read(tmp_path, cards, units="mm-t-s-N-MPa")
    dofmap = model.dof_map()
    _, lc = model.supports(dofmap, mpc_id=7)
    rows = rows_of(model, lc, dofmap)
    assert rows[0] == pytest.approx({(1, 2): 1.0, (2, 2): -0.5, (3, 3): 0.5 / 2000.0},
                                    rel=1e-15)
    assert rows[1] == {(2, 0): 1.0, (1, 0): -1.0}
    np.testing.assert_array_equal(lc.slave_dofs, dofmap.index[model.node_index([1, 2]),
                                                             [2, 0]])
    model = read(tmp_path, deck(card("MPC", 8, 1, 3, 1.0, 11, 4, 1.0)))
    with pytest.raises(ValueError, match=r"MPC 8 \(equation 1 of the set\): GRID 11 has no "
                                         r"DOF rx"):
        model.supports(model.dof_map(), mpc_id=8)


def test_rbe2_rows_against_hand_values(tmp_path):
    model = read(tmp_path, deck(card("RBE2", 7, 100, 123456, 1)))
    dofmap = model.dof_map()
    assert np.all(dofmap.index[model.node_index([100])[0]] >= 0)  # element-less: 6 DOFs
    _, lc = model.supports(dofmap)
    # GRID 1 at r = (1, 2, 3) from GRID 100: u_1 = u_100 + theta_100 x r, theta_1 = theta_100
    expected = [
        {(1, 0): 1.0, (100, 0): -1.0, (100, 4): -3.0, (100, 5): 2.0},  # ux - (ty rz - tz ry)
        {(1, 1): 1.0, (100, 1): -1.0, (100, 5): -1.0, (100, 3): 3.0},  # uy - (tz rx - tx rz)
        {(1, 2): 1.0, (100, 2): -1.0, (100, 3): -2.0, (100, 4): 1.0},  # uz - (tx ry - ty rx)
        {(1, 3): 1.0, (100, 3): -1.0}, {(1, 4): 1.0, (100, 4): -1.0},
        {(1, 5): 1.0, (100, 5): -1.0}]
    assert rows_of(model, lc, dofmap) == expected
    # a rigid motion of GRID 100 moves GRID 1 rigidly
    red = build_reduction(dofmap.n_dofs, [], [lc])
    q = np.array([0.1, -0.2, 0.3, 0.01, 0.02, -0.03])
    free = np.searchsorted(red.free_dofs, dofmap.index[model.node_index([100])[0]])
    u_r = np.zeros(red.n_free)
    u_r[free] = q
    u = red.expand(u_r)
    r = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(u[dofmap.index[model.node_index([1])[0]]],
                               np.r_[q[:3] + np.cross(q[3:], r), q[3:]], rtol=1e-15,
                               atol=1e-17)


def test_rbe2_dofs_telewing_does_not_have(tmp_path):
    # dependent rotations of a solid node are dropped: three rows
    model = read(tmp_path, deck(card("RBE2", 7, 1, 123456, 11)))
    _, lc = model.supports(model.dof_map())
    assert lc.n_rows == 3
    # an independent solid node with a lever arm needs rotations it does not have
    model = read(tmp_path, deck(card("RBE2", 8, 11, 123, 101)))
    with pytest.raises(ValueError, match="RBE2 8: GRID 11 has no DOF r[xyz] in telewing's "
                                         "model"):
        model.supports(model.dof_map())
    # without a lever arm it does not: GRID 11 and a GRID at the same point
    model = read(tmp_path, deck(card("GRID", 102, None, 10.0, 0.0, 0.0),
                                card("RBE2", 9, 11, 123, 102)))
    assert model.supports(model.dof_map())[1].n_rows == 3


def test_rbe3_of_a_symmetric_pattern_is_the_average(tmp_path):
    model = read(tmp_path, deck(card("RBE3", 7, None, 200, 123, 1.0, 123, 1, 2, 3, 4)))
    dofmap = model.dof_map()
    _, lc = model.supports(dofmap)
    rows = rows_of(model, lc, dofmap)
    assert len(rows) == 3
    for c, row in enumerate(rows):
        assert_row(row, {(200, c): 1.0, **{(g, c): -0.25 for g in (1, 2, 3, 4)}})


def test_rbe3_reproduces_a_rigid_motion_exactly(tmp_path):
    """Five solid and shell nodes, two weight groups; REFC 123456 on an element-less GRID off
    the pattern's centroid: a rigid motion of the independent nodes is the reference node's."""
    cards = deck(card("RBE3", 7, None, 101, 123456, 1.0, 123, 1, 2, 11, 2.5, 123, 15, 17,
                      3.0, 12, 18))
    model = read(tmp_path, cards)
    dofmap = model.dof_map()
    _, lc = model.supports(dofmap)
    red = build_reduction(dofmap.n_dofs, [], [lc])
    a, b = np.array([0.3, -0.1, 0.2]), np.array([0.02, -0.01, 0.03])
    x = model.mesh.nodes_m
    u_full = np.zeros(dofmap.n_dofs)
    for n in range(model.mesh.n_nodes):
        idx = dofmap.index[n]
        u_full[idx[:3][idx[:3] >= 0]] = (a + np.cross(b, x[n]))[idx[:3] >= 0]
        u_full[idx[3:][idx[3:] >= 0]] = b[idx[3:] >= 0]
    u = red.expand(u_full[red.free_dofs])
    ref = dofmap.index[model.node_index([101])[0]]
    x_ref = x[model.node_index([101])[0]]
    np.testing.assert_allclose(u[ref], np.r_[a + np.cross(b, x_ref), b], rtol=1e-12,
                               atol=1e-15)
    assert lc.n_rows == 6


def test_rbe3_that_cannot_be_fitted(tmp_path):
    collinear = [card("GRID", 300 + k, None, float(k), 0.0, 0.0) for k in range(3)]
    masses = [card("CONM2", 40 + k, 300 + k, None, 1.0) for k in range(3)]
    model = read(tmp_path, deck(*collinear, *masses,
                                card("RBE3", 7, None, 101, 123456, 1.0, 123, 300, 301, 302)))
    with pytest.raises(ValueError, match="RBE3 7: its independent points do not determine "
                                         "component rx of the reference GRID 101"):
        model.supports(model.dof_map())
    # the translations alone are determined on the points' line
    model = read(tmp_path, deck(*collinear, *masses,
                                card("RBE3", 7, None, 301, 123, 1.0, 123, 300, 302)))
    rows = rows_of(model, model.supports(model.dof_map())[1], model.dof_map())
    assert_row(rows[1], {(301, 1): 1.0, (300, 1): -0.5, (302, 1): -0.5})
    # rotations of solid nodes as independent components: an error naming the RBE3
    model = read(tmp_path, deck(card("RBE3", 8, None, 101, 123, 1.0, 123456, 11, 12, 13)))
    with pytest.raises(ValueError, match="RBE3 8: GRID 11 has no DOF rx"):
        model.supports(model.dof_map())


def test_a_dof_dependent_twice_names_both_cards(tmp_path):
    model = read(tmp_path, deck(card("RBE2", 7, 100, 123, 1), card("MPC", 3, 1, 1, 1.0, 2, 1,
                                                                 -1.0)))
    with pytest.raises(ValueError, match="GRID 1 ux is the dependent DOF of two constraints: "
                                         "MPC 3 .* and RBE2 7"):
        model.supports(model.dof_map(), mpc_id=3)
    model = read(tmp_path, deck(card("RBE2", 7, 100, 123, 1), card("SPC1", 4, 3, 1)))
    with pytest.raises(ValueError, match="GRID 1 uz is dependent in RBE2 7 and prescribed by "
                                         "SPC set 4"):
        model.supports(model.dof_map(), spc_id=4)
