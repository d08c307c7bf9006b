"""Point masses (telewing.fem.point_masses) and CONM2 (docs/bulk_data.md, "Point masses"): the
6 x 6 mass of an offset mass with inertia against a hand-written matrix and the kinetic energy
of a rigid motion, CONM2 with CID = 0, a rotated CORD2R and CID = -1, WTMASS, and nodes without
rotations."""

import numpy as np
import pytest

from telewing.fem.dofs import build_dof_map
from telewing.fem.point_masses import PointMasses, point_mass_matrices, point_mass_matrix
from telewing.io.nastran import read_bulk_data

from .bulk_decks import card, write_deck

MASS_KG = 2.0
OFFSET_M = np.array([0.1, -0.2, 0.3])
INERTIA_KGM2 = np.array([[1.0, 0.1, 0.0], [0.1, 2.0, 0.2], [0.0, 0.2, 3.0]])
#: By hand: m I; -m [d]x = [[0, 0.6, 0.4], [-0.6, 0, 0.2], [-0.4, -0.2, 0]] and its transpose;
#: J + m (|d|^2 I - d d^T) = J + 2 [[0.13, 0.02, -0.03], [0.02, 0.10, 0.06], [-0.03, 0.06, 0.05]].
HAND_6X6 = np.array([
    [2.0, 0.0, 0.0, 0.0, 0.6, 0.4],
    [0.0, 2.0, 0.0, -0.6, 0.0, 0.2],
    [0.0, 0.0, 2.0, -0.4, -0.2, 0.0],
    [0.0, -0.6, -0.4, 1.26, 0.14, -0.06],
    [0.6, 0.0, -0.2, 0.14, 2.2, 0.32],
    [0.4, 0.2, 0.0, -0.06, 0.32, 3.1],
])


def one_mass(node=0):
    return PointMasses([node], [MASS_KG], [OFFSET_M], [INERTIA_KGM2], [7])


def test_point_mass_matrix_against_hand_values():
    mats = point_mass_matrices(one_mass())
    np.testing.assert_allclose(mats[0], HAND_6X6, rtol=1e-14, atol=1e-15)
    # kinetic energy of a rigid motion (v, omega) of the node: m |v + omega x d|^2 + w^T J w
    v, w = np.array([1.0, 2.0, 3.0]), np.array([0.1, 0.2, 0.3])
    q = np.r_[v, w]
    two_t = MASS_KG * np.sum((v + np.cross(w, OFFSET_M)) ** 2) + w @ INERTIA_KGM2 @ w
    assert q @ mats[0] @ q == pytest.approx(two_t, rel=1e-14)
    assert np.all(np.linalg.eigvalsh(mats[0]) > 0.0)


def test_point_masses_are_validated():
    with pytest.raises(ValueError, match="point masses 3: mass_kg must be finite and >= 0"):
        PointMasses([0], [-1.0], [[0, 0, 0]], [np.eye(3)], [3])
    with pytest.raises(ValueError, match="point masses 4: inertia_kgm2 must be symmetric"):
        PointMasses([0], [1.0], [[0, 0, 0]], [[[1, 1, 0], [0, 1, 0], [0, 0, 1]]], [4])


# CORD2R 1: z along basic X, x along basic Y, y = Z; R = [Y, Z, X] (columns)
CORD = card("CORD2R", 1, 0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0)


