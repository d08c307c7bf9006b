"""Dense SPD algebra (telewing.fem.dense): MKL and scipy paths against numpy."""

import mmap
import sys

import numpy as np
import pytest

import telewing.fem.dense as dense


def _spd(n, seed=0):
    rng = np.random.default_rng(seed)
    b = rng.standard_normal((n, n))
    return b @ b.T + n * np.eye(n)


@pytest.fixture(params=["scipy", "mkl"])
def backend(request, monkeypatch, require_optional):
    if request.param == "mkl":
        # MKL comes with pypardiso (a dependency); without it telewing.fem.dense uses scipy
        # only, so there is no MKL path to test on such a machine (tests/conftest.py).
        require_optional("mkl")
        monkeypatch.setattr(dense, "MKL_FROM", 1)
    else:
        monkeypatch.setattr(dense, "MKL_FROM", 10**9)
    return request.param


def test_factor_solve_inverse_and_product(backend):
    a = _spd(300)
    rng = np.random.default_rng(1)
    b = rng.standard_normal((300, 7))
    fac = dense.spd_factor(a)
    assert fac.backend == backend
    np.testing.assert_allclose(a @ fac.solve(b), b, atol=1e-10)
    np.testing.assert_allclose(a @ fac.solve(b[:, 0]), b[:, 0], atol=1e-10)
    np.testing.assert_allclose(np.log(fac.pivots).sum(), np.linalg.slogdet(a)[1], rtol=1e-12)
    inv, piv = dense.spd_inverse_inplace(a.copy())
    np.testing.assert_allclose(inv, np.linalg.inv(a), atol=1e-14)
    np.testing.assert_array_equal(inv, inv.T)
    np.testing.assert_allclose(piv, fac.pivots, rtol=1e-12)
    # both products obey the forward error bound |fl(AB) - AB| <= gamma_n |A| |B| with
    # gamma_n = n u / (1 - n u) (Higham, Accuracy and Stability of Numerical Algorithms, 2002,
    # eq. 3.13): an entry-wise relative tolerance fails on entries near zero, and by how much
    # depends on the BLAS kernel the CPU selects
    n, u = a.shape[1], np.finfo(float).eps / 2
    bound = 2 * n * u / (1 - n * u) * (np.abs(a) @ np.abs(b))
    assert np.all(np.abs(dense.matmul(a, b) - a @ b) <= bound)


def test_not_positive_definite_is_none(backend):
    a = _spd(50)
    a[10, 10] = -1e6
    assert dense.spd_factor(a) is None
    assert dense.spd_inverse_inplace(a.copy()) is None


def test_overwrite_uses_the_buffer_and_shapes_are_checked(backend):
    a = _spd(40)
    a0 = a.copy()
    fac = dense.spd_factor(a, overwrite=True)
    np.testing.assert_allclose(a0 @ fac.solve(np.ones(40)), np.ones(40), atol=1e-10)
    with pytest.raises(ValueError, match="square"):
        dense.spd_factor(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="C-contiguous"):
        dense.spd_factor(np.asfortranarray(_spd(5))[:, :5].T[::1, :][:, ::-1])


def test_factor_of_a_square_block_of_a_larger_matrix(backend):
    big = _spd(60)
    block = big[:45, :45]
    want = np.linalg.solve(big[:45, :45], np.arange(45.0))
    fac = dense.spd_factor(block, overwrite=True)
    np.testing.assert_allclose(fac.solve(np.arange(45.0)), want, rtol=1e-10)
    with pytest.raises(ValueError, match="C-contiguous"):
        dense.spd_inverse_inplace(_spd(60)[:45, :45])


