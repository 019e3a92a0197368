"""The time loop of a train: many building blocks under one nominal motion ``Y(t)``.

Each step is :func:`vsi.core.train_step.train_newton` (the constrained midpoint rule of
:mod:`vsi.core.integrator`, block by block). The loop, :func:`integrate_train`, gives each
concern a function, as the one-vehicle loop does: its arrays (:func:`_outputs`,
:func:`_workspace`, :func:`_blocks_at_entry`); the step size and the landing on the next
change of kinematics, the step matrix, the damping's work and the rules that end a run
(:mod:`vsi.core.stepping`, shared with the one-vehicle kernel); a new compliance window
(:func:`_rebuild_window`); the retries (:func:`_keep_multipliers`); the acceptance of a step
(:func:`_accept` for the blocks, :func:`_advance_structure`; before a change, the consistent
velocities, :func:`_consistent_velocities`); the histories (:func:`_energies`,
:func:`_record`, :func:`_deck`, :func:`_row`); the changes of kinematics (:func:`_change`): a
block's arrival on the first span, a support or joint, its departure, projected together
when they fall in the same instant (formulation note, Sec. 6), and with them the stepped
block (:func:`_block`); the run's info (:func:`_finish_info`).

On a chain of simply supported spans (``span_dofs`` per span) only the spans under the train
are stepped, the DOF block from the last block's span to the first's: the spans no block has
reached are at rest, and a span every block has left keeps, in ``q`` and ``vq``, its state
at that instant, its energy carried by the ledger as a constant (``L_KBF``, ``L_UBF``) until
:func:`vsi.core.free_spans.train_free_vibration` replaces it by the span's free vibration,
as for one vehicle (:mod:`vsi.core.integrator`). The block grows and shrinks at changes of
kinematics, where the step's factors and the window are made again. A continuous guideway,
or a chain with ``free_spans="integrated"``, is stepped whole.

What runs at every step is written in the loop or in functions that are leaves (they call
no compiled function that stays a call) or inlined straight-line code, and the Newton step,
the window's check and the banded products are called from the loop itself, so that their
reference counts are pruned (:mod:`vsi.core._jit`). Measured (``benchmarks/ab.py --min``):
gathering the step matrix's factor and the window's check into one function, and a step's
three history calls into one, cost 13 to 16 % of a step with one block (HSLM-A1 as moving
forces, one magnet), as they take 14 arrays each and call others; they stay written out.
What runs once per window, change of kinematics or run takes the geometry and the matrices
as tuples (``geo``, ``mats``), whose reference counts are paid only then.

The ledger, relative to the entry state: ``KV + KS + US + KB + UB - Wext + Wjump - Wdrv -
Wimp + Diss + DissS + Impact = E0`` (layout ``TH_*``); it closes to the Newton tolerance at
every step and exactly across projections.
"""

import numpy as np

from ._jit import jit, jit_inline
from .banded import band_cholesky, band_pair_matvec, tail_bandwidth
from .blocks import block_fields, has_inertia, locate_block, next_event, position
from .stepping import (after_attempt, damping_work, factor_step_matrix, first_step, grow,
                       grow_nan, min_deflection, span_step, status_after_step)
from .layout import (DIVERGED, EXITED, FAIL_NEWTON, FAIL_NONE,
                     FAIL_NONFINITE, N_BS, N_TH, N_TI, N_TOT, N_X, RUNNING, S_AZ, S_G1,
                     S_G2, S_IMP, S_L1, S_L2, S_LOST, S_R, S_RS, S_VY1, S_VY2,
                     S_VZ, S_Z, TH_DISS, TH_DISSS,
                     TH_IMPACT, TH_ITER, TH_JUMP, TH_KB, TH_KS, TH_KV, TH_NON, TH_NUMDISS, TH_P,
                     TH_T, TH_UB, TH_US, TH_VMID, TH_WDRV, TH_WEXT, TH_WIMP, TH_Y, TH_YDOT,
                     TIME_LIMIT, T_RDY0, T_RKY, T_RP, TI_EXIT_SPEED, TI_E_STRUCT, TI_FAIL_CAUSE,
                     TI_FAIL_T, TI_MIN_U2,
                     TI_NROWS, TI_NSTEPS, TI_STATUS, TI_T, TI_Y, T_F1OFF, T_IY, T_MOFF, T_SM, T_TR,
                     WIN_NDOF, WIN_ON, X_DQ, X_KQ, X_MV, X_RHS)
from .profile import profile_at
from .records import TrainCrossing
from .train_step import (_multipliers, project_train, ride_at, ride_predict, suspension,
                         train_newton)
from .window import MARGIN, MAX_DOFS, build_window, new_table, window_covers

# ledger accumulators, entries of the vector ``led``; L_KBF, L_UBF: the kinetic and strain
# energy of the spans left behind, as each was left (J)
(L_WEXT, L_WDRV, L_WIMP, L_DISS, L_DISSS, L_IMPACT, L_JUMP, L_NUMDISS, L_WNUM, L_KBF, L_UBF,
 N_LED) = range(12)
# the stepped block blk[B_*]: its DOFs [lo, hi), elements [el_lo, el_hi), spans [s_lo, s_hi]
(B_LO, B_HI, B_EL_LO, B_EL_HI, B_S_LO, B_S_HI, N_B) = range(7)


