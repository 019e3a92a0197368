"""One time step of a train (Newton on the contact multipliers) and the velocity projection
at a change of kinematics.

The step is the constrained midpoint rule of :mod:`vsi.core.integrator`, block by block. With
``k2 = 2 / dt^2``, block ``k``'s multipliers follow from its position at the end of the step,

    lam1_k = k2 M_k (y1_k' - y1_k - dt ydot1_k) - F1_k,
    lam2_k = k2 M_k (y2_k' - y2_k - dt ydot2_k) - F2_k - f_k,

where ``f_k`` is the suspension's force on the block over the step, ``k_k (z_bar - y2_bar - e_k)
+ c_k (dz - dy2_k) / dt``. The sprung mass's own midpoint equation ``k2 m_k (dz - dt zdot)
= Fs_k - f_k`` is linear in ``dz`` and is eliminated: ``f_k`` becomes affine in ``dy2_k``
(slope ``-a b / (a + b)``, ``a = k_k / 2 + c_k / dt``, ``b = k2 m_k``), so a sprung block is a
block with a stiffer vertical "inertia". The structure is linear,

    A dq = 2/dt M_b qdot - K q - sum_k cbar_k^T lam_k,     cbar_k = (c_k(S_k0) + c_k(S_k1)) / 2,

and the nominal motion's row is ``k2 I_Y (dY - dt Ydot) - sum T_k/R_k + sum_k G_kY . lam_k = 0``
with the discrete derivative ``G_kY`` of :mod:`vsi.core.kinematics` (``I_Y``: rotary inertias
and sprung masses, which move with ``Ydot``). Blocks without a mass or a suspension have
``lam_k = -F_k``; blocks on the rigid approach or departure only add their mass to the ``Y``
row. Newton runs on ``u = (dY, lam of the blocks with inertia on the guideway)``: each
iteration is one banded solve for ``dq`` and the fields at every block; the Jacobian, formed
once per step (chord Newton: a Jacobian kept from the step before, whose blocks have moved on
by a 128th of an element, was measured to need twice the iterations; the system is so nearly
linear that a fresh Jacobian converges in one correction, a stale one at the rate of its
error), needs the structure's compliance ``c_k^T A^{-1} cbar_j``: a
few products with ``A^{-1}`` kept on the elements under the train (:mod:`vsi.core.window`),
or one banded solve per unknown where that window does not serve the step. The energy
identity of the midpoint rule holds block by block, so the discrete energy balance closes to
the Newton tolerance (the suspensions' springs are quadratic, so their midpoint force is
their exact discrete gradient).

On a track with a profile every block with inertia rides it (formulation note, Sec. 7):
``y2_k`` gains ``r(S_k)``, ``G_kY`` its secant over the step, on the guideway and off it.
:func:`ride_predict` evaluates the profile's table under every block at Newton's first
iterate, once a step, and the later iterates carry it by its Taylor series (:func:`ride_at`).
Off the guideway ``lam2_k`` is an explicit function of ``dY`` (as a ``magnet_c``'s
``lam1``) and enters the ``Y`` row alone (:func:`_rigid_ground_row`). Their ``lam2`` and
``G2Y`` are not kept in ``st`` (no force is recorded off the guideway): the multipliers a
block brings onto the guideway, Newton's first guess there, are those of a smooth track, so
that a profile of zero elevation gives a smooth track's numbers bit for bit.
"""

import numpy as np

from ._jit import hold, jit, jit_inline
from .banded import U, band_matvec, band_solve, band_solve_split
from .blocks import (block_fields, contact_functions, contact_rows, end_fields_dots,
                     has_inertia, locate_block, scatter, scatter_step, slopes)
from .dense import lu_factor, lu_solve
from .profile import profile_at
from .window import G_HI, G_LO
from .layout import (S_G1, S_G1Y, S_G2, S_G2Y, S_L1, S_L2, S_R, S_RS, S_VY1, S_VY2,
                     S_VZ, S_Z, T_F1OFF, T_IY, T_RDY0, T_RKY, T_RP,
                     T_MOFF, T_SM, T_TR, WIN_FIRST, WIN_LAST, WIN_ON, X_DQ, X_KQ, X_MV,
                     X_Q1, X_QBAR, X_RHS)


# the round-off of a block's position relative to the structure's deflection scale
ROUND = 16.0 * np.finfo(np.float64).eps


@jit
def suspension(bp, st, k, dt):
    """The sprung mass eliminated from block ``k``'s vertical equation over a step ``dt``:
    ``(s_K, s_0, a, b)`` with the suspension's force on the block ``f = s_0 - s_K dy2`` and
    ``dz = (b dt zdot + Fs + a dy2 - f0) / (a + b)``, ``f0 = k (z - y2) + Fs`` (zeros for an
    unsprung block)."""
    kk = bp[k].k_s
    sK = s0 = a = b = 0.0
    if kk > 0.0:
        a = 0.5 * kk + bp[k].c_s / dt
        b = 2.0 * bp[k].m_s / dt**2
        f0 = kk * (st[k, S_Z] - st[k, S_G2]) + bp[k].F_s
        s0 = f0 + a * (b * dt * st[k, S_VZ] + bp[k].F_s - f0) / (a + b)
        sK = a * b / (a + b)
    hold(bp, st)
    return sK, s0, a, b


