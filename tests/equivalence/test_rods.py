"""Rod generation across a planar interface (docs/method.md §4, issue 5 verification)."""

from itertools import pairwise

import numpy as np
import pytest

from telewing.equivalence.rods import (
    RodParameters,
    equivalent_model,
    generate_rods,
    rod_block,
    rod_interface,
    shifted_nodes,
)
from telewing.fem.assembly import assemble
from telewing.fem.dofs import build_dof_map
from telewing.fem.mesh import ElementBlock, Mesh
from telewing.fem.structured import box_hexes, grid_quads

from .models import ALU, MM, STEEL

H = 0.1 * MM


def _blocks(n_lower=(4, 4, 2), n_upper=(4, 4, 2), upper_x0_mm=0.0):
    """Lower block [0,1]^2 x [0,1] mm, upper block [x0, x0+1] x [0,1] x [1,2] mm."""
    lin = lambda n, a, b: np.linspace(a * MM, b * MM, n + 1)  # noqa: E731
    nl, hl, gl = box_hexes(lin(n_lower[0], 0, 1), lin(n_lower[1], 0, 1), lin(n_lower[2], 0, 1))
    nu, hu, gu = box_hexes(lin(n_upper[0], upper_x0_mm, upper_x0_mm + 1), lin(n_upper[1], 0, 1),
                           lin(n_upper[2], 1, 2), offset=nl.shape[0])
    mesh = Mesh(np.concatenate([nl, nu]), (ElementBlock("hex8", hl, STEEL, name="middle"),
                                           ElementBlock("hex8", hu, ALU, name="wing")))
    itf = rod_interface(mesh.nodes_m, gu[:, :, 0].ravel(), gl[:, :, -1].ravel(), [0, 0, 1],
                        wing_faces=grid_quads(gu[:, :, 0], flip=True),
                        middle_faces=grid_quads(gl[:, :, -1]))
    return mesh, itf, gl, gu


def _rods(mesh, itf, h, alpha):
    return generate_rods(shifted_nodes(mesh.nodes_m, [itf], h), itf, h, alpha)


def test_alpha_one_on_matching_meshes_connects_exactly_the_facing_nodes():
    mesh, itf, gl, gu = _blocks()
    rods = _rods(mesh, itf, H, 1.0)
    facing = {(int(w), int(m)) for w, m in zip(gu[:, :, 0].ravel(), gl[:, :, -1].ravel(),
                                                strict=True)}
    assert {tuple(p) for p in rods.node_pairs.tolist()} == facing
    np.testing.assert_allclose(rods.length_m, H, rtol=1e-12)
    np.testing.assert_allclose(rods.inclination_deg, 0.0, atol=1e-6)
    st = rods.statistics()
    assert st.n_rods == 25 and st.n_wing_nodes_without_rod == 0
    assert st.n_middle_nodes_without_rod == 0


@pytest.mark.parametrize(
    "radius_in_spacings, expected",
    [(0.99, 25), (1.0, 25 + 80), (np.sqrt(2.0), 25 + 80 + 64), (1.99, 25 + 80 + 64)],
)
def test_rod_count_follows_the_lattice_disk(radius_in_spacings, expected):
    # 5 x 5 matching nodes, spacing s; l <= alpha h  <=>  in-plane distance <= h sqrt(alpha^2-1)
    mesh, itf, _, _ = _blocks()
    s = 0.25 * MM
    alpha = np.sqrt(1.0 + (radius_in_spacings * s / H) ** 2) * (1.0 + 1e-7)
    assert _rods(mesh, itf, H, alpha).n_rods == expected


def test_rod_count_matches_brute_force_and_grows_with_h_and_alpha():
    mesh, itf, _, _ = _blocks((3, 4, 2), (5, 3, 2))
    counts = {}
    for h in np.array([0.05, 0.1, 0.2, 0.4, 1.0]) * MM:
        for alpha in (1.0, 2.0, 4.0, 10.0):
            x = shifted_nodes(mesh.nodes_m, [itf], h)
            d = np.linalg.norm(x[itf.wing_nodes][:, None] - x[itf.middle_nodes][None], axis=2)
            rods = _rods(mesh, itf, h, alpha)
            assert rods.n_rods == int(np.sum(d <= alpha * h * (1 + 1e-9)))
            assert np.all(rods.length_m <= alpha * h * (1 + 1e-9))
            counts[h, alpha] = rods.n_rods
    hs = sorted({k[0] for k in counts})
    alphas = sorted({k[1] for k in counts})
    for h in hs:
        assert all(counts[h, a] <= counts[h, b] for a, b in pairwise(alphas))
    for a in alphas[1:]:
        assert all(counts[g, a] <= counts[k, a] for g, k in pairwise(hs))
    assert counts[hs[-1], 10.0] > counts[hs[0], 2.0] > 0


