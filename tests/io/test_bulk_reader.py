"""The bulk data reader (docs/bulk_data.md): GRID and CORD2R coordinates against hand values,
every element, property and material card into telewing's blocks, face numbering and face sets,
SET1 node sets, CAERO5 / PAERO5 plain data, the field formats, and the report of what telewing
cannot represent (UnsupportedCardsError, ignore=)."""

import numpy as np
import pytest

from telewing.fem.assembly import assemble
from telewing.fem.dofs import build_dof_map
from telewing.io.nastran import (
    SOLUTION_CARDS,
    UnsupportedCardsError,
    element_face_set,
    read_bulk_data,
)

from .bulk_decks import card, write_deck

pytestmark = pytest.mark.optional("pynastran")

MM = 1e-3


def read(tmp_path, cards, units="mm-t-s-N-MPa", name="deck.bdf", **kw):
    return read_bulk_data(write_deck(tmp_path / name, cards), units, **kw)


# ----------------------------------------------------------------- coordinates (hand values)
CORDS = [
    # system 1: origin (10, 20, 30) mm, z along basic X, x along basic Y (C - A = (3, 7, 0),
    # its part across z is 7 Y), so y = z x x = Z: local (a, b, c) -> A + a Y + b Z + c X
    card("CORD2R", 1, 0, 10.0, 20.0, 30.0, 15.0, 20.0, 30.0, 13.0, 27.0, 30.0),
    # system 2 in system 1: origin (0, 0, 100) of 1 = (110, 20, 30) basic, z along y1 = Z,
    # x along -x1 = -Y, y = Z x -Y = X: local (a, b, c) -> (110 + b, 20 - a, 30 + c)
    card("CORD2R", 2, 1, 0.0, 0.0, 100.0, 0.0, 50.0, 100.0, -40.0, 0.0, 100.0),
]


def test_grid_coordinates_in_chained_cord2r_against_hand_values(tmp_path):
    model = read(tmp_path, [*CORDS, card("GRID", 1, 2, 1.0, 2.0, 3.0),
                            card("GRID", 2, 1, 1.0, 2.0, 3.0),
                            card("GRID", 3, None, 1.0, 2.0, 3.0),  # CP blank: GRDSET's 1
                            card("GRID", 4, None, 0.0, 0.0, 5.0),
                            card("GRID", 5, 0, 0.0, 0.0, 5.0), card("GRDSET", None, 1)])
    np.testing.assert_array_equal(model.grid_ids, [1, 2, 3, 4, 5])
    expected_mm = [[112.0, 19.0, 33.0],  # system 2: (110 + 2, 20 - 1, 30 + 3)
                   [13.0, 21.0, 32.0],   # system 1: (10 + 3, 20 + 1, 30 + 2)
                   [13.0, 21.0, 32.0],
                   [15.0, 20.0, 30.0],   # system 1: (10 + 5, 20, 30)
                   [0.0, 0.0, 5.0]]      # CP = 0 given: basic
    np.testing.assert_allclose(model.mesh.nodes_m, np.array(expected_mm) * MM, rtol=1e-14,
                               atol=1e-17)


def test_cord2r_errors_name_the_card(tmp_path):
    with pytest.raises(ValueError, match="CORD2R 3: point C lies on the line"):
        read(tmp_path, [card("CORD2R", 3, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0),
                        card("GRID", 1, 3, 0.0, 0.0, 0.0)])
    with pytest.raises(ValueError, match=r"CORD2R 5: its reference systems form a cycle "
                                         r"\(4 -> 5 -> 4\)"):
        read(tmp_path, [card("CORD2R", 4, 5, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0),
                        card("CORD2R", 5, 4, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0)])
    with pytest.raises(ValueError, match="GRID 1: coordinate system 9 is not defined"):
        read(tmp_path, [card("GRID", 1, 9, 0.0, 0.0, 0.0)])


