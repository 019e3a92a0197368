"""One time step of the constrained midpoint rule (Newton) and the velocity projection.

See :mod:`vsi.core.integrator` for the scheme. ``_newton`` solves one step for the increments
``(dY, dq)``; ``_project`` is the D-orthogonal projection of the velocities onto those a given
kinematics allows: the perfectly plastic impact at a change of span (formulation note, Sec. 3).
"""

import numpy as np

from ._jit import jit
from .banded import band_matvec, bordered_solve
from .kinematics import (contact_jacobian, contact_position, discrete_derivative,
                         field_values, point_basis, scatter)


@jit
def newton_step(dt, Y, vY, q, vq, y1, y2, vy1, vy2, s, e0, vals0, F0, prescribed, v0,
                span_start, h, n_el, n_spans, qt, qs, ct, cs, el_dofs, M_band, K_band,
                A_band, LA, M, Iy, TR, Rbar, F1, F2, alpha, beta, so, tol, max_it,
                q_scale, Y_scale, vals1, F1f, Fb0, Fb1, dq, q1, qbar, bn, tmp, rq, c1, c2,
                J1q, J2q, U1, U2, fY, eY, Z1, Z2, wf, z):
    """Newton iterations of one step from ``(Y, q, vY, vq, y, vy)`` over ``dt``.

    Unknowns are the increments ``dY, dq``. The residual is evaluated once more after the
    last correction, so the returned multipliers belong to the returned state. Returns
    ``(converged, iterations, e1, dY, lam1, lam2, G1Y, G2Y)``; ``dq``, ``c1``, ``c2``,
    ``vals1`` and ``F1f`` hold the state at the end of the step.
    """
    n = q.shape[0]
    band_matvec(M_band, vq, bn)
    band_matvec(K_band, q, tmp)
    for i in range(n):
        bn[i] = 2.0 / dt * bn[i] - tmp[i]
    k = 2.0 * M / dt**2
    kI = 2.0 * Iy / dt**2
    dY = v0 * dt if prescribed else vY * dt
    for i in range(n):
        dq[i] = vq[i] * dt
    dY_small = 1e-9 * Y_scale
    Gw = np.zeros(6)
    aY = 0.0
    conv = False
    lam1 = lam2 = G1Y = G2Y = 0.0
    e1 = -1
    it = 0
    while True:
        Y1 = Y + dY
        for i in range(n):
            q1[i] = q[i] + dq[i]
            qbar[i] = q[i] + 0.5 * dq[i]
        e1 = point_basis(Y1, s, span_start, h, n_el, n_spans, qt, qs, ct, cs, vals1)
        field_values(vals1, e1, el_dofs, q1, F1f)
        field_values(vals1, e1, el_dofs, qbar, Fb1)
        field_values(vals0, e0, el_dofs, qbar, Fb0)
        g1, g2 = contact_position(F1f, alpha, beta, Rbar, so)
        lam1 = k * (Y1 + g1 - y1 - dt * vy1) - F1
        lam2 = k * (Rbar + g2 - y2 - dt * vy2) - F2
        G1Y, G2Y = discrete_derivative(Y, Y1, vals0, e0, vals1, e1, el_dofs, F0, F1f,
                                       Fb0, Fb1, alpha, beta, Rbar, so, dY_small, c1, c2)
        if conv or it >= max_it:
            break
        band_matvec(A_band, dq, tmp)
        for i in range(n):
            rq[i] = -(tmp[i] - bn[i] + c1[i] * lam1 + c2[i] * lam2)
        rY = kI * (dY - dt * vY) - TR + G1Y * lam1 + G2Y * lam2
        if it == 0:
            # the Jacobian of the predictor serves the whole step (chord Newton): later
            # iterations cost one banded solve each
            J1Y, J2Y = contact_jacobian(F1f, vals1, e1, el_dofs, alpha, beta, Rbar, so,
                                        J1q, J2q)
            for i in range(n):
                U1[i] = k * c1[i]
                U2[i] = k * c2[i]
                fY[i] = k * (c1[i] * J1Y + c2[i] * J2Y)
                eY[i] = k * (G1Y * J1q[i] + G2Y * J2q[i])
            # the multipliers act through shape functions that move with Y1 (geometric terms)
            scatter(fY, vals1[1], e1, el_dofs, 0.5 * lam1 * alpha)
            scatter(fY, vals1[5], e1, el_dofs, 0.5 * lam1 * beta)
            scatter(fY, vals1[4], e1, el_dofs, 0.5 * lam2)
            if abs(dY) >= dY_small:
                w = 0.5 / dY
                scatter(eY, vals1[0], e1, el_dofs, w * lam1 * alpha)
                scatter(eY, vals0[0], e0, el_dofs, -w * lam1 * alpha)
                scatter(eY, vals1[4], e1, el_dofs, w * lam1 * beta)
                scatter(eY, vals0[4], e0, el_dofs, -w * lam1 * beta)
                scatter(eY, vals1[3], e1, el_dofs, w * lam2)
                scatter(eY, vals0[3], e0, el_dofs, -w * lam2)
            aY = kI + k * (G1Y * J1Y + G2Y * J2Y)
        dYc = bordered_solve(LA, M > 0.0, U1, U2, J1q, J2q, Z1, Z2, fY, eY, aY, -rY,
                             rq, z, wf, not prescribed, Gw, it > 0)
        dqmax = 0.0
        for i in range(n):
            dq[i] += z[i]
            dqmax = max(dqmax, abs(z[i]))
        dY += dYc
        it += 1
        if not (np.isfinite(dYc) and np.isfinite(dqmax)):
            return False, it, e1, dY, lam1, lam2, G1Y, G2Y
        conv = abs(dYc) <= tol * Y_scale and dqmax <= tol * q_scale
    return conv, it, e1, dY, lam1, lam2, G1Y, G2Y


