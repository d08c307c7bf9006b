"""Loads of the bulk data reader (docs/bulk_data.md, "Loads"): FORCE and MOMENT in a rotated
CORD2R and in deck units, PLOAD4 on shells (along the element normal) and on solid faces (into
the element) with the resultant p A, THRU ranges, LOAD combinations, and the errors."""

import numpy as np
import pytest

from telewing.fem.faces import face_areas
from telewing.io.nastran import UnsupportedCardsError, read_bulk_data

from .bulk_decks import LBF_N, card, write_deck

pytestmark = pytest.mark.optional("pynastran")

MM = 1e-3


def deck(*extra):
    """mm: a 2 x 1 plate of CQUAD4 (GRIDs 1-6, z = 0, normal +Z) and a CTRIA3 beside it, a
    10 mm cube (CHEXA 10, GRIDs 11-18) and a wedge on it (CPENTA 20, GRIDs 15, 16, 18, 21-23)."""
    plate = {1: (0, 0), 2: (20, 0), 3: (40, 0), 4: (0, 30), 5: (20, 30), 6: (40, 30),
             7: (60, 0)}
    cards = [card("GRID", g, None, float(x), float(y), 0.0) for g, (x, y) in plate.items()]
    cube = [(0, 0, 0), (10, 0, 0), (10, 10, 0), (0, 10, 0), (0, 0, 10), (10, 0, 10),
            (10, 10, 10), (0, 10, 10)]
    cards += [card("GRID", 11 + k, None, 100.0 + x, float(y), float(z))
              for k, (x, y, z) in enumerate(cube)]
    cards += [card("GRID", 21, None, 100.0, 0.0, 20.0), card("GRID", 22, None, 110.0, 0.0, 20.0),
              card("GRID", 23, None, 100.0, 10.0, 20.0)]
    cards += [card("CQUAD4", 1, 1, 1, 2, 5, 4), card("CQUAD4", 2, 1, 2, 3, 6, 5),
              card("CTRIA3", 3, 1, 3, 7, 6), card("PSHELL", 1, 1, 1.0, 1, None, 1),
              card("CHEXA", 10, 2, *range(11, 19)), card("CPENTA", 20, 2, 15, 16, 18, 21, 22, 23),
              card("PSOLID", 2, 1), card("MAT1", 1, 70000.0, None, 0.3), *extra]
    return cards


def read(tmp_path, cards, units="mm-t-s-N-MPa"):
    return read_bulk_data(write_deck(tmp_path / "deck.bdf", cards), units)


def nodal(model, dofmap, f):
    """(n_nodes, 6) field of a force vector."""
    return dofmap.nodal_field(f)


