"""Symmetric banded linear algebra in LAPACK lower-band storage ``band[i - j, j] = A[i, j]``.

Cholesky ``A = L L^T`` costs ``O(n p^2)`` and a solve ``O(n p)`` for half-bandwidth ``p``;
the vehicle adds a rank-two update (Sherman-Morrison-Woodbury) and a border for ``Y``
(Schur complement), so a time step of a guideway of any length costs time linear in its
DOF count.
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


@jit
def bordered_solve(L, use_u, U1, U2, V1, V2, Z1, Z2, f, e, a, b1, b2, z, wf, has_border):
    """Solve ``[[a, e^T], [f, B]] [y; z] = [b1; b2]`` with ``B = A + U1 V1^T + U2 V2^T``.

    ``L`` is the banded Cholesky factor of ``A``. Without a border only ``B z = b2`` is
    solved. Returns ``y``; ``z`` receives the rest. ``Z1, Z2, wf``: work vectors.
    """
    band_solve(L, b2, z)
    if has_border:
        band_solve(L, f, wf)
    if use_u:
        band_solve(L, U1, Z1)
        band_solve(L, U2, Z2)
        g11 = 1.0 + V1 @ Z1
        g12 = V1 @ Z2
        g21 = V2 @ Z1
        g22 = 1.0 + V2 @ Z2
        det = g11 * g22 - g12 * g21
        _woodbury(z, Z1, Z2, V1, V2, g11, g12, g21, g22, det)
        if has_border:
            _woodbury(wf, Z1, Z2, V1, V2, g11, g12, g21, g22, det)
    if not has_border:
        return 0.0
    y = (b1 - e @ z) / (a - e @ wf)
    z -= wf * y
    return y


@jit
def _woodbury(w, Z1, Z2, V1, V2, g11, g12, g21, g22, det):
    # w <- w - Z G^{-1} V^T w   (the Sherman-Morrison-Woodbury correction, rank two)
    r1 = V1 @ w
    r2 = V2 @ w
    s1 = (g22 * r1 - g12 * r2) / det
    s2 = (-g21 * r1 + g11 * r2) / det
    w -= Z1 * s1 + Z2 * s2