@jit
def project_velocities(vY, vq, vy1, vy2, J1Y, J2Y, J1q, J2q, prescribed, v0, M, Iy, M_band,
                       LM, rq, U1, U2, fY, Z1, Z2, wf, z, dv):
    """D-orthogonal projection of the velocities onto those the kinematics ``J`` allows.

    Solves ``M_J x_dot+ = W^T D w-`` (formulation note, Sec. 3) with
    ``M_J = M J1^T J1 + M J2^T J2 + diag(Iy, M_b)``; under prescribed motion ``Ydot`` stays
    ``v0`` and only ``qdot`` is projected. ``vq`` is updated in place. Returns
    ``(vY, vy1, vy2, carnot, drive)``: the Carnot loss ``1/2 |w+ - w-|_D^2 >= 0`` and the work
    of the drive's impulse (prescribed motion; zero otherwise).
    """
    n = vq.shape[0]
    Gw = np.zeros(6)
    band_matvec(M_band, vq, rq)
    for i in range(n):
        dv[i] = vq[i]
        rq[i] += M * (J1q[i] * vy1 + J2q[i] * vy2)
        U1[i] = M * J1q[i]
        U2[i] = M * J2q[i]
        fY[i] = M * (J1q[i] * J1Y + J2q[i] * J2Y)
    if prescribed:
        for i in range(n):
            rq[i] -= fY[i] * v0
        bordered_solve(LM, M > 0.0, U1, U2, J1q, J2q, Z1, Z2, fY, fY, 0.0, 0.0, rq, z, wf,
                       False, Gw, False)
        vYn = v0
    else:
        aY = Iy + M * (J1Y * J1Y + J2Y * J2Y)
        b1 = Iy * vY + M * (J1Y * vy1 + J2Y * vy2)
        vYn = bordered_solve(LM, M > 0.0, U1, U2, J1q, J2q, Z1, Z2, fY, fY, aY, b1, rq, z,
                             wf, True, Gw, False)
    for i in range(n):
        vq[i] = z[i]
        dv[i] -= z[i]  # old minus new
    vy1n = J1Y * vYn + J1q @ vq
    vy2n = J2Y * vYn + J2q @ vq
    band_matvec(M_band, dv, wf)
    dKb = -(vq @ wf) - 0.5 * (dv @ wf)  # 1/2 vq+ M vq+ - 1/2 vq- M vq-
    carnot = 0.5 * (M * ((vy1n - vy1)**2 + (vy2n - vy2)**2) + Iy * (vYn - vY)**2
                    + (dv @ wf))
    drive = 0.0
    if prescribed:
        dKv = 0.5 * (M * (vy1n**2 + vy2n**2 - vy1**2 - vy2**2) + Iy * (vYn**2 - vY**2))
        drive = dKv + dKb + carnot
    return vYn, vy1n, vy2n, carnot, drive