def test_force_and_moment_in_a_rotated_system(tmp_path):
    # CORD2R 1: z along basic X, x along basic Y (y = Z): its x is basic Y
    cords = card("CORD2R", 1, 0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    model = read(tmp_path, deck(cords, card("FORCE", 5, 1, 1, 2.0, 1.0, 0.0, 0.5),
                                card("MOMENT", 5, 2, 0, 3.0, 0.0, 0.0, 1.0),
                                card("FORCE", 6, 11, 0, 1.0, 0.0, 0.0, -1.0)))
    dofmap = model.dof_map()
    f = nodal(model, dofmap, model.load_vector(dofmap, 5))
    one, two = model.node_index([1, 2])
    # F N = (2, 0, 1) in system 1 = 2 Y + 1 X in basic [N]; the moment 3 N mm about Z
    np.testing.assert_allclose(f[one], [1.0, 2.0, 0.0, 0.0, 0.0, 0.0], rtol=1e-15)
    np.testing.assert_allclose(f[two], [0.0, 0.0, 0.0, 0.0, 0.0, 3.0 * MM], rtol=1e-15)
    assert np.count_nonzero(f) == 3
    f6 = nodal(model, dofmap, model.load_vector(dofmap, 6))
    np.testing.assert_allclose(f6[model.node_index([11])[0], :3], [0, 0, -1.0])
    # in the US system the same card is in lbf
    us = read(tmp_path, deck(card("FORCE", 5, 1, 0, 2.0, 1.0, 0.0, 0.0)), units="in-lbf-s")
    dm = us.dof_map()
    assert us.load_vector(dm, 5)[dm.index[0, 0]] == pytest.approx(2.0 * LBF_N, rel=1e-15)


def test_moment_on_a_solid_node_is_an_error(tmp_path):
    model = read(tmp_path, deck(card("MOMENT", 5, 11, 0, 3.0, 0.0, 0.0, 1.0)))
    with pytest.raises(ValueError, match="MOMENT 5: GRID 11 has no DOFs rx/ry/rz"):
        model.load_vector(model.dof_map(), 5)


def test_pload4_on_shells_acts_along_the_normal(tmp_path):
    model = read(tmp_path, deck(card("PLOAD4", 7, 1, 0.5), card("PLOAD4", 8, 1, 0.25, None,
                                                                 None, None, "THRU", 3)))
    dofmap = model.dof_map()
    f = nodal(model, dofmap, model.load_vector(dofmap, 7))
    area = 20 * 30 * MM**2
    # Nastran: positive pressure along +n (here +Z), p A = 0.5 MPa x 600 mm^2 = 300 N
    np.testing.assert_allclose(f[:, :3].sum(axis=0), [0, 0, 0.5e6 * area], rtol=1e-14)
    np.testing.assert_allclose(f[model.node_index([1, 2, 5, 4]), 2], 0.5e6 * area / 4,
                               rtol=1e-14)
    f8 = nodal(model, dofmap, model.load_vector(dofmap, 8))
    total = (2 * 600 + 0.5 * 20 * 30) * MM**2
    np.testing.assert_allclose(f8[:, :3].sum(axis=0), [0, 0, 0.25e6 * total], rtol=1e-14)


@pytest.mark.parametrize("fields, grids, normal", [
    ((10, 2.0, None, None, None, 15, 17), {15, 16, 17, 18}, (0, 0, 1)),  # hex top, G1 / G34
    ((10, 2.0, None, None, None, 12, 15), {11, 12, 16, 15}, (0, -1, 0)),  # hex side y = 0
    ((20, 2.0, None, None, None, 15, 22), {15, 16, 22, 21}, (0, -1, 0)),  # wedge quad face
    ((20, 2.0, None, None, None, 23, None), {21, 22, 23}, (0, 0, 1)),    # wedge triangle
])
def test_pload4_on_solid_faces_pushes_into_the_element(tmp_path, fields, grids, normal):
    model = read(tmp_path, deck(card("PLOAD4", 9, *fields)))
    dofmap = model.dof_map()
    f = nodal(model, dofmap, model.load_vector(dofmap, 9))
    loaded = set(model.grid_ids[np.any(f != 0.0, axis=1)].tolist())
    assert loaded == grids
    area = face_areas(model.mesh.nodes_m[model.node_index(sorted(grids))][None, :3])[0] \
        if len(grids) == 3 else 100 * MM**2
    np.testing.assert_allclose(f[:, :3].sum(axis=0), -2.0e6 * area * np.array(normal),
                               rtol=1e-14, atol=1e-12)


def test_load_combination(tmp_path):
    model = read(tmp_path, deck(card("FORCE", 1, 1, 0, 2.0, 1.0, 0.0, 0.0),
                                card("PLOAD4", 2, 1, 0.5),
                                card("LOAD", 100, 2.0, 1.5, 1, -1.0, 2)))
    dofmap = model.dof_map()
    f = model.load_vector(dofmap, 100)
    expected = 2.0 * (1.5 * model.load_vector(dofmap, 1) - model.load_vector(dofmap, 2))
    np.testing.assert_allclose(f, expected, rtol=1e-15)
    assert f[dofmap.index[0, 0]] == pytest.approx(6.0, rel=1e-15)
    with pytest.raises(ValueError, match=r"load set 3 is not in the deck; load sets: "
                                         r"\[1, 2, 100\]"):
        model.load_vector(dofmap, 3)


def test_pload4_that_telewing_cannot_represent(tmp_path):
    with pytest.raises(UnsupportedCardsError) as info:
        read(tmp_path, deck(card("PLOAD4", 7, 1, 0.5, 0.6),
                            card("PLOAD4", 8, 1, 0.5, None, None, None, None, None, 0, 0.0, 0.0,
                                 1.0)))
    text = str(info.value)
    assert "PLOAD4 (corner pressures P2-P4 differ from P1: uniform pressure only): 7" in text
    assert "PLOAD4 (CID / N1-N3 given: pressure normal to the face only): 8" in text
