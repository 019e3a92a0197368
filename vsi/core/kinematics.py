"""Contact kinematics: the map ``x = (Y, q) -> y = (Y + g1, Rbar + g2)`` of each vehicle model.

Fields at the contact point (index): 0 ``u1``, 1 ``u1_S``, 2 ``u1_SS``, 3 ``u2``, 4 ``u2_S``,
5 ``u2_SS``. Each is a row vector ``a_f(Y)`` of one element's shape functions, so that
``f = a_f(Y) . q``. The contact functions are

    g1 = alpha u1 + beta u2_S + so Rbar u1_S u2_S,    g2 = u2 - so Rbar u2_S^2 / 2

with ``alpha = 0`` for ``magnet_c`` (else 1), ``beta = -Rbar`` and ``so = 1`` for the
second-order option (formulation note, Sec. 1). Besides the exact Jacobian, this module builds
a *discrete derivative* ``G`` between two states with ``G (x1 - x0) = phi(x1) - phi(x0)``
exactly (a secant in ``Y``, midpoint averages in ``q``, the product rule
``d(AB) = A_bar dB + B_bar dA``), which makes the time integrator conserve energy exactly.

Layout, chosen for the time step's inner loop (few arrays; on reference counts see
:mod:`vsi.core._jit`): the shape function values of the two ends of a step live in one
array ``V[iv, f, k]`` (``iv`` 0: start, 1: end; local DOF ``k``: six quintic, then four
cubic), field values in rows of ``Fs[j, f]``, and vectors in rows of 2-D arrays. The
Jacobian and the discrete derivative are returned as scalar coefficients of the field rows,
``J1q = sum_f cJ1[f] a_f``, which :func:`combine` turns into vectors.
"""

import numpy as np

from ._jit import hold, jit, jit_inline


@jit
def locate(Y, s, span_start, h, n_el, n_spans):
    """Element index and local coordinate ``xi`` of ``Y`` on span ``s`` (``-1`` off the spans).

    Points slightly outside the span are extrapolated on its first or last element, which
    is what a Newton iterate needs before a change of span is located exactly.
    """
    e, xi = -1, 0.0
    if 0 <= s < n_spans:
        j = int(np.floor((Y - span_start[s]) / h[s]))
        j = min(max(j, 0), n_el - 1)
        e, xi = s * n_el + j, (Y - span_start[s]) / h[s] - j
    hold(span_start, h)
    return e, xi


@jit_inline
def point_basis(Y, s, span_start, h, n_el, n_spans, table, V, iv, axial=True, curvature=True):
    """Fill ``V[iv, f, k]`` with field ``f`` of local DOF ``k`` at ``Y``.

    ``table``: the per-span coefficients of :func:`vsi.fem.shape.contact_table`. Only the
    blocks a field can have (axial fields on the cubic DOFs 6..9, bending fields on the
    quintic DOFs 0..5) are written; the others must be zero in ``V`` from the start.
    Without ``axial`` (a contact that does not read ``u1``) the axial fields are not
    written either, and without ``curvature`` (one that reads ``u2_SS`` only times a zero
    ``beta``) the curvature ``u2_SS`` (``f = 5``) is not. Returns the element index (``-1``:
    off the guideway, all zero).
    """
    e, xi = locate(Y, s, span_start, h, n_el, n_spans)
    if e < 0:
        for f in range(6):
            for k in range(10):
                V[iv, f, k] = 0.0
    else:
        x2 = xi * xi
        x3 = x2 * xi
        x4 = x3 * xi
        x5 = x4 * xi
        for f in range(3 if axial else 0):
            for k in range(6, 10):
                V[iv, f, k] = (table[s, f, 0, k] + table[s, f, 1, k] * xi
                               + table[s, f, 2, k] * x2 + table[s, f, 3, k] * x3)
        for f in range(3, 6 if curvature else 5):
            for k in range(6):
                V[iv, f, k] = (table[s, f, 0, k] + table[s, f, 1, k] * xi
                               + table[s, f, 2, k] * x2 + table[s, f, 3, k] * x3
                               + table[s, f, 4, k] * x4 + table[s, f, 5, k] * x5)
    hold(span_start, h, table, V)
    return e


@jit_inline
def fields(V, iv, e, dofs, X, r, Fs, jf):
    """``Fs[jf, f] = a_f . X[r]``: the fields at the point of ``V[iv]`` on element ``e``
    (``dofs[e, k]``: index into ``X[r]`` of local DOF ``k``, ``-1`` where fixed)."""
    u0 = u1 = u2 = w0 = w1 = w2 = 0.0
    if e >= 0:
        for k in range(10):
            i = dofs[e, k]
            if i < 0:
                continue
            x = X[r, i]
            if k < 6:  # quintic DOF: bending fields
                w0 += V[iv, 3, k] * x
                w1 += V[iv, 4, k] * x
                w2 += V[iv, 5, k] * x
            else:  # cubic DOF: axial fields
                u0 += V[iv, 0, k] * x
                u1 += V[iv, 1, k] * x
                u2 += V[iv, 2, k] * x
    Fs[jf, 0] = u0
    Fs[jf, 1] = u1
    Fs[jf, 2] = u2
    Fs[jf, 3] = w0
    Fs[jf, 4] = w1
    Fs[jf, 5] = w2


