"""Energy-conserving time integration of the coupled vehicle-guideway system.

The vehicle's position ``y = (y1, y2)`` and the generalised coordinates ``x = (Y, q)`` are
tied by the holonomic constraint ``y = phi(x)`` (:mod:`vsi.core.kinematics`). In these
coordinates every energy is quadratic or linear,

    E = 1/2 M |ydot|^2 + 1/2 (I_w/R^2) Ydot^2 + 1/2 qdot^T M_b qdot + 1/2 q^T K q
        - F . y - (T/R) Y,

and the nonlinearity sits in the constraint alone. One step is the constrained midpoint rule
with a discrete derivative ``G`` of the constraint (Gonzalez, J. Nonlinear Sci. 9, 1999):

    M (v_y1 - v_y0) / dt = F + lam,                      y1 = phi(x1),
    D (v_x1 - v_x0) / dt = -grad V(x_mid) - G^T lam - C v_mid,   x1 - x0 = dt v_mid,

with ``v_mid = (v0 + v1)/2``. Because ``G (x1 - x0) = phi(x1) - phi(x0)`` exactly, the step
changes ``E`` by exactly ``-dt v_mid^T C v_mid`` (plus the drive's work ``P dY`` under
prescribed motion): the discrete energy balance closes to the Newton tolerance at any step
size, and the scheme is second-order accurate and unconditionally stable. ``-lam`` is the
contact force on the guideway at the midpoint of the step.

Eliminating ``y`` and ``lam`` leaves a nonlinear system in ``(Y1, q1)``. The structure is
linear with the banded matrix ``A = (2/dt^2 + a0/dt) M_b + (1/2 + a1/dt) K`` (factored once
per step size), and the contact touches it only on the DOFs of the elements under the
contact point, so Newton runs on ``dY`` and those DOFs alone (:mod:`vsi.core.step`); a step
costs one banded solve and two banded products: time per step is linear in the number of
structural coordinates, with a small constant.

On a chain of simply supported spans the spans do not interact: only the span under the
vehicle is stepped (its DOF block ``span_dofs[s]``). The spans ahead are at rest; a span left
behind keeps, in ``q`` and ``vq``, its state at the instant the vehicle left it, and its
energy enters the ledger as that constant (columns ``H_KBF``, ``H_UBF``) until
:mod:`vsi.core.free_spans` replaces it by the span's free vibration.

The time loop, :func:`integrate`, gives each concern a function: the step matrix for a step
size (:func:`factor_step_matrix`); the step size and its landing on the span end
(:mod:`vsi.core.stepping`, shared with the train kernel); the structure's free response
(:func:`_free_load`); the neighbourhood of the contact point and its block of ``A^-1``
(:func:`_elements_in_reach`, :func:`_refresh_neighbourhood`, :func:`_state_on_neighbourhood`);
the Newton attempts (:func:`vsi.core.step.newton_step`); the acceptance of a step
(:func:`_advance_structure`, :func:`_advance_vehicle`, :func:`_end_becomes_start`); the
checks after it (:func:`_contact_loss`, :func:`status_after_step`); the history
(:func:`_record`, :func:`_record_step`); the change of span (:func:`_next_block`,
:func:`_change_span`) and the run's info vector (:func:`_finish_info`). The energy ledger's
accumulators stay in the loop, as scalars, where each line is booked.

The step's own concerns are ``jit_inline`` functions that call no compiled function, so that
the loop compiles as if written in one piece: numba's inliner copies each array argument
into a new variable, whose reference-count pair LLVM prunes only where no call intervenes
(:mod:`vsi.core._jit`; :func:`hold` is inlined away). The compiled kernels of a step (the
banded ones, ``newton_step``, ``_record``) are called from the loop itself. What runs only
for a new step size, a new neighbourhood or a change of span is a plain ``jit`` function,
whose reference counts are paid only then.
"""

import numpy as np

from ._jit import hold, jit, jit_inline
from .banded import (U, band_cholesky, band_pair_matvec, band_solve_split,
                     tail_bandwidth)
from .kinematics import combine, contact_position, fields, jacobian, point_basis
from .records import Crossing
from .stepping import (after_attempt, damping_work, factor_step_matrix, first_step, grow,
                       min_deflection, span_step, status_after_step)
from .layout import (DIVERGED, EXITED, FAIL_NEWTON, FAIL_NONE,
                     FAIL_NONFINITE, H_DISS, H_DRIFT, H_FC1, H_FC2, H_IMPACT, H_ITER, H_JUMP, H_KB,
                     H_KBF, H_KV, H_MID, H_NUMDISS, H_P, H_SPAN, H_T, H_U1C, H_U2C, H_UB, H_UBF,
                     H_VMID, H_WDRV, H_WEXT, H_WIMP, H_Y, H_Y1, H_Y2, H_YDOT, I_EXIT_SPEED,
                     I_E_STRUCT, I_FAIL_CAUSE, I_FAIL_T, I_LOST, I_LOST_AT, I_MIN_U2, I_NROWS,
                     I_STATUS, I_T, I_Y, N_HIST, N_INFO, N_WORK, RUNNING, TIME_LIMIT,
                     W_DFD, W_GL, W_QD, W_VQD)
