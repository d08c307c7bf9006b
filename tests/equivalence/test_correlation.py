"""MAC, one-to-one mode pairing, frequency errors and the static error map (docs/method.md §6)."""

import numpy as np
import pytest

from telewing.equivalence.correlation import (
    correlate_modes,
    mac_matrix,
    pair_modes,
    static_error_map,
)
from telewing.fem.assembly import assemble
from telewing.fem.constraints import build_reduction, fix
from telewing.fem.dofs import build_dof_map
from telewing.fem.mesh import ElementBlock, Mesh
from telewing.fem.modal import solve_modes
from telewing.fem.structured import box_hexes

from .models import ALU

RNG = np.random.default_rng(11)


def _bar_modes(n_modes=8):
    nodes, hexes, g = box_hexes(np.linspace(0, 0.2, 11), np.linspace(0, 0.02, 3),
                                np.linspace(0, 0.01, 2))
    mesh = Mesh(nodes, (ElementBlock("hex8", hexes, ALU),))
    dm = build_dof_map(mesh)
    k, m = assemble(mesh, dm)
    modes = solve_modes(k, m, build_reduction(dm.n_dofs, [fix(dm, g[0].ravel())]), n_modes)
    return modes.frequencies_hz, modes.phi


def test_mac_of_orthonormal_vectors_and_of_modes_with_themselves():
    q, _ = np.linalg.qr(RNG.standard_normal((60, 6)))
    np.testing.assert_allclose(mac_matrix(q, q), np.eye(6), atol=1e-14)
    _, phi = _bar_modes()
    mac = mac_matrix(phi, phi)
    np.testing.assert_allclose(np.diag(mac), 1.0, rtol=1e-13)
    assert np.all((mac >= 0.0) & (mac <= 1.0)) and np.allclose(mac, mac.T)
    assert mac[~np.eye(8, dtype=bool)].max() < 0.9  # distinct modes


def test_pairing_recovers_a_permutation_despite_scaling_signs_and_noise():
    f, phi = _bar_modes()
    perm = RNG.permutation(8)
    scale = RNG.uniform(0.1, 10.0, 8) * RNG.choice([-1.0, 1.0], 8)
    phi_eq = phi[:, perm] * scale + 1e-3 * np.abs(phi).max() * RNG.standard_normal(phi.shape)
    f_eq = f[perm] * (1.0 + 0.01 * np.arange(8))
    cor = correlate_modes(f, phi, f_eq, phi_eq)
    p = cor.pairing
    np.testing.assert_array_equal(p.reference_modes, np.arange(8))
    np.testing.assert_array_equal(perm[p.equivalent_modes], np.arange(8))
    assert p.min_paired_mac > 0.99
    np.testing.assert_allclose(cor.relative_error, 0.01 * np.argsort(perm), rtol=1e-12,
                               atol=1e-15)
    assert cor.max_abs_relative_error == pytest.approx(0.07)
    sub = cor.mac[np.ix_(p.reference_modes, p.equivalent_modes)]
    assert p.max_off_pair_mac == pytest.approx(sub[~np.eye(8, dtype=bool)].max())


def test_pairing_is_one_to_one_where_greedy_would_repeat_a_mode():
    mac = np.array([[0.90, 0.80, 0.0], [0.85, 0.10, 0.0], [0.0, 0.0, 0.95]])
    p = pair_modes(mac)  # greedy by row takes column 0 twice; the assignment does not
    np.testing.assert_array_equal(p.equivalent_modes, [1, 0, 2])
    assert p.min_paired_mac == 0.80 and p.max_off_pair_mac == 0.90
    rect = pair_modes(np.array([[0.1, 0.9, 0.2, 0.0], [0.95, 0.3, 0.1, 0.2]]))
    np.testing.assert_array_equal(rect.equivalent_modes, [1, 0])


def test_static_error_map_normalisations():
    u_ref = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 4.0], [1e-9, 0.0, 0.0]])
    u_eq = np.array([[0.0, 0.1, 2.0], [0.0, 0.0, 3.8], [2e-9, 0.0, 0.0]])
    m = static_error_map(u_ref, u_eq)
    np.testing.assert_allclose(m.error, [0.1 / 4, 0.2 / 4, 1e-9 / 4])
    assert m.max_abs_error == pytest.approx(0.05) and m.node_of_max == 1
    assert m.reference_max_m == 4.0
    mag = static_error_map(u_ref.ravel(), u_eq.ravel(), "magnitude_focus_max")
    np.testing.assert_allclose(mag.error, [(np.hypot(0.1, 2.0) - 2.0) / 4, -0.05, 1e-9 / 4])
    loc = static_error_map(u_ref, u_eq, "local")
    np.testing.assert_allclose(loc.error, [0.05, 0.05, 1.0])
    assert loc.node_of_max == 2  # the local normalisation blows up where nothing moves
    with pytest.raises(ValueError, match="normalisation"):
        static_error_map(u_ref, u_eq, "relative")
