"""One time step of the constrained midpoint rule (Newton) and the velocity projection.

See :mod:`vsi.core.integrator` for the scheme. The structure is linear, and the contact acts
on it only through the DOFs of the few elements the contact point visits during a step (the
set ``D``, at most a few dozen DOFs). With ``A`` the step's banded matrix, the structural
increment is

    dq = A^{-1} bn - W gamma,     W = A^{-1}[:, D],   gamma = c1 lam1 + c2 lam2 (on D),

so Newton needs ``dq`` only on ``D``: its unknowns are ``(dY, p = dq[D])``, and every
iteration costs ``O(|D|^2)`` with the block ``W_DD`` of ``A^{-1}`` (cached while the contact
stays on the same elements and ``dt`` does not change). The full ``dq`` is formed once per
step. ``project_velocities`` is the D-orthogonal projection of the velocities onto those a
given kinematics allows: the perfectly plastic impact at a change of span (formulation note,
Sec. 3).
"""

import numpy as np

from ._jit import hold, jit, jit_inline
from .banded import U, band_matvec, band_solve_split, bordered_solve
from .kinematics import (combine, contact_position, discrete_derivative, fields, jacobian,
                         point_basis)
from .layout import (W_C1, W_C2, W_DFD, W_EY, W_FY, W_GAM, W_GL, W_J1, W_J2, W_P, W_Q1, W_QB, W_QD,
                     W_RP, W_U1, W_U2, W_VQD, W_WF, W_Z1, W_Z2)


@jit
def neighbourhood(e_lo, n_loc, el_dofs, Dg, c, el_loc):
    """Collect the DOFs of elements ``e_lo .. e_lo + n_loc - 1`` into ``Dg[c]`` (global
    indices, in order of appearance); ``el_loc[j, k]`` is the position in ``Dg[c]`` of local
    DOF ``k`` of element ``e_lo + j`` (``-1`` where fixed). Returns ``|D|``."""
    nD = 0
    for j in range(n_loc):
        for k in range(10):
            g = el_dofs[e_lo + j, k]
            el_loc[j, k] = -1
            if g < 0:
                continue
            pos = -1
            for a in range(nD):
                if Dg[c, a] == g:
                    pos = a
                    break
            if pos < 0:
                Dg[c, nD] = g
                pos = nD
                nD += 1
            el_loc[j, k] = pos
    hold(el_dofs, Dg, el_loc)
    return nD


@jit
def inverse_columns(LA, lo, mid, hi, Dg, c, nD, nD_old, reuse, Wt, WDD, unit):
    """Rows ``Wt[c, a] = A^{-1} e_{Dg[c, a]}`` on the block ``[lo, hi)`` (split at ``mid``,
    :func:`vsi.core.banded.band_solve_split`) and ``WDD = Wt[c][:, Dg[c]]``.

    ``Dg`` and ``Wt`` are double buffers: ``1 - c`` holds the previous neighbourhood. With
    ``reuse`` (same ``A``), rows of DOFs already in it are copied instead of solved again (the
    contact moving on by one element keeps two thirds of them).
    """
    o = 1 - c
    for a in range(nD):
        src = -1
        if reuse:
            for b in range(nD_old):
                if Dg[o, b] == Dg[c, a]:
                    src = b
                    break
        if src >= 0:
            for i in range(U(lo), U(hi)):
                Wt[c, a, i] = Wt[o, src, i]
        else:
            for i in range(U(lo), U(hi)):
                unit[i] = 0.0
            unit[Dg[c, a]] = 1.0
            band_solve_split(LA, unit, unit, lo, mid, hi)
            for i in range(U(lo), U(hi)):
                Wt[c, a, i] = unit[i]
    for a in range(nD):
        for b in range(nD):
            WDD[a, b] = Wt[c, a, Dg[c, b]]


# The round-off floor of Newton's corrections of p. The multipliers come from the vehicle's
# absolute positions, lam1 = k (Y1 + g1 - y1 - dt vy1) and lam2 = k (Rbar + g2 - y2 - dt vy2),
# k = 2 M / dt^2: a change of g1 (g2) below an ulp of |Y1| (|y2|) is lost in the sum, which
# rounds up or down by that ulp from one iteration to the next, and the correction of p
# carries each ulp times a column of Z G^-1 (Z: rows W_Z1, W_Z2, W_DD k c; G = I + J^T Z, the
# Woodbury factor). Measured on a stiff guideway (EI = 1e12 on 10 m spans, a 2 t wheel, where
# tol times the deflection scale is 4e-17 m): lam1 and lam2 jump by k ulp between iterations
# and the corrections stall at up to 0.75 eps (|Y1| |Z G^-1 e1| + |y2| |Z G^-1 e2|), at every
# halving of the step (Z grows as dt shrinks); the floor is 16 eps times that sum. On the
# paper's span it stays below 0.08 of tol times the deflection scale (0.21 on a chain of
# three), so it changes no number there; growing with |Y1|, it would reach it some 340 m into
# a chain of the paper's spans, from where it can stop Newton one correction earlier, on a
# correction below the floor.
ROUND = 16.0 * np.finfo(np.float64).eps