from .step import (constraint_drift, inverse_columns, neighbourhood, newton_step,
                   project_velocities)

# largest number of elements one step may visit (the neighbourhood D of vsi.core.step)
MAX_LOCAL_ELEMENTS = 8


@jit
def integrate(span_start, span_end, h, el_dofs, n_el, span_dofs, span_split, table, Hmid, e_mid,
              H_mid, M_band, K_band, a0, a1, veh, run, hist_capacity):
    """Run one crossing.

    ``veh``: the vehicle, a one-row table of :data:`vsi.core.records.BLOCK`; ``run``: the
    run's scalars (:class:`vsi.core.records.RunOptions`). Returns a
    :class:`vsi.core.records.Crossing`: ``hist`` has ``info[I_NROWS]`` valid rows of
    ``N_HIST`` columns; ``leave_row[s]`` is the row recorded just after the vehicle left span
    ``s`` (``-1`` if it did not); ``q, vq`` the final structural state (on a chain: each
    span's state when it was left).
    """
    n_spans = span_start.shape[0]
    M, Iy, TR, Rbar = veh[0].M, veh[0].Iy, veh[0].TR, veh[0].Rbar
    F1, F2, alpha, beta, so = veh[0].F1, veh[0].F2, veh[0].alpha, veh[0].beta, veh[0].so
    v0, dt_nom, t_max, prescribed = run.v0, run.dt, run.t_max, run.prescribed
    damped = a0 > 0.0 or a1 > 0.0
    hist, info, span_speed, span_energy, span_min_u2, span_impact, leave_row = _outputs(
        hist_capacity, n_spans)
    (Mv, Kq, dfree, dq, unit, pw, A_band, LA, LM, Dg, Wt, el_loc, WDD,
     wk) = _workspace(M_band, n_el)
    # the state: the structure at rest, the contact point at the start of the first span,
    # the first span's DOF block stepped (blk = (lo, hi, mid, p_tail, el_lo, el_hi))
    q, vq, q2, vq2, V, Fs, e0, y1, y2, blk = _entry(span_start, h, n_el, table, el_dofs,
                                                    span_dofs, span_split, M_band, K_band, veh)
    lo, hi, mid, p_tail, el_lo, el_hi = blk
    Y, vY, t, s = 0.0, v0, 0.0, 0
    vy1, vy2 = v0, 0.0  # the beam is at rest: ydot = (Ydot, 0)
    Wext = Wdrv = Wimp = Diss = Impact = Wjump = Numdiss = Wnum = 0.0
    KB = UB = KBF = UBF = 0.0  # structure energy: stepped block, spans left behind
    outs = (info, span_speed, span_energy, span_impact, leave_row)
    geo = (span_start, span_end, h, n_el, table, el_dofs, span_dofs, span_split, e_mid, H_mid)
    mats, work = (M_band, K_band, LM), (Mv, Kq, q, vq, q2, V, Fs, pw)
    dt_fact, lo_fact = -1.0, -1
    # the neighbourhood D of the contact point (its buffer c of Dg, Wt) and the block W of A^-1
    c, nD, D_lo, D_n, W_ok = 0, 0, -1, 0, False
    _record(hist, 0, t, Y, vY, s, Fs, q, el_dofs, e_mid, H_mid, M, Iy, vy1, vy2, KB, UB, KBF,
            UBF, Wext, Wdrv, Wimp, Diss, Impact, Wjump, y1, y2, 0.0)
    nrow, steps, min_u2, dt = 1, 0, 0.0, dt_nom
    status, cause, fail_t, lost, lost_at = RUNNING, FAIL_NONE, np.nan, False, np.nan

    while status == RUNNING:
        # the history grows between runs of steps, so that the step loop never rebinds it (a
        # rebound array costs reference counts at every pass): a step records one or two rows
        hist = grow(hist, nrow, 2)
        while status == RUNNING and nrow + 2 <= hist.shape[0]:
            if steps >= run.max_steps or t >= t_max - 1e-12 * dt_nom:
                status = TIME_LIMIT
                break
            # the step: its size, aimed at the span end when it comes within reach
            # (vsi.core.stepping), then Newton attempts until one stands
            target = span_end[s]
            speed = v0 if prescribed else vY
            dt, landing = first_step(Y, speed, dt_nom, t_max, t, target)
            ok, wide, halvings, it, e1, dt_prev, Y_prev = False, False, 0, 0, -1, 0.0, Y
            dY = lam1 = lam2 = G1Y = G2Y = 0.0
            cause = FAIL_NEWTON  # unless a break below says otherwise
            for attempt in range(60):
                if dt != dt_fact or lo != lo_fact:
                    if not factor_step_matrix(M_band, K_band, a0, a1, dt, A_band, LA, lo, hi):
                        cause = FAIL_NONFINITE
                        break
                    dt_fact, lo_fact = dt, lo
                    W_ok = False
                # the structure's response over the step without the contact, and the
                # elements the contact point may visit
                _free_load(Mv, Kq, dt, dfree, lo, hi)
                band_solve_split(LA, dfree, dfree, lo, mid, hi)
                n_loc = _elements_in_reach(Y, speed, dt, wide, s, e0, span_start, h, n_el,
                                           el_loc.shape[0])
                if not (W_ok and e0 == D_lo and n_loc == D_n):
                    c, nD = _refresh_neighbourhood(e0, n_loc, W_ok, c, nD, el_dofs, Dg, el_loc,
                                                   LA, lo, mid, hi, Wt, WDD, unit)
                    D_lo, D_n, W_ok = e0, n_loc, True
                _state_on_neighbourhood(Dg, c, nD, q, vq, dfree, wk)
                conv, it, e1, dY, lam1, lam2, G1Y, G2Y = newton_step(
                    dt, Y, vY, y1, y2, vy1, vy2, s, e0, span_start, h, n_el, n_spans, table, V,
                    Fs, D_lo, D_n, el_loc, nD, wk, WDD, veh, run)
                if not conv and e1 < 0 and not wide:
                    wide = True  # the contact point left the element: widen D, same dt
                    continue
                ok, retry, dt, halvings, landing, dt_prev, Y_prev, cause = after_attempt(
                    conv, np.isfinite(dY) and np.isfinite(lam1) and np.isfinite(lam2), Y + dY,
                    target, dt, halvings, landing, dt_prev, Y_prev, cause, prescribed,
                    run.Y_scale)
                if not retry:
                    break
            if not ok:
                status, fail_t = DIVERGED, t
                break

            # accept the step
            _advance_structure(dfree, wk, Wt, c, nD, dq, q, vq, dt, lo, hi)
            if damped:
                Diss += damping_work(M_band, K_band, dq, a0, a1, dt, lo, hi)
            Y, vY, y1, y2, vy1, vy2, v_mid, P, Wext, Wdrv = _advance_vehicle(
                Fs, Y, vY, y1, y2, vy1, vy2, dY, dt, prescribed, v0, G1Y, G2Y, lam1, lam2,
                alpha, beta, Rbar, so, F1, F2, TR, Wext, Wdrv)
            t, steps = t + dt, steps + 1
            _end_becomes_start(Fs, V)
            e0 = e1
            kb2, ub2 = band_pair_matvec(M_band, K_band, vq, q, Mv, Kq, lo, hi, mid, p_tail)
            # the velocities' O(dt^2) distance from the velocity constraint (constraint_drift)
            drift = constraint_drift(V, Fs, e0, el_dofs, vq2, vY, vy1, vy2, alpha, beta, Rbar, so)
            if landing:
                vY, vy1, vy2, Numdiss, Wnum, kb2, ub2 = _consistent_velocities(
                    vY, vy1, vy2, Numdiss, Wnum, e0, blk, el_dofs, mats, work, veh, run)
            KB, UB = 0.5 * kb2, 0.5 * ub2

            lost, lost_at = _contact_loss(lost, lost_at, -lam2, F2, veh[0].wheel, Y, dY)
            nrow += 1
            _record(hist, nrow - 1, t, Y, vY, s, Fs, q, el_dofs, e_mid, H_mid, M, Iy, vy1, vy2,
                    KB, UB, KBF, UBF, Wext, Wdrv, Wimp + Wnum, Diss, Impact, Wjump, y1, y2, drift)
            _record_step(hist, nrow - 1, lam1, lam2, v_mid, P if prescribed else np.nan, it,
                         Numdiss)
            min_u2 = min(min_u2, min_deflection(q, el_dofs, Hmid, n_el, span_min_u2, Fs[0, 3], s,
                                                 el_lo, el_hi))
            status, cause, fail_t = status_after_step(Y, vY, KB + UB, lost, t, cause, fail_t, run)
            if status != RUNNING:
                break

            if landing:
                # change of span: a perfectly plastic impact onto the next kinematics
                (s, e0, vY, vy1, vy2, y1, y2, KB, UB, KBF, UBF, Wext, Wimp, Impact, Wjump, dt_nom,
                 blk) = _leave_span(s, t, Y, vY, vy1, vy2, y1, y2, KB, UB, KBF, UBF, Wext, Wdrv,
                                    Wimp, Wnum, Diss, Impact, Wjump, Numdiss, dt_nom, nrow,
                                    blk, hist, outs, geo, mats, work, veh, run)
                lo, hi, mid, p_tail, el_lo, el_hi = blk
                nrow += 1
                W_ok = False
                if s == n_spans:
                    status = EXITED

    _finish_info(info, status, nrow, t, Y, lost, lost_at, min_u2, fail_t, cause)
    return Crossing(hist, info, span_speed, span_energy, span_min_u2, span_impact, leave_row, q,
                    vq)