def test_fixed_and_large_field_formats(tmp_path):
    """Small fixed fields with Nastran's exponent forms (1.-3, 2+1) and a large-field card
    (16-character fields, ``*`` continuation)."""
    small = f"{'GRID':<8}{1:>8}{'':8}{'1.-3':>8}{'2+1':>8}{'-.5E+01':>8}"
    large = f"{'GRID*':<8}{2:>16}{'':16}{'12.5':>16}{'-1.0':>16}\n{'*':<8}{'0.25':>16}"
    path = tmp_path / "fixed.bdf"
    path.write_text(f"BEGIN BULK\n{small}\n{large}\nENDDATA\n")
    model = read_bulk_data(path, "SI")
    np.testing.assert_allclose(model.mesh.nodes_m, [[1e-3, 20.0, -5.0], [12.5, -1.0, 0.25]],
                               rtol=1e-15)


# ------------------------------------------------------------------------ elements and faces
def solids_and_shells():
    """Cube 1 (hex 10, G1-G8 positive), cube 2 beside it written upside down (hex 11, swapped
    by the reader), a wedge on top of cube 1, a quad and a triangle on its faces, a CROD and a
    CONROD; mm."""
    xyz = {1: (0, 0, 0), 2: (10, 0, 0), 3: (10, 10, 0), 4: (0, 10, 0), 5: (0, 0, 10),
           6: (10, 0, 10), 7: (10, 10, 10), 8: (0, 10, 10), 9: (20, 0, 0), 10: (20, 10, 0),
           11: (20, 0, 10), 12: (20, 10, 10), 13: (0, 0, 20), 14: (10, 0, 20), 15: (0, 10, 20)}
    cards = [card("GRID", g, None, *map(float, p)) for g, p in xyz.items()]
    cards += [card("CHEXA", 10, 10, 1, 2, 3, 4, 5, 6, 7, 8),
              card("CHEXA", 11, 10, 6, 11, 12, 7, 2, 9, 10, 3),
              card("CPENTA", 20, 10, 5, 6, 8, 13, 14, 15),
              card("CQUAD4", 30, 30, 1, 2, 6, 5),
              card("CTRIA3", 31, 31, 4, 3, 8, None, None, None, None, 0, 2.0, 2.0, 2.0),
              card("CROD", 40, 40, 7, 12), card("CONROD", 41, 12, 14, 1, 3.0),
              card("PSOLID", 10, 1), card("PSHELL", 30, 2, 1.0, 2, None, 2),
              card("PSHELL", 31, 2, None, 2, None, 2, 0.833333),
              card("PROD", 40, 1, 2.0),
              card("MAT1", 1, 206000.0, None, 0.3, 7.85e-9),
              card("MAT1", 2, 71000.0, 26691.7293233083, None, 2.8e-9)]
    return cards, {g: np.array(p, float) * MM for g, p in xyz.items()}