# rows of the work array ``wk`` of newton_step: vsi.core.layout, W_*


@jit
def newton_step(dt, Y, vY, y1, y2, vy1, vy2, s, e0, span_start, h, n_el, n_spans, table, V,
                Fs, e_lo, n_loc, el_loc, nD, wk, WDD, veh, run):
    """Newton iterations of one step from ``(Y, vY, y, vy)`` and the structure's state on
    ``D`` (rows ``W_QD``, ``W_VQD`` of ``wk``; ``W_DFD``: ``(A^{-1} bn)[D]``).

    ``V[0]``, ``Fs[0]``: shape functions and fields at the start of the step (element
    ``e0``); ``V[1]`` and ``Fs[1..3]`` receive the end of the step (:mod:`vsi.core.kinematics`).
    Unknowns are ``dY`` and ``p = dq[D]``; the Jacobian of the predictor serves the whole
    step (chord Newton). The state is evaluated once more after the last correction, so the
    returned multipliers and ``gam = c1 lam1 + c2 lam2`` (row ``W_GAM``) belong to the
    returned state; row ``W_GL`` is the linearised ``gam`` of the last correction, for which
    ``p = dfD - W_DD gl`` holds exactly: the structure's full increment is formed with it, so
    that the structure ends where the contact was evaluated and the Newton residual stays a
    small force on ``D`` (a mismatch of positions would be weighted by the whole contact force
    in the energy). Converged when the last corrections of ``dY`` and ``p`` are below ``tol``
    times their scales (for ``p``, or below the round-off floor of its residual, ``ROUND``).
    Returns ``(converged, iterations, e1, dY, lam1, lam2, G1Y, G2Y)``;
    ``e1`` is ``-1`` if the contact point left the elements of ``D``. ``veh``, ``run``: the
    vehicle and the solver options (:mod:`vsi.core.layout`).
    """
    M, Iy, TR, Rbar = veh[0].M, veh[0].Iy, veh[0].TR, veh[0].Rbar
    F1, F2, alpha, beta, so = veh[0].F1, veh[0].F2, veh[0].alpha, veh[0].beta, veh[0].so
    prescribed, v0 = run.prescribed, run.v0
    tol, max_it = run.newton_tol, run.newton_max_iter
    q_scale, Y_scale = run.q_scale, run.Y_scale
    k = 2.0 * M / dt**2
    kI = 2.0 * Iy / dt**2
    dY = v0 * dt if prescribed else vY * dt
    for a in range(U(nD)):
        wk[W_P, a] = wk[W_VQD, a] * dt
    dY_small = 1e-9 * Y_scale
    e0l = e0 - e_lo
    G0 = G1 = G2 = G3 = Gdet = 0.0
    S = 1.0
    conv = False
    lam1 = lam2 = G1Y = G2Y = 0.0
    e1 = -1
    it = 0
    q_tol = tol * q_scale  # raised to the round-off floor with the Jacobian
    while True:
        Y1 = Y + dY
        e1 = point_basis(Y1, s, span_start, h, n_el, n_spans, table, V, 1)
        e1l = e1 - e_lo
        if e1 < 0 or e1l < 0 or e1l >= n_loc:
            conv, e1 = False, -1
            break
        for a in range(U(nD)):
            wk[W_Q1, a] = wk[W_QD, a] + wk[W_P, a]
            wk[W_QB, a] = wk[W_QD, a] + 0.5 * wk[W_P, a]
        fields(V, 1, e1l, el_loc, wk, W_Q1, Fs, 1)
        fields(V, 0, e0l, el_loc, wk, W_QB, Fs, 2)
        fields(V, 1, e1l, el_loc, wk, W_QB, Fs, 3)
        g1, g2 = contact_position(Fs, 1, alpha, beta, Rbar, so)
        lam1 = k * (Y1 + g1 - y1 - dt * vy1) - F1
        lam2 = k * (Rbar + g2 - y2 - dt * vy2) - F2
        G1Y, G2Y, c0, c1, c4, d3, d4 = discrete_derivative(Y, Y1, Fs, alpha, beta, Rbar, so,
                                                           dY_small)
        for a in range(U(nD)):
            wk[W_C1, a] = 0.0
            wk[W_C2, a] = 0.0
        combine(wk, W_C1, V, 0, e0l, el_loc, 0.5 * c0, 0.5 * c1, 0.5 * c4, 0.5 * d3, 0.5 * d4)
        combine(wk, W_C1, V, 1, e1l, el_loc, 0.5 * c0, 0.5 * c1, 0.5 * c4, 0.5 * d3, 0.5 * d4)
        for a in range(U(nD)):
            wk[W_GAM, a] = wk[W_C1, a] * lam1 + wk[W_C2, a] * lam2
        if conv or it >= max_it:
            break
        # residual of the structure on D: p - dfD + W_DD gam
        for a in range(U(nD)):
            r = wk[W_P, a] - wk[W_DFD, a]
            for b in range(U(nD)):
                r += WDD[a, b] * wk[W_GAM, b]
            wk[W_RP, a] = -r
        rY = kI * (dY - dt * vY) - TR + G1Y * lam1 + G2Y * lam2
        if it == 0:
            G0, G1, G2, G3, Gdet, q_tol, S = _chord_jacobian(
                Fs, V, e0l, e1l, el_loc, wk, WDD, nD, dY, dY_small, k, kI, lam1, lam2, G1Y,
                G2Y, Y1, y2, alpha, beta, Rbar, so, tol * q_scale)
        s1, s2 = _woodbury(wk, W_RP, G0, G1, G2, G3, Gdet, nD)
        _axpy2(wk, W_RP, W_Z1, s1, W_Z2, s2, nD)
        dYc = 0.0
        if not prescribed:
            dYc = (-rY - _dot(wk, W_EY, W_RP, nD)) / S
            for a in range(U(nD)):
                wk[W_RP, a] -= wk[W_WF, a] * dYc
        zmax = 0.0
        s1 = s2 = 0.0
        for a in range(U(nD)):
            z = wk[W_RP, a]
            wk[W_P, a] += z
            zmax = max(zmax, abs(z))
            s1 += wk[W_J1, a] * z
            s2 += wk[W_J2, a] * z
        for a in range(U(nD)):
            wk[W_GL, a] = (wk[W_GAM, a] + wk[W_U1, a] * s1 + wk[W_U2, a] * s2
                           + wk[W_FY, a] * dYc)
        dY += dYc
        it += 1
        if not (np.isfinite(dYc) and np.isfinite(zmax)):
            conv = False
            break
        conv = abs(dYc) <= tol * Y_scale and zmax <= q_tol
    # one exit, where every array argument is last used (vsi.core._jit.hold)
    hold(span_start, h, table, V, Fs, el_loc, wk, WDD)
    return conv, it, e1, dY, lam1, lam2, G1Y, G2Y