@jit
def _outputs(capacity, n_spans):
    """The arrays of a :class:`vsi.core.records.Crossing` but the state: the history
    (``capacity`` rows of ``N_HIST``, grown by the loop), ``info`` (``N_INFO``, ``I_*``), the
    per-span tables (the speed and the structure's energy as the contact point leaves the
    span, its smallest ``u2``, the impact loss at its end) and the row recorded just after
    the vehicle left each span (``-1``: it did not)."""
    hist = np.empty((capacity, N_HIST))
    info = np.full(N_INFO, np.nan)
    span_speed = np.full(n_spans, np.nan)
    span_energy = np.full(n_spans, np.nan)
    span_min_u2 = np.zeros(n_spans)
    span_impact = np.zeros(n_spans)
    leave_row = np.full(n_spans, -1, dtype=np.int64)
    return hist, info, span_speed, span_energy, span_min_u2, span_impact, leave_row


@jit
def _entry(span_start, h, n_el, table, el_dofs, span_dofs, span_split, M_band, K_band, veh):
    """The state at entry: ``q``, ``vq`` zero (and their one-row views ``q2``, ``vq2``, the
    rows a kinematics routine reads), the shape functions ``V`` and fields ``Fs`` of the
    contact point at the start of the first span (:mod:`vsi.core.kinematics`), its element
    ``e0`` and the vehicle's position ``(y1, y2)`` (m) there, and the first span's DOF block
    ``(lo, hi, mid, p_tail, el_lo, el_hi)``: bending DOFs ``[lo, mid)``, axial ``[mid, hi)``
    (``mid = -1``: not split), the axial DOFs' half-bandwidth and the block's elements."""
    n_spans, n = span_start.shape[0], M_band.shape[1]
    q, vq = np.zeros(n), np.zeros(n)
    q2 = q.reshape((1, n))  # the same memory
    vq2 = vq.reshape((1, n))
    V = np.zeros((2, 6, 10))  # shape functions at the start / end of the step
    Fs = np.zeros((4, 6))  # fields at the start / end of the step, at q_bar (kinematics)
    e0 = point_basis(0.0, 0, span_start, h, n_el, n_spans, table, V, 0)
    fields(V, 0, e0, el_dofs, q2, 0, Fs, 0)
    g1, g2 = contact_position(Fs, 0, veh[0].alpha, veh[0].beta, veh[0].Rbar, veh[0].so)
    lo, hi, mid = span_dofs[0, 0], span_dofs[0, 1], span_split[0]
    p_tail = tail_bandwidth(M_band, K_band, mid, hi)
    el_lo, el_hi = _block_elements(span_dofs, 0, n, n_el, el_dofs.shape[0])
    return (q, vq, q2, vq2, V, Fs, e0, 0.0 + g1, veh[0].Rbar + g2,
            (lo, hi, mid, p_tail, el_lo, el_hi))