@jit_inline
def combine(out, ro, V, iv, e, dofs, c0, c1, c4, d3, d4):
    """``out[ro] += c0 a_0 + c1 a_1 + c4 a_4`` and ``out[ro + 1] += d3 a_3 + d4 a_4``: the
    two rows of a Jacobian-like pair (``dphi1/dq``, ``dphi2/dq``) from field coefficients."""
    if e < 0:
        return
    for k in range(6, 10):
        i = dofs[e, k]
        if i >= 0:
            out[ro, i] += c0 * V[iv, 0, k] + c1 * V[iv, 1, k]
    for k in range(6):
        i = dofs[e, k]
        if i >= 0:
            out[ro, i] += c4 * V[iv, 4, k]
            out[ro + 1, i] += d3 * V[iv, 3, k] + d4 * V[iv, 4, k]


@jit_inline
def contact_position(Fs, j, alpha, beta, Rbar, so):
    """``(g1, g2)`` from the field values ``Fs[j]``."""
    g1 = alpha * Fs[j, 0] + beta * Fs[j, 4] + so * Rbar * Fs[j, 1] * Fs[j, 4]
    g2 = Fs[j, 3] - 0.5 * so * Rbar * Fs[j, 4] * Fs[j, 4]
    return g1, g2


@jit_inline
def jacobian(Fs, j, alpha, beta, Rbar, so):
    """Exact Jacobian at the state of ``Fs[j]``: ``(J1Y, J2Y, c0, c1, c4, d3, d4)`` with
    ``dphi1/dq = c0 a_0 + c1 a_1 + c4 a_4`` and ``dphi2/dq = d3 a_3 + d4 a_4``."""
    u1S, u1SS, u2S, u2SS = Fs[j, 1], Fs[j, 2], Fs[j, 4], Fs[j, 5]
    J1Y = 1.0 + alpha * u1S + beta * u2SS + so * Rbar * (u1SS * u2S + u1S * u2SS)
    J2Y = u2S - so * Rbar * u2S * u2SS
    return (J1Y, J2Y, alpha, so * Rbar * u2S, beta + so * Rbar * u1S, 1.0,
            -so * Rbar * u2S)


@jit_inline
def discrete_derivative(Y0, Y1, Fs, alpha, beta, Rbar, so, dY_small):
    """Discrete derivative ``G`` of ``phi`` between states 0 and 1 (module docstring).

    ``Fs`` rows: 0, 1 the fields of each state with its own ``q``; 2, 3 the fields at ``Y0``,
    ``Y1`` evaluated with ``q_bar = (q0 + q1)/2``. Returns ``(G1Y, G2Y, c0, c1, c4, d3, d4)``:
    the q-parts are the average over both ends of ``c0 a_0 + c1 a_1 + c4 a_4`` (``G1q``) and
    ``d3 a_3 + d4 a_4`` (``G2q``). Where ``|Y1 - Y0| < dY_small`` the secant is replaced by
    the midpoint derivative, which differs from it by ``O(dY^2)``.
    """
    dY = Y1 - Y0
    if abs(dY) >= dY_small:
        s0 = (Fs[3, 0] - Fs[2, 0]) / dY
        s1 = (Fs[3, 1] - Fs[2, 1]) / dY
        s3 = (Fs[3, 3] - Fs[2, 3]) / dY
        s4 = (Fs[3, 4] - Fs[2, 4]) / dY
    else:
        s0 = 0.5 * (Fs[2, 1] + Fs[3, 1])
        s1 = 0.5 * (Fs[2, 2] + Fs[3, 2])
        s3 = 0.5 * (Fs[2, 4] + Fs[3, 4])
        s4 = 0.5 * (Fs[2, 5] + Fs[3, 5])
    A1 = 0.5 * (Fs[0, 1] + Fs[1, 1])  # u1_S averaged over the step
    B4 = 0.5 * (Fs[0, 4] + Fs[1, 4])  # u2_S averaged over the step
    G1Y = 1.0 + alpha * s0 + beta * s4 + so * Rbar * (A1 * s4 + B4 * s1)
    G2Y = s3 - so * Rbar * B4 * s4
    return G1Y, G2Y, alpha, so * Rbar * B4, beta + so * Rbar * A1, 1.0, -so * Rbar * B4