@jit_inline
def _chord_jacobian(Fs, V, e0l, e1l, el_loc, wk, WDD, nD, dY, dY_small, k, kI, lam1, lam2, G1Y,
                    G2Y, Y1, y2, alpha, beta, Rbar, so, q_tol):
    """The Jacobian of :func:`newton_step`'s predictor, which serves the whole step (chord
    Newton), reduced to what its corrections need: rows ``W_J1``, ``W_J2`` (the contact
    functions' gradients on D), ``W_U1``, ``W_U2``, ``W_FY``, ``W_EY`` of ``wk``, and
    ``W_Z1``, ``W_Z2``, ``W_WF`` (their products with ``WDD``, the last one after the
    Woodbury solve). Returns ``(G0, G1, G2, G3, Gdet, q_tol, S)``: the 2 x 2 capacitance
    matrix of the rank-two update and its determinant, the tolerance of the corrections of
    ``p`` raised to their round-off floor (given: ``tol q_scale``), and the Schur complement
    of the ``dY`` row. Straight-line code calling nothing that stays a call, inlined
    (``jit_inline``) so that ``newton_step`` stays a leaf (:mod:`vsi.core._jit`)."""
    J1Y, J2Y, j0, j1, j4, i3, i4 = jacobian(Fs, 1, alpha, beta, Rbar, so)
    for a in range(U(nD)):
        wk[W_J1, a] = 0.0
        wk[W_J2, a] = 0.0
    combine(wk, W_J1, V, 1, e1l, el_loc, j0, j1, j4, i3, i4)
    w = 0.5 / dY if abs(dY) >= dY_small else 0.0
    for a in range(U(nD)):
        wk[W_U1, a] = k * wk[W_C1, a]
        wk[W_U2, a] = k * wk[W_C2, a]
        wk[W_FY, a] = k * (wk[W_C1, a] * J1Y + wk[W_C2, a] * J2Y)
        wk[W_EY, a] = k * (G1Y * wk[W_J1, a] + G2Y * wk[W_J2, a])
    # the multipliers act through shape functions that move with Y1 (geometric terms)
    for kk in range(10):
        i = el_loc[e1l, kk]
        if i >= 0:
            wk[W_FY, i] += 0.5 * (lam1 * alpha * V[1, 1, kk] + lam1 * beta * V[1, 5, kk]
                                  + lam2 * V[1, 4, kk])
            wk[W_EY, i] += w * (lam1 * alpha * V[1, 0, kk] + lam1 * beta * V[1, 4, kk]
                                + lam2 * V[1, 3, kk])
        i = el_loc[e0l, kk]
        if i >= 0:
            wk[W_EY, i] -= w * (lam1 * alpha * V[0, 0, kk] + lam1 * beta * V[0, 4, kk]
                                + lam2 * V[0, 3, kk])
    aY = kI + k * (G1Y * J1Y + G2Y * J2Y)
    # reduced Jacobian [[aY, eY^T], [W fY, I + W (U1 J1q^T + U2 J2q^T)]]: a rank-two
    # update of the identity (Woodbury) with a border for dY (Schur complement)
    for a in range(U(nD)):
        z1 = z2 = zf = 0.0
        for b in range(U(nD)):
            z1 += WDD[a, b] * wk[W_U1, b]
            z2 += WDD[a, b] * wk[W_U2, b]
            zf += WDD[a, b] * wk[W_FY, b]
        wk[W_Z1, a] = z1
        wk[W_Z2, a] = z2
        wk[W_WF, a] = zf
    G0 = 1.0 + _dot(wk, W_J1, W_Z1, nD)
    G1 = _dot(wk, W_J1, W_Z2, nD)
    G2 = _dot(wk, W_J2, W_Z1, nD)
    G3 = 1.0 + _dot(wk, W_J2, W_Z2, nD)
    Gdet = G0 * G3 - G1 * G2
    z_round = 0.0
    for a in range(U(nD)):
        z1, z2 = wk[W_Z1, a], wk[W_Z2, a]
        z_round = max(z_round, abs(z1 * G3 - z2 * G2) * abs(Y1)
                      + abs(z2 * G0 - z1 * G1) * abs(y2))
    q_tol = max(q_tol, ROUND * z_round / abs(Gdet))
    s1, s2 = _woodbury(wk, W_WF, G0, G1, G2, G3, Gdet, nD)
    _axpy2(wk, W_WF, W_Z1, s1, W_Z2, s2, nD)
    S = aY - _dot(wk, W_EY, W_WF, nD)
    return G0, G1, G2, G3, Gdet, q_tol, S