@jit
def _workspace(M_band, n_el):
    """The loop's work arrays, allocated once: vectors on the whole structure (``Mv = M_b
    vq``, ``Kq = K q``, the free response, ``dq``, a unit vector, the 11 rows of the velocity
    projection, :func:`_project`), the step matrix, its factor and that of ``M_b`` (block by
    block on a chain: there are no entries between blocks), and the neighbourhood D of the
    contact point (:mod:`vsi.core.step`) with its rows of ``A^-1``: double buffers, row ``c``
    the current neighbourhood and ``1 - c`` the previous one (swapping two array variables
    instead would cost reference counts at every step), the elements of D, the block ``WDD``
    and Newton's vectors on D (rows ``W_*``)."""
    n = M_band.shape[1]
    n_loc_max = min(MAX_LOCAL_ELEMENTS, n_el)
    maxD = 5 * n_loc_max + 5
    LM = np.empty_like(M_band)
    band_cholesky(M_band, LM, 0, n)
    return (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((11, n)),
            np.empty_like(M_band), np.empty_like(M_band), LM,
            np.zeros((2, maxD), dtype=np.int64), np.zeros((2, maxD, n)),
            np.zeros((n_loc_max, 10), dtype=np.int64), np.zeros((maxD, maxD)),
            np.zeros((N_WORK, maxD)))