@pytest.mark.parametrize("q", [1, dense.TRANSPOSED_FROM - 1, dense.TRANSPOSED_FROM, 40])
def test_symmetric_product_and_the_single_precision_copy(backend, q):
    a = _spd(300, seed=2)
    rng = np.random.default_rng(3)
    b = rng.standard_normal((300, q))
    n, u = a.shape[1], np.finfo(float).eps / 2
    exact = np.abs(a) @ np.abs(b)
    # the forward error bound of the float64 product (see above), whichever way it is formed
    assert np.all(np.abs(dense.symmetric_matmul(a, b) - a @ b) <= 2 * n * u / (1 - n * u) * exact)
    a32 = dense.single_copy(a, block=64)
    assert a32.dtype == np.float32
    np.testing.assert_array_equal(a32, a.astype(np.float32))
    # float32 storage and products: the same bound with the unit roundoff of float32, plus
    # the rounding of b to float32 (one more u32 |A| |B|)
    u32 = np.finfo(np.float32).eps / 2
    y = dense.matmul(a32, b)
    assert y.dtype == np.float64
    assert np.all(np.abs(y - a @ b) <= (2 * (n + 2) * u32 / (1 - (n + 2) * u32)) * exact)


def test_single_precision_in_place_keeps_the_values_and_releases_half_the_buffer():
    rng = np.random.default_rng(4)
    for n, k in [(1, 3), (5, 7), (700, 300), (1000, 1000)]:
        a = rng.standard_normal((n, k))
        expected = a.astype(np.float32)
        out = dense.to_single_inplace(a, block=64)
        assert out.dtype == np.float32 and out.shape == (n, k)
        np.testing.assert_array_equal(out, expected)
    # a view (not owning its buffer) is copied instead; the original is left alone
    base = rng.standard_normal((40, 40))
    view = base[:20]
    out = dense.to_single_inplace(view)
    np.testing.assert_array_equal(out, view.astype(np.float32))
    assert out.base is None or out.base is not base


# Linux only: the resident size is read from /proc/self/statm, and to_single_inplace returns
# the pages with madvise only on Linux (elsewhere the second half stays allocated, by design);
# the values themselves are checked on every platform by the test above.
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc/self/statm is Linux's")
def test_single_precision_in_place_returns_the_second_half_to_the_system():
    def resident_bytes():
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * mmap.PAGESIZE

    a = np.ones((4000, 8000))  # 256 MB, every page touched
    before = resident_bytes()
    out = dense.to_single_inplace(a)
    released = before - resident_bytes()
    # half of the buffer (128 MB) is released, up to the pages at its ends and noise
    assert released >= 0.9 * a.nbytes / 2
    assert out[-1, -1] == 1.0 and out.dtype == np.float32


def test_single_inverse_beside_the_matrix_leaves_it_unchanged(monkeypatch, require_optional):
    """The float32 inverse of S + B formed in S's own upper triangle (the paper set-up's
    memory): the same float32 values as the float64 inverse of a copy, rounded; S unchanged bit
    for bit, also when S + B is not positive definite."""
    require_optional("mkl")
    monkeypatch.setattr(dense, "MKL_FROM", 1)
    n = 300
    rng = np.random.default_rng(3)
    q = np.linalg.qr(rng.standard_normal((n, 3)))[0]
    s = _spd(n, seed=4)
    proj = np.eye(n) - q @ q.T
    s = proj @ s @ proj                         # singular on span(q) ...
    s = 0.5 * (s + s.T)
    idx = np.array([3, 50, 299])                # ... fixed by B on three DOFs
    b = np.zeros((n, n))
    b[np.ix_(idx, idx)] = 1e3 + np.eye(3) * 2e3
    r, c = np.nonzero(b)
    before = s.copy()
    inv32, rows, piv = dense.spd_inverse_single(s, r, c, b[r, c], np.array([50, 7]), block=64)
    np.testing.assert_array_equal(s, before)
    ref, ref_piv = dense.spd_inverse_inplace(s + b)
    assert inv32.dtype == np.float32
    np.testing.assert_array_equal(inv32, ref.astype(np.float32))
    np.testing.assert_array_equal(rows, ref[[50, 7]])
    np.testing.assert_array_equal(piv, ref_piv)
    np.testing.assert_allclose(inv32 @ (s + b), np.eye(n), atol=1e-3)
    # without B, S is singular: None, and S is still unchanged
    assert dense.spd_inverse_single(s, r[:0], c[:0], b[r, c][:0], idx, block=64) is None
    np.testing.assert_array_equal(s, before)
