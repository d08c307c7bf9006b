"""The Woodbury capacitance against its dense definition, in row blocks and threads."""

import numpy as np
import pytest
import scipy.sparse as sp

from telewing.equivalence import woodbury as wb


def _case(n, n_r, cols_of, rng):
    g = rng.standard_normal((n, n))
    a = g @ g.T + n * np.eye(n)  # stands for S_JJ + k0 U_p^T U_p (SPD)
    u_p = sp.csr_matrix((np.ones(3), (np.arange(3), cols_of(3))), shape=(3, n))
    inv = wb.RegularisedInverse(np.linalg.inv(a), u_p, k0=2.0)
    u_r = sp.csr_matrix((rng.standard_normal(4 * n_r), cols_of(4 * n_r),
                         np.arange(0, 4 * n_r + 1, 4)), shape=(n_r, n))
    u_r.sum_duplicates()
    return inv, u_r, rng.uniform(1.0, 5.0, n_r)


@pytest.mark.parametrize("touched", ["few", "most"])  # copy of A^-1 on the touched DOFs, or not
@pytest.mark.parametrize("blocks", [False, True])
def test_capacitance_solves_the_dense_capacitance(monkeypatch, touched, blocks):
    rng = np.random.default_rng(3)
    n, n_r = 80, 50
    span = n // 4 if touched == "few" else n
    inv, u_r, k = _case(n, n_r, lambda m: rng.integers(0, span, m), rng)
    if blocks:  # 3 rows per block, products split over threads
        monkeypatch.setattr(wb, "ROW_BLOCK_BYTES", 3 * 8 * n)
        monkeypatch.setattr(wb, "THREADED_FROM", 1)
    cap = wb.capacitance(inv, u_r, k)
    u = sp.vstack([u_r, inv.u_p]).toarray()
    dense = u @ inv.ainv @ u.T + np.diag(np.concatenate([1.0 / k, np.full(3, -1.0 / inv.k0)]))
    v = rng.standard_normal((n_r + 3, 2))
    np.testing.assert_allclose(cap.solve(v), np.linalg.solve(dense, v), rtol=1e-10, atol=1e-12)