# --- the concerns of the step loop (module docstring): the inlined ones return the scalars
# they update, an inlined function cannot rebind its caller's variables ----------------------

@jit_inline
def _free_load(Mv, Kq, dt, dfree, lo, hi):
    """``dfree = 2/dt M_b vq - K q`` on the block ``[lo, hi)``, the right-hand side whose
    solve ``A^{-1}`` is the structure's increment over the step without the contact
    (``Mv = M_b vq``, ``Kq = K q`` from the end of the last step)."""
    c_v = 2.0 / dt
    for i in range(U(lo), U(hi)):
        dfree[i] = c_v * Mv[i] - Kq[i]
    hold(Mv, Kq, dfree)


@jit_inline
def _elements_in_reach(Y, speed, dt, wide, s, e0, span_start, h, n_el, n_loc_max):
    """How many elements from ``e0`` (the contact point's, at ``Y`` (m)) a step of ``dt`` (s)
    at ``speed`` (m/s) may visit on span ``s``: two more than 1.5 steps' travel covers, at
    most ``n_loc_max`` and up to the span's last.

    A step that cannot reach the end of its element needs that element alone: D has 10 DOFs
    instead of 15, and Newton's O(|D|^2) work halves (if an iterate leaves it all the same,
    the step is retried on the wider D: ``wide``).
    """
    last = (s + 1) * n_el - 1
    reach = int(1.5 * max(speed, 0.0) * dt / h[s]) + 2
    n_loc = min(reach, n_loc_max, last - e0 + 1)
    e_end = span_start[s] + (e0 - s * n_el + 1) * h[s]
    if not wide and Y + 2.0 * max(speed, 0.0) * dt < e_end:
        n_loc = 1
    return n_loc


@jit
def _refresh_neighbourhood(e0, n_loc, reuse, c, nD, el_dofs, Dg, el_loc, LA, lo, mid, hi, Wt,
                           WDD, unit):
    """A new neighbourhood D, the DOFs of elements ``e0 .. e0 + n_loc - 1``, into buffer
    ``1 - c`` of ``Dg`` (:func:`vsi.core.step.neighbourhood`), with its rows of ``A^{-1}``
    into ``Wt[1 - c]`` and their block ``WDD`` (:func:`vsi.core.step.inverse_columns`; with
    ``reuse``, ``A`` unchanged since the last D, the rows both share are copied). Returns
    ``(c, nD)``: the buffer now current and ``|D|``."""
    c = 1 - c
    nD_old = nD
    nD = neighbourhood(e0, n_loc, el_dofs, Dg, c, el_loc)
    inverse_columns(LA, lo, mid, hi, Dg, c, nD, nD_old, reuse, Wt, WDD, unit)
    return c, nD


@jit_inline
def _state_on_neighbourhood(Dg, c, nD, q, vq, dfree, wk):
    """The structure's state and free response on D, rows ``W_QD``, ``W_VQD``, ``W_DFD`` of
    ``wk``: Newton's starting point (:func:`vsi.core.step.newton_step`)."""
    for a in range(nD):
        i = Dg[c, a]
        wk[W_QD, a] = q[i]
        wk[W_VQD, a] = vq[i]
        wk[W_DFD, a] = dfree[i]
    hold(Dg, q, vq, dfree, wk)


@jit_inline
def _advance_structure(dfree, wk, Wt, c, nD, dq, q, vq, dt, lo, hi):
    """Accept the step for the structure: its increment on the whole block
    ``dq = dfree - W gl`` (``gl``: row ``W_GL`` of ``wk``, the contact's load on D), the new
    ``q`` and ``vq = 2 dq / dt - vq``."""
    for i in range(U(lo), U(hi)):
        dq[i] = dfree[i]
    for a in range(nD):
        ga = wk[W_GL, a]
        if ga != 0.0:
            for i in range(U(lo), U(hi)):
                dq[i] -= ga * Wt[c, a, i]
    c_v = 2.0 / dt
    for i in range(U(lo), U(hi)):
        vq[i] = c_v * dq[i] - vq[i]
        q[i] += dq[i]
    hold(dfree, wk, Wt, dq, q, vq)