@jit
def integrate_train(span_start, span_end, h, el_dofs, n_el, span_dofs, table, H_el, H_mid,
                    e_mid, R_acc, acc_rng, M_band, K_band, a0, a1, mid, bp, prof, run, capacity):
    """Run one crossing of the train ``bp`` (:data:`vsi.core.records.BLOCK`, the first block
    first): a :class:`vsi.core.records.TrainCrossing`. ``span_dofs``: the spans' DOF blocks
    (all ``[0, n_dofs)``: the whole structure stepped); ``H_mid``, ``e_mid``, ``R_acc``,
    ``acc_rng``: the midspans' rows (:func:`_deck`, :func:`_advance_structure`); ``mid``: the
    first axial DOF (``-1``: none, as on every chain); ``prof``: the track profile's table
    (:mod:`vsi.core.profile`; read where ``run.profiled``). The train starts with its first
    block at ``Y = run.Y0`` (``< 0``: on the approach)."""
    n_spans, n, n_blk = span_start.shape[0], M_band.shape[1], bp.shape[0]
    v0, dt_nom, t_max, prescribed = run.v0, run.dt, run.t_max, run.prescribed
    damped = a0 > 0.0 or a1 > 0.0
    p_tail = tail_bandwidth(M_band, K_band, mid, n)
    geo = (span_start, span_end, h, n_el, table, el_dofs, span_dofs)
    mats = (M_band, K_band, mid, p_tail)
    th, sh, bh, info, span_speed, span_energy, span_min_u2, span_impact, span_peak, rows, outs = (
        _outputs(capacity, n_spans, n_blk))
    (A_band, LF, dt_fact, LM, X, Z, Sw, wel, wg, rng_fail, act, Jm, piv, du, W, Gm, share,
     lam_save, chg, led, E, acc, rng, tot, blk, q, vq) = _workspace(M_band, bp, n_el, geo)
    # M_b qdot and K q, kept for the next step; the first block at the start of the first span
    Mv, Kq, Y, vY, t = X[X_MV], X[X_KQ], run.Y0, v0, 0.0
    bs, Vb, eb, Fb, st, target, sprung = _blocks_at_entry(bp, v0, geo, rng, tot, blk, prof, run)
    ride = run.profiled
    lo, hi, el_lo, el_hi = blk[0], blk[1], blk[2], blk[3]  # the stepped block (_block)
    _row(th, sh, 0, t, Y, vY, 0.0, 0.0, np.nan, np.nan, 0, 1, t, Y, False, q, el_dofs, H_mid,
         e_mid, acc, span_peak, bp, st, E, led, rng, tot, sprung, ride)
    nrow, steps, min_u2, status, cause, fail_t = 1, 0, 0.0, RUNNING, FAIL_NONE, np.nan
    dt_win = dt_fail = 0.0  # the window's step size (0: none yet); that of one too large

    while status == RUNNING:
        th, sh, bh = grow(th, nrow, 2), grow(sh, nrow, 2), grow_nan(bh, nrow, 2)
        while status == RUNNING and nrow + 2 <= th.shape[0]:
            if steps >= run.max_steps or t >= t_max - 1e-12 * dt_nom:
                status = TIME_LIMIT
                break
            _keep_multipliers(st, lam_save, False)
            # land exactly on the next change of kinematics (vsi.core.stepping)
            dt, landing = first_step(Y, v0 if prescribed else vY, dt_nom, t_max, t, target)
            ok, halvings, it, dY, P, dt_prev, Y_prev = False, 0, 0, 0.0, 0.0, 0.0, Y
            cause = FAIL_NEWTON  # unless a break below says otherwise
            for attempt in range(60):
                fi = 0 if dt == dt_nom else 1  # which factor
                if dt != dt_fact[fi]:
                    dt_fact[fi] = -1.0  # until the new factor is complete
                    if not factor_step_matrix(M_band, K_band, a0, a1, dt, A_band, LF[fi], lo, hi):
                        cause = FAIL_NONFINITE
                        break
                    dt_fact[fi] = dt
                wel[-1, WIN_ON] = 0
                if fi == 0:
                    yes, first, last, axial = window_covers(dt, dt_win, bp, eb, rng, wel)
                    if not yes and last >= 0:
                        dt_win, dt_fail = _rebuild_window(dt, dt_win, dt_fail, rng, rng_fail,
                                                          LF[0], lo, mid, hi, geo, first,
                                                          last, axial, Sw, wel, wg, X[X_RHS])
                    wel[-1, WIN_ON] = 1 if last >= 0 and wel[-1, WIN_NDOF] > 0 else 0
                if ride:  # the profile at Newton's first iterate (train_step.ride_predict)
                    tot[T_RDY0] = (v0 if prescribed else vY) * dt
                    (tot[T_RKY], tot[T_RP], tot[T_RP + 1], tot[T_RP + 2], tot[T_RP + 3],
                     tot[T_RP + 4]) = ride_predict(Y, tot[T_RDY0], dt, bp, st, Fb, prof,
                                                   run.prof_s0, 1.0 / run.prof_ds, rng[0],
                                                   rng[1])
                conv, it, dY, P = train_newton(dt, Y, vY, q, LF[fi], lo, mid, hi, bp, bs, Vb,
                                               eb, Fb, st, span_start, h, prof, table, el_dofs,
                                               X, Z, Sw, wel, act, Jm, piv, du, rng, tot, run)
                ok, retry, dt, halvings, landing, dt_prev, Y_prev, cause = after_attempt(
                    conv, np.isfinite(dY), Y + dY, target, dt, halvings, landing, dt_prev,
                    Y_prev, cause, prescribed, run.Y_scale)
                if not retry:
                    break
                if not conv:
                    _keep_multipliers(st, lam_save, True)  # a hard step: retry at half the size
            if not ok:
                status, fail_t = DIVERGED, t
                break

            # accept the step: the blocks, the structure, then the history
            n_on = _accept(dt, dY, P, Y, q, vq, X, bp, bs, n_spans, Vb, eb, Fb, st, bh, nrow,
                           led, prescribed, rng, tot, sprung, ride)
            if damped:
                led[L_DISS] += damping_work(M_band, K_band, X[X_DQ], a0, a1, dt, lo, hi)
            _advance_structure(X, q, vq, acc, R_acc, acc_rng, dt, lo, hi)
            vmid, t_mid, Y_mid = dY / dt, t + 0.5 * dt, Y + 0.5 * dY
            Y, vY, t = Y + dY, (v0 if prescribed else 2.0 * dY / dt - vY), t + dt
            steps += 1
            kb2, ub2 = band_pair_matvec(M_band, K_band, vq, q, Mv, Kq, lo, hi, mid, p_tail)
            if landing:
                vY, kb2, ub2 = _consistent_velocities(vY, q, vq, X, bp, bs, Vb, eb, Fb, st,
                                                      rng, LM, W, Gm, share, led, blk, geo,
                                                      mats, run)
            # the spans left behind enter with their energies as they were left
            KB, UB = 0.5 * kb2 + led[L_KBF], 0.5 * ub2 + led[L_UBF]
            _energies(bp, st, vY, E, rng, tot, sprung, ride)
            _record(th, nrow, t, Y, vY, E, KB, UB, led, P if prescribed else np.nan, vmid, it,
                    n_on)
            _deck(q, el_dofs, H_mid, e_mid, sh, nrow, acc, n_spans, t, Y, t_mid, Y_mid,
                  span_peak, True)
            nrow += 1
            min_u2 = min(min_u2, min_deflection(q, el_dofs, H_el, n_el, span_min_u2, 0.0, -1,
                                                 el_lo, el_hi))
            lost = run.stop_on_contact_loss and _any_lost(bp, st)
            status, cause, fail_t = status_after_step(Y, vY, KB + UB, lost, t, cause, fail_t, run)
            if status != RUNNING:
                break
            if not landing:
                continue

            # a change of kinematics: every block whose change falls on this instant; a new
            # stepped block wants new factors and a new window
            vY, KB, UB, dt_nom, target, dt_win = _change(vY, Y, dt_nom, dt_win, q, vq, X, bp,
                                                         bs, rng, tot, Vb, eb, Fb, st, chg, LM,
                                                         W, Gm, share, led, dt_fact, blk, outs,
                                                         geo, mats, run, nrow)
            lo, hi, el_lo, el_hi = blk[0], blk[1], blk[2], blk[3]
            _row(th, sh, nrow, t, Y, vY, KB, UB, np.nan, np.nan, 0, rng[1] - rng[0], t, Y,
                 False, q, el_dofs, H_mid, e_mid, acc, span_peak, bp, st, E, led, rng, tot,
                 sprung, ride)
            nrow += 1
            status = EXITED if bs[n_blk - 1] >= n_spans else status

    _finish_info(info, status, nrow, t, Y, min_u2, fail_t, cause, steps)
    return TrainCrossing(th, sh, bh, info, span_speed, span_energy, span_min_u2, span_impact,
                         span_peak, rows, st, q, vq)


