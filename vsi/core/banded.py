"""Symmetric banded linear algebra in LAPACK lower-band storage ``band[i - j, j] = A[i, j]``.

Every routine works on the diagonal block ``[lo, hi)`` of the matrix: on a chain of simply
supported spans each span is one such block (there are no entries between blocks), so the
time loop steps the span under the vehicle alone; on a continuous guideway the block is the
whole matrix. Cholesky ``A = L L^T`` costs ``O(n p^2)`` and a solve ``O(n p)`` for
half-bandwidth ``p``. The factor keeps the *reciprocal* of its diagonal in row 0, so that a
solve has no divisions.

The loops of the routines called at every step run over unsigned indices (``U``): numba
guards every signed index against negative wrap-around, and that test in the loop body keeps
LLVM from vectorising it (the paired product of an 82-unknown span, half-bandwidth 5, took
1.8 us with signed and 0.44 us with unsigned indices). All index arithmetic there stays
unsigned: numba promotes a mix of ``uint64`` and ``int64`` to ``float64``.
"""

import numpy as np

from ._jit import hold, jit, jit_inline

U = np.uint64


@jit
def band_matvec(band, x, out, lo, hi):
    """``out = A x`` on the block ``[lo, hi)`` (``band`` shape ``(p + 1, n)``)."""
    p1 = band.shape[0]
    for i in range(lo, hi):
        out[i] = band[0, i] * x[i]
    for d in range(1, p1):
        for j in range(lo, hi - d):
            a = band[d, j]
            out[j + d] += a * x[j]
            out[j] += a * x[j + d]


@jit
def band_pair_matvec(A, B, x, y, Ax, By, lo, hi, mid=-1, p_tail=-1):
    """``Ax = A x`` and ``By = B y`` in one sweep over two bands of the same shape; returns
    ``(x . Ax, y . By)`` (twice the kinetic and strain energy when ``A, B = M, K``).

    With ``mid`` (``lo < mid < hi``) and ``p_tail``, the diagonals beyond ``p_tail`` have no
    entries in columns ``mid..hi-1`` (a span's axial DOFs, half-bandwidth 3, after its
    bending DOFs, half-bandwidth 5) and are swept over the first part only. The lower and
    upper triangles go in separate loops, each free of loop-carried dependencies, so that
    they vectorise."""
    p1 = A.shape[0]
    ulo, uhi = U(lo), U(hi)
    for i in range(ulo, uhi):
        Ax[i] = A[0, i] * x[i]
        By[i] = B[0, i] * y[i]
    for d in range(1, min(p1, hi - lo)):
        ud = U(d)
        end = hi
        if lo < mid < hi and 0 <= p_tail < d:
            end = mid
            if end - lo <= d:
                continue
        uend = U(end)
        for j in range(ulo, uend - ud):
            Ax[j] += A[ud, j] * x[j + ud]
            By[j] += B[ud, j] * y[j + ud]
        for j in range(ulo, uend - ud):
            Ax[j + ud] += A[ud, j] * x[j]
            By[j + ud] += B[ud, j] * y[j]
    ex = ey = 0.0
    for i in range(ulo, uhi):
        ex += x[i] * Ax[i]
        ey += y[i] * By[i]
    return ex, ey


@jit
def tail_bandwidth(A, B, mid, hi):
    """Largest ``d`` with an entry ``A[j + d, j]`` or ``B[j + d, j]`` in columns
    ``mid <= j < hi`` (``-1`` where ``mid`` is not inside the block)."""
    if not 0 <= mid < hi:
        return -1
    p = 0
    for d in range(1, A.shape[0]):
        for j in range(mid, hi - d):
            if A[d, j] != 0.0 or B[d, j] != 0.0:
                p = d
    return p


@jit
def band_quadratic(band, x, lo, hi):
    """``x^T A x`` on the block ``[lo, hi)``."""
    p1 = band.shape[0]
    s = 0.0
    for i in range(lo, hi):
        s += band[0, i] * x[i] * x[i]
    for d in range(1, p1):
        for j in range(lo, hi - d):
            s += 2.0 * band[d, j] * x[j] * x[j + d]
    return s


@jit
def band_cholesky(band, L, lo, hi):
    """Factor the block ``[lo, hi)`` of ``A`` into ``L`` (same storage, row 0 holding
    ``1 / L_jj``); returns False if the block is not positive definite."""
    p1 = band.shape[0]
    p = p1 - 1
    for j in range(lo, hi):
        for d in range(p1):
            L[d, j] = band[d, j]
    for j in range(lo, hi):
        s = L[0, j]
        for k in range(max(lo, j - p), j):
            s -= L[j - k, k] * L[j - k, k]
        if not s > 0.0:
            return False
        rdj = 1.0 / np.sqrt(s)
        L[0, j] = rdj
        for i in range(j + 1, min(hi, j + p1)):
            s = L[i - j, j]
            for k in range(max(lo, i - p), j):
                s -= L[i - k, k] * L[j - k, k]
            L[i - j, j] = s * rdj
    return True