# Small helpers of newton_step on rows of ``wk``: plain ``jit``, because LLVM inlines them
# as they are, while numba's inliner would copy ``wk`` into a new variable whose reference
# count, taken around the helper's loop, is not pruned (vsi.core._jit)
@jit
def _dot(wk, r1, r2, n):
    s = 0.0
    for i in range(U(n)):
        s += wk[r1, i] * wk[r2, i]
    return s


@jit
def _woodbury(wk, r, G0, G1, G2, G3, Gdet, n):
    # (s1, s2) with (I + Z1 J1^T + Z2 J2^T)^{-1} row r = row r - s1 Z1 - s2 Z2, where
    # G = I + V^T Z (2 x 2, determinant Gdet); applied by _axpy2. Both dot products in one
    # loop rather than two _dot calls: small enough for LLVM to inline it
    r1 = r2 = 0.0
    for i in range(U(n)):
        r1 += wk[W_J1, i] * wk[r, i]
        r2 += wk[W_J2, i] * wk[r, i]
    return (G3 * r1 - G1 * r2) / Gdet, (-G2 * r1 + G0 * r2) / Gdet


@jit
def _axpy2(wk, r, r1, s1, r2, s2, n):
    # row r <- row r - s1 row r1 - s2 row r2
    for i in range(U(n)):
        wk[r, i] -= wk[r1, i] * s1 + wk[r2, i] * s2