# --- the concerns of the loop (module docstring) -------------------------------------------

@jit
def _outputs(capacity, n_spans, n_blk):
    """The arrays of a :class:`vsi.core.records.TrainCrossing` but the state: ``hist``
    (``capacity`` rows of ``N_TH``, grown by the loop), ``deck`` per row the midspan ``u2``
    of every span then its filtered acceleration, ``forces`` per row every block's contact
    force along then across the guideway (NaN off it), ``info`` (``N_TI``, ``TI_*``), the
    per-span tables (speed and structure's energy as the first block leaves the span, its
    smallest ``u2``, the impact losses at its supports), ``span_peak[s]``: the largest
    downward midspan deflection with its ``t`` and ``Y``, then the largest ``|acceleration|``
    with its ``t`` and ``Y``, and ``rows[s]``: the rows recorded as the first and as the
    last block left span ``s`` (-1: not yet; the last only where the span is then left to
    its free vibration, :func:`_block`), then the tuple ``outs`` of :func:`_change`."""
    th = np.empty((capacity, N_TH))
    sh = np.empty((capacity, 2 * n_spans))
    bh = np.full((capacity, 2 * n_blk), np.nan)
    info = np.full(N_TI, np.nan)
    span_speed = np.full(n_spans, np.nan)
    span_energy = np.full(n_spans, np.nan)
    span_min_u2 = np.zeros(n_spans)
    span_impact = np.zeros(n_spans)
    span_peak = np.zeros((n_spans, 6))
    span_peak[:, 1:3] = np.nan
    span_peak[:, 4:6] = np.nan
    rows = np.full((n_spans, 2), -1, dtype=np.int64)
    return (th, sh, bh, info, span_speed, span_energy, span_min_u2, span_impact, span_peak, rows,
            (info, span_speed, span_energy, span_impact, rows))


