import os

import numpy as np
import pytest
import scipy.sparse as sp

from telewing.fem.linsolve import available_backends, factorize


def _laplacian(n: int, shift: float) -> sp.csr_matrix:
    main = np.full(n, 2.0 + shift)
    return sp.diags([main, -np.ones(n - 1), -np.ones(n - 1)], [0, -1, 1], format="csr")


@pytest.mark.parametrize("backend", available_backends())
def test_spd_solve_matches_dense(backend):
    a = _laplacian(200, 0.1)
    rng = np.random.default_rng(0)
    b = rng.standard_normal((200, 3))
    fac = factorize(a, positive_definite=True, backend=backend)
    x = fac.solve(b)
    assert fac.backend == backend
    np.testing.assert_allclose(a @ x, b, rtol=0, atol=1e-10)
    np.testing.assert_allclose(fac.solve(b[:, 0]), x[:, 0], rtol=1e-12, atol=1e-12)
    fac.close()


@pytest.mark.parametrize("backend", [b for b in available_backends() if b != "cholmod"])
def test_indefinite_solve(backend):
    a = _laplacian(100, -1.0)  # eigenvalues 1 - 2cos(k pi/101): both signs
    b = np.arange(100.0)
    x = factorize(a, positive_definite=False, backend=backend).solve(b)
    np.testing.assert_allclose(a @ x, b, atol=1e-8)


def test_unknown_backend_is_a_clear_error():
    with pytest.raises(ValueError, match="solver backend must be one of"):
        factorize(_laplacian(5, 1.0), backend="mumps")


@pytest.mark.parametrize("backend", available_backends())
def test_solve_after_close_is_a_clear_error(backend):
    fac = factorize(_laplacian(50, 0.1), positive_definite=True, backend=backend)
    fac.close()
    fac.close()  # closing twice is harmless
    with pytest.raises(RuntimeError, match="closed"):
        fac.solve(np.ones(50))


def _resident_bytes() -> int:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


# PARDISO is the backend whose memory lives outside Python (scipy and CHOLMOD free theirs with
# the object), and the resident size is read from Linux's /proc: elsewhere there is nothing to
# measure.
@pytest.mark.skipif("pardiso" not in available_backends() or not os.path.exists("/proc/self/statm"),
                    reason="needs PARDISO and Linux /proc")
def test_pardiso_close_returns_the_memory():
    """Closing releases all of PARDISO's memory for the matrix (phase -1): 20 factorizations
    of a 43,200-DOF matrix, each closed, grow the process by less than 50 MB. With phase 0 (L
    and U only) the same 20 cycles grew it by 275 MB (measured; docs/fem.md "Solvers")."""
    n = 120
    lap = sp.diags([np.full(n, 2.0), -np.ones(n - 1), -np.ones(n - 1)], [0, -1, 1])
    a = sp.kron(sp.kron(sp.eye(n), lap) + sp.kron(lap, sp.eye(n)), sp.eye(3))
    a = (a + 0.1 * sp.eye(a.shape[0])).tocsr()
    b = np.ones(a.shape[0])

    def cycle():
        fac = factorize(a, positive_definite=True, backend="pardiso")
        fac.solve(b)
        fac.close()

    for _ in range(2):  # the allocators' pools
        cycle()
    before = _resident_bytes()
    for _ in range(20):
        cycle()
    assert _resident_bytes() - before < 50e6