@jit
def train_newton(dt, Y, vY, q, LA, lo, mid, hi, bp, bs, Vb, eb, Fb, st, span_start, h, prof,
                 table, el_dofs, X, Z, Sw, wel, act, Jm, piv, du, rng, tot, run):
    """Newton iterations of one step from ``(Y, vY, q)`` and the blocks' state ``st``.

    ``LA``: the banded factor of the step's matrix on the DOF block ``[lo, hi)`` (split at
    ``mid``). ``X``: the structural vectors (rows ``X_*`` of :mod:`vsi.core.layout`; ``M_b
    qdot`` and ``K q`` given). Work arrays: ``Z`` (``2 n_blocks`` rows: the columns ``A^{-1}
    cbar_j``), ``Sw``, ``wel`` (the compliance window, :mod:`vsi.core.window`, where the time
    loop has set it on), ``act`` (:func:`_unknowns`), ``Jm``, ``piv``, ``du`` (the dense
    Jacobian, its pivots, the residuals then the corrections); ``rng``, ``tot``: the blocks on
    the guideway and the totals (``T_*``: the blocks on rigid ground enter only through them).
    On a profile (``run.profiled``, ``prof``; module docstring) :func:`ride_predict` has set
    the first iterate.

    Converged when the last corrections of ``dY`` and of the multipliers are below ``tol``
    times their scales; the state is then evaluated once more, at the corrected values (the
    ``Y`` row's residual is ``2 I_Y / dt^2`` times the correction, which only that evaluation
    makes small enough for the energy balance). On return ``X[X_DQ]`` holds ``dq``, ``Vb[:,
    1]``, ``eb[:, 1]``, ``Fb[:, 1..3]`` the end of the step, ``st[:, S_L*]`` the multipliers
    and ``st[:, S_G*Y]`` the discrete derivatives. Returns ``(converged, corrections, dY,
    P)``, ``P`` the drive force of prescribed motion (the ``Y`` row's residual).
    """
    prescribed, ride, n_el, p_inv = run.prescribed, run.profiled, run.n_el, 1.0 / run.prof_ds
    tol, max_it = run.newton_tol, run.newton_max_iter
    Y_scale, L_scale, q_scale = run.Y_scale, run.load_scale, run.q_scale
    k2 = 2.0 / dt**2
    c_v = 2.0 / dt
    dY_small = 1e-9 * Y_scale
    # the Y row's own inertia (rotary inertias, sprung masses and the masses of the blocks on
    # rigid ground, whose ydot1 = Ydot) and forces
    k_lo, k_hi = rng[0], rng[1]
    kI = k2 * (tot[T_IY] + tot[T_SM] + tot[T_MOFF])
    FY = tot[T_TR] + tot[T_F1OFF]
    o = 0 if prescribed else 1
    m, nu = _unknowns(bp, k_lo, k_hi, o, act)
    dY = run.v0 * dt if prescribed else vY * dt
    conv = False
    it = 0
    P = 0.0
    while True:
        Y1 = Y + dY
        d = dY - tot[T_RDY0]  # on a profile: past the first iterate (ride_predict)
        RY_off = 0.0
        if ride:
            if abs(d) * p_inv > TAYLOR:
                conv = False  # moved too far for the profile's series: halve the step
                break
            RY_off = _rigid_ground_row(d, dY, dY_small, tot, Fb, st, k_lo, k_hi)
        # the structure's increment under the current multipliers
        for i in range(lo, hi):
            X[X_RHS, i] = c_v * X[X_MV, i] - X[X_KQ, i]
        for k in range(k_lo, k_hi):
            if it == 0 or not prescribed:  # prescribed: Y1, and the blocks' points, fixed
                locate_block(Y1, k, 1, bp, bs, Vb, eb, span_start, h, n_el, table)
            l1, l2 = _multipliers(bp, st, k)
            scatter_step(X, X_RHS, Vb, k, eb, el_dofs, -0.5 * l1, -0.5 * l2, bp)
        band_solve_split(LA, X[X_RHS], X[X_DQ], lo, mid, hi)
        for i in range(lo, hi):
            X[X_Q1, i] = q[i] + X[X_DQ, i]
            X[X_QBAR, i] = q[i] + 0.5 * X[X_DQ, i]
        # residuals: the Y row and, for the blocks with inertia, lam(positions) - lam
        RY = kI * (dY - dt * vY) - FY
        kY = kI
        a = 0
        for k in range(k_lo, k_hi):
            # the fields at the end of the step (Fb[k, 1]) and G_kY: the secant of c_k(S) .
            # q_bar over the step (written out: as a helper, even a leaf with one exit, it
            # cost 8 % of a step with ten blocks, benchmarks/ab.py --min), or its midpoint
            # derivative where the step hardly moves
            if abs(dY) >= dY_small:
                g1a, g2a, g1b, g2b = end_fields_dots(k, Vb, eb, el_dofs, X, X_Q1, X_QBAR, Fb,
                                                     bp)
                G1Y, G2Y = 1.0 + (g1b - g1a) / dY, (g2b - g2a) / dY
            else:
                G1Y, G2Y = _midpoint_slopes(k, Vb, eb, el_dofs, X, Fb, bp)
            r1 = 0.0
            if ride and has_inertia(bp, k):  # the profile's secant (ride_predict)
                r1, rs1 = ride_at(Fb, k, d)
                G2Y += ((r1 - Fb[k, 4, R_0]) / dY if abs(dY) >= dY_small
                        else 0.5 * (st[k, S_RS] + rs1))
            st[k, S_G1Y] = G1Y
            st[k, S_G2Y] = G2Y
            if has_inertia(bp, k):
                g1, g2 = contact_functions(Fb, k, 1, bp)
                g2 += r1  # the profile (0 on a smooth track)
                kM = k2 * bp[k].M
                sK, s0, _, _ = suspension(bp, st, k, dt)
                # the multipliers the block's position asks for (its midpoint equations)
                r1 = kM * (dY + g1 - st[k, S_G1] - dt * st[k, S_VY1]) - bp[k].F1
                r2 = (kM + sK) * (g2 - st[k, S_G2]) - kM * dt * st[k, S_VY2] - bp[k].F2 - s0
                c1, c2 = act[a, 1], act[a, 2]
                if c1 < 0:
                    # no contact along the guideway (c1 = 0): lam1 acts on Y alone, as the
                    # explicit function of dY above, and adds its stiffness to the Y row
                    st[k, S_L1] = r1
                    kY += kM * G1Y
                else:
                    du[c1] = r1 - st[k, S_L1]
                du[c2] = r2 - st[k, S_L2]
                a += 1
            l1, l2 = _multipliers(bp, st, k)
            RY += G1Y * l1 + G2Y * l2
        RY += RY_off
        if it == 0:
            kY += tot[T_RKY]
        if prescribed:
            P = RY
        else:
            du[0] = RY
        if nu == 0:
            conv = True
            break
        if conv or it >= max_it:
            break
        if it == 0:
            _jacobian(dt, kY, m, o, act, bp, bs, Vb, eb, Fb, st, el_dofs, LA, lo, mid, hi, Z,
                      Sw, wel, Jm, ride)
            if not lu_factor(Jm, nu, piv):
                conv = False
                break
        ok, dYc, big_l = _correction(du, nu, Jm, piv, act, m, bp, st, dt, tol * L_scale,
                                     q_scale, prescribed)
        if not ok:
            conv = False
            break
        dY += dYc
        it += 1
        conv = abs(dYc) <= tol * Y_scale and big_l <= 1.0
    # one exit, where every array dies (vsi.core._jit)
    hold(q, LA, bp, bs, Vb, eb, Fb, st, span_start, h, prof, table, el_dofs, X, Z, Sw, wel, act,
         Jm, piv, du, rng, tot, run)
    return conv, it, dY, P