@jit
def _workspace(M_band, bp, n_el, geo):
    """The loop's work arrays, allocated once: the step matrix and its two factors ``LF``
    ([0] for the nominal step, with its compliance window, [1] for a transient one, a
    landing or a halving, so that neither is undone by the other) with their step sizes,
    the factor of ``M_b``, the step's structural vectors ``X`` (rows ``X_*``), the
    compliance window (:mod:`vsi.core.window`; full size only for a train with inertia),
    Newton's and the projections' work arrays (:mod:`vsi.core.train_step`), the ledger's
    accumulators ``led`` (``L_*``), the energies ``E = (KV, KS, US)``, the deck's
    accelerations, the blocks on the guideway ``rng``, the totals ``tot`` (``T_*``), the
    stepped block ``blk`` (``B_*``) and the structure's state ``q, qdot`` (at rest)."""
    n = M_band.shape[1]
    n_blk = bp.shape[0]
    n_spans, n_elements = geo[0].shape[0], geo[5].shape[0]
    A_band = np.empty_like(M_band)
    LF = np.empty((2, M_band.shape[0], n))
    dt_fact = np.full(2, -1.0)
    LM = np.empty_like(M_band)
    band_cholesky(M_band, LM, 0, n)  # M_b has no entries between spans: good for any block
    X = np.zeros((N_X, n))
    Z = np.zeros((2 * n_blk, n))
    n_w = 1
    for k in range(n_blk):
        if has_inertia(bp, k):
            n_w = min(n, MAX_DOFS)
    Sw = np.zeros((n_w + 1, n_w))
    wel = new_table(n_elements)
    wg = np.full((2, n), -1, dtype=np.int64)
    rng_fail = np.full(2, -1, dtype=np.int64)
    act = np.zeros((n_blk, 3), dtype=np.int64)
    Jm = np.zeros((2 * n_blk + 1, 2 * n_blk + 1))
    piv = np.zeros(2 * n_blk + 1, dtype=np.int64)
    du = np.zeros(2 * n_blk + 1)
    W = np.zeros((4 * n_blk + 3, n))
    Gm = np.zeros((2 * n_blk, 2 * n_blk))
    share = np.zeros(n_blk)
    lam_save = np.zeros((n_blk, 2))
    chg = np.zeros(n_blk, dtype=np.bool_)
    led = np.zeros(N_LED)
    E = np.zeros(3)
    acc = np.zeros(n_spans)
    rng = np.zeros(2, dtype=np.int64)
    tot = np.zeros(N_TOT)
    blk = np.zeros(N_B, dtype=np.int64)
    return (A_band, LF, dt_fact, LM, X, Z, Sw, wel, wg, rng_fail, act, Jm, piv, du, W, Gm,
            share, lam_save, chg, led, E, acc, rng, tot, blk, np.zeros(n), np.zeros(n))


@jit
def _blocks_at_entry(bp, v0, geo, rng, tot, blk, prof, run):
    """The blocks' spans ``bs``, shape functions ``Vb``, elements ``eb``, fields ``Fb`` and
    state ``st`` (rows ``S_*``) at entry, with the blocks on the guideway ``rng``, the
    totals ``tot`` (:func:`_totals`) and the stepped block ``blk`` (:func:`_block`): every
    block at rest on rigid ground (the first at ``Y0 = run.Y0``: at the start of the first
    span, where the beam is at rest too, u = 0, or on the approach), moving with ``Ydot =
    v0`` and, on a profile (``prof``, ``run.profiled``), riding it: ``y2 = r(S_k)``, ``ydot2 =
    r'(S_k) v0``; every suspension in static equilibrium (z = y2, the spring compressed by Fs
    / k); the multipliers at the static load. Returns them, the first change of kinematics
    and whether any block is sprung."""
    span_start, span_end, h, n_el, table, el_dofs, span_dofs = geo
    n_blk = bp.shape[0]
    bs = np.full(n_blk, -1, dtype=np.int64)
    Y0 = run.Y0
    if Y0 >= 0.0:
        bs[0] = 0
    Vb = np.zeros((n_blk, 2, 6, 10))
    eb = np.full((n_blk, 2), -1, dtype=np.int64)
    Fb = np.zeros((n_blk, 5, 6))
    st = np.zeros((n_blk, N_BS))
    for k in range(n_blk):
        st[k, S_G1] = 0.0
        st[k, S_G2] = 0.0
        st[k, S_VY1] = v0
        st[k, S_Z] = 0.0
        st[k, S_L1] = -bp[k].F1
        st[k, S_L2] = -(bp[k].F2 + bp[k].F_s)
        st[k, S_LOST] = np.nan
        if run.profiled and has_inertia(bp, k):
            r, rs, _ = profile_at(Y0 - bp[k].pos, prof, run.prof_s0, 1.0 / run.prof_ds)
            st[k, S_G2] = st[k, S_Z] = st[k, S_R] = r
            st[k, S_RS] = rs
            st[k, S_VY2] = rs * v0
    if bs[0] == 0:
        locate_block(Y0, 0, 0, bp, bs, Vb, eb, span_start, h, n_el, table)
    _totals(bp, bs, span_start.shape[0], rng, tot)
    _block(bs, geo, blk)
    return bs, Vb, eb, Fb, st, next_event(bp, bs, span_start, span_end), _any_sprung(bp)