def test_every_element_card_becomes_a_block(tmp_path):
    cards, xyz = solids_and_shells()
    model = read(tmp_path, cards)
    blocks = {b.name: (b, ids) for b, ids in zip(model.mesh.blocks, model.element_ids,
                                                  strict=True)}
    assert list(blocks) == ["CHEXA PID 10", "CPENTA PID 10", "CQUAD4 PID 30", "CTRIA3 PID 31",
                            "CROD PID 40", "CONROD MID 1"]
    kinds = [b.kind for b, _ in blocks.values()]
    assert kinds == ["hex8", "wedge6", "quad4_shell", "tri3_shell", "rod2", "rod2"]
    hexes, ids = blocks["CHEXA PID 10"]
    np.testing.assert_array_equal(ids, [10, 11])
    g = model.grid_ids
    assert g[hexes.connectivity[0]].tolist() == [1, 2, 3, 4, 5, 6, 7, 8]
    # hex 11 was written with its ends swapped (negative Jacobian): the reader swaps them back
    assert g[hexes.connectivity[1]].tolist() == [2, 9, 10, 3, 6, 11, 12, 7]
    assert model.flipped[0].tolist() == [False, True]
    assert hexes.material.youngs_modulus_pa == pytest.approx(206e9, rel=1e-15)
    assert hexes.material.density_kgm3 == pytest.approx(7850.0, rel=1e-12)
    quad, _ = blocks["CQUAD4 PID 30"]
    tri, _ = blocks["CTRIA3 PID 31"]
    np.testing.assert_allclose([quad.thickness_m[0], tri.thickness_m[0]], [1e-3, 2e-3],
                               rtol=1e-15)
    # MAT1 2 gives E and G: nu = E / 2G - 1
    assert quad.material.poisson_ratio == pytest.approx(71000.0 / (2 * 26691.7293233083) - 1,
                                                        rel=1e-14)
    assert quad.material.poisson_ratio == pytest.approx(0.33, abs=1e-12)
    rod, _ = blocks["CROD PID 40"]
    conrod, _ = blocks["CONROD MID 1"]
    np.testing.assert_allclose([rod.area_m2[0], conrod.area_m2[0]], [2e-6, 3e-6], rtol=1e-15)
    np.testing.assert_allclose(model.mesh.nodes_m[model.node_index([12])[0]], xyz[12],
                               rtol=1e-15)
    # every kernel accepts its block (positive Jacobians), K is symmetric with the 6 rigid
    # motions of the free body as null space
    dofmap = build_dof_map(model.mesh)
    k, m = assemble(model.mesh, dofmap)
    assert abs(k - k.T).max() <= 1e-9 * abs(k).max()
    assert m.diagonal().min() >= 0.0
    x = model.mesh.nodes_m
    rigid = np.zeros((dofmap.n_dofs, 6))
    for c in range(3):
        rigid[dofmap.index[:, c], c] = 1.0
    for c, (a, b) in enumerate(((1, 2), (2, 0), (0, 1))):  # rotation about axis c
        rigid[dofmap.index[:, a], 3 + c] = -x[:, b]
        rigid[dofmap.index[:, b], 3 + c] = x[:, a]
        rot = dofmap.index[:, 3 + c]
        rigid[rot[rot >= 0], 3 + c] = 1.0
    assert np.abs(k @ rigid).max() <= 1e-12 * abs(k).max()  # measured 1.6e-16


# (element id, face number) -> (its GRIDs, outward unit normal)
FACES = {
    (10, 1): ({1, 2, 3, 4}, (0, 0, -1)), (10, 2): ({5, 6, 7, 8}, (0, 0, 1)),
    (10, 3): ({1, 2, 6, 5}, (0, -1, 0)), (10, 4): ({2, 3, 7, 6}, (1, 0, 0)),
    (10, 5): ({3, 4, 8, 7}, (0, 1, 0)), (10, 6): ({4, 1, 5, 8}, (-1, 0, 0)),
    # hex 11 in its deck order G1-G8 = 6 11 12 7 2 9 10 3: S1 is the top
    (11, 1): ({6, 11, 12, 7}, (0, 0, 1)), (11, 2): ({2, 9, 10, 3}, (0, 0, -1)),
    (11, 3): ({6, 11, 9, 2}, (0, -1, 0)), (11, 4): ({11, 12, 10, 9}, (1, 0, 0)),
    (20, 1): ({5, 6, 8}, (0, 0, -1)), (20, 2): ({13, 14, 15}, (0, 0, 1)),
    (20, 3): ({5, 6, 14, 13}, (0, -1, 0)), (20, 4): ({6, 8, 15, 14}, (0.5**0.5, 0.5**0.5, 0)),
    (20, 5): ({8, 5, 13, 15}, (-1, 0, 0)),
    (30, 1): ({1, 2, 6, 5}, (0, -1, 0)), (30, 2): ({1, 2, 6, 5}, (0, 1, 0)),
    (31, 1): ({4, 3, 8}, (0, -1, 0)),
}