# the profile's numbers of block k over a step, in its scratch row Fb[k, 4] (free while Newton
# runs: the projections alone use it): the suspension-eliminated stiffness K and offset B of
# lam2 = K r1 - B (off the guideway; K = 0: a massless block, which does not ride), r at the
# start, and r, r', r'' at the end of the step as Newton's first iterate puts it
R_K, R_B, R_0, R_1, R_S1, R_SS1 = range(6)
#: Newton's iterates move the blocks' contact points from the first by far less than a cell of
#: the profile: there the profile at the blocks is its Taylor series to the curvature about the
#: first iterate (:func:`ride_predict`). Its remainder, the cubic coefficient times d^3 in
#: cell units, is at most about 1e-9 of a cell's cubic term at d = 1e-3 cells: 3e-16 m on an
#: FRA class 5 profile, 1e-14 m on a 1 cm harmonic of 1 m (1e-12 of its amplitude). The
#: energy identity does not depend on it (the same r1 is used everywhere). An iterate that
#: moves further fails the step, which is then halved.
TAYLOR = 1e-3


@jit
def ride_predict(Y, dY, dt, bp, st, Fb, prof, s0, inv_ds, k_lo, k_hi):
    """Every block with inertia on a track with a profile (``prof``, cells of ``1 / inv_ds``
    from ``s0``, :mod:`vsi.core.profile`), at Newton's first iterate ``dY`` of a step of
    ``dt`` from ``Y``: the row ``Fb[k, 4]`` (layout ``R_*``), from the table. Returns the ``Y``
    row's stiffness there from the blocks on the rigid approach or departure, where ``y2_k =
    r(S_k)`` and ``lam2_k = K r1 - B`` with ``K = 2 M / dt^2 + s_K``, ``B = K r0 + 2 M / dt
    ydot2 + F2 + s_0`` (the suspension eliminated as on the guideway, :func:`suspension`),
    ``K G2Y r'``, and the coefficients ``P0 .. P4`` of their part of its residual at any
    later iterate ``d`` past this one, ``sum_k G2Y lam2 = P(d) / (dY + d)``: with the Taylor
    series ``r1 = r + s d + w d^2 / 2`` (:func:`ride_at`), ``(r1 - r0) lam2`` is a
    polynomial of degree four in ``d``, and so is its sum. Returns ``(kY, P0, .., P4)``.

    Called by the time loop before :func:`train_newton`, which carries the profile to its
    later iterates by that series (a table look-up costs 5 to 7 ns a block, and most of a
    long train is off a short guideway: the sum is then one polynomial, whatever the train's
    length). The look-up is :func:`vsi.core.profile.profile_at`. A leaf with one exit."""
    k2 = 2.0 / dt**2
    Y1 = Y + dY
    inv_dY = 1.0 / dY if dY != 0.0 else 0.0
    kY = P0 = P1 = P2 = P3 = P4 = 0.0
    for k in range(bp.shape[0]):
        M, kk = bp[k].M, bp[k].k_s
        K = B = 0.0
        if M > 0.0 or kk > 0.0:
            sK = s_0 = 0.0
            if kk > 0.0:
                sK, s_0, _, _ = suspension(bp, st, k, dt)
            kM = k2 * M
            K = kM + sK
            B = K * st[k, S_G2] + kM * dt * st[k, S_VY2] + bp[k].F2 + s_0
            r1, rs1, w = profile_at(Y1 - bp[k].pos, prof, s0, inv_ds)
            Fb[k, 4, R_1] = r1
            Fb[k, 4, R_S1] = rs1
            Fb[k, 4, R_SS1] = w
            if not k_lo <= k < k_hi:
                a = r1 - st[k, S_R]
                kY += K * a * inv_dY * rs1
                v0 = K * r1 - B
                aKv = a * K + v0
                P0 += a * v0
                P1 += rs1 * aKv
                P2 += K * rs1 * rs1 + 0.5 * w * aKv
                P3 += K * rs1 * w
                P4 += 0.25 * K * w * w
        Fb[k, 4, R_K] = K
        Fb[k, 4, R_B] = B
        Fb[k, 4, R_0] = st[k, S_R]
    hold(bp, st, Fb, prof)
    return kY, P0, P1, P2, P3, P4