@jit
def _block(bs, geo, blk):
    """The stepped block ``blk`` (``B_*``) for the blocks' spans ``bs``: the spans from the
    last block's to the first's (a block on the approach counts as on the first span, one
    departed as on the last), with their DOFs and elements. Behind it every block has
    passed: those spans vibrate freely, kept as they were left (:mod:`vsi.core.free_spans`
    follows them); ahead of it none has arrived: those are at rest. Where the spans share
    one DOF block (a continuous guideway, a chain stepped whole) it is the whole structure.
    Returns whether its DOFs changed."""
    n_el, span_dofs = geo[3], geo[6]
    n_spans = span_dofs.shape[0]
    s_lo = min(max(bs[bs.shape[0] - 1], 0), n_spans - 1)
    s_hi = min(max(bs[0], 0), n_spans - 1)
    lo, hi = span_dofs[s_lo, 0], span_dofs[s_hi, 1]
    if lo == 0 and hi == span_dofs[n_spans - 1, 1]:
        s_lo, s_hi = 0, n_spans - 1
    moved = lo != blk[B_LO] or hi != blk[B_HI]
    blk[B_LO], blk[B_HI], blk[B_S_LO], blk[B_S_HI] = lo, hi, s_lo, s_hi
    blk[B_EL_LO], blk[B_EL_HI] = s_lo * n_el, (s_hi + 1) * n_el
    return moved


@jit_inline
def _keep_multipliers(st, lam_save, restore):
    """Save the blocks' multipliers before a step into ``lam_save`` or, with ``restore``,
    put them back for a retry of the step (Newton starts from them)."""
    for k in range(st.shape[0]):
        if restore:
            st[k, S_L1] = lam_save[k, 0]
            st[k, S_L2] = lam_save[k, 1]
        else:
            lam_save[k, 0] = st[k, S_L1]
            lam_save[k, 1] = st[k, S_L2]


@jit
def _rebuild_window(dt, dt_win, dt_fail, rng, rng_fail, L, lo, mid, hi, geo, first, last,
                    axial, Sw, wel, wg, x):
    """A new compliance window on elements ``first .. last`` and ``MARGIN`` more ahead, for
    the factor ``L`` of a step of ``dt`` (:func:`vsi.core.window.build_window`), unless one
    of this size for the same blocks on the guideway was found too large already. Returns
    the window's step size and that of the last window found too large."""
    if dt == dt_fail and rng[0] == rng_fail[0] and rng[1] == rng_fail[1]:
        return dt_win, dt_fail
    el_dofs, span_dofs, n_el = geo[5], geo[6], geo[3]
    if not build_window(L, lo, mid, hi, el_dofs, first,
                        min(last + 1 + MARGIN, el_dofs.shape[0] - 1), axial, Sw, wel, wg, x,
                        span_dofs, n_el):
        # more DOFs under the train than the window holds: not tried again before the step
        # size or the blocks on the guideway change
        dt_fail = dt
        rng_fail[0], rng_fail[1] = rng[0], rng[1]
    return dt, dt_fail


@jit_inline
def _advance_structure(X, q, vq, acc, R_acc, acc_rng, dt, lo, hi):
    """The structure at the end of an accepted step, ``dq = X[X_DQ]`` on the stepped block
    ``[lo, hi)``: the deck's filtered acceleration over the step from the change of
    ``qdot`` (zero on the spans outside the block: those ahead are at rest, those behind
    :mod:`vsi.core.free_spans` follows), then ``qdot`` and ``q``."""
    c_v = 2.0 / dt
    for s in range(acc.shape[0]):
        a_s = 0.0
        if lo <= acc_rng[s, 0] and acc_rng[s, 1] <= hi:
            for i in range(acc_rng[s, 0], acc_rng[s, 1]):
                a_s += R_acc[s, i] * (c_v * X[X_DQ, i] - 2.0 * vq[i])
        acc[s] = a_s / dt
    for i in range(lo, hi):
        vq[i] = c_v * X[X_DQ, i] - vq[i]
        q[i] += X[X_DQ, i]


@jit
def _consistent_velocities(vY, q, vq, X, bp, bs, Vb, eb, Fb, st, rng, LM, W, Gm, share, led,
                           blk, geo, mats, run):
    """Before a change of kinematics, the velocities made consistent with the kinematics
    they leave, on the stepped block ``blk``: this O(dt^2) correction is numerical, not
    booked (``energy_residual`` shows it). Returns ``(Ydot, qdot^T M_b qdot, q^T K q)`` of
    the block."""
    el_dofs = geo[5]
    M_band, K_band, mid, p_tail = mats
    lo, hi = blk[B_LO], blk[B_HI]
    _rigid_ground_velocities(st, vY, rng, run.profiled)
    vY, loss, drive = project_train(vY, vq, bp, bs, geo[0].shape[0], Vb, eb, Fb, st, el_dofs,
                                    M_band, LM, lo, hi, run.prescribed, run.v0, W, Gm, share)
    led[L_NUMDISS] += loss
    led[L_WNUM] += drive
    kb2, ub2 = band_pair_matvec(M_band, K_band, vq, q, X[X_MV], X[X_KQ], lo, hi, mid, p_tail)
    return vY, kb2, ub2


@jit
def _finish_info(info, status, nrow, t, Y, min_u2, fail_t, cause, steps):
    """The run's ``info`` (``TI_*``) at its end."""
    info[TI_STATUS] = status
    info[TI_NROWS] = nrow
    info[TI_T] = t
    info[TI_Y] = Y
    info[TI_MIN_U2] = min_u2
    info[TI_FAIL_T] = fail_t
    info[TI_FAIL_CAUSE] = cause if status == DIVERGED else FAIL_NONE
    info[TI_NSTEPS] = steps