@jit
def constraint_drift(V, Fs, e, dofs, vq2, vY, vy1, vy2, alpha, beta, Rbar, so):
    """``max |ydot - J(x) xdot|`` at the state of ``Fs[0]``, ``V[0]`` (element ``e``).

    The midpoint rule leaves the node velocities off the velocity constraint by an
    alternating ``O(dt^2)`` error (the state stays second-order accurate and the energy
    exact); it is measured here and removed only where the kinematics change. ``J_q vq``
    comes from the fields of ``vq2[0]`` at the contact point (row 2 of ``Fs`` is free until
    the next Newton iteration): the Jacobian's rows are combinations of those fields.
    """
    J1Y, J2Y, j0, j1, j4, i3, i4 = jacobian(Fs, 0, alpha, beta, Rbar, so)
    fields(V, 0, e, dofs, vq2, 0, Fs, 2)
    r1 = vy1 - J1Y * vY - (j0 * Fs[2, 0] + j1 * Fs[2, 1] + j4 * Fs[2, 4])
    r2 = vy2 - J2Y * vY - (i3 * Fs[2, 3] + i4 * Fs[2, 4])
    hold(V, Fs, dofs, vq2)
    return max(abs(r1), abs(r2))


@jit
def project_velocities(vY, vq, vy1, vy2, J1Y, J2Y, J1q, J2q, prescribed, v0, M, Iy, M_band,
                       LM, lo, hi, rq, U1, U2, fY, Z1, Z2, wf, z, dv):
    """D-orthogonal projection of the velocities onto those the kinematics ``J`` allows.

    Solves ``M_J x_dot+ = W^T D w-`` (formulation note, Sec. 3) with
    ``M_J = M J1^T J1 + M J2^T J2 + diag(Iy, M_b)`` on the DOF block ``[lo, hi)`` that holds
    the support of ``J`` (the mass matrix has no entries outside it, so the other velocities
    keep their values); under prescribed motion ``Ydot`` stays ``v0`` and only ``qdot`` is
    projected. ``vq`` is updated in place. Returns ``(vY, vy1, vy2, carnot, drive)``: the
    Carnot loss ``1/2 |w+ - w-|_D^2 >= 0`` and the work of the drive's impulse (prescribed
    motion; zero otherwise).
    """
    band_matvec(M_band, vq, rq, lo, hi)
    for i in range(lo, hi):
        dv[i] = vq[i]
        rq[i] += M * (J1q[i] * vy1 + J2q[i] * vy2)
        U1[i] = M * J1q[i]
        U2[i] = M * J2q[i]
        fY[i] = M * (J1q[i] * J1Y + J2q[i] * J2Y)
    if prescribed:
        for i in range(lo, hi):
            rq[i] -= fY[i] * v0
        bordered_solve(LM, lo, hi, M > 0.0, U1, U2, J1q, J2q, Z1, Z2, fY, fY, 0.0, 0.0, rq,
                       z, wf, False)
        vYn = v0
    else:
        aY = Iy + M * (J1Y * J1Y + J2Y * J2Y)
        b1 = Iy * vY + M * (J1Y * vy1 + J2Y * vy2)
        vYn = bordered_solve(LM, lo, hi, M > 0.0, U1, U2, J1q, J2q, Z1, Z2, fY, fY, aY, b1,
                             rq, z, wf, True)
    vy1n = J1Y * vYn
    vy2n = J2Y * vYn
    for i in range(lo, hi):
        vq[i] = z[i]
        dv[i] -= z[i]  # old minus new
        vy1n += J1q[i] * z[i]
        vy2n += J2q[i] * z[i]
    band_matvec(M_band, dv, wf, lo, hi)
    vMv = dMd = 0.0
    for i in range(lo, hi):
        vMv += vq[i] * wf[i]
        dMd += dv[i] * wf[i]
    dKb = -vMv - 0.5 * dMd  # 1/2 vq+ M vq+ - 1/2 vq- M vq-
    carnot = 0.5 * (M * ((vy1n - vy1)**2 + (vy2n - vy2)**2) + Iy * (vYn - vY)**2 + dMd)
    drive = 0.0
    if prescribed:
        dKv = 0.5 * (M * (vy1n**2 + vy2n**2 - vy1**2 - vy2**2) + Iy * (vYn**2 - vY**2))
        drive = dKv + dKb + carnot
    return vYn, vy1n, vy2n, carnot, drive