def test_no_rod_leaves_the_overlap_and_outside_nodes_are_reported():
    mesh, itf, gl, gu = _blocks(upper_x0_mm=0.5)  # overlap x in [0.5, 1] mm
    assert itf.wing_nodes_outside.size == 10  # upper columns x = 1.25, 1.5 mm
    assert itf.middle_nodes_outside.size == 10  # lower columns x = 0, 0.25 mm
    rods = _rods(mesh, itf, 1.0 * MM, 10.0)  # reach 10 mm: every overlap pair
    x = mesh.nodes_m[rods.node_pairs, 0]
    assert rods.n_rods == 15 * 15
    assert np.all((x >= 0.5 * MM - 1e-15) & (x <= 1.0 * MM + 1e-15))
    st = rods.statistics()
    assert st.n_wing_nodes_outside_overlap == 10 and st.n_middle_nodes_outside_overlap == 10


def test_assembled_rods_are_ea_over_l_along_their_axes():
    mesh, itf, _, _ = _blocks((3, 4, 2), (5, 3, 2))
    params = RodParameters(7.4e9, 0.25 * MM, 4.14)
    model = equivalent_model(mesh, [itf], params, area_m2=2e-6)
    rods = model.rod_sets[0]
    assert rods.n_rods > 50 and rods.inclination_deg.max() > 45.0
    dm = build_dof_map(model.mesh)
    k_rods, _ = assemble(Mesh(model.mesh.nodes_m, (model.mesh.blocks[-1],)), dm)
    # independent: sum_k (E A / l_k) b_k b_k^T with b_k = (e_i - e_j) (x) c_k
    x = model.mesh.nodes_m
    c = x[rods.node_pairs[:, 0]] - x[rods.node_pairs[:, 1]]
    length = np.linalg.norm(c, axis=1)
    c /= length[:, None]
    b = np.zeros((dm.n_dofs, rods.n_rods))
    cols = np.arange(rods.n_rods)
    for comp in range(3):
        b[dm.index[rods.node_pairs[:, 0], comp], cols] += c[:, comp]
        b[dm.index[rods.node_pairs[:, 1], comp], cols] -= c[:, comp]
    expected = b @ np.diag(7.4e9 * 2e-6 / length) @ b.T
    np.testing.assert_allclose(k_rods.toarray(), expected, rtol=1e-12,
                               atol=1e-12 * np.abs(expected).max())
    # one rod: stretching along its axis costs E A / l, moving across it costs nothing
    k0 = rod_block(rods, 7.4e9, area_m2=2e-6)
    i, j = rods.node_pairs[-1]
    km, _ = assemble(Mesh(x, (ElementBlock("rod2", [[i, j]], k0.material, area_m2=2e-6),)), dm)
    axis = c[-1]
    across = np.cross(axis, [0.3, -0.5, 0.8])
    for vec, stiff in ((axis, 7.4e9 * 2e-6 / length[-1]), (across / np.linalg.norm(across), 0.0)):
        u = np.zeros(dm.n_dofs)
        u[dm.index[i, :3]] = vec
        force = km @ u
        np.testing.assert_allclose(force[dm.index[i, :3]], stiff * vec,
                                   atol=1e-9 * 7.4e9 * 2e-6 / length[-1])


def test_equivalent_model_moves_only_the_chosen_nodes_and_keeps_its_inputs():
    mesh, itf, gl, gu = _blocks((3, 4, 2), (5, 3, 2))
    before = mesh.nodes_m.copy()
    params = RodParameters(1e9, 0.3 * MM, 2.0)
    model = equivalent_model(mesh, [itf], params)
    np.testing.assert_array_equal(mesh.nodes_m, before)
    moved = np.zeros(mesh.n_nodes, bool)
    moved[gu[:, :, 0].ravel()] = True
    delta = model.mesh.nodes_m - before
    np.testing.assert_allclose(delta[moved], [[0, 0, 0.3 * MM]] * moved.sum(), rtol=1e-12)
    assert np.all(delta[~moved] == 0.0)
    rigid = rod_interface(mesh.nodes_m, gu[:, :, 0].ravel(), gl[:, :, -1].ravel(), [0, 0, 1],
                          moved_nodes=gu.ravel())
    delta = equivalent_model(mesh, [rigid], params).mesh.nodes_m - before
    np.testing.assert_allclose(delta[gu.ravel(), 2], 0.3 * MM, rtol=1e-12)
    assert np.all(delta[gl.ravel()] == 0.0)
    assert model.mesh.blocks[-1].kind == "rod2"
    assert build_dof_map(model.mesh).n_dofs == build_dof_map(mesh).n_dofs


def test_invalid_interfaces_are_rejected():
    mesh, itf, gl, gu = _blocks()
    wing, middle = gu[:, :, 0].ravel(), gl[:, :, -1].ravel()
    with pytest.raises(ValueError, match="both"):
        rod_interface(mesh.nodes_m, wing, np.r_[middle, wing[:1]], [0, 0, 1])
    with pytest.raises(ValueError, match="must not be moved"):
        rod_interface(mesh.nodes_m, wing, middle, [0, 0, 1], moved_nodes=np.r_[wing, middle])
    with pytest.raises(ValueError, match="must be moved"):
        rod_interface(mesh.nodes_m, wing, middle, [0, 0, 1], moved_nodes=wing[1:])
    with pytest.raises(ValueError, match="alpha"):
        RodParameters(1e9, 1e-4, 0.5)