@jit
def _accept(dt, dY, P, Y, q, vq, X, bp, bs, n_spans, Vb, eb, Fb, st, bh, r, led, prescribed,
            rng, tot, sprung, ride):
    """Accept a converged step (``X[X_DQ] = dq``) for the blocks: their new positions and
    velocities, the suspensions' update, the work of the applied forces and torques, the
    dashpots' dissipation, the contact forces of row ``r`` of ``bh`` (NaN already off the
    guideway) and losses of contact. The blocks on rigid ground (outside ``rng``) enter the
    work through ``tot`` and are visited only where the train has suspensions (``sprung``):
    their ``ydot1`` is ``Ydot``, kept by the caller; on a track with a profile (``ride``)
    every block with inertia rides it, on the guideway and off it (``y2`` with ``r(S_k)``). The
    structure itself is updated by the caller. Returns the number of blocks on the guideway
    during the step."""
    n_blk = bp.shape[0]
    k_lo, k_hi = rng[0], rng[1]
    dW = (tot[T_TR] + tot[T_F1OFF]) * dY
    every = sprung or ride
    c_v = 2.0 / dt
    for k in range(0 if every else k_lo, n_blk if every else k_hi):
        on = k_lo <= k < k_hi
        rides = ride and has_inertia(bp, k)
        r1 = rs1 = 0.0
        if rides:  # the profile at the end of the step (train_step.ride_predict, ride_at)
            r1, rs1 = ride_at(Fb, k, dY - tot[T_RDY0])
        if rides and not on and bp[k].k_s == 0.0:
            # an unsprung block on rigid ground: y2 = r(S_k) (most of a long train on a short
            # guideway: the short way)
            dy2 = r1 - st[k, S_G2]
            dW += bp[k].F2 * dy2
            st[k, S_VY2] = c_v * dy2 - st[k, S_VY2]
            st[k, S_G2] = st[k, S_R] = r1
            st[k, S_RS] = rs1
            continue
        if not (on or rides or bp[k].k_s > 0.0):
            continue
        g1n, g2n = position(Fb, k, 1, bp, bs, n_spans)
        if rides:
            g2n += r1
            st[k, S_R] = r1
            st[k, S_RS] = rs1
        dy1 = dY + g1n - st[k, S_G1]
        dy2 = g2n - st[k, S_G2]
        if bp[k].k_s > 0.0:
            _, _, a, b = suspension(bp, st, k, dt)
            f0 = bp[k].k_s * (st[k, S_Z] - st[k, S_G2]) + bp[k].F_s
            dz = (b * dt * st[k, S_VZ] + bp[k].F_s + a * dy2 - f0) / (a + b)
            vz = 2.0 * dz / dt - st[k, S_VZ]
            st[k, S_AZ] = max(st[k, S_AZ], abs(vz - st[k, S_VZ]) / dt)
            led[L_DISSS] += bp[k].c_s * (dz - dy2) ** 2 / dt
            dW += bp[k].F_s * dz
            st[k, S_Z] += dz
            st[k, S_VZ] = vz
        if not on:
            if rides:  # on rigid ground, y2 = r(S_k): its work and velocity (as above)
                dW += bp[k].F2 * dy2
                st[k, S_VY2] = c_v * dy2 - st[k, S_VY2]
                st[k, S_G2] = g2n
            continue
        dW += bp[k].F1 * dy1 + bp[k].F2 * dy2
        st[k, S_VY1] = 2.0 * dy1 / dt - st[k, S_VY1]
        st[k, S_VY2] = 2.0 * dy2 / dt - st[k, S_VY2]
        st[k, S_G1] = g1n
        st[k, S_G2] = g2n
        if on:
            l1, l2 = _multipliers(bp, st, k)
            bh[r, k] = -l1
            bh[r, n_blk + k] = -l2
            static = bp[k].F2 + bp[k].F_s
            if (bp[k].wheel and static != 0.0 and -l2 / static < 0.0
                    and np.isnan(st[k, S_LOST])):
                st[k, S_LOST] = Y + 0.5 * dY - bp[k].pos
            # the end of the step becomes its start: the shape functions' nonzero blocks
            # (axial fields on DOFs 6..9, bending fields on 0..5; kinematics.point_basis)
            for f in range(6):
                Fb[k, 0, f] = Fb[k, 1, f]
            for f in range(3):
                for j in range(6, 10):
                    Vb[k, 0, f, j] = Vb[k, 1, f, j]
                for j in range(6):
                    Vb[k, 0, 3 + f, j] = Vb[k, 1, 3 + f, j]
            eb[k, 0] = eb[k, 1]
    led[L_WEXT] += dW
    if prescribed:
        led[L_WDRV] += P * dY
    return k_hi - k_lo