@jit_inline
def _advance_vehicle(Fs, Y, vY, y1, y2, vy1, vy2, dY, dt, prescribed, v0, G1Y, G2Y, lam1, lam2,
                     alpha, beta, Rbar, so, F1, F2, TR, Wext, Wdrv):
    """Accept the step for the vehicle: ``Y + dY`` (m), its position ``y = (Y + g1, Rbar +
    g2)`` at the end (fields ``Fs[1]``), the end velocities of the midpoint rule (twice the
    mean velocity minus the start's, m/s; ``Ydot = v0`` under prescribed motion), and the work
    (J) of the applied forces and torque, ``Wext``, and of the drive, ``Wdrv``, whose force
    ``P`` (N) holds ``Ydot`` under prescribed motion. Returns ``(Y, vY, y1, y2, vy1, vy2,
    v_mid, P, Wext, Wdrv)``, ``v_mid = dY / dt`` the mean speed over the step (m/s)."""
    Y1 = Y + dY
    g1, g2 = contact_position(Fs, 1, alpha, beta, Rbar, so)
    y1n, y2n = Y1 + g1, Rbar + g2
    vy1 = 2.0 * (y1n - y1) / dt - vy1
    vy2 = 2.0 * (y2n - y2) / dt - vy2
    vY_new = v0 if prescribed else 2.0 * dY / dt - vY
    v_mid = dY / dt  # midpoint velocity; Yddot at the nodes is formed from it
    P = 0.0
    if prescribed:
        P = G1Y * lam1 + G2Y * lam2 - TR
        Wdrv += P * dY
    Wext += F1 * (y1n - y1) + F2 * (y2n - y2) + TR * dY
    return Y1, vY_new, y1n, y2n, vy1, vy2, v_mid, P, Wext, Wdrv


@jit_inline
def _end_becomes_start(Fs, V):
    """The fields and shape functions of the end of the step (row 1 of ``Fs``, ``V``) become
    those of the start of the next (row 0)."""
    for f in range(6):
        Fs[0, f] = Fs[1, f]
    for f in range(6):
        for k in range(10):
            V[0, f, k] = V[1, f, k]
    hold(Fs, V)


@jit_inline
def _contact_loss(lost, lost_at, fc2, F2, is_wheel, Y, dY):
    """A wheel loses contact where its contact force across the guideway ``fc2`` (N, over
    the step ending at ``Y`` (m)) turns against its load ``F2``; a magnet holds the gap
    actively. Returns ``(lost, lost_at)``, the first loss at the step's midpoint (m)."""
    if F2 != 0.0 and is_wheel and fc2 / F2 < 0.0 and not lost:
        return True, Y - 0.5 * dY
    return lost, lost_at


@jit_inline
def _record_step(hist, r, lam1, lam2, v_mid, P, it, Numdiss):
    """The columns of history row ``r`` that only a step has: the contact forces on the
    guideway ``-lam`` (N) and the midpoint speed (m/s) over it, the drive's force (N; NaN
    under free motion), Newton's iterations and the numerical dissipation so far (J)."""
    hist[r, H_FC1] = -lam1
    hist[r, H_FC2] = -lam2
    hist[r, H_VMID] = v_mid
    hist[r, H_P] = P
    hist[r, H_ITER] = it
    hist[r, H_NUMDISS] = Numdiss


# --- a change of span, and the end of the run -------------------------------------------

@jit
def _consistent_velocities(vY, vy1, vy2, Numdiss, Wnum, e0, blk, el_dofs, mats, work, veh,
                           run):
    """At a span end, before the change of span, the velocities made consistent with the
    kinematics they leave (the contact point's, element ``e0``, :func:`_project`): an
    O(dt^2) correction that is numerical, not booked as an impact (energy_residual shows it):
    its loss goes to ``Numdiss``, the drive's work it needs to ``Wnum`` (J). Returns ``(vY,
    vy1, vy2, Numdiss, Wnum, kb2, ub2)``, ``kb2``, ``ub2`` twice the stepped block's kinetic
    and strain energies after it (and ``Mv``, ``Kq`` of ``work`` formed on it)."""
    lo, hi, mid, p_tail, _, _ = blk
    M_band, K_band, LM = mats
    Mv, Kq, q, vq, _, V, Fs, pw = work
    vY, vy1, vy2, loss, drive = _project(vY, vq, vy1, vy2, Fs, V, e0, el_dofs, veh,
                                         run.prescribed, run.v0, M_band, LM, lo, hi, pw)
    kb2, ub2 = band_pair_matvec(M_band, K_band, vq, q, Mv, Kq, lo, hi, mid, p_tail)
    return vY, vy1, vy2, Numdiss + loss, Wnum + drive, kb2, ub2


