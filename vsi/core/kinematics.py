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
"""

import numpy as np

from ._jit import jit

N_FIELDS = 6


@jit
def _secant(Fb0, Fb1, f, df, dY, secant):
    # secant of field f over the step, or the midpoint value of its S-derivative df
    if secant:
        return (Fb1[f] - Fb0[f]) / dY
    return 0.5 * (Fb0[df] + Fb1[df])


@jit
def locate(Y, s, span_start, h, n_el, n_spans):
    """Element index and local coordinate ``xi`` of ``Y`` on span ``s`` (``-1`` off the spans).

    Points slightly outside the span are extrapolated on its first or last element, which
    is what a Newton iterate needs before a change of span is located exactly.
    """
    if s < 0 or s >= n_spans:
        return -1, 0.0
    j = int(np.floor((Y - span_start[s]) / h[s]))
    j = min(max(j, 0), n_el - 1)
    xi = (Y - span_start[s]) / h[s] - j
    return s * n_el + j, xi


@jit
def point_basis(Y, s, span_start, h, n_el, n_spans, table, vals):
    """Fill ``vals[f, k]`` (shape ``(6, 10)``) with field ``f`` of local DOF ``k`` at ``Y``.

    ``table``: the per-span coefficients of :func:`vsi.fem.shape.contact_table`. Only the
    blocks a field can have (axial fields on the cubic DOFs 6..9, bending fields on the
    quintic DOFs 0..5) are written; the others must be zero in ``vals`` from the start.
    Returns the element index (``-1``: off the guideway, all zero).
    """
    e, xi = locate(Y, s, span_start, h, n_el, n_spans)
    if e < 0:
        vals[:, :] = 0.0
        return e
    x2 = xi * xi
    x3 = x2 * xi
    x4 = x3 * xi
    x5 = x4 * xi
    for f in range(3):
        for k in range(6, 10):
            c = table[s, f, k]
            vals[f, k] = c[0] + c[1] * xi + c[2] * x2 + c[3] * x3
    for f in range(3, 6):
        for k in range(6):
            c = table[s, f, k]
            vals[f, k] = c[0] + c[1] * xi + c[2] * x2 + c[3] * x3 + c[4] * x4 + c[5] * x5
    return e


@jit
def field_values(vals, e, el_dofs, q, out):
    """``out[f] = a_f . q`` for every field (zero off the guideway)."""
    if e < 0:
        out[:] = 0.0
        return
    u0 = u1 = u2 = 0.0
    for k in range(6, 10):
        i = el_dofs[e, k]
        if i >= 0:
            qi = q[i]
            u0 += vals[0, k] * qi
            u1 += vals[1, k] * qi
            u2 += vals[2, k] * qi
    w0 = w1 = w2 = 0.0
    for k in range(6):
        i = el_dofs[e, k]
        if i >= 0:
            qi = q[i]
            w0 += vals[3, k] * qi
            w1 += vals[4, k] * qi
            w2 += vals[5, k] * qi
    out[0] = u0
    out[1] = u1
    out[2] = u2
    out[3] = w0
    out[4] = w1
    out[5] = w2


@jit
def scatter(vec, vals, f, e, el_dofs, coef):
    """``vec += coef * a_f`` for field ``f`` of element ``e`` (``vals`` as in point_basis)."""
    if e < 0 or coef == 0.0:
        return
    k0, k1 = (6, 10) if f < 3 else (0, 6)
    for k in range(k0, k1):
        i = el_dofs[e, k]
        if i >= 0:
            vec[i] += coef * vals[f, k]


@jit
def contact_position(F, alpha, beta, Rbar, so):
    """``(g1, g2)`` from the field values ``F``."""
    g1 = alpha * F[0] + beta * F[4] + so * Rbar * F[1] * F[4]
    g2 = F[3] - 0.5 * so * Rbar * F[4] * F[4]
    return g1, g2


@jit
def contact_jacobian(F, vals, e, el_dofs, alpha, beta, Rbar, so, J1q, J2q):
    """Exact Jacobian at one state: returns ``(dphi1/dY, dphi2/dY)``, fills ``dphi_i/dq``."""
    for i in range(J1q.shape[0]):
        J1q[i] = 0.0
        J2q[i] = 0.0
    if e < 0:
        return 1.0, 0.0
    scatter(J1q, vals, 0, e, el_dofs, alpha)
    scatter(J1q, vals, 4, e, el_dofs, beta + so * Rbar * F[1])
    scatter(J1q, vals, 1, e, el_dofs, so * Rbar * F[4])
    scatter(J2q, vals, 3, e, el_dofs, 1.0)
    scatter(J2q, vals, 4, e, el_dofs, -so * Rbar * F[4])
    J1Y = 1.0 + alpha * F[1] + beta * F[5] + so * Rbar * (F[2] * F[4] + F[1] * F[5])
    J2Y = F[4] - so * Rbar * F[4] * F[5]
    return J1Y, J2Y


@jit
def discrete_derivative(Y0, Y1, vals0, e0, vals1, e1, el_dofs, F0, F1, Fb0, Fb1,
                        alpha, beta, Rbar, so, dY_small, c1, c2):
    """Discrete derivative ``G`` of ``phi`` between states 0 and 1 (module docstring).

    ``F0, F1``: fields of each state with its own ``q``; ``Fb0, Fb1``: fields at ``Y0, Y1``
    evaluated with ``q_bar = (q0 + q1)/2``. Fills the q-parts ``c1, c2`` (shape ``(n,)``) and
    returns the Y-parts ``(G1Y, G2Y)``. Where ``|Y1 - Y0| < dY_small`` the secant is replaced
    by the midpoint derivative, which differs from it by ``O(dY^2)``.
    """
    dY = Y1 - Y0
    secant = abs(dY) >= dY_small
    s0 = _secant(Fb0, Fb1, 0, 1, dY, secant)
    s1 = _secant(Fb0, Fb1, 1, 2, dY, secant)
    s3 = _secant(Fb0, Fb1, 3, 4, dY, secant)
    s4 = _secant(Fb0, Fb1, 4, 5, dY, secant)
    A1 = 0.5 * (F0[1] + F1[1])  # u1_S averaged over the step
    B4 = 0.5 * (F0[4] + F1[4])  # u2_S averaged over the step
    G1Y = 1.0 + alpha * s0 + beta * s4 + so * Rbar * (A1 * s4 + B4 * s1)
    G2Y = s3 - so * Rbar * B4 * s4
    for i in range(c1.shape[0]):
        c1[i] = 0.0
        c2[i] = 0.0
    _add_half(c1, c2, vals0, e0, el_dofs, alpha, beta, Rbar, so, A1, B4)
    _add_half(c1, c2, vals1, e1, el_dofs, alpha, beta, Rbar, so, A1, B4)
    return G1Y, G2Y


@jit
def _add_half(c1, c2, vals, e, el_dofs, alpha, beta, Rbar, so, A1, B4):
    # half of the q-part of G from one end of the step (G_q is the average of both ends)
    scatter(c1, vals, 0, e, el_dofs, 0.5 * alpha)
    scatter(c1, vals, 4, e, el_dofs, 0.5 * (beta + so * Rbar * A1))
    scatter(c1, vals, 1, e, el_dofs, 0.5 * so * Rbar * B4)
    scatter(c2, vals, 3, e, el_dofs, 0.5)
    scatter(c2, vals, 4, e, el_dofs, -0.5 * so * Rbar * B4)