@jit_inline
def ride_at(Fb, k, d):
    """``(r, r')`` under block ``k`` at the iterate ``d`` past Newton's first: the Taylor
    series of :func:`ride_predict`'s row ``Fb[k, 4]``."""
    rs, rss = Fb[k, 4, R_S1], Fb[k, 4, R_SS1]
    return Fb[k, 4, R_1] + d * (rs + 0.5 * d * rss), rs + d * rss


@jit
def _midpoint_slopes(k, Vb, eb, el_dofs, X, Fb, bp):
    """``(G1Y, G2Y)`` of block ``k`` where the step hardly moves: the midpoint derivative of
    its contact functions with ``q_bar`` (the fields in rows 2 and 3 of ``Fb``; row 1, the
    end of the step with ``q1``, too). A leaf."""
    block_fields(k, 1, Vb, eb, el_dofs, X, X_Q1, Fb, 1)
    block_fields(k, 0, Vb, eb, el_dofs, X, X_QBAR, Fb, 2)
    block_fields(k, 1, Vb, eb, el_dofs, X, X_QBAR, Fb, 3)
    s1a, s2a = slopes(Fb, k, 2, bp)
    s1b, s2b = slopes(Fb, k, 3, bp)
    hold(Vb, eb, el_dofs, X, Fb, bp)
    return 0.5 * (s1a + s1b), 0.5 * (s2a + s2b)


@jit
def _rigid_ground_row(d, dY, dY_small, tot, Fb, st, k_lo, k_hi):
    """The ``Y`` row's residual from the blocks on rigid ground of a track with a profile at
    the iterate ``d`` past Newton's first (:func:`ride_predict`): its polynomial, or, where
    the step hardly moves (the midpoint derivative), the sum block by block. A leaf."""
    if abs(dY) >= dY_small:
        RY = (tot[T_RP] + d * (tot[T_RP + 1] + d * (tot[T_RP + 2] + d * (
            tot[T_RP + 3] + d * tot[T_RP + 4])))) / dY
    else:
        RY = 0.0
        for k in range(Fb.shape[0]):
            K = Fb[k, 4, R_K]
            if K == 0.0 or k_lo <= k < k_hi:
                continue
            r1, rs1 = ride_at(Fb, k, d)
            RY += 0.5 * (st[k, S_RS] + rs1) * (K * r1 - Fb[k, 4, R_B])
    hold(tot, Fb, st)
    return RY