@jit
def _leave_span(s, t, Y, vY, vy1, vy2, y1, y2, KB, UB, KBF, UBF, Wext, Wdrv, Wimp, Wnum, Diss,
                Impact, Wjump, Numdiss, dt_nom, r, blk, hist, outs, geo, mats, work, veh, run):
    """The contact point, at ``Y`` (m) at time ``t`` (s), leaves span ``s``: the per-span
    tables (``outs``), on a chain the next DOF block (``blk = (lo, hi, mid, p_tail, el_lo,
    el_hi)``, :func:`_next_block`) with the span left behind carried in the ledger as the
    constants ``KBF``, ``UBF``, the plastic impact onto the next kinematics
    (:func:`_change_span`), the next span's nominal step (:func:`vsi.core.stepping.span_step`)
    and history row ``r``, the state just after the change. Once per span: the arrays travel
    as tuples (``outs``, ``geo``, ``mats``, ``work``, as built by :func:`integrate`), whose
    reference counts are paid only here.

    Returns ``(s + 1, e0, vY, vy1, vy2, y1, y2, KB, UB, KBF, UBF, Wext, Wimp, Impact, Wjump,
    dt_nom, blk)``: the new span and contact element, the vehicle's projected state, the
    structure's energies and the ledger's updated entries (J), the nominal step (s) and the
    stepped block.
    """
    info, span_speed, span_energy, span_impact, leave_row = outs
    span_start, span_end, h, n_el, table, el_dofs, span_dofs, span_split, e_mid, H_mid = geo
    M_band, K_band, LM = mats
    Mv, Kq, q, vq, q2, V, Fs, pw = work
    lo, hi, mid, p_tail, el_lo, el_hi = blk
    n_spans, n = span_start.shape[0], M_band.shape[1]
    span_speed[s] = vY
    s_new = s + 1
    if s_new < n_spans and span_dofs[s_new, 0] != lo:
        # a chain: the span just left vibrates on its own from now on
        KBF += KB
        UBF += UB
        lo, hi, mid, p_tail, el_lo, el_hi = _next_block(
            s_new, span_dofs, span_split, n, n_el, el_dofs.shape[0], M_band, K_band, vq, q, Mv,
            Kq)
    e0, vY, vy1, vy2, y1, y2, carnot, drive, jump = _change_span(
        Y, s_new, vY, vy1, vy2, y1, y2, span_start, h, n_el, n_spans, table, V, Fs, el_dofs, q2,
        vq, veh, run.prescribed, run.v0, M_band, LM, lo, hi, pw)
    Wimp += drive
    Impact += carnot
    span_impact[s] = carnot
    Wjump += jump
    Wext += jump
    if run.steps_per_element > 0.0 and s_new < n_spans:
        dt_nom = span_step(h[s_new], vY, run.steps_per_element, run.dt_axial, dt_nom)
    kb2, ub2 = band_pair_matvec(M_band, K_band, vq, q, Mv, Kq, lo, hi, mid, p_tail)
    KB, UB = 0.5 * kb2, 0.5 * ub2
    e_struct = KB + UB + KBF + UBF
    span_energy[s] = e_struct
    _record(hist, r, t, Y, vY, s_new, Fs, q, el_dofs, e_mid, H_mid, veh[0].M, veh[0].Iy, vy1,
            vy2, KB, UB, KBF, UBF, Wext, Wdrv, Wimp + Wnum, Diss, Impact, Wjump, y1, y2, 0.0)
    hist[r, H_NUMDISS] = Numdiss
    leave_row[s] = r
    if s_new == n_spans:
        info[I_EXIT_SPEED] = span_speed[n_spans - 1]
        info[I_E_STRUCT] = e_struct
    return (s_new, e0, vY, vy1, vy2, y1, y2, KB, UB, KBF, UBF, Wext, Wimp, Impact, Wjump, dt_nom,
            (lo, hi, mid, p_tail, el_lo, el_hi))


@jit
def _next_block(s, span_dofs, span_split, n, n_el, n_elements, M_band, K_band, vq, q, Mv, Kq):
    """On a chain, the DOF block of span ``s`` becomes the stepped one: returns its ``(lo,
    hi, mid, p_tail, el_lo, el_hi)`` (:func:`vsi.core.banded.band_pair_matvec`,
    :func:`_block_elements`), with ``Mv = M_b vq`` and ``Kq = K q`` formed on it."""
    lo, hi = span_dofs[s, 0], span_dofs[s, 1]
    mid = span_split[s]
    p_tail = tail_bandwidth(M_band, K_band, mid, hi)
    el_lo, el_hi = _block_elements(span_dofs, s, n, n_el, n_elements)
    band_pair_matvec(M_band, K_band, vq, q, Mv, Kq, lo, hi, mid, p_tail)
    return lo, hi, mid, p_tail, el_lo, el_hi


