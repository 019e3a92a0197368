"""The banded linear algebra of the time loop against dense NumPy on the same matrices.

The routines of :mod:`vsi.core.banded` work on a diagonal block ``[lo, hi)`` of a matrix in
lower-band storage and have fast paths (unsigned indices, and a register-window solve at
half-bandwidth 5), so each is checked on random symmetric positive definite band matrices of
several half-bandwidths, on blocks that start at 0 and inside the array, down to blocks
smaller than the band, and the entries outside the block must be left untouched.
"""

import numpy as np
import pytest

from vsi.core.banded import (band_cholesky, band_matvec, band_pair_matvec, band_quadratic,
                             band_solve, band_solve_split, bordered_solve, tail_bandwidth)

# (half-bandwidth p, number of columns n, block lo, block hi)
CASES = [(5, 82, 0, 82), (5, 120, 37, 119), (5, 40, 3, 9), (5, 40, 10, 15), (5, 12, 0, 1),
         (3, 30, 0, 30), (2, 25, 4, 21), (1, 10, 0, 10), (7, 50, 5, 50), (0, 8, 2, 6)]


def random_band(rng, p, n):
    """A symmetric positive definite matrix: lower-band array ``(p + 1, n)`` and dense."""
    band = rng.uniform(-1.0, 1.0, (p + 1, n))
    band[0] = 2.0 * (p + 1) + rng.uniform(0.0, 1.0, n)  # diagonally dominant
    for d in range(1, p + 1):
        band[d, n - d:] = 0.0  # entries past the matrix's last row
    return band, dense_of(band)


def dense_of(band):
    """The symmetric dense matrix of a lower-band array ``(p + 1, n)``."""
    p1, n = band.shape
    dense = np.zeros((n, n))
    for d in range(p1):
        idx = np.arange(n - d)
        dense[idx + d, idx] = band[d, :n - d]
        dense[idx, idx + d] = band[d, :n - d]
    return dense


def block_dense(dense, lo, hi):
    return dense[lo:hi, lo:hi]


@pytest.mark.parametrize("p, n, lo, hi", CASES)
def test_solve_matches_dense(p, n, lo, hi):
    rng = np.random.default_rng(100 * p + n + lo)
    band, dense = random_band(rng, p, n)
    L = np.empty_like(band)
    assert band_cholesky(band, L, lo, hi)
    b = rng.normal(size=n)
    x = np.full(n, 7.0)
    band_solve(L, b, x, lo, hi)
    expected = np.linalg.solve(block_dense(dense, lo, hi), b[lo:hi])
    np.testing.assert_allclose(x[lo:hi], expected, rtol=1e-12, atol=1e-14)
    assert np.all(x[:lo] == 7.0) and np.all(x[hi:] == 7.0)
    # in place (x aliasing b)
    y = b.copy()
    band_solve(L, y, y, lo, hi)
    np.testing.assert_array_equal(y[lo:hi], x[lo:hi])
    np.testing.assert_array_equal(y[:lo], b[:lo])