@jit
def _change(vY, Y, dt_nom, dt_win, q, vq, X, bp, bs, rng, tot, Vb, eb, Fb, st, chg, LM, W, Gm,
            share, led, dt_fact, blk, outs, geo, mats, run, nrow):
    """The blocks whose change of kinematics falls on ``Y`` (``chg``) move on to their next
    kinematics: one perfectly plastic impact onto all the new constraints at once
    (formulation note, Sec. 6), on the stepped block before and after (:func:`_block`). The
    Carnot loss is booked to the blocks that changed, in proportion to their own velocity
    jumps (equally where those vanish), and to the span of the support each passed; the
    applied forces' work through the positions' jumps to ``L_JUMP``. The first block's
    departure from a span records that span's speed and energy (``outs``: the run's
    ``info``, the span tables and ``rows``, :func:`_outputs`; ``nrow`` the row about to be
    recorded); the last block's arrival at the end, the exit speed, its departure the energy
    left in the structure. A span the last block leaves keeps its state, its energy booked
    to ``L_KBF``, ``L_UBF``; a new block invalidates the step's factors ``dt_fact`` and the
    window ``dt_win``. Then the blocks on the guideway and their totals, the nominal step
    for the new speed (:func:`vsi.core.stepping.span_step`) and the next change. Returns
    ``(vY, KB, UB, dt_nom, target, dt_win)``."""
    span_start, span_end, h, n_el, table, el_dofs, span_dofs = geo
    M_band, K_band, mid, p_tail = mats
    info, span_speed, span_energy, span_impact, rows = outs
    n_blk, n_spans = bp.shape[0], span_start.shape[0]
    n_chg = 0
    for k in range(n_blk):
        chg[k] = False
        if bs[k] < n_spans:
            bnd = span_start[0] if bs[k] < 0 else span_end[bs[k]]
            if abs(bp[k].pos + bnd - Y) <= 1e-9 * run.Y_scale:
                chg[k] = True
                n_chg += 1
    first_left = chg[0] and bs[0] >= 0
    if first_left:
        span_speed[bs[0]] = vY
        rows[bs[0], 0] = nrow
    if chg[n_blk - 1] and bs[n_blk - 1] == n_spans - 1:
        info[TI_EXIT_SPEED] = vY  # the last block reaches the end, before departing

    _rigid_ground_velocities(st, vY, rng, run.profiled)
    q2 = q.reshape((1, q.shape[0]))
    for k in range(n_blk):
        if chg[k]:
            bs[k] += 1
            if bs[k] < n_spans:
                locate_block(Y, k, 0, bp, bs, Vb, eb, span_start, h, n_el, table)
                block_fields(k, 0, Vb, eb, el_dofs, q2, 0, Fb, 0)
            else:
                eb[k, 0] = -1
    lo, s_lo = blk[B_LO], blk[B_S_LO]  # the block being left
    moved = _block(bs, geo, blk)
    vY, carnot, drive = project_train(vY, vq, bp, bs, n_spans, Vb, eb, Fb, st, el_dofs, M_band,
                                      LM, lo, blk[B_HI], run.prescribed, run.v0, W, Gm, share)
    led[L_WIMP] += drive
    led[L_IMPACT] += carnot
    total = 0.0
    for k in range(n_blk):
        if chg[k]:
            total += share[k]
    jump = 0.0
    for k in range(n_blk):
        if not chg[k]:
            continue
        part = carnot * share[k] / total if total > 0.0 else carnot / n_chg
        st[k, S_IMP] += part
        s = min(max(bs[k] - 1, 0), n_spans - 1)  # the span whose support the block passed
        span_impact[s] += part
        g1n, g2n = position(Fb, k, 0, bp, bs, n_spans)
        if run.profiled and has_inertia(bp, k):
            g2n += st[k, S_R]  # the profile is continuous: it cancels in the jump
        jump += bp[k].F1 * (g1n - st[k, S_G1]) + bp[k].F2 * (g2n - st[k, S_G2])
        st[k, S_G1] = g1n
        st[k, S_G2] = g2n
    led[L_JUMP] += jump
    led[L_WEXT] += jump
    for s in range(s_lo, blk[B_S_LO]):  # spans left to their free vibration
        kb2, ub2 = band_pair_matvec(M_band, K_band, vq, q, X[X_MV], X[X_KQ], span_dofs[s, 0],
                                    span_dofs[s, 1])
        led[L_KBF] += 0.5 * kb2
        led[L_UBF] += 0.5 * ub2
        rows[s, 1] = nrow
    kb2, ub2 = band_pair_matvec(M_band, K_band, vq, q, X[X_MV], X[X_KQ], blk[B_LO], blk[B_HI],
                                mid, p_tail)
    KB, UB = 0.5 * kb2 + led[L_KBF], 0.5 * ub2 + led[L_UBF]
    if moved:
        dt_fact[0] = dt_fact[1] = -1.0
        dt_win = 0.0
    if first_left:
        span_energy[bs[0] - 1] = KB + UB
    if bs[n_blk - 1] >= n_spans:
        info[TI_E_STRUCT] = KB + UB
    if run.steps_per_element > 0.0:
        # the shortest element (run.Y_scale), which the contact points cross at this speed
        dt_nom = span_step(run.Y_scale, vY, run.steps_per_element, run.dt_axial, dt_nom)
    _totals(bp, bs, n_spans, rng, tot)
    return vY, KB, UB, dt_nom, next_event(bp, bs, span_start, span_end), dt_win


@jit
def _row(th, sh, r, t, Y, vY, KB, UB, P, vmid, it, n_on, t_mid, Y_mid, has_acc, q, el_dofs,
         H_mid, e_mid, acc, span_peak, bp, st, E, led, rng, tot, sprung, ride):
    """Row ``r`` of the histories: the blocks' energies (:func:`_energies`), the run's
    history (:func:`_record`) and the deck's (:func:`_deck`)."""
    _energies(bp, st, vY, E, rng, tot, sprung, ride)
    _record(th, r, t, Y, vY, E, KB, UB, led, P, vmid, it, n_on)
    _deck(q, el_dofs, H_mid, e_mid, sh, r, acc, acc.shape[0], t, Y, t_mid, Y_mid, span_peak,
          has_acc)


