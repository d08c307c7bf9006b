import numpy as np
import pytest
import scipy.sparse as sp

from telewing.fem.constraints import Prescribed, build_reduction
from telewing.fem.linsolve import available_backends
from telewing.fem.modal import solve_modes
from telewing.fem.static import solve_static


def _chain(n: int, k: float = 4.0e6, m: float = 0.5):
    """Spring-mass chain, DOF 0 at the wall (fixed), lumped masses."""
    main = np.full(n + 1, 2 * k)
    main[[0, -1]] = k
    kk = sp.diags([main, -k * np.ones(n), -k * np.ones(n)], [0, -1, 1], format="csr")
    mm = sp.diags(np.full(n + 1, m), format="csr")
    return kk, mm


@pytest.mark.parametrize("backend", available_backends())
def test_chain_modes_match_closed_form(backend):
    n, k, m = 1200, 4.0e6, 0.5
    kk, mm = _chain(n, k, m)
    red = build_reduction(n + 1, [Prescribed(np.array([0]), np.array([0.0]))])
    sol = solve_modes(kk, mm, red, 8, backend=backend)
    j = np.arange(1, 9)
    exact = 2 * np.sqrt(k / m) * np.sin((2 * j - 1) * np.pi / (2 * (2 * n + 1))) / (2 * np.pi)
    np.testing.assert_allclose(sol.frequencies_hz, exact, rtol=1e-9)
    assert sol.backend == backend and sol.converged and sol.n_rigid_body_modes == 0
    np.testing.assert_allclose(sol.phi.T @ mm @ sol.phi, np.eye(8), atol=1e-9)
    assert np.all(sol.phi[0] == 0.0)


def test_free_chain_reports_one_rigid_body_mode():
    kk, mm = _chain(800)
    sol = solve_modes(kk, mm, build_reduction(801), 3)
    assert sol.n_rigid_body_modes == 1
    assert abs(sol.frequencies_hz[0]) < 1e-3 < sol.frequencies_hz[1]


def test_dense_path_for_small_models():
    kk, mm = _chain(5)
    sol = solve_modes(kk, mm, build_reduction(6, [Prescribed(np.array([0]), np.array([0.0]))]), 5)
    assert sol.backend == "dense"
    j = np.arange(1, 6)
    exact = 2 * np.sqrt(4e6 / 0.5) * np.sin((2 * j - 1) * np.pi / 22) / (2 * np.pi)
    np.testing.assert_allclose(sol.frequencies_hz, exact, rtol=1e-12)


@pytest.mark.parametrize("backend", available_backends())
def test_static_with_prescribed_displacement(backend):
    kk, _ = _chain(1000, k=2.0)
    f = np.zeros(1001)
    red = build_reduction(1001, [Prescribed(np.array([0, 1000]), np.array([0.0, 1.0]))])
    sol = solve_static(kk, f, red, backend=backend)
    np.testing.assert_allclose(sol.u, np.linspace(0, 1, 1001), atol=1e-10)
    np.testing.assert_allclose(sol.reactions[[0, 1000]], [-0.002, 0.002], rtol=1e-8)
    assert sol.backend == backend


def test_bad_mode_count():
    kk, mm = _chain(10)
    with pytest.raises(ValueError, match="n_modes must be >= 1"):
        solve_modes(kk, mm, build_reduction(11), 0)


def test_dense_path_is_accurate_for_thin_shells(monkeypatch):
    """Very thin plates make M badly conditioned (rotary inertia ~ t^3): the dense path must
    agree with the sparse shift-invert path."""
    from telewing.fem import modal
    from telewing.fem.assembly import assemble
    from telewing.fem.constraints import fix
    from telewing.fem.dofs import build_dof_map
    from telewing.fem.materials import ALUMINIUM
    from telewing.fem.mesh import ElementBlock, Mesh
    from telewing.verification import _shell_meshes as sm

    grid = sm.structured_quads(6, 6, sm.rectangle(1.0, 1.0))
    mesh = Mesh(grid.nodes_m, (ElementBlock("quad4_shell", grid.elements, ALUMINIUM,
                                            thickness_m=1e-4),))
    dm = build_dof_map(mesh)
    k, m = assemble(mesh, dm)
    red = build_reduction(dm.n_dofs, [fix(dm, grid.grid[0, :], range(6))])
    dense = solve_modes(k, m, red, 5)
    assert dense.backend == "dense"
    monkeypatch.setattr(modal, "DENSE_LIMIT", 0)
    sparse = solve_modes(k, m, red, 5)
    assert sparse.backend != "dense"
    # Agreement to the accuracy each solution can claim, not to a fixed rtol (which one CPU
    # kernel meets and another misses: 1.04e-7 measured under MKL_CBWR=COMPATIBLE): for an
    # M-normalised approximate pair (lam, phi) of the definite pencil (K, M) some eigenvalue
    # lies within ||K phi - lam M phi||_{M^-1} of lam (Parlett, The Symmetric Eigenvalue
    # Problem, 1998, section 15.9), so the two paths must agree within the sum of their bounds.
    import scipy.sparse.linalg as spla

    kr, mr = red.reduce_matrix(k).tocsc(), red.reduce_matrix(m).tocsc()
    m_solve = spla.factorized(mr)

    def eigen_and_bound(sol):
        lam = (2 * np.pi * sol.frequencies_hz) ** 2
        phi = sol.phi[red.free_dofs]
        phi = phi / np.sqrt(np.einsum("ij,ij->j", phi, mr @ phi))
        r = kr @ phi - (mr @ phi) * lam
        bound = np.sqrt([r[:, j] @ m_solve(r[:, j]) for j in range(lam.size)])
        return lam, bound

    lam_d, b_d = eigen_and_bound(dense)
    lam_s, b_s = eigen_and_bound(sparse)
    assert np.all(np.abs(lam_d - lam_s) <= b_d + b_s + 8 * np.finfo(float).eps * lam_d)
    # the sharper Kato-Temple bound ||r||^2 / gap (same reference) for the modes whose both
    # neighbours were computed
    gap = np.minimum(np.diff(lam_d, prepend=0.0), np.diff(lam_d, append=np.inf))[:-1]
    quad = (b_d[:-1] ** 2 + b_s[:-1] ** 2) / gap
    assert np.all(np.abs(lam_d - lam_s)[:-1] <= quad + 8 * np.finfo(float).eps * lam_d[:-1])
    # ...and the bounds are tight enough to mean something: 1e-4 on lambda (5e-5 on the
    # frequency). Measured on mode 1 (2026-12-17): 8.1e-6 to 1.18e-5, varying from call to
    # call (ARPACK draws a new start vector on every call in a process, and under load MKL's
    # PARDISO runs on fewer threads); the earlier limit of 1e-5 sat inside that spread and
    # failed one run in several on a loaded machine.
    assert np.all(quad / lam_d[:-1] < 1e-4)