@jit_inline
def band_solve(L, b, x, lo, hi):
    """Solve ``L L^T x = b`` on the block with the factor of :func:`band_cholesky`; ``x``
    may alias ``b``.

    Both sweeps are chains of dependent operations, one row after the other, so their
    latency sets the cost. At half-bandwidth 5 (the guideway's, :mod:`vsi.fem.assembly`)
    the last five solved entries are kept in registers and the newest is subtracted last,
    which leaves one multiply-add and one multiply on the chain per row (2.5 times faster
    than the general loop below). Inlined (``jit_inline``) and held to one exit, so that a
    caller stays free of calls and reference counts (:mod:`vsi.core._jit`).
    """
    if L.shape[0] == 6 and hi - lo > 5:
        _solve_p5(L, b, x, U(lo), U(hi))
    else:
        p = U(L.shape[0] - 1)
        ulo, uhi = U(lo), U(hi)
        for i in range(ulo, uhi):
            x[i] = b[i]
        for j in range(ulo, uhi):
            xj = x[j] * L[0, j]
            x[j] = xj
            for d in range(U(1), min(p, uhi - U(1) - j) + U(1)):
                x[j + d] -= L[d, j] * xj
        for k in range(uhi - ulo):
            i = uhi - U(1) - U(k)
            s = x[i]
            for d in range(U(1), min(p, uhi - U(1) - i) + U(1)):
                s -= L[d, i] * x[i + d]
            x[i] = s * L[0, i]
    hold(L, b, x)


@jit_inline
def _solve_p5(L, b, x, lo, hi):
    # band_solve at half-bandwidth 5, hi - lo > 5 (unsigned lo, hi)
    five = U(5)
    _first_rows(L, b, x, lo)
    _forward_p5(L, b, x, lo + five, hi)
    _last_rows(L, x, hi)
    _backward_p5(L, x, lo, hi - five)


# The pieces of the sweeps at half-bandwidth 5 (unsigned indices). Every row subtracts its
# terms in one order, the farthest first, so that a block solved alone and as part of a
# larger matrix with no entries between them give the same bits (free_spans="modal" vs
# "integrated"). Inside a block the last five solved entries are held in registers
# (x1 .. x5: one to five rows away) and the newest is subtracted last.

@jit_inline
def _first_rows(L, b, x, start):
    # the forward sweep's first five rows of a block starting at `start`
    for k in range(U(5)):
        i = start + k
        s = b[i]
        for m in range(k):
            d = k - m
            s -= L[d, i - d] * x[i - d]
        x[i] = s * L[0, i]


@jit_inline
def _forward_p5(L, b, x, i0, i1):
    # forward sweep over rows i0 .. i1 - 1, at least five rows into their block
    one, two, three, four, five = U(1), U(2), U(3), U(4), U(5)
    x1, x2, x3, x4, x5 = x[i0 - one], x[i0 - two], x[i0 - three], x[i0 - four], x[i0 - five]
    for i in range(i0, i1):
        s = (b[i] - L[5, i - five] * x5 - L[4, i - four] * x4 - L[3, i - three] * x3
             - L[2, i - two] * x2)
        xi = (s - L[1, i - one] * x1) * L[0, i]
        x[i] = xi
        x5, x4, x3, x2, x1 = x4, x3, x2, x1, xi


@jit_inline
def _last_rows(L, x, end):
    # the backward sweep's first five rows of a block ending before `end`
    for k in range(U(5)):
        i = end - U(1) - k
        s = x[i]
        for m in range(k):
            d = k - m
            s -= L[d, i] * x[i + d]
        x[i] = s * L[0, i]


@jit_inline
def _backward_p5(L, x, i0, i1):
    # backward sweep over rows i1 - 1 down to i0, at least five rows before their block's end
    one, two, three, four = U(1), U(2), U(3), U(4)
    x1, x2, x3, x4, x5 = x[i1], x[i1 + one], x[i1 + two], x[i1 + three], x[i1 + four]
    for k in range(i1 - i0):
        i = i1 - one - k
        s = x[i] - L[5, i] * x5 - L[4, i] * x4 - L[3, i] * x3 - L[2, i] * x2
        xi = (s - L[1, i] * x1) * L[0, i]
        x[i] = xi
        x5, x4, x3, x2, x1 = x4, x3, x2, x1, xi