@jit
def _energies(bp, st, vY, E, rng, tot, sprung, ride):
    """``E = (KV, KS, US)``: the blocks' kinetic energy (their translation and the wheels'
    rotation), the sprung masses' and the suspension springs' energy (the blocks on rigid
    ground, outside ``rng``, move with ``Ydot``, and on a profile, ``ride``, vertically with
    ``ydot2``)."""
    KV = 0.5 * (tot[T_IY] + tot[T_MOFF]) * vY**2
    KS = 0.5 * tot[T_SM] * vY**2
    US = 0.0
    for k in range(rng[0], rng[1]):
        KV += 0.5 * bp[k].M * (st[k, S_VY1] ** 2 + st[k, S_VY2] ** 2)
    for k in range(bp.shape[0] if ride else 0):
        if not rng[0] <= k < rng[1]:
            KV += 0.5 * bp[k].M * st[k, S_VY2] ** 2
    for k in range(bp.shape[0] if sprung else 0):
        if bp[k].k_s > 0.0:
            KS += 0.5 * bp[k].m_s * st[k, S_VZ] ** 2
            # 1/2 k (z - y2 - e)^2 with e = -Fs / k: zero stretch of the unloaded spring
            x = st[k, S_Z] - st[k, S_G2] + bp[k].F_s / bp[k].k_s
            US += 0.5 * bp[k].k_s * x * x
    E[0] = KV
    E[1] = KS
    E[2] = US


@jit
def _record(th, r, t, Y, vY, E, KB, UB, led, P, vmid, it, n_on):
    """Write history row ``r``."""
    th[r, TH_T] = t
    th[r, TH_Y] = Y
    th[r, TH_YDOT] = vY
    th[r, TH_KV] = E[0]
    th[r, TH_KS] = E[1]
    th[r, TH_US] = E[2]
    th[r, TH_KB] = KB
    th[r, TH_UB] = UB
    th[r, TH_WEXT] = led[L_WEXT]
    th[r, TH_WDRV] = led[L_WDRV]
    th[r, TH_WIMP] = led[L_WIMP] + led[L_WNUM]
    th[r, TH_DISS] = led[L_DISS]
    th[r, TH_DISSS] = led[L_DISSS]
    th[r, TH_IMPACT] = led[L_IMPACT]
    th[r, TH_JUMP] = led[L_JUMP]
    th[r, TH_NUMDISS] = led[L_NUMDISS]
    th[r, TH_P] = P
    th[r, TH_VMID] = vmid
    th[r, TH_ITER] = it
    th[r, TH_NON] = n_on


@jit
def _deck(q, el_dofs, H_mid, e_mid, sh, r, acc, n_spans, t, Y, t_mid, Y_mid, span_peak,
          has_acc):
    """Row ``r`` of the deck's history: every span's midspan ``u2`` (at ``t``, ``Y``) and, for
    a step (``has_acc``), its filtered acceleration ``acc`` over the step (at its midpoint
    ``t_mid``, ``Y_mid``); the peaks with their times and positions."""
    for s in range(n_spans):
        w = 0.0
        e = e_mid[s]
        for k in range(6):
            i = el_dofs[e, k]
            if i >= 0:
                w += H_mid[s, k] * q[i]
        sh[r, s] = w
        if -w > span_peak[s, 0]:
            span_peak[s, 0] = -w
            span_peak[s, 1] = t
            span_peak[s, 2] = Y
        if has_acc:
            sh[r, n_spans + s] = acc[s]
            if abs(acc[s]) > span_peak[s, 3]:
                span_peak[s, 3] = abs(acc[s])
                span_peak[s, 4] = t_mid
                span_peak[s, 5] = Y_mid
        else:
            sh[r, n_spans + s] = np.nan


@jit
def _rigid_ground_velocities(st, vY, rng, ride):
    """The velocities ``ydot = (Ydot, 0)`` of the blocks on rigid ground (outside ``rng``),
    which the steps leave to ``Ydot`` (:func:`_accept`), for a projection; on a profile
    (``ride``) their ``ydot2``, which the steps keep, is left as it is."""
    for k in range(st.shape[0]):
        if not rng[0] <= k < rng[1]:
            st[k, S_VY1] = vY
            if not ride:
                st[k, S_VY2] = 0.0


@jit
def _totals(bp, bs, n_spans, rng, tot):
    """The blocks on the guideway ``rng = (k_lo, k_hi)`` and the totals ``tot[T_*]``
    (:mod:`vsi.core.layout`), from the blocks' spans ``bs``."""
    n_blk = bp.shape[0]
    k_lo = 0
    while k_lo < n_blk and bs[k_lo] >= n_spans:
        k_lo += 1
    k_hi = k_lo
    while k_hi < n_blk and 0 <= bs[k_hi] < n_spans:
        k_hi += 1
    rng[0], rng[1] = k_lo, k_hi
    for i in range(tot.shape[0]):
        tot[i] = 0.0
    for k in range(n_blk):
        tot[T_IY] += bp[k].Iy
        tot[T_SM] += bp[k].m_s
        tot[T_TR] += bp[k].TR
        if not k_lo <= k < k_hi:
            tot[T_MOFF] += bp[k].M
            tot[T_F1OFF] += bp[k].F1


@jit
def _any_sprung(bp):
    for k in range(bp.shape[0]):
        if bp[k].k_s > 0.0:
            return True
    return False


@jit
def _any_lost(bp, st):
    for k in range(bp.shape[0]):
        if not np.isnan(st[k, S_LOST]):
            return True
    return False

