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
def bordered_solve(L, use_u, U1, U2, V1, V2, Z1, Z2, f, e, a, b1, b2, z, wf, has_border,
                   G, reuse):
    """Solve ``[[a, e^T], [f, B]] [y; z] = [b1; b2]`` with ``B = A + U1 V1^T + U2 V2^T``.

    ``L`` is the banded Cholesky factor of ``A``. Without a border only ``B z = b2`` is
    solved. Returns ``y``; ``z`` receives the rest. ``Z1, Z2, wf`` and ``G`` (length 6) keep
    what depends on the matrix alone: with ``reuse`` a further right-hand side costs one
    banded solve (a chord-Newton iteration with a frozen Jacobian).
    """
    if not reuse:
        if has_border:
            band_solve(L, f, wf)
        if use_u:
            band_solve(L, U1, Z1)
            band_solve(L, U2, Z2)
            G[0] = 1.0 + V1 @ Z1
            G[1] = V1 @ Z2
            G[2] = V2 @ Z1
            G[3] = 1.0 + V2 @ Z2
            G[4] = G[0] * G[3] - G[1] * G[2]
            if has_border:
                _woodbury(wf, Z1, Z2, V1, V2, G)
        if has_border:
            G[5] = a - e @ wf
    band_solve(L, b2, z)
    if use_u:
        _woodbury(z, Z1, Z2, V1, V2, G)
    if not has_border:
        return 0.0
    y = (b1 - e @ z) / G[5]
    z -= wf * y
    return y


@jit
def _woodbury(w, Z1, Z2, V1, V2, G):
    # w <- w - Z G^{-1} V^T w   (the Sherman-Morrison-Woodbury correction, rank two)
    r1 = V1 @ w
    r2 = V2 @ w
    s1 = (G[3] * r1 - G[1] * r2) / G[4]
    s2 = (-G[2] * r1 + G[0] * r2) / G[4]
    w -= Z1 * s1 + Z2 * s2