def test_element_face_numbering_and_outward_normals(tmp_path):
    cards, _ = solids_and_shells()
    model = read(tmp_path, cards)
    pairs = list(FACES)
    faces = element_face_set(model, pairs)
    quads = [p for p in pairs if len(FACES[p][0]) == 4]
    tris = [p for p in pairs if len(FACES[p][0]) == 3]
    assert len(faces.quads) == len(quads) and len(faces.triangles) == len(tris)
    for arrays, normals, keys in ((faces.quads, faces.quad_normals, quads),
                                  (faces.triangles, faces.triangle_normals, tris)):
        for nodes, normal, key in zip(arrays, normals, keys, strict=True):
            assert set(model.grid_ids[nodes].tolist()) == FACES[key][0], key
            np.testing.assert_allclose(normal, FACES[key][1], atol=1e-14, err_msg=str(key))
    with pytest.raises(ValueError, match="face numbers of a hex8 are 1..6, got 7"):
        element_face_set(model, [(10, 7)])
    with pytest.raises(ValueError, match="face numbers of a wedge6 are 1..5, got 6"):
        element_face_set(model, [(20, 6)])
    with pytest.raises(ValueError, match="rod2 elements .* have no faces"):
        element_face_set(model, [(40, 1)])
    with pytest.raises(ValueError, match="element 99 is not"):
        element_face_set(model, [(99, 1)])


def test_bsurf_bsurfs_and_set1(tmp_path):
    cards, _ = solids_and_shells()
    cards += [card("BSURFS", 5, None, None, None, 10, 7, 8, 5, 20, 15, 14, 6),
              card("BSURFS", 6, None, None, None, 11, 9, 2, 6),
              card("BSURF", 7, 30, 31), card("SET1", 8, 1, "THRU", 4, 13),
              card("SET1", 9, 15, 14)]
    model = read(tmp_path, cards)
    top = model.face_sets["BSURFS 5"]
    g = model.grid_ids
    # a face named by three corners starts at G1, outward: hex 10's top from 7, the wedge's
    # side face 6 8 15 14 from 15
    assert g[top.quads].tolist() == [[7, 8, 5, 6], [15, 14, 6, 8]]
    np.testing.assert_allclose(top.quad_normals, [[0, 0, 1], [0.5**0.5, 0.5**0.5, 0]],
                               atol=1e-14)
    side = model.face_sets["BSURFS 6"]
    assert g[side.quads].tolist() == [[9, 11, 6, 2]]
    np.testing.assert_allclose(side.quad_normals, [[0, -1, 0]], atol=1e-14)
    shells = model.face_sets["BSURF 7"]
    assert g[shells.quads].tolist() == [[1, 2, 6, 5]] and g[shells.triangles].tolist() == \
        [[4, 3, 8]]
    assert g[model.mesh.node_sets["SET1 8"]].tolist() == [1, 2, 3, 4, 13]
    assert g[model.mesh.node_sets["SET1 9"]].tolist() == [15, 14]
    with pytest.raises(ValueError, match="BSURFS 3: GRIDs \\[1, 2, 7\\] are corners of 0"):
        read(tmp_path, [*solids_and_shells()[0],
                        card("BSURFS", 3, None, None, None, 10, 1, 2, 7)])
    with pytest.raises(ValueError, match="BSURF 4: element 10 is not a shell"):
        read(tmp_path, [*solids_and_shells()[0], card("BSURF", 4, 10)])


# ------------------------------------------------------------------------------ materials
@pytest.mark.parametrize("fields, e, nu", [
    ((70000.0, None, 0.25), 70e9, 0.25),                      # E, NU: G derived
    ((70000.0, 28000.0, None), 70e9, 70000.0 / 56000.0 - 1),  # E, G: NU = E / 2G - 1
    ((None, 28000.0, 0.25), 70e9, 0.25),                      # G, NU: E = 2 (1 + NU) G
    ((70000.0, 28000.0, 0.25), 70e9, 0.25),                   # consistent triple
])
def test_mat1_derives_the_missing_constant(tmp_path, fields, e, nu):
    model = read(tmp_path, [card("GRID", 1, None, 0.0, 0.0, 0.0),
                            card("GRID", 2, None, 1.0, 0.0, 0.0), card("CROD", 1, 1, 1, 2),
                            card("PROD", 1, 1, 1.0), card("MAT1", 1, *fields, 2.7e-9)])
    mat = model.mesh.blocks[0].material
    assert mat.youngs_modulus_pa == pytest.approx(e, rel=1e-14)
    assert mat.poisson_ratio == pytest.approx(nu, rel=1e-14)
    assert mat.shear_modulus_pa == pytest.approx(28e9, rel=1e-14)
    assert mat.density_kgm3 == pytest.approx(2700.0, rel=1e-12)
    assert mat.name == "MAT1 1"