@jit
def _correction(du, nu, Jm, piv, act, m, bp, st, dt, tol_l, q_scale, prescribed):
    """Newton's correction from the residuals ``du[:nu]`` and the factored Jacobian ``Jm``
    (``piv``), the multipliers corrected in ``st`` (:func:`_correct`). Returns ``(ok, dYc,
    big_l)``: whether it is finite, the correction of ``dY`` (0 prescribed) and the largest
    of the multipliers' relative to the tolerance (:func:`_correction_size`). A leaf."""
    for j in range(nu):
        du[j] = -du[j]
    lu_solve(Jm, nu, piv, du)
    dYc = 0.0 if prescribed else du[0]
    big_l = _correction_size(du, act, m, bp, st, dt, tol_l, q_scale)
    ok = np.isfinite(dYc) and np.isfinite(big_l)
    if ok:
        _correct(du, act, m, st)
    hold(du, Jm, piv, act, bp, st)
    return ok, dYc, big_l


@jit
def _correction_size(du, act, m, bp, st, dt, tol_l, q_scale):
    """The largest correction of a multiplier (the ``m`` blocks of ``act``, corrections in
    ``du``) relative to what counts as converged: ``tol_l`` (N, the tolerance times the load
    scale) or the round-off of its residual, a few ulps of the block's position (``q_scale``,
    m) times its stiffness ``2 M / dt^2`` (with the suspension's, for ``lam2``), which only
    small halved steps reach. At most 1: converged. A leaf with one exit."""
    k2 = 2.0 / dt**2
    big_l = 0.0
    for a in range(m):
        k = act[a, 0]
        sK, _, _, _ = suspension(bp, st, k, dt)
        kM = k2 * bp[k].M
        if act[a, 1] >= 0:
            big_l = max(big_l, abs(du[act[a, 1]]) / (tol_l + ROUND * kM * q_scale))
        big_l = max(big_l, abs(du[act[a, 2]]) / (tol_l + ROUND * (kM + sK) * q_scale))
    hold(du, act, bp, st)
    return big_l


@jit
def _correct(du, act, m, st):
    """The multipliers of the ``m`` blocks of ``act`` (rows ``S_L1``, ``S_L2`` of ``st``)
    corrected by ``du``. A leaf with one exit."""
    for a in range(m):
        k = act[a, 0]
        if act[a, 1] >= 0:
            st[k, S_L1] += du[act[a, 1]]
        st[k, S_L2] += du[act[a, 2]]
    hold(du, act, st)


@jit
def _unknowns(bp, k_lo, k_hi, o, act):
    """The unknowns of a step after ``dY`` (``o = 1`` under free motion, 0 prescribed): for
    each block with inertia on the guideway, ``act[a] = (k, column of lam1 or -1, column of
    lam2)``. A block whose contact does not move the structure along the guideway (``c1 =
    0``: ``magnet_c``) has no ``lam1`` unknown: its ``lam1`` is an explicit function of
    ``dY``. Returns ``(m, nu)``: the number of such blocks and of unknowns."""
    m = 0
    nu = o
    for k in range(k_lo, k_hi):
        if has_inertia(bp, k):
            act[m, 0] = k
            if bp[k].alpha == 0.0 and bp[k].beta == 0.0:
                act[m, 1] = -1
            else:
                act[m, 1] = nu
                nu += 1
            act[m, 2] = nu
            nu += 1
            m += 1
    hold(bp, act)
    return m, nu


@jit
def _multipliers(bp, st, k):
    # the multipliers block k's contact exerts on the structure: unknowns where it has
    # inertia, its applied forces otherwise (a massless moving force)
    l1, l2 = -bp[k].F1, -bp[k].F2
    if has_inertia(bp, k):
        l1, l2 = st[k, S_L1], st[k, S_L2]
    hold(bp, st)
    return l1, l2