@pytest.mark.parametrize("p, n, lo, hi", CASES)
def test_products_match_dense(p, n, lo, hi):
    rng = np.random.default_rng(7 * p + n + hi)
    A, Ad = random_band(rng, p, n)
    B, Bd = random_band(rng, p, n)
    x, y = rng.normal(size=n), rng.normal(size=n)
    Ax, By = np.full(n, 3.0), np.full(n, 3.0)
    ex, ey = band_pair_matvec(A, B, x, y, Ax, By, lo, hi)
    Ab, Bb = block_dense(Ad, lo, hi), block_dense(Bd, lo, hi)
    np.testing.assert_allclose(Ax[lo:hi], Ab @ x[lo:hi], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(By[lo:hi], Bb @ y[lo:hi], rtol=1e-13, atol=1e-13)
    assert np.all(Ax[:lo] == 3.0) and np.all(Ax[hi:] == 3.0)
    assert ex == pytest.approx(x[lo:hi] @ Ab @ x[lo:hi], rel=1e-12)
    assert ey == pytest.approx(y[lo:hi] @ Bb @ y[lo:hi], rel=1e-12)
    out = np.zeros(n)
    band_matvec(A, x, out, lo, hi)
    np.testing.assert_allclose(out[lo:hi], Ab @ x[lo:hi], rtol=1e-13, atol=1e-13)
    assert band_quadratic(A, x, lo, hi) == pytest.approx(x[lo:hi] @ Ab @ x[lo:hi], rel=1e-12)


@pytest.mark.parametrize("p, n, lo, hi", [c for c in CASES if c[3] - c[2] >= 3])
def test_bordered_solve_matches_dense(p, n, lo, hi):
    """``[[a, e^T], [f, A + U1 V1^T + U2 V2^T]] [y; z] = [b1; b2]``, assembled densely."""
    rng = np.random.default_rng(p + 3 * n)
    A, Ad = random_band(rng, p, n)
    L = np.empty_like(A)
    assert band_cholesky(A, L, lo, hi)
    m = hi - lo
    vecs = [np.zeros(n) for _ in range(6)]
    for v in vecs:
        v[lo:hi] = 0.3 * rng.normal(size=m)
    U1, U2, V1, V2, f, e = vecs
    a, b1 = 5.0, rng.normal()
    b2 = np.zeros(n)
    b2[lo:hi] = rng.normal(size=m)
    z, wf, Z1, Z2 = (np.zeros(n) for _ in range(4))
    y = bordered_solve(L, lo, hi, True, U1.copy(), U2.copy(), V1, V2, Z1, Z2, f.copy(), e,
                       a, b1, b2.copy(), z, wf, True)
    sl = slice(lo, hi)
    B = block_dense(Ad, lo, hi) + np.outer(U1[sl], V1[sl]) + np.outer(U2[sl], V2[sl])
    full = np.block([[np.array([[a]]), e[sl][None, :]], [f[sl][:, None], B]])
    sol = np.linalg.solve(full, np.concatenate(([b1], b2[sl])))
    assert y == pytest.approx(sol[0], rel=1e-10, abs=1e-12)
    np.testing.assert_allclose(z[sl], sol[1:], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("p, n, lo, mid, hi", [
    (5, 82, 0, 49, 82), (5, 82, 0, 33, 82), (5, 120, 10, 60, 110), (5, 30, 0, 12, 18),
    (5, 30, 2, 6, 20), (5, 30, 2, 16, 21), (3, 40, 0, 20, 40)])
def test_split_solve_is_the_solve_of_two_uncoupled_blocks(p, n, lo, mid, hi):
    """Two blocks with no entries between them: the side-by-side sweeps give the same bits
    as one sweep over both (and hence the dense solution), fallbacks included."""
    rng = np.random.default_rng(n + mid)
    band, _ = random_band(rng, p, n)
    for d in range(1, p + 1):
        for j in range(max(0, mid - d), mid):
            band[d, j] = 0.0  # no coupling across mid
    L = np.empty_like(band)
    assert band_cholesky(band, L, lo, hi)
    b = rng.normal(size=n)
    x1, x2 = np.full(n, 5.0), np.full(n, 5.0)
    band_solve(L, b, x1, lo, hi)
    band_solve_split(L, b, x2, lo, mid, hi)
    np.testing.assert_array_equal(x2, x1)
    A = block_dense(dense_of(band), lo, hi)  # of the band as edited
    np.testing.assert_allclose(x2[lo:hi], np.linalg.solve(A, b[lo:hi]), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("lo, mid, hi", [(0, 49, 82), (10, 40, 70), (0, 78, 82)])
def test_pair_product_skips_the_empty_diagonals_of_the_second_block(lo, mid, hi):
    """A band whose second block (from ``mid``) has half-bandwidth 3 and no entries to the
    first: the product restricted to the first block's diagonals beyond 3 is the dense one,
    the same bits as the full sweep, and tail_bandwidth finds the 3."""
    rng = np.random.default_rng(mid)
    n, p = 90, 5
    bands, denses = [], []
    for _ in range(2):
        band, _ = random_band(rng, p, n)
        for d in range(1, p + 1):
            for j in range(n - d):
                if (j < mid <= j + d) or (j >= mid and d > 3):
                    band[d, j] = 0.0
        bands.append(band)
        denses.append(block_dense(dense_of(band), lo, hi))  # of the band as edited
    A, B = bands
    assert tail_bandwidth(A, B, mid, hi) == 3
    x, y = rng.normal(size=n), rng.normal(size=n)
    Ax1, By1, Ax2, By2 = (np.zeros(n) for _ in range(4))
    e1 = band_pair_matvec(A, B, x, y, Ax1, By1, lo, hi)
    e2 = band_pair_matvec(A, B, x, y, Ax2, By2, lo, hi, mid, 3)
    np.testing.assert_allclose(Ax2[lo:hi], denses[0] @ x[lo:hi], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(By2[lo:hi], denses[1] @ y[lo:hi], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(Ax2[lo:hi], Ax1[lo:hi])
    np.testing.assert_array_equal(By2[lo:hi], By1[lo:hi])
    assert e2 == e1