def rod_deck(*extra):
    return [card("GRID", 1, None, 0.0, 0.0, 0.0), card("GRID", 2, None, 1.0, 0.0, 0.0),
            card("CROD", 1, 1, 1, 2), card("PROD", 1, 1, 1.0), *extra]


@pytest.mark.parametrize("fields, reason", [
    ((70000.0, 26000.0, 0.33), "E, G and NU not isotropic"),
    ((70000.0, None, None), "fewer than two of E, G, NU given"),
    ((None, 26000.0, None), "fewer than two of E, G, NU given"),
    ((None, None, 0.3), "fewer than two of E, G, NU given"),
    ((70000.0, None, 0.5), "not a valid isotropic material"),
    ((70000.0, None, 0.3, 0.0, 0.0, 0.0, 0.02), "GE != 0"),
])
def test_mat1_that_telewing_cannot_represent(tmp_path, fields, reason):
    with pytest.raises(UnsupportedCardsError, match=f"MAT1 \\({reason}.*\\): 1"):
        read(tmp_path, rod_deck(card("MAT1", 1, *fields)))


@pytest.mark.parametrize("fields, reason", [
    ((1, 2.0, None, None, 1), "MID2 != MID1"),
    ((1, 2.0, 1, None, None), "MID3 != MID1"),
    ((1, 2.0, 1, None, 2), "MID3 != MID1"),
    ((1, 2.0, 1, 0.5, 1), "12I/T\\^3 != 1"),
    ((1, 2.0, 1, None, 1, 1.0), "TS/T != 5/6"),
    ((1, 2.0, 1, None, 1, None, 1e-9), "NSM != 0"),
    ((1, 2.0, -1, None, 1), "MID2 != MID1"),
])
def test_pshell_that_telewing_cannot_represent(tmp_path, fields, reason):
    cards = [card("GRID", g, None, float(x), float(y), 0.0)
             for g, (x, y) in enumerate([(0, 0), (1, 0), (1, 1), (0, 1)], start=1)]
    cards += [card("CQUAD4", 1, 7, 1, 2, 3, 4), card("PSHELL", 7, *fields),
              card("MAT1", 1, 70000.0, None, 0.3), card("MAT1", 2, 70000.0, None, 0.3)]
    with pytest.raises(UnsupportedCardsError, match=f"PSHELL \\({reason}.*\\): 7"):
        read(tmp_path, cards)


def test_shell_corner_thickness_and_tflag(tmp_path):
    cards = [card("GRID", g, None, float(x), float(y), 0.0)
             for g, (x, y) in enumerate([(0, 0), (1, 0), (1, 1), (0, 1)], start=1)]
    cards += [card("CQUAD4", 1, 7, 1, 2, 3, 4, None, None, None, 1, 0.5, 0.5, 0.5, 0.5),
              card("CQUAD4", 2, 7, 1, 2, 3, 4, None, None, None, 0, 3.0, 3.0, 3.0, 3.0),
              card("CTRIA3", 3, 7, 1, 2, 3), card("PSHELL", 7, 1, 4.0, 1, None, 1),
              card("MAT1", 1, 70000.0, None, 0.3)]
    model = read(tmp_path, cards)
    np.testing.assert_allclose(model.mesh.blocks[0].thickness_m, [2e-3, 3e-3], rtol=1e-15)
    np.testing.assert_allclose(model.mesh.blocks[1].thickness_m, [4e-3], rtol=1e-15)
    cards[4] = card("CQUAD4", 1, 7, 1, 2, 3, 4, None, None, None, 0, 1.0, 1.0, 2.0, 1.0)
    with pytest.raises(UnsupportedCardsError, match="CQUAD4 \\(corner thicknesses T1.. "
                                                    "differ.*\\): 1"):
        read(tmp_path, cards)
    cards[4] = card("CQUAD4", 1, 7, 1, 2, 3, 4, None, 0.5)
    with pytest.raises(UnsupportedCardsError, match="CQUAD4 \\(ZOFFS != 0.*\\): 1"):
        read(tmp_path, cards)