@jit
def _jacobian(dt, kY, m, o, act, bp, bs, Vb, eb, Fb, st, el_dofs, LA, lo, mid, hi, Z, Sw, wel,
              Jm, ride):
    """The chord Jacobian of :func:`train_newton` in ``Jm[:nu, :nu]``.

    Rows and columns: the ``Y`` row (free motion; ``kY`` its stiffness), then the unknown
    multipliers of the active blocks (``act``, :func:`_unknowns`). The geometric terms (the
    multipliers times the change of the shape functions with ``Y``) are left out: they are
    ``O(lam dt^2 / (M h))`` against the inertia and only slow the convergence a little.
    The compliance columns ``A^{-1} cbar_j`` come from the window ``S`` where it serves the
    step (:mod:`vsi.core.window`; in the window's indices), else from banded solves. On a
    track with a profile (``ride``) a block's slope gains the profile's.
    """
    k2 = 2.0 / dt**2
    nu = o
    for a in range(m):
        nu = act[a, 2] + 1
    for i in range(nu):
        for j in range(nu):
            Jm[i, j] = 0.0
    n_el = el_dofs.shape[0]
    # the window serves the step if it is this factor's and holds every block's element
    on = wel[n_el, WIN_ON] == 1
    for a in range(m):
        for iv in range(2):
            e = eb[act[a, 0], iv]
            on = on and wel[n_el, WIN_FIRST] <= e <= wel[n_el, WIN_LAST]
    wr = Sw.shape[0] - 1  # the work row
    # the window's DOFs the rows below read (those of the blocks' elements at the end of the
    # step): a range, as the window numbers its DOFs element by element; the columns are
    # formed on it alone (the window reaches MARGIN elements ahead of the blocks)
    i_lo, i_hi = U(Sw.shape[1]), U(0)
    if on:
        for a in range(m):
            e = eb[act[a, 0], 1]
            for jj in range(10):
                b = wel[e, jj]
                if b >= 0:
                    i_lo = min(i_lo, U(b))
                    i_hi = max(i_hi, U(b) + U(1))
    # compliance columns A^{-1} cbar_j of each unknown multiplier, in Z[column - o]
    for a in range(m):
        j = act[a, 0]
        for comp in range(2):
            col = act[a, 1 + comp]
            if col < 0:
                continue
            r = col - o
            w1 = 0.5 if comp == 0 else 0.0
            if on:
                # cbar_j in the window's indices, then S cbar_j over its nonzeros (the DOFs of
                # the block's one or two elements; each is cleared once taken)
                scatter(Sw, wr, Vb, j, 0, eb, wel, w1, 0.5 - w1, bp)
                scatter(Sw, wr, Vb, j, 1, eb, wel, w1, 0.5 - w1, bp)
                # the column on the group of the block's span alone (a chain's span, or the
                # whole window; vsi.core.window): read only there, by the blocks of the group
                g0, g1 = U(wel[eb[j, 1], G_LO]), U(wel[eb[j, 1], G_HI])
                g0, g1 = max(g0, i_lo), min(g1, i_hi)
                for i in range(g0, g1):
                    Z[r, i] = 0.0
                for iv in range(2):
                    e = eb[j, iv]
                    for jj in range(10):
                        b = wel[e, jj]
                        if b < 0 or Sw[wr, b] == 0.0:
                            continue
                        w = Sw[wr, b]
                        Sw[wr, b] = 0.0
                        for i in range(g0, g1):
                            Z[r, i] += w * Sw[b, i]
            else:
                for i in range(lo, hi):
                    Z[r, i] = 0.0
                scatter(Z, r, Vb, j, 0, eb, el_dofs, w1, 0.5 - w1, bp)
                scatter(Z, r, Vb, j, 1, eb, el_dofs, w1, 0.5 - w1, bp)
                band_solve_split(LA, Z[r], Z[r], lo, mid, hi)
    if o == 1:
        Jm[0, 0] = kY
    for a in range(m):
        k = act[a, 0]
        c1, c2 = act[a, 1], act[a, 2]
        kM = k2 * bp[k].M
        sK, _, _, _ = suspension(bp, st, k, dt)
        J1Y, J2Y = slopes(Fb, k, 1, bp)
        if ride:  # the profile's slope at the first iterate (ride_predict)
            J2Y += Fb[k, 4, R_S1]
        if o == 1:
            Jm[0, c2] = st[k, S_G2Y]
            Jm[c2, 0] = (kM + sK) * J2Y
            if c1 >= 0:
                Jm[0, c1] = st[k, S_G1Y]
                Jm[c1, 0] = kM * J1Y
        # the block's rows of the compliance block, from the columns in Z: with the window,
        # those of the unknowns of its group's blocks (consecutive: blocks move in order)
        if on:
            r_lo, r_hi = _group_columns(a, m, act, eb, wel)
            contact_rows(Jm, c1, c2, -kM, -(kM + sK), Vb, k, 1, eb, wel, Z, r_hi - o, o, bp,
                         r_lo - o)
        else:
            contact_rows(Jm, c1, c2, -kM, -(kM + sK), Vb, k, 1, eb, el_dofs, Z, nu - o, o, bp)
        if c1 >= 0:
            Jm[c1, c1] -= 1.0
        Jm[c2, c2] -= 1.0
    hold(act, bp, bs, Vb, eb, Fb, st, el_dofs, LA, Z, Sw, wel, Jm)