def conm2_deck(units_mm: bool):
    """Three CONM2 of the same physical mass on element-less GRIDs 1-3 at (1, 1, 1) m: CID 0,
    CID 1 (offset and inertia given in the rotated system) and CID -1 (X = the centre of
    gravity in basic coordinates); the inertia fields carry Nastran's sign, I21 = -J_xy."""
    length, mass = (1e-3, 1e3) if units_mm else (1.0, 1.0)
    inertia = mass * length**2
    j = INERTIA_KGM2
    d1 = OFFSET_M[[1, 2, 0]]                 # R^T d
    j1 = j[np.ix_([1, 2, 0], [1, 2, 0])]     # R^T J R

    def fields(jj):  # Nastran's I11, I21, I22, I31, I32, I33
        return jj[0, 0], -jj[1, 0], jj[1, 1], -jj[2, 0], -jj[2, 1], jj[2, 2]

    cg = np.array([1.0, 1.0, 1.0]) + OFFSET_M
    return [CORD] + [card("GRID", g, None, 1.0 / length, 1.0 / length, 1.0 / length)
                     for g in (1, 2, 3)] + [
        card("CONM2", 11, 1, 0, MASS_KG / mass, *(OFFSET_M / length), None,
             *(np.array(fields(j)) / inertia)),
        card("CONM2", 12, 2, 1, MASS_KG / mass, *(d1 / length), None,
             *(np.array(fields(j1)) / inertia)),
        card("CONM2", 13, 3, -1, MASS_KG / mass, *(cg / length), None,
             *(np.array(fields(j)) / inertia))]


@pytest.mark.optional("pynastran")
@pytest.mark.parametrize("units", ["SI", "mm-t-s-N-MPa"])
def test_conm2_against_hand_values(tmp_path, units):
    model = read_bulk_data(write_deck(tmp_path / "m.bdf", conm2_deck(units != "SI")), units)
    dofmap = model.dof_map()
    assert dofmap.n_dofs == 18  # element-less GRIDs named by a CONM2: six DOFs each
    m = model.point_mass_matrix(dofmap).toarray()
    for g in (1, 2, 3):
        idx = dofmap.index[model.node_index([g])[0]]
        np.testing.assert_allclose(m[np.ix_(idx, idx)], HAND_6X6, rtol=1e-12, atol=1e-13,
                                   err_msg=f"CONM2 on GRID {g}")
    np.testing.assert_array_equal(model.point_masses.labels, [11, 12, 13])


@pytest.mark.optional("pynastran")
def test_wtmass_scales_every_mass_term(tmp_path):
    cards = conm2_deck(False) + [card("PARAM", "WTMASS", 0.25)]
    model = read_bulk_data(write_deck(tmp_path / "w.bdf", cards), "SI")
    dofmap = model.dof_map()
    idx = dofmap.index[model.node_index([1])[0]]
    np.testing.assert_allclose(model.point_mass_matrix(dofmap).toarray()[np.ix_(idx, idx)],
                               0.25 * HAND_6X6, rtol=1e-12, atol=1e-13)


@pytest.mark.optional("pynastran")
def test_a_mass_on_a_node_without_rotations(tmp_path):
    """On a solid node the translational block m I stays, the offset coupling and the rotary
    inertia are dropped with a warning naming the CONM2; no DOFs at all is an error."""
    cube = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1),
            (0, 1, 1)]
    cards = [card("GRID", k + 1, None, *map(float, p)) for k, p in enumerate(cube)]
    cards += [card("CHEXA", 1, 1, *range(1, 9)), card("PSOLID", 1, 1),
              card("MAT1", 1, 70e9, None, 0.3, 0.0), card("GRID", 9, None, 5.0, 5.0, 5.0),
              card("CONM2", 21, 7, 0, 2.0, 0.1, -0.2, 0.3, None, 1.0, -0.1, 2.0, 0.0, -0.2,
                   3.0),
              card("CONM2", 22, 9, 0, 1.0)]
    model = read_bulk_data(write_deck(tmp_path / "s.bdf", cards), "SI")
    dofmap = model.dof_map()
    with pytest.warns(UserWarning, match="point masses 21: their nodes have no rotational DOFs"):
        m = model.point_mass_matrix(dofmap)
    idx = dofmap.index[model.node_index([7])[0]]
    assert np.all(idx[3:] < 0)
    np.testing.assert_allclose(m.toarray()[np.ix_(idx[:3], idx[:3])], 2.0 * np.eye(3),
                               rtol=1e-15)
    assert m.sum() == pytest.approx(2.0 * 3 + 1.0 * 3, rel=1e-14)
    with pytest.raises(ValueError, match="point masses 22 sit on nodes without translational "
                                         "DOFs"):
        point_mass_matrix(model.point_masses, build_dof_map(model.mesh))