# ---------------------------------------------------------------- what cannot be represented
def test_unsupported_cards_are_listed_in_one_error(tmp_path):
    cards, _ = solids_and_shells()
    cards += [card("CTETRA", 50, 10, 1, 2, 3, 5),
              card("CHEXA", 51, 10, *range(1, 16), *range(1, 6)),   # 20 nodes
              card("CPENTA", 52, 10, *range(1, 16)),                # 15 nodes
              card("GRID", 99, None, 0.0, 0.0, 0.0, 1)]              # CD = 1
    cards += [card("CBAR", 100 + k, 1, 1, 2, 1.0, 0.0, 0.0) for k in range(13)]
    cards += [card("CELAS2", 200, 1.0, 1, 1)]
    with pytest.raises(UnsupportedCardsError) as info:
        read(tmp_path, cards)
    err = info.value
    assert isinstance(err, ValueError)
    text = str(err)
    assert "CTETRA (telewing has no tetrahedral element): 50" in text
    assert "CHEXA (mid-side nodes (20-node element)" in text and "): 51" in text
    assert "CPENTA (mid-side nodes (15-node element): telewing's wedge6 has 6 corner nodes " \
           "only): 52" in text
    assert "GRID (CD != 0: displacement coordinate systems (and fluid points" in text
    assert "CBAR (telewing has no beam element): 100, 101, 102, 103, 104, 105, 106, 107, " \
           "108, 109, +3 more" in text
    assert "CELAS2 (telewing has no spring, damper or gap): 200" in text
    assert "pass ignore=('CTETRA', 'CBAR', 'CELAS2',) to drop the card types" in text
    assert err.cards[("CBAR", "telewing has no beam element")] == list(range(100, 113))
    assert "telewing reads: GRID, GRDSET, CORD2R" in text


def test_ignore_drops_card_types_with_a_warning(tmp_path):
    cards, _ = solids_and_shells()
    cards += [card("CBAR", 100 + k, 1, 1, 2, 1.0, 0.0, 0.0) for k in range(3)]
    cards += [card("EIGRL", 10, None, None, 12), card("PARAM", "COUPMASS", 1),
              card("PARAM", "AUTOSPC", "YES")]
    with pytest.warns(UserWarning, match=r"dropped 3 CBAR \(100, 101, 102\); 1 EIGRL \(10\)"):
        model = read(tmp_path, cards, ignore=("cbar", *SOLUTION_CARDS))
    assert sum(b.n_elements for b in model.mesh.blocks) == 7
    with pytest.raises(TypeError, match="ignore must be a sequence of card names"):
        read(tmp_path, cards, ignore="CBAR")


def test_unknown_unit_system_lists_the_allowed_ones(tmp_path):
    with pytest.raises(ValueError, match="unknown unit system 'mm'; allowed: mm-t-s-N-MPa, "
                                         "m-kg-s-N-Pa, mm-kg-ms-kN-GPa, in-lbf-s, SI"):
        read(tmp_path, [card("GRID", 1, None, 0.0, 0.0, 0.0)], units="mm")


def test_case_control_is_skipped_and_wtmass_applied(tmp_path):
    deck = rod_deck(card("MAT1", 1, 70000.0, None, 0.3, 2.7e-9),
                    card("PARAM", "WTMASS", 0.5), card("PARAM", "GRDPNT", 0))
    model = read(tmp_path, deck)
    assert model.wtmass == 0.5
    assert model.mesh.blocks[0].material.density_kgm3 == pytest.approx(1350.0, rel=1e-12)
    bulk_only = tmp_path / "bulk_only.bdf"
    write_deck(bulk_only, deck, executive=False)
    assert read_bulk_data(bulk_only, "mm-t-s-N-MPa").wtmass == 0.5
    with pytest.raises(ValueError, match="PARAM WTMASS must be > 0"):
        read(tmp_path, rod_deck(card("MAT1", 1, 70000.0, None, 0.3),
                                card("PARAM", "WTMASS", -1.0)))