@jit
def _group_columns(a, m, act, eb, wel):
    """The columns ``[r_lo, r_hi)`` of the unknowns whose blocks stand on the window group of
    active block ``a``'s (:mod:`vsi.core.window`): the others' compliance columns vanish on
    it."""
    g = wel[eb[act[a, 0], 1], G_LO]
    a0 = a1 = a
    while a0 > 0 and wel[eb[act[a0 - 1, 0], 1], G_LO] == g:
        a0 -= 1
    while a1 < m - 1 and wel[eb[act[a1 + 1, 0], 1], G_LO] == g:
        a1 += 1
    r_lo = act[a0, 1] if act[a0, 1] >= 0 else act[a0, 2]
    hold(act, eb, wel)
    return r_lo, act[a1, 2] + 1


@jit
def project_train(vY, vq, bp, bs, n_spans, Vb, eb, Fb, st, el_dofs, M_band, LM, lo, hi,
                  prescribed, v0, W, Gm, share):
    """D-orthogonal projection of the velocities onto those the current kinematics allow
    (formulation note, Secs. 3 and 6): ``M_J xdot+ = W^T D w-`` for ``x = (Y, q)``.

    ``M_J = M_b + sum_k M_k J_kq^T J_kq`` with a border for ``Y``, over the blocks with a mass
    on the guideway (``Vb[:, 0]``, ``Fb[:, 0]``: their kinematics); ``I_Y`` holds the rotary
    inertias, the sprung masses (whose vertical motion is not constrained) and the masses of
    the blocks on rigid ground. Solved with the banded factor ``LM`` of ``M_b`` on ``[lo,
    hi)``, a Woodbury update of rank ``2 n_on`` (capacitance matrix ``Gm``) and a Schur
    complement on ``Y``; under prescribed motion ``Ydot`` stays ``v0``. ``W``: ``4 n_blocks +
    3`` work rows. ``vq`` and the blocks' velocities ``st[:, S_VY*]`` are updated in place;
    ``share[k]``: block ``k``'s own part of the loss, ``1/2 M_k |dydot_k|^2 + 1/2 (I_k/R_k^2 +
    m_k) dYdot^2``. Returns ``(vY+, carnot, drive)``: the whole Carnot loss ``1/2 |w+ -
    w-|_D^2`` (the structure's part included) and the drive impulse's work (prescribed).
    """
    n_blk = bp.shape[0]
    r, IY, AY, bY = _woodbury_columns(vY, bp, bs, n_spans, Vb, eb, Fb, st, el_dofs, lo, hi, W)
    # rows: [0, r) u_i, [r, 2r) M_b^-1 u_i, 2r: b_q, 2r + 1: w, 2r + 2: B^-1 f
    ib, iw, i_f = 2 * r, 2 * r + 1, 2 * r + 2
    for i in range(r):
        band_solve(LM, W[i], W[r + i], lo, hi)
    band_matvec(M_band, vq, W[ib], lo, hi)
    a_vec = np.zeros(r)
    rr = 0
    for k in range(n_blk):
        if not (bp[k].M > 0.0 and 0 <= bs[k] < n_spans):
            continue
        J1Y, J2Y = slopes(Fb, k, 0, bp)
        J2Y += st[k, S_RS]  # the profile's slope (0 on a smooth track)
        sq = np.sqrt(bp[k].M)
        a_vec[rr] = sq * J1Y
        a_vec[rr + 1] = sq * J2Y
        # b_q += M_k c_k^T ydot_k = sum_p sqrt(M_k) ydot_k^p u_i
        for i in range(lo, hi):
            W[ib, i] += sq * (st[k, S_VY1] * W[rr, i] + st[k, S_VY2] * W[rr + 1, i])
        rr += 2
    piv = np.empty(r, dtype=np.int64)
    for i in range(r):
        for j in range(r):
            Gm[i, j] = _dot(W, i, r + j, lo, hi) + (1.0 if i == j else 0.0)
    if r > 0 and not lu_factor(Gm, r, piv):
        return np.nan, np.nan, np.nan
    # w = B^-1 b_q and B^-1 f = M^-1 U G^-1 a
    band_solve(LM, W[ib], W[iw], lo, hi)
    t = np.zeros(r)
    for i in range(r):
        t[i] = _dot(W, i, iw, lo, hi)
    lu_solve(Gm, r, piv, t)
    g = a_vec.copy()
    lu_solve(Gm, r, piv, g)
    for x in range(lo, hi):
        s_w = W[iw, x]
        s_f = 0.0
        for i in range(r):
            s_w -= W[r + i, x] * t[i]
            s_f += W[r + i, x] * g[i]
        W[iw, x] = s_w
        W[i_f, x] = s_f
    if prescribed:
        vYn = v0
    else:
        fw = 0.0
        fBf = 0.0
        for i in range(r):
            fw += a_vec[i] * _dot(W, i, iw, lo, hi)
            fBf += a_vec[i] * _dot(W, i, i_f, lo, hi)
        vYn = (bY - fw) / (AY - fBf)
    # the new velocities, the loss and the drive's work
    dK = 0.5 * IY * (vYn * vYn - vY * vY)
    carnot = 0.5 * IY * (vYn - vY) ** 2
    for x in range(lo, hi):
        vn = W[iw, x] - vYn * W[i_f, x]
        W[ib, x] = vq[x] - vn  # old minus new
        vq[x] = vn
    band_matvec(M_band, W[ib], W[iw], lo, hi)
    dMd = _dot(W, ib, iw, lo, hi)
    vMv = 0.0
    for x in range(lo, hi):
        vMv += vq[x] * W[iw, x]
    dK += -vMv - 0.5 * dMd  # 1/2 vq+ M vq+ - 1/2 vq- M vq-
    carnot += 0.5 * dMd
    carnot, dK = _projected_blocks(vY, vYn, vq, bp, bs, n_spans, Vb, eb, Fb, st, el_dofs,
                                   share, carnot, dK)
    drive = dK + carnot if prescribed else 0.0
    return vYn, carnot, drive


