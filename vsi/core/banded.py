"""Symmetric banded linear algebra in LAPACK lower-band storage ``band[i - j, j] = A[i, j]``.

Cholesky ``A = L L^T`` costs ``O(n p^2)`` and a solve ``O(n p)`` for half-bandwidth ``p``;
the time step of a guideway of any length therefore costs time linear in its DOF count.
"""

import numpy as np

from ._jit import jit


@jit
def band_matvec(band, x, out):
    """``out = A x`` for symmetric ``A`` in lower-band form, ``band`` shape ``(p + 1, n)``."""
    p1, n = band.shape
    for i in range(n):
        out[i] = band[0, i] * x[i]
    for d in range(1, p1):
        for j in range(n - d):
            a = band[d, j]
            out[j + d] += a * x[j]
            out[j] += a * x[j + d]


@jit
def band_quadratic(band, x):
    """``x^T A x``."""
    p1, n = band.shape
    s = 0.0
    for i in range(n):
        s += band[0, i] * x[i] * x[i]
    for d in range(1, p1):
        for j in range(n - d):
            s += 2.0 * band[d, j] * x[j] * x[j + d]
    return s


@jit
def band_cholesky(band, L):
    """Factor ``A = L L^T`` into ``L`` (same storage); returns False if ``A`` is not SPD."""
    p1, n = band.shape
    p = p1 - 1
    for j in range(n):
        for d in range(p1):
            L[d, j] = band[d, j]
    for j in range(n):
        s = L[0, j]
        for k in range(max(0, j - p), j):
            s -= L[j - k, k] * L[j - k, k]
        if not s > 0.0:
            return False
        dj = np.sqrt(s)
        L[0, j] = dj
        for i in range(j + 1, min(n, j + p1)):
            s = L[i - j, j]
            for k in range(max(0, i - p), j):
                s -= L[i - k, k] * L[j - k, k]
            L[i - j, j] = s / dj
    return True


@jit
def band_solve(L, b, x):
    """Solve ``L L^T x = b`` with the factor of :func:`band_cholesky`; ``x`` may alias ``b``."""
    p1, n = L.shape
    p = p1 - 1
    for i in range(n):
        s = b[i]
        for k in range(max(0, i - p), i):
            s -= L[i - k, k] * x[k]
        x[i] = s / L[0, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, min(n, i + p1)):
            s -= L[k - i, i] * x[k]
        x[i] = s / L[0, i]
