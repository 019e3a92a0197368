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

from ._jit import jit
from .banded import band_matvec, band_solve, bordered_solve
from .kinematics import (contact_jacobian, contact_position, discrete_derivative,
                         field_values, point_basis, scatter)


@jit
def neighbourhood(e_lo, n_loc, el_dofs, Dg, el_loc):
    """Collect the DOFs of elements ``e_lo .. e_lo + n_loc - 1`` into ``Dg`` (global indices,
    in order of appearance); ``el_loc[j, k]`` is the position in ``Dg`` of local DOF ``k`` of
    element ``e_lo + j`` (``-1`` where fixed). Returns ``|D|``."""
    nD = 0
    for j in range(n_loc):
        for k in range(10):
            g = el_dofs[e_lo + j, k]
            el_loc[j, k] = -1
            if g < 0:
                continue
            pos = -1
            for a in range(nD):
                if Dg[a] == g:
                    pos = a
                    break
            if pos < 0:
                Dg[nD] = g
                pos = nD
                nD += 1
            el_loc[j, k] = pos
    return nD


@jit
def inverse_columns(LA, lo, hi, Dg, nD, Dg_old, nD_old, reuse, W_old, Wt, WDD, unit):
    """Rows ``Wt[a] = A^{-1} e_{Dg[a]}`` on the block ``[lo, hi)`` and ``WDD = Wt[:, Dg]``.

    With ``reuse`` (same ``A``), rows of DOFs already in ``Dg_old`` are copied from ``W_old``
    instead of solved again (the contact moving on by one element keeps two thirds of them).
    Returns ``max |Wt|``: a bound on how far a unit change of the contact forces moves any
    DOF."""
    for a in range(nD):
        src = -1
        if reuse:
            for b in range(nD_old):
                if Dg_old[b] == Dg[a]:
                    src = b
                    break
        if src >= 0:
            Wt[a, lo:hi] = W_old[src, lo:hi]
        else:
            unit[lo:hi] = 0.0
            unit[Dg[a]] = 1.0
            band_solve(LA, unit, unit, lo, hi)
            Wt[a, lo:hi] = unit[lo:hi]
    wmax = 0.0
    for a in range(nD):
        for i in range(lo, hi):
            wmax = max(wmax, abs(Wt[a, i]))
        for b in range(nD):
            WDD[a, b] = Wt[a, Dg[b]]
    return wmax