@jit
def _woodbury_columns(vY, bp, bs, n_spans, Vb, eb, Fb, st, el_dofs, lo, hi, W):
    """The Woodbury columns ``u_i = sqrt(M_k) c_k^(p)`` of the blocks with a mass on the
    guideway into rows ``0 .. r - 1`` of ``W`` (two per block), and the ``Y`` border of
    :func:`project_train`: ``IY`` (the rotary inertias and sprung masses, kg), ``AY`` (with
    the blocks' masses along their slopes, or whole on rigid ground) and ``bY`` (the
    momentum along ``Y``, N s). Returns ``(r, IY, AY, bY)``."""
    n_blk = bp.shape[0]
    r = 0
    IY = 0.0
    for k in range(n_blk):
        IY += bp[k].Iy + bp[k].m_s
    bY = IY * vY
    AY = IY
    for k in range(n_blk):
        M = bp[k].M
        if not M > 0.0:
            continue
        if not 0 <= bs[k] < n_spans:
            # rigid ground: y1 = Y - p_k, and y2 = r(S_k) on a profile (r' = 0 if smooth)
            rs = st[k, S_RS]
            AY += M * (1.0 + rs * rs)
            bY += M * (st[k, S_VY1] + rs * st[k, S_VY2])
            continue
        J1Y, J2Y = slopes(Fb, k, 0, bp)
        J2Y += st[k, S_RS]
        AY += M * (J1Y * J1Y + J2Y * J2Y)
        bY += M * (J1Y * st[k, S_VY1] + J2Y * st[k, S_VY2])
        sq = np.sqrt(M)
        for comp in range(2):
            for i in range(lo, hi):
                W[r, i] = 0.0
            scatter(W, r, Vb, k, 0, eb, el_dofs, sq if comp == 0 else 0.0,
                    0.0 if comp == 0 else sq, bp)
            r += 1
    return r, IY, AY, bY


@jit
def _projected_blocks(vY, vYn, vq, bp, bs, n_spans, Vb, eb, Fb, st, el_dofs, share, carnot,
                      dK):
    """The blocks' velocities after the projection (``Ydot+ = vYn``, ``qdot+ = vq``): on the
    guideway those the kinematics give, on rigid ground ``(Ydot+, r' Ydot+)`` (``r' = 0`` on a
    smooth track). Adds each block's
    loss to ``carnot`` and its change of kinetic energy to ``dK`` (J), in block order, and
    writes its own part of the loss to ``share[k]`` (:func:`project_train`). Returns
    ``(carnot, dK)``."""
    for k in range(bp.shape[0]):
        M = bp[k].M
        v1o, v2o = st[k, S_VY1], st[k, S_VY2]
        if 0 <= bs[k] < n_spans:
            J1Y, J2Y = slopes(Fb, k, 0, bp)
            block_fields(k, 0, Vb, eb, el_dofs, _row(vq), 0, Fb, 4)
            g1, g2 = contact_functions(Fb, k, 4, bp)
            v1n = J1Y * vYn + g1
            v2n = (J2Y + st[k, S_RS]) * vYn + g2
        else:
            v1n, v2n = vYn, st[k, S_RS] * vYn
        st[k, S_VY1] = v1n
        st[k, S_VY2] = v2n
        own = 0.5 * M * ((v1n - v1o) ** 2 + (v2n - v2o) ** 2)
        carnot += own
        dK += 0.5 * M * (v1n * v1n + v2n * v2n - v1o * v1o - v2o * v2o)
        share[k] = own + 0.5 * (bp[k].Iy + bp[k].m_s) * (vYn - vY) ** 2
    return carnot, dK


@jit
def _row(v):
    return v.reshape((1, v.shape[0]))


@jit
def _dot(W, i, j, lo, hi):
    s = 0.0
    for x in range(lo, hi):
        s += W[i, x] * W[j, x]
    return s
