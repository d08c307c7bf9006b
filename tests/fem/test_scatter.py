"""Scatter of element matrices into a global CSR matrix, against a dense loop."""

import numpy as np
import pytest

from telewing.fem.assembly import scatter


def _dense(n_dofs, edofs, mats):
    out = np.zeros((n_dofs, n_dofs), dtype=np.result_type(*[m.dtype for m in mats]))
    for e, m in zip(edofs, mats, strict=True):
        for dofs, k in zip(e, m, strict=True):
            np.add.at(out, np.ix_(dofs, dofs), k)  # repeated DOFs summed too
    return out


@pytest.mark.parametrize("complex_", [False, True])
def test_scatter_sums_blocks_of_different_sizes(complex_):
    rng = np.random.default_rng(1)
    n_dofs = 30
    edofs = [rng.integers(0, n_dofs, (7, 4)), rng.integers(0, n_dofs, (5, 6))]
    mats = [rng.standard_normal((7, 4, 4)), rng.standard_normal((5, 6, 6))]
    if complex_:
        mats[1] = mats[1] + 1j * rng.standard_normal((5, 6, 6))
    a = scatter(n_dofs, edofs, mats)
    assert a.shape == (n_dofs, n_dofs) and a.has_canonical_format
    assert a.dtype == (np.complex128 if complex_ else np.float64)
    np.testing.assert_allclose(a.toarray(), _dense(n_dofs, edofs, mats), rtol=0, atol=1e-13)


def test_scatter_of_nothing_and_mismatched_lists():
    assert scatter(5, [], []).nnz == 0
    with pytest.raises(ValueError, match="2 DOF arrays for 1 matrix arrays"):
        scatter(5, [np.zeros((1, 2), int)] * 2, [np.zeros((1, 2, 2))])