@jit
def _change_span(Y, s, vY, vy1, vy2, y1, y2, span_start, h, n_el, n_spans, table, V, Fs,
                 el_dofs, q2, vq, veh, prescribed, v0, M_band, LM, lo, hi, pw):
    """The contact point at ``Y`` (m), the end of a span, moves on to span ``s``: a perfectly
    plastic impact onto its kinematics (:func:`_project`, on the DOF block ``[lo, hi)``), and
    the jump of the vehicle's position ``y`` to them. ``V[0]``, ``Fs[0]`` receive the start of
    the next step.

    Returns ``(e0, vY, vy1, vy2, y1, y2, carnot, drive, jump)``: the contact point's element,
    the projected velocities (m/s), the new position (m), and the ledger's entries (J): the
    Carnot loss, the work of the drive's impulse (prescribed motion) and the work of the
    applied forces through the jump.
    """
    e0 = point_basis(Y, s, span_start, h, n_el, n_spans, table, V, 0)
    fields(V, 0, e0, el_dofs, q2, 0, Fs, 0)
    vY, vy1, vy2, carnot, drive = _project(vY, vq, vy1, vy2, Fs, V, e0, el_dofs, veh,
                                           prescribed, v0, M_band, LM, lo, hi, pw)
    g1, g2 = contact_position(Fs, 0, veh[0].alpha, veh[0].beta, veh[0].Rbar, veh[0].so)
    y1n, y2n = Y + g1, veh[0].Rbar + g2
    jump = veh[0].F1 * (y1n - y1) + veh[0].F2 * (y2n - y2)
    return e0, vY, vy1, vy2, y1n, y2n, carnot, drive, jump


@jit_inline
def _finish_info(info, status, nrow, t, Y, lost, lost_at, min_u2, fail_t, cause):
    """The run's ``info`` vector (layout ``I_*``) at its end; the exit speed and the energy
    left in the structure are set at the exit."""
    info[I_STATUS] = status
    info[I_NROWS] = nrow
    info[I_T] = t
    info[I_Y] = Y
    info[I_LOST] = 1.0 if lost else 0.0
    info[I_LOST_AT] = lost_at
    info[I_MIN_U2] = min_u2
    info[I_FAIL_T] = fail_t
    info[I_FAIL_CAUSE] = cause if status == DIVERGED else FAIL_NONE


@jit
def _project(vY, vq, vy1, vy2, Fs, V, e, el_dofs, veh, prescribed, v0, M_band, LM, lo, hi, pw):
    """:func:`vsi.core.step.project_velocities` onto the kinematics at the contact point of
    ``Fs[0]``, ``V[0]`` (element ``e``); ``pw``: 11 work rows. Returns ``(vY, vy1, vy2, loss,
    drive)``."""
    J1Y, J2Y, j0, j1, j4, i3, i4 = jacobian(Fs, 0, veh[0].alpha, veh[0].beta, veh[0].Rbar,
                                            veh[0].so)
    pw[0:2, lo:hi] = 0.0
    combine(pw, 0, V, 0, e, el_dofs, j0, j1, j4, i3, i4)
    return project_velocities(vY, vq, vy1, vy2, J1Y, J2Y, pw[0], pw[1], prescribed, v0,
                              veh[0].M, veh[0].Iy, M_band, LM, lo, hi, pw[2], pw[3], pw[4],
                              pw[5], pw[6], pw[7], pw[8], pw[9], pw[10])


@jit
def _block_elements(span_dofs, s, n, n_el, n_elements):
    # elements of the stepped block: the span on a chain, every element otherwise
    if span_dofs[s, 0] == 0 and span_dofs[s, 1] == n:
        return 0, n_elements
    return s * n_el, (s + 1) * n_el


@jit
def _record(hist, r, t, Y, vY, s, Fs, q, el_dofs, e_mid, H_mid, M, Iy, vy1, vy2, KB, UB, KBF,
            UBF, Wext, Wdrv, Wimp, Diss, Impact, Wjump, y1, y2, drift):
    """Write the node values of one history row."""
    hist[r, H_T] = t
    hist[r, H_Y] = Y
    hist[r, H_YDOT] = vY
    hist[r, H_SPAN] = s + 1
    hist[r, H_U1C] = Fs[0, 0]
    hist[r, H_U2C] = Fs[0, 3]
    mid = 0.0
    for k in range(6):
        i = el_dofs[e_mid, k]
        if i >= 0:
            mid += H_mid[k] * q[i]
    hist[r, H_MID] = mid
    hist[r, H_KV] = 0.5 * (M * (vy1 * vy1 + vy2 * vy2) + Iy * vY * vY)
    hist[r, H_KB] = KB + KBF
    hist[r, H_UB] = UB + UBF
    hist[r, H_KBF] = KBF
    hist[r, H_UBF] = UBF
    hist[r, H_WEXT] = Wext
    hist[r, H_WDRV] = Wdrv
    hist[r, H_WIMP] = Wimp
    hist[r, H_DISS] = Diss
    hist[r, H_IMPACT] = Impact
    hist[r, H_JUMP] = Wjump
    hist[r, H_FC1] = np.nan
    hist[r, H_FC2] = np.nan
    hist[r, H_VMID] = np.nan
    hist[r, H_P] = np.nan
    hist[r, H_ITER] = 0
    hist[r, H_Y1] = y1
    hist[r, H_Y2] = y2
    hist[r, H_DRIFT] = drift
    hist[r, H_NUMDISS] = 0.0
