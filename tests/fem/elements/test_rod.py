"""Element contracts of the 2-node rod (docs/method.md §4)."""

import numpy as np
import pytest

from telewing.fem.elements import rod
from telewing.fem.materials import IsotropicMaterial

MAT = IsotropicMaterial(7.4e9, 0.3, 7850.0, "rod")
AREA = 1e-6  # 1 mm^2, the default (docs/method.md §4)


def random_rods(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    start = rng.uniform(-1.0, 1.0, (n, 3))
    return np.stack([start, start + rng.uniform(-1e-3, 1e-3, (n, 3))], axis=1)


def test_axial_stiffness_along_the_axis_and_nothing_across_it():
    xyz = random_rods(50)
    k, _ = rod.stiffness_mass(xyz, np.full(50, AREA), MAT)
    c, length = rod.direction_cosines(xyz)
    ea_l = MAT.youngs_modulus_pa * AREA / length
    # stretch: node 1 moves by c -> force EA/l on node 1 along +c, on node 0 along -c
    u = np.concatenate([np.zeros((50, 3)), c], axis=1)
    f = np.einsum("eij,ej->ei", k, u)
    np.testing.assert_allclose(f[:, 3:], ea_l[:, None] * c, rtol=1e-12)
    np.testing.assert_allclose(f[:, :3], -ea_l[:, None] * c, rtol=1e-12)
    # any relative displacement across the axis: no force
    across = np.cross(c, np.random.default_rng(1).standard_normal((50, 3)))
    u = np.concatenate([np.zeros((50, 3)), across], axis=1)
    assert np.abs(np.einsum("eij,ej->ei", k, u)).max() < 1e-12 * ea_l.max() * np.abs(across).max()


def test_axis_aligned_rod_is_the_local_matrix():
    xyz = np.array([[[0.0, 0.0, 0.0], [0.0, 0.0, 0.25e-3]]])  # along z, l = h = 0.25 mm
    k, m = rod.stiffness_mass(xyz, [AREA], MAT)
    l = 0.25e-3
    ea_l, rho_al = MAT.youngs_modulus_pa * AREA / l, MAT.density_kgm3 * AREA * l
    zz = np.ix_([2, 5], [2, 5])
    np.testing.assert_allclose(k[0][zz], ea_l * np.array([[1, -1], [-1, 1]]), rtol=1e-14)
    np.testing.assert_allclose(m[0][zz], rho_al * np.array([[1, 0.5], [0.5, 1]]) / 3, rtol=1e-14)
    rest = np.ones((6, 6), bool)
    rest[zz] = False
    assert np.all(k[0][rest] == 0.0) and np.all(m[0][rest] == 0.0)


def test_symmetric_rank_one_stiffness():
    xyz = random_rods(20)
    k, m = rod.stiffness_mass(xyz, np.full(20, AREA), MAT)
    np.testing.assert_allclose(k, k.transpose(0, 2, 1), rtol=0, atol=1e-12 * np.abs(k).max())
    np.testing.assert_allclose(m, m.transpose(0, 2, 1), rtol=0, atol=1e-12 * np.abs(m).max())
    _, length = rod.direction_cosines(xyz)
    eig = np.linalg.eigvalsh(k)
    np.testing.assert_allclose(eig[:, -1], 2 * MAT.youngs_modulus_pa * AREA / length, rtol=1e-12)
    assert np.abs(eig[:, :5]).max() < 1e-12 * eig.max()


def test_mass_of_rigid_translation():
    """docs/method.md §4: M_e = T^T m_e T, mass rho A l (c . d)^2 in direction d;
    "isotropic": rho A l."""
    xyz = random_rods(30, seed=4)
    c, length = rod.direction_cosines(xyz)
    rho_al = MAT.density_kgm3 * AREA * length
    _, m_axial = rod.stiffness_mass(xyz, AREA, MAT)
    _, m_iso = rod.stiffness_mass(xyz, AREA, MAT, translational_mass="isotropic")
    for d in (*np.eye(3), np.array([2.0, -1.0, 2.0]) / 3.0):
        u = np.tile(d, 2)
        np.testing.assert_allclose(u @ m_axial @ u, rho_al * (c @ d) ** 2, rtol=1e-12)
        np.testing.assert_allclose(u @ m_iso @ u, rho_al, rtol=1e-12)


def test_rigid_rotation_invariance():
    xyz = random_rods(10, seed=2)
    q, r = np.linalg.qr(np.random.default_rng(9).standard_normal((3, 3)))
    rot = q * np.sign(np.diag(r))
    r_blk = np.kron(np.eye(2), rot)
    for form in rod.TRANSLATIONAL_MASS:
        k, m = rod.stiffness_mass(xyz, AREA, MAT, translational_mass=form)
        k_r, m_r = rod.stiffness_mass(xyz @ rot.T + 0.3, AREA, MAT, translational_mass=form)
        np.testing.assert_allclose(k_r, r_blk @ k @ r_blk.T, rtol=0, atol=1e-10 * np.abs(k).max())
        np.testing.assert_allclose(m_r, r_blk @ m @ r_blk.T, rtol=0, atol=1e-10 * np.abs(m).max())


def test_invalid_input_is_an_error():
    xyz = random_rods(3)
    with pytest.raises(ValueError, match="zero length"):
        rod.stiffness_mass(np.stack([xyz[:, 0], xyz[:, 0]], axis=1), AREA, MAT)
    with pytest.raises(ValueError, match="area_m2"):
        rod.stiffness_mass(xyz, [AREA, 0.0, AREA], MAT)
    with pytest.raises(ValueError, match="translational_mass"):
        rod.stiffness_mass(xyz, AREA, MAT, translational_mass="lumped")
    with pytest.raises(ValueError, match="shape"):
        rod.stiffness_mass(xyz[:, :1], AREA, MAT)