def test_broken_references_name_the_card(tmp_path):
    with pytest.raises(ValueError, match="CROD 1: GRID 3 is not defined"):
        read(tmp_path, [card("GRID", 1, None, 0.0, 0.0, 0.0), card("CROD", 1, 1, 1, 3),
                        card("PROD", 1, 1, 1.0), card("MAT1", 1, 1.0, None, 0.3)])
    with pytest.raises(ValueError, match="CROD 1: PID 1 is a PSOLID; a CROD needs a PROD"):
        read(tmp_path, [card("GRID", 1, None, 0.0, 0.0, 0.0),
                        card("GRID", 2, None, 1.0, 0.0, 0.0), card("CROD", 1, 1, 1, 2),
                        card("PSOLID", 1, 1), card("MAT1", 1, 1.0, None, 0.3)])
    with pytest.raises(ValueError, match="CROD 1: MAT1 4 is not defined"):
        read(tmp_path, rod_deck(card("MAT1", 1, 70000.0, None, 0.3))[:3]
             + [card("PROD", 1, 4, 1.0)])
    with pytest.raises(ValueError, match="element id 1 is used twice"):
        read(tmp_path, rod_deck(card("MAT1", 1, 70000.0, None, 0.3),
                                card("CONM2", 1, 1, None, 1.0)))
    with pytest.raises(ValueError, match="GRID 2 is defined more than once"):
        read(tmp_path, rod_deck(card("MAT1", 1, 70000.0, None, 0.3),
                                card("GRID", 2, None, 0.0, 0.0, 0.0)))


# ------------------------------------------------------------------------ aerodynamic strips
def test_caero5_paero5_as_plain_data(tmp_path):
    cards = [*CORDS,
             card("CAERO5", 1001, 7, 1, 4, None, 1, 50, None,
                  0.0, 0.0, 0.0, 200.0, 0.0, 300.0, 0.0, 150.0),
             card("CAERO5", 1002, 7, 0, 0, 60, 0, 0, None,
                  0.0, 0.0, 0.0, 100.0, 0.0, 300.0, 0.0, 100.0),
             card("PAERO5", 7, 1, 70, 0, 0, 0, 0, None, None, 0.0, 0.0),
             card("AEFACT", 50, 0.01, 0.005, 0.0033, 1e-4, 5e-5, 3.3e-5),
             card("AEFACT", 60, 0.0, 0.5, 1.0), card("AEFACT", 70, 5.0, 0.0, 6.0, 0.0)]
    model = read(tmp_path, cards)
    first, second = model.aero
    # system 1: local (a, b, c) -> (10 + c, 20 + a, 30 + b) mm; 2 = 1 + X12 along x1 = Y
    np.testing.assert_allclose(first.corners_m, np.array([[10, 20, 30], [10, 220, 30],
                                                          [10, 170, 330], [10, 20, 330]])
                               * MM, rtol=1e-14)
    np.testing.assert_allclose(first.span_fractions, [0, 0.25, 0.5, 0.75, 1.0])
    assert first.n_strips == 4 and first.theory == 1
    np.testing.assert_allclose(first.thickness, [0.01, 0.005, 0.0033, 1e-4, 5e-5, 3.3e-5])
    np.testing.assert_allclose(second.span_fractions, [0.0, 0.5, 1.0])
    assert second.thickness.size == 0
    paero = first.paero
    assert paero.pid == 7 and paero.nalpha == 1
    np.testing.assert_allclose(paero.alpha, [5.0, 0.0, 6.0, 0.0])
    np.testing.assert_allclose(paero.caoc, [0.0, 0.0])


def test_include_files_are_read(tmp_path):
    (tmp_path / "part.bdf").write_text("\n".join(rod_deck()) + "\n")
    main = tmp_path / "main.bdf"
    main.write_text("SOL 103\nCEND\nBEGIN BULK\nINCLUDE 'part.bdf'\n"
                    + card("MAT1", 1, 70000.0, None, 0.3) + "\nENDDATA\n")
    model = read_bulk_data(main, "mm-t-s-N-MPa")
    assert model.mesh.n_nodes == 2 and model.mesh.blocks[0].name == "CROD PID 1"
    np.testing.assert_allclose(model.mesh.nodes_m[1], [1e-3, 0.0, 0.0], rtol=1e-15)