@jit
def band_solve_split(L, b, x, lo, mid, hi):
    """:func:`band_solve` on a block ``[lo, hi)`` made of two blocks ``[lo, mid)`` and
    ``[mid, hi)`` with no entries between them (the bending and the axial DOFs of a span,
    :mod:`vsi.fem.assembly`), as the same bits.

    The two sweeps of each are chains of dependent rows; run side by side in one loop they
    overlap (0.44 -> 0.30 us on the paper's span). Falls back to :func:`band_solve` on the
    whole block when either part is five rows or fewer or the half-bandwidth is not 5.
    """
    if L.shape[0] != 6 or mid - lo <= 5 or hi - mid <= 5:
        band_solve(L, b, x, lo, hi)
    else:
        one, two, three, four, five = U(1), U(2), U(3), U(4), U(5)
        ulo, umid, uhi = U(lo), U(mid), U(hi)
        na, nc = umid - ulo, uhi - umid
        n_both, n_long = min(na, nc), max(na, nc)
        _first_rows(L, b, x, ulo)
        _first_rows(L, b, x, umid)
        a1, a2, a3, a4, a5 = x[ulo + four], x[ulo + three], x[ulo + two], x[ulo + one], x[ulo]
        c1, c2, c3, c4, c5 = (x[umid + four], x[umid + three], x[umid + two], x[umid + one],
                              x[umid])
        for k in range(five, n_both):  # _forward_p5 on both parts at once
            i = ulo + k
            j = umid + k
            sa = (b[i] - L[5, i - five] * a5 - L[4, i - four] * a4 - L[3, i - three] * a3
                  - L[2, i - two] * a2)
            sc = (b[j] - L[5, j - five] * c5 - L[4, j - four] * c4 - L[3, j - three] * c3
                  - L[2, j - two] * c2)
            xa = (sa - L[1, i - one] * a1) * L[0, i]
            xc = (sc - L[1, j - one] * c1) * L[0, j]
            x[i] = xa
            x[j] = xc
            a5, a4, a3, a2, a1 = a4, a3, a2, a1, xa
            c5, c4, c3, c2, c1 = c4, c3, c2, c1, xc
        start = ulo if na > nc else umid  # the rest of the longer part
        _forward_p5(L, b, x, start + n_both, start + n_long)
        _last_rows(L, x, umid)
        _last_rows(L, x, uhi)
        a1, a2, a3, a4, a5 = (x[umid - five], x[umid - four], x[umid - three], x[umid - two],
                              x[umid - one])
        c1, c2, c3, c4, c5 = (x[uhi - five], x[uhi - four], x[uhi - three], x[uhi - two],
                              x[uhi - one])
        for k in range(five, n_both):  # _backward_p5 on both parts at once
            i = umid - one - k
            j = uhi - one - k
            sa = x[i] - L[5, i] * a5 - L[4, i] * a4 - L[3, i] * a3 - L[2, i] * a2
            sc = x[j] - L[5, j] * c5 - L[4, j] * c4 - L[3, j] * c3 - L[2, j] * c2
            xa = (sa - L[1, i] * a1) * L[0, i]
            xc = (sc - L[1, j] * c1) * L[0, j]
            x[i] = xa
            x[j] = xc
            a5, a4, a3, a2, a1 = a4, a3, a2, a1, xa
            c5, c4, c3, c2, c1 = c4, c3, c2, c1, xc
        end = umid if na > nc else uhi
        _backward_p5(L, x, end - n_long, end - n_both)
    hold(L, b, x)


@jit
def bordered_solve(L, lo, hi, use_u, U1, U2, V1, V2, Z1, Z2, f, e, a, b1, b2, z, wf,
                   has_border):
    """Solve ``[[a, e^T], [f, B]] [y; z] = [b1; b2]`` with ``B = A + U1 V1^T + U2 V2^T`` on
    the block ``[lo, hi)``.

    ``L`` is the banded Cholesky factor of ``A``: a rank-two update (Sherman-Morrison-Woodbury)
    and a border (Schur complement) cost three more banded solves. Without a border only
    ``B z = b2`` is solved. Returns ``y``; ``z`` receives the rest.
    """
    G = np.zeros(6)
    if has_border:
        band_solve(L, f, wf, lo, hi)
    if use_u:
        band_solve(L, U1, Z1, lo, hi)
        band_solve(L, U2, Z2, lo, hi)
        G[0] = 1.0 + _dot(V1, Z1, lo, hi)
        G[1] = _dot(V1, Z2, lo, hi)
        G[2] = _dot(V2, Z1, lo, hi)
        G[3] = 1.0 + _dot(V2, Z2, lo, hi)
        G[4] = G[0] * G[3] - G[1] * G[2]
        if has_border:
            _woodbury(wf, Z1, Z2, V1, V2, G, lo, hi)
    band_solve(L, b2, z, lo, hi)
    if use_u:
        _woodbury(z, Z1, Z2, V1, V2, G, lo, hi)
    if not has_border:
        return 0.0
    y = (b1 - _dot(e, z, lo, hi)) / (a - _dot(e, wf, lo, hi))
    for i in range(lo, hi):
        z[i] -= wf[i] * y
    return y


@jit
def _dot(x, y, lo, hi):
    s = 0.0
    for i in range(lo, hi):
        s += x[i] * y[i]
    return s


@jit
def _woodbury(w, Z1, Z2, V1, V2, G, lo, hi):
    # w <- w - Z G^{-1} V^T w   (the Sherman-Morrison-Woodbury correction, rank two)
    r1 = _dot(V1, w, lo, hi)
    r2 = _dot(V2, w, lo, hi)
    s1 = (G[3] * r1 - G[1] * r2) / G[4]
    s2 = (-G[2] * r1 + G[0] * r2) / G[4]
    for i in range(lo, hi):
        w[i] -= Z1[i] * s1 + Z2[i] * s2