@jit
def newton_step(dt, Y, vY, y1, y2, vy1, vy2, s, e0, vals0, F0, prescribed, v0,
                span_start, h, n_el, n_spans, table, e_lo, n_loc, el_loc, nD,
                qD, vqD, dfD, WDD, wmax, M, Iy, TR, Rbar, F1, F2, alpha, beta, so, tol,
                max_it, q_scale, Y_scale, vals1, F1f, Fb0, Fb1, p, c1, c2, gam, gl, U1, U2,
                J1q, J2q, fY, eY, Z1, Z2, wf, rp, q1D, qbD):
    """Newton iterations of one step from ``(Y, vY, y, vy)`` and the structure's state on
    ``D`` (``qD``, ``vqD``; ``dfD = (A^{-1} bn)[D]``).

    Unknowns are ``dY`` and ``p = dq[D]``; the Jacobian of the predictor serves the whole
    step (chord Newton). The state is evaluated once more after the last correction, so the
    returned multipliers and ``gam = c1 lam1 + c2 lam2`` belong to the returned state;
    ``gl`` is the linearised ``gam`` of the last correction, for which ``p = dfD - W_DD gl``
    holds exactly: the structure's full increment is formed with it, so that the structure
    ends where the contact was evaluated and the Newton residual stays a small force on ``D``
    (a mismatch of positions would be weighted by the whole contact force in the energy).
    Converged when the last corrections of ``dY`` and ``p`` are below ``tol`` times their
    scales. Returns
    ``(converged, iterations, e1, dY, lam1, lam2, G1Y, G2Y)``; ``e1`` is ``-1`` if the
    contact point left the elements of ``D``.
    """
    k = 2.0 * M / dt**2
    kI = 2.0 * Iy / dt**2
    dY = v0 * dt if prescribed else vY * dt
    for a in range(nD):
        p[a] = vqD[a] * dt
    dY_small = 1e-9 * Y_scale
    e0l = e0 - e_lo
    Gm = np.zeros(5)
    S = 1.0
    conv = False
    lam1 = lam2 = G1Y = G2Y = 0.0
    e1 = -1
    it = 0
    while True:
        Y1 = Y + dY
        e1 = point_basis(Y1, s, span_start, h, n_el, n_spans, table, vals1)
        e1l = e1 - e_lo
        if e1 < 0 or e1l < 0 or e1l >= n_loc:
            return False, it, -1, dY, lam1, lam2, G1Y, G2Y
        for a in range(nD):
            q1D[a] = qD[a] + p[a]
            qbD[a] = qD[a] + 0.5 * p[a]
        field_values(vals1, e1l, el_loc, q1D, F1f)
        field_values(vals1, e1l, el_loc, qbD, Fb1)
        field_values(vals0, e0l, el_loc, qbD, Fb0)
        g1, g2 = contact_position(F1f, alpha, beta, Rbar, so)
        lam1 = k * (Y1 + g1 - y1 - dt * vy1) - F1
        lam2 = k * (Rbar + g2 - y2 - dt * vy2) - F2
        G1Y, G2Y = discrete_derivative(Y, Y1, vals0, e0l, vals1, e1l, el_loc, F0, F1f,
                                       Fb0, Fb1, alpha, beta, Rbar, so, dY_small, c1, c2)
        for a in range(nD):
            gam[a] = c1[a] * lam1 + c2[a] * lam2
        if conv:
            break
        if it >= max_it:
            break
        # residual of the structure on D: p - dfD + W_DD gam
        for a in range(nD):
            r = p[a] - dfD[a]
            for b in range(nD):
                r += WDD[a, b] * gam[b]
            rp[a] = -r
        rY = kI * (dY - dt * vY) - TR + G1Y * lam1 + G2Y * lam2
        if it == 0:
            J1Y, J2Y = contact_jacobian(F1f, vals1, e1l, el_loc, alpha, beta, Rbar, so,
                                        J1q, J2q)
            for a in range(nD):
                U1[a] = k * c1[a]
                U2[a] = k * c2[a]
                fY[a] = k * (c1[a] * J1Y + c2[a] * J2Y)
                eY[a] = k * (G1Y * J1q[a] + G2Y * J2q[a])
            # the multipliers act through shape functions that move with Y1 (geometric terms)
            scatter(fY, vals1, 1, e1l, el_loc, 0.5 * lam1 * alpha)
            scatter(fY, vals1, 5, e1l, el_loc, 0.5 * lam1 * beta)
            scatter(fY, vals1, 4, e1l, el_loc, 0.5 * lam2)
            if abs(dY) >= dY_small:
                w = 0.5 / dY
                scatter(eY, vals1, 0, e1l, el_loc, w * lam1 * alpha)
                scatter(eY, vals0, 0, e0l, el_loc, -w * lam1 * alpha)
                scatter(eY, vals1, 4, e1l, el_loc, w * lam1 * beta)
                scatter(eY, vals0, 4, e0l, el_loc, -w * lam1 * beta)
                scatter(eY, vals1, 3, e1l, el_loc, w * lam2)
                scatter(eY, vals0, 3, e0l, el_loc, -w * lam2)
            aY = kI + k * (G1Y * J1Y + G2Y * J2Y)
            # reduced Jacobian [[aY, eY^T], [W fY, I + W k (c1 J1q^T + c2 J2q^T)]]:
            # a rank-two update of the identity (Woodbury) with a border for dY (Schur)
            for a in range(nD):
                z1 = z2 = zf = 0.0
                for b in range(nD):
                    z1 += WDD[a, b] * U1[b]
                    z2 += WDD[a, b] * U2[b]
                    zf += WDD[a, b] * fY[b]
                Z1[a] = z1
                Z2[a] = z2
                wf[a] = zf
            Gm[0] = 1.0 + _dot(J1q, Z1, nD)
            Gm[1] = _dot(J1q, Z2, nD)
            Gm[2] = _dot(J2q, Z1, nD)
            Gm[3] = 1.0 + _dot(J2q, Z2, nD)
            Gm[4] = Gm[0] * Gm[3] - Gm[1] * Gm[2]
            _woodbury(wf, Z1, Z2, J1q, J2q, Gm, nD)
            S = aY - _dot(eY, wf, nD)
        _woodbury(rp, Z1, Z2, J1q, J2q, Gm, nD)
        dYc = 0.0
        if not prescribed:
            dYc = (-rY - _dot(eY, rp, nD)) / S
            for a in range(nD):
                rp[a] -= wf[a] * dYc
        zmax = 0.0
        for a in range(nD):
            p[a] += rp[a]
            zmax = max(zmax, abs(rp[a]))
        s1 = _dot(J1q, rp, nD)
        s2 = _dot(J2q, rp, nD)
        for a in range(nD):
            gl[a] = gam[a] + U1[a] * s1 + U2[a] * s2 + fY[a] * dYc
        dY += dYc
        it += 1
        if not (np.isfinite(dYc) and np.isfinite(zmax)):
            return False, it, e1, dY, lam1, lam2, G1Y, G2Y
        conv = abs(dYc) <= tol * Y_scale and zmax <= tol * q_scale
    return conv, it, e1, dY, lam1, lam2, G1Y, G2Y


@jit
def _dot(x, y, n):
    s = 0.0
    for i in range(n):
        s += x[i] * y[i]
    return s


@jit
def _woodbury(w, Z1, Z2, V1, V2, G, n):
    # w <- w - Z G^{-1} V^T w: the inverse of (I + Z1 V1^T + Z2 V2^T) applied to w
    r1 = _dot(V1, w, n)
    r2 = _dot(V2, w, n)
    s1 = (G[3] * r1 - G[1] * r2) / G[4]
    s2 = (-G[2] * r1 + G[0] * r2) / G[4]
    for i in range(n):
        w[i] -= Z1[i] * s1 + Z2[i] * s2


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
