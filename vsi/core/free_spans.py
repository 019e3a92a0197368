"""The free vibration of the spans a vehicle has left on a chain of simply supported spans.

The time loop (:mod:`vsi.core.integrator`) steps only the span under the vehicle; each span
it leaves keeps, in ``q`` and ``vq``, its state at that instant, and the ledger carries its
energy as a constant. Nothing acts on such a span any more, so its motion is the free
response of a linear system, and the same midpoint rule applied to it decouples exactly in
its modes (``K phi = omega^2 M phi``, ``phi^T M phi = 1``; Rayleigh damping is diagonal in
them): per mode and step

    [eta1, v1] = T(dt) [eta0, v0],   T = 1/det [[a - b k, 2 b], [-2 k, 2 - a - b k]],
    a = 1 + dt c / 2,  b = dt / 2,  k = dt omega^2 / 2,  c = a0 + a1 omega^2,
    det = a + b k,

which is what the time loop would have computed had it stepped the whole chain (the
``free_spans="integrated"`` option does, for checks), at a cost per step independent of the
number of spans:

* energies and dissipation need only the second moments of the modal states summed over the
  spans of one type (same length and section): ``S <- T S T^T`` per mode. Undamped, ``T``
  turns ``v + i omega eta`` by an angle, so ``Svv + omega^2 Sqq`` stays constant and
  ``(Svv - omega^2 Sqq) + 2 i omega Sqv`` turns by twice that angle: two numbers a mode;
* the first span's midspan deflection (a history column) follows that span alone;
* the largest deflection of a span after the vehicle left it is found span by span, with
  bounds that let most rows go unevaluated. Undamped, the midpoint rule conserves each
  mode's energy; damped, it only removes energy. So the modal amplitudes
  ``A_i = sqrt(eta_i^2 + v_i^2 / omega_i^2)`` never grow, and
  ``|u2(x)| <= sum_i A_i |phi_i(x)|`` for all later times: a span, or a point of it, whose
  bound is below the largest deflection it already had is done for good. At the other
  points the ``N_LOW`` modes of largest bound are summed and the rest is bounded by its
  amplitudes; and since the map of one step changes a mode's state by at most
  ``rho_i = |T_i - I|`` (spectral norm, in the energy norm in which ``|T_i| <= 1``), ``k``
  steps change that sum by at most ``k R`` with ``R = sum_low A_i rho_i |phi_i(x)|``, and
  within a run of equal steps its second differences are at most
  ``R2 = sum_low A_i rho_i^2 |phi_i(x)|``, so that it stays above its value plus ``k`` times
  its next step's change less ``R2 k (k - 1) / 2``. A point whose sum, less the rest's
  bound, stays above the span's minimum by either bound for ``k`` steps cannot beat it
  there, so the low modes jump ``k`` rows at once (a run of equal steps as one matrix power),
  and the full modal sum is formed, after bringing every mode up to date the same way, only
  at rows where no bound excludes a new minimum. The result is that of summing every mode
  at every point and step, at a cost that grows with the rows where a span comes close to
  its largest deflection, not with the rows it spends behind the vehicle.

A train (:func:`train_free_vibration`) leaves a span when its last block does. Its deck
check reads every span's midspan deflection and filtered acceleration at every row, so each
span behind is also stepped in the modes that show there (the symmetric bending modes, and
for the acceleration those up to the cut-off ``f_c``): a cost per row proportional to the
spans behind, with a small constant, against a banded step of the whole span.
"""

import numpy as np

from ._jit import hold, jit, jit_inline
from .banded import U, band_matvec, band_pair_matvec
from .layout import (EXITED, H_DISS, H_KB, H_KBF, H_MID, H_T, H_UB, H_UBF, TH_DISS, TH_KB, TH_T,
                     TH_UB, TH_Y, TI_E_STRUCT, TI_MIN_U2, TI_STATUS)

# modes summed at the points of a tracked span (the rest is bounded)
N_LOW = 12
# binary powers T^(2^b), b < N_POW, of a mode's propagator kept for the jumps of tracking
N_POW = 16


@jit
def _propagator(dt, w2, c):
    a = 1.0 + 0.5 * dt * c
    b = 0.5 * dt
    k = 0.5 * dt * w2
    det = a + b * k
    return (a - b * k) / det, 2.0 * b / det, -2.0 * k / det, (2.0 - a - b * k) / det


@jit
def free_vibration(hist, nrow, leave_row, span_dofs, span_type, Phi, w2, P_eval, P_mid,
                   q, vq, M_band, a0, a1, span_min_u2):
    """Replace the frozen energies of the spans left behind by their free vibration.

    ``hist`` rows ``0..nrow-1`` as written by ``integrate``: adds to ``H_KB``, ``H_UB`` the
    kinetic and strain energy of the spans behind minus the constants ``H_KBF``, ``H_UBF``
    the time loop booked for them, to ``H_DISS`` their dissipation, and writes ``H_MID``
    after the first span is left. ``span_type[s]`` indexes the per-type modal data:
    ``Phi[t]`` (``nb x nb``, columns mass-normalised modes on the span's DOF block), ``w2[t]``
    (``omega^2``, rad^2/s^2), ``P_eval[t]`` (``u2`` of each mode at the nodes and element
    midpoints, ``n_pts x nb``), ``P_mid`` (``u2`` of each mode of the first span at its
    midspan). Updates ``span_min_u2`` and returns its smallest value.
    """
    n_spans = span_dofs.shape[0]
    n_types, nb = w2.shape
    peak, n_shows = _mode_peaks(P_eval, P_mid, span_type[0])
    eta, eta_v = _modal_states(leave_row, nrow, span_dofs, span_type, Phi, q, vq, M_band)
    # each span's largest deflection after it was left (on copies: eta[0] is stepped below)
    run_end = _run_ends(hist, nrow)
    for s in range(n_spans):
        if leave_row[s] < 0 or leave_row[s] >= nrow - 1:
            continue
        t_ = span_type[s]
        span_min_u2[s] = _track_span(eta[s].copy(), eta_v[s].copy(), leave_row[s], nrow,
                                     hist, run_end, w2[t_], a0, a1, P_eval[t_], peak[t_],
                                     n_shows[t_], span_min_u2[s])
    Sqq, Sqv, Svv, behind, E_sum, Dm, Xm, R2, T, C, cdt = _moments(n_types, nb)
    diss = 0.0
    dt_T = -1.0
    damped = a0 > 0.0 or a1 > 0.0
    joined = 0  # spans 0 .. joined - 1 have been added to the moments
    for r in range(1, nrow):
        dt = hist[r, H_T] - hist[r - 1, H_T]
        if dt > 0.0:
            if dt != dt_T:
                _moment_propagators(dt, w2, a0, a1, T, C, R2, cdt)
                dt_T = dt
            diss = _step_moments(diss, damped, behind, T, C, R2, cdt, Sqq, Sqv, Svv, Dm, Xm)
            if 0 <= leave_row[0] < r:
                _advance(eta, eta_v, 0, T, span_type[0], n_shows[span_type[0]])
        while joined < n_spans and 0 <= leave_row[joined] <= r:  # spans are left in order
            s = joined
            joined += 1
            if leave_row[s] == r and r < nrow - 1:
                _join(eta, eta_v, s, span_type[s], w2, damped, behind, Sqq, Sqv, Svv, E_sum,
                      Dm, Xm)
        if 0 <= leave_row[0] < r:
            t0 = span_type[0]
            hist[r, H_MID] = _dot4(eta, P_mid, 0, n_shows[t0])
        kb, ub = _moment_energies(damped, behind, w2, Sqq, Svv, E_sum, Dm)
        hist[r, H_KB] += 0.5 * kb - hist[r, H_KBF]
        hist[r, H_UB] += 0.5 * ub - hist[r, H_UBF]
        hist[r, H_DISS] += diss
    return span_min_u2.min()


@jit
def _moments(n_types, nb):
    """The second moments per type and mode, summed over the spans behind, of ``eta^2``,
    ``eta v``, ``v^2`` (``Sqq, Sqv, Svv``; damped), the spans behind per type, and undamped
    each mode's sum of energies ``E = Svv + w2 Sqq`` (constant, summed over the modes) and
    ``D + iX`` with ``D = Svv - w2 Sqq``, ``X = 2 omega Sqv``, which turns by twice the
    step's angle (module docstring); then the propagators of the last step size (nearly
    every step has the nominal one), one contiguous array per entry so that the update of
    the moments vectorises (:func:`_moment_propagators`)."""
    return (np.zeros((n_types, nb)), np.zeros((n_types, nb)), np.zeros((n_types, nb)),
            np.zeros(n_types, dtype=np.int64), np.zeros(n_types), np.zeros((n_types, nb)),
            np.zeros((n_types, nb)), np.zeros((2, n_types, nb)), np.zeros((4, n_types, nb)),
            np.zeros((9, n_types, nb)), np.zeros((n_types, nb)))


@jit_inline
def _step_moments(diss, damped, behind, T, C, R2, cdt, Sqq, Sqv, Svv, Dm, Xm):
    """One step of the moments of the spans behind (:func:`_moments`); returns ``diss``
    with the step's dissipation added."""
    n_types, nb = Sqq.shape
    for t_ in range(n_types):
        if behind[t_] == 0:
            continue
        if damped:
            for i in range(nb):
                d1 = T[0, t_, i] - 1.0
                T12 = T[1, t_, i]
                diss += cdt[t_, i] * (d1 * d1 * Sqq[t_, i] + 2.0 * d1 * T12 * Sqv[t_, i]
                                      + T12 * T12 * Svv[t_, i])
            for i in range(U(nb)):
                qq, qv, vv = Sqq[t_, i], Sqv[t_, i], Svv[t_, i]
                Sqq[t_, i] = C[0, t_, i] * qq + C[1, t_, i] * qv + C[2, t_, i] * vv
                Sqv[t_, i] = C[3, t_, i] * qq + C[4, t_, i] * qv + C[5, t_, i] * vv
                Svv[t_, i] = C[6, t_, i] * qq + C[7, t_, i] * qv + C[8, t_, i] * vv
        else:
            for i in range(U(nb)):
                d, x = Dm[t_, i], Xm[t_, i]
                Dm[t_, i] = R2[0, t_, i] * d - R2[1, t_, i] * x
                Xm[t_, i] = R2[1, t_, i] * d + R2[0, t_, i] * x
    return diss


@jit_inline
def _join(eta, eta_v, s, t_, w2, damped, behind, Sqq, Sqv, Svv, E_sum, Dm, Xm):
    """Span ``s`` (of type ``t_``, modal state ``eta[s], eta_v[s]``) joins the moments."""
    behind[t_] += 1
    for i in range(w2.shape[1]):
        x, v = eta[s, i], eta_v[s, i]
        if damped:
            Sqq[t_, i] += x * x
            Sqv[t_, i] += x * v
            Svv[t_, i] += v * v
        else:
            E_sum[t_] += v * v + w2[t_, i] * x * x
            Dm[t_, i] += v * v - w2[t_, i] * x * x
            Xm[t_, i] += 2.0 * np.sqrt(w2[t_, i]) * x * v


@jit_inline
def _moment_energies(damped, behind, w2, Sqq, Svv, E_sum, Dm):
    """Twice the kinetic and the strain energy of the spans behind, ``(kb, ub)``."""
    kb = ub = 0.0
    n_types, nb = Sqq.shape
    for t_ in range(n_types):
        if behind[t_] == 0:
            continue
        if damped:
            kb += _dot4(Svv, None, t_, nb)
            ub += _dot4(Sqq, w2, t_, nb)
        else:
            sD = _dot4(Dm, None, t_, nb)
            kb += 0.5 * (E_sum[t_] + sD)
            ub += 0.5 * (E_sum[t_] - sD)
    return kb, ub


@jit
def _mode_peaks(P_eval, P_mid, type0):
    """Per span type and mode, the largest ``|u2|`` over the evaluation points, and how many
    modes show in ``u2`` at all: those with a deflection come first (:mod:`vsi.fem.modal`;
    the axial ones have none), and only they are followed span by span (the first span's
    midspan, ``P_mid``, counts for its type ``type0``)."""
    n_types, n_pts, nb = P_eval.shape
    peak = np.zeros((n_types, nb))
    n_shows = np.zeros(n_types, dtype=np.int64)
    for t_ in range(n_types):
        for i in range(nb):
            m = 0.0
            for j in range(n_pts):
                m = max(m, abs(P_eval[t_, j, i]))
            peak[t_, i] = m
            if m > 0.0 or (t_ == type0 and P_mid[i] != 0.0):
                n_shows[t_] = i + 1
    return peak, n_shows


@jit
def _modal_states(leave_row, nrow, span_dofs, span_type, Phi, q, vq, M_band):
    """The modal state ``(eta, eta_v)`` (shape ``(n_spans, nb)``) of every span when it was
    left, ``Phi^T M_b q`` and ``Phi^T M_b qdot`` on its DOF block (zero for the others)."""
    n_spans = span_dofs.shape[0]
    nb = Phi.shape[1]
    eta = np.zeros((n_spans, nb))
    eta_v = np.zeros((n_spans, nb))
    Mq = np.zeros(q.shape[0])
    Mv = np.zeros(q.shape[0])
    for s in range(n_spans):
        if leave_row[s] < 0 or leave_row[s] >= nrow - 1:
            continue
        lo, hi = span_dofs[s, 0], span_dofs[s, 1]
        band_matvec(M_band, q, Mq, lo, hi)
        band_matvec(M_band, vq, Mv, lo, hi)
        Ph = Phi[span_type[s]]
        for i in range(nb):
            x = 0.0
            v = 0.0
            for j in range(nb):
                x += Ph[j, i] * Mq[lo + j]
                v += Ph[j, i] * Mv[lo + j]
            eta[s, i] = x
            eta_v[s, i] = v
    return eta, eta_v


@jit
def _moment_propagators(dt, w2, a0, a1, T, C, R2, cdt):
    """For a step of ``dt`` (s), every type's and mode's propagator ``T`` (:func:`_propagator`),
    the coefficients ``C`` of ``S <- T S T^T`` on the second moments (qq, qv, vv), the
    rotation ``R2`` of the undamped case (``T`` is the rotation ``c + i sigma`` of ``v + i
    omega eta``, which turns ``D + iX`` by twice its angle) and the damping rates ``c / dt``."""
    n_types, nb = w2.shape
    for t_ in range(n_types):
        for i in range(nb):
            c = a0 + a1 * w2[t_, i]
            T11, T12, T21, T22 = _propagator(dt, w2[t_, i], c)
            T[0, t_, i], T[1, t_, i], T[2, t_, i], T[3, t_, i] = T11, T12, T21, T22
            cdt[t_, i] = c / dt
            C[0, t_, i] = T11 * T11
            C[1, t_, i] = 2.0 * T11 * T12
            C[2, t_, i] = T12 * T12
            C[3, t_, i] = T11 * T21
            C[4, t_, i] = T11 * T22 + T12 * T21
            C[5, t_, i] = T12 * T22
            C[6, t_, i] = T21 * T21
            C[7, t_, i] = 2.0 * T21 * T22
            C[8, t_, i] = T22 * T22
            sig = T12 * np.sqrt(w2[t_, i])
            R2[0, t_, i] = T11 * T11 - sig * sig
            R2[1, t_, i] = 2.0 * T11 * sig


@jit
def _track_span(x, v, r0, nrow, hist, run_end, w2, a0, a1, P, peak, n_modes, low):
    """Smallest ``u2`` of a span in free vibration at rows ``r0 + 1 .. nrow - 1``, or
    ``low`` (its smallest so far) if smaller (module docstring).

    ``x, v``: modal state at row ``r0`` (overwritten); ``P``: ``u2`` of each mode at the
    evaluation points (``n_pts x nb``), ``peak``: its largest magnitude per mode; only the
    first ``n_modes`` modes show in ``u2``.
    """
    nb = x.shape[0]
    n_pts = P.shape[0]
    if _bound(x, v, w2, peak) <= -low:
        return low
    n_low = min(N_LOW, nb)
    low_modes = np.zeros(n_low, dtype=np.int64)
    B_rest = np.zeros(n_pts)
    B_full = np.zeros(n_pts)
    _screen(x, v, w2, P, peak, low_modes, B_rest, B_full)
    # the low modes, stepped on their own, their rate bounds and their values at the points
    lx = np.zeros(n_low)
    lv = np.zeros(n_low)
    lw2 = np.zeros(n_low)
    rate = np.zeros(n_low)
    for m in range(n_low):
        i = low_modes[m]
        lx[m], lv[m], lw2[m] = x[i], v[i], w2[i]
    _largest_step_norms(lw2, a0, a1, hist, run_end, r0, nrow, rate)
    rho = rate.copy()
    for m in range(n_low):
        i = low_modes[m]
        rate[m] *= np.sqrt(x[i] * x[i] + v[i] * v[i] / w2[i])  # times the amplitude
    pts = np.zeros(n_pts, dtype=np.int64)  # the points that may still beat the minimum
    n_act = 0
    for j in range(n_pts):
        if B_full[j] > -low:
            pts[n_act] = j
            n_act += 1
    lP = np.zeros((n_pts, n_low))
    R = np.zeros(n_pts)  # bound of the low-mode sum's change in one step
    R2 = np.zeros(n_pts)  # bound of its second difference
    for a in range(n_act):
        j = pts[a]
        for m in range(n_low):
            lP[a, m] = P[j, low_modes[m]]
            R[a] += abs(lP[a, m]) * rate[m]
            R2[a] += abs(lP[a, m]) * rate[m] * rho[m]
    dlx = np.zeros(n_low)  # the low modes' change over the next step
    nT = np.zeros((n_low, 4))  # their propagators at the step nT_dt
    nT_dt = -1.0
    r_low = r_full = r0
    # binary powers of the propagators at the step of the last run jumped (_advance_rows)
    low_dt = np.zeros(1)
    low_pow = np.zeros((n_low, N_POW, 4))
    full_dt = np.zeros(1)
    full_pow = np.zeros((n_modes, N_POW, 4))
    r = r0 + 1
    while r < nrow and n_act > 0:
        _advance_rows(lx, lv, lw2, n_low, a0, a1, hist, run_end, r_low, r, low_dt, low_pow)
        r_low = r
        # the steps of the run after row r have one size: over them the sum's second
        # differences are bounded too, and its first difference is known
        run = 0
        if r + 1 < nrow:
            dt = hist[r + 1, H_T] - hist[r, H_T]
            if dt > 0.0:
                run = run_end[r + 1] - r
                if dt != nT_dt:
                    for m in range(n_low):
                        nT[m, 0], nT[m, 1], nT[m, 2], nT[m, 3] = _propagator(
                            dt, lw2[m], a0 + a1 * lw2[m])
                    nT_dt = dt
                for m in range(n_low):
                    dlx[m] = (nT[m, 0] - 1.0) * lx[m] + nT[m, 1] * lv[m]
        skip = nrow  # rows after r that no point can use
        a = 0
        while a < n_act:
            u = 0.0
            du = 0.0
            for m in range(n_low):
                u += lP[a, m] * lx[m]
                du += lP[a, m] * dlx[m]
            gap = u - B_rest[pts[a]] - low
            if gap >= 0.0:
                # k more rows are safe while gap - k R >= 0 (any steps), or, within the
                # run, while gap + k du - R2 k (k - 1) / 2 >= 0
                k = gap / R[a] if R[a] > 0.0 else 1.0 * nrow
                if run > 0 and R2[a] > 0.0:
                    b = du + 0.5 * R2[a]
                    kq = (b + np.sqrt(b * b + 2.0 * R2[a] * gap)) / R2[a]
                    k = max(k, min(kq, 1.0 * run))
                skip = min(skip, int(min(k, 1.0 * nrow)))
                a += 1
                continue
            # the other modes could bring this point below the minimum: sum them all
            _advance_rows(x, v, w2, n_modes, a0, a1, hist, run_end, r_full, r, full_dt,
                          full_pow)
            r_full = r
            u = 0.0
            j = pts[a]
            for i in range(n_modes):
                u += P[j, i] * x[i]
            skip = 0
            if u < low:
                low = u
                n_act, a = _drop_points(low, a, n_act, pts, B_full, R, R2, lP)
                continue
            a += 1
        r += 1 + skip
    return low


@jit
def _largest_step_norms(lw2, a0, a1, hist, run_end, r0, nrow, rate):
    """Into ``rate[m]``, the largest step norm (:func:`_step_norm`) of low mode ``m``
    (``omega^2 = lw2[m]``) over the step sizes of rows ``r0 + 1 .. nrow - 1``, one per run of
    equal sizes."""
    r = r0 + 1
    while r < nrow:
        dt = hist[r, H_T] - hist[r - 1, H_T]
        if dt > 0.0:
            for m in range(lw2.shape[0]):
                rate[m] = max(rate[m], _step_norm(dt, lw2[m], a0 + a1 * lw2[m]))
        r = run_end[r] + 1


@jit
def _drop_points(low, a, n_act, pts, B_full, R, R2, lP):
    """Drop for good the points whose bound the new minimum ``low`` excludes, keeping the
    others' rows in order; returns the number kept and the index of the point after ``a``
    among them (where the scan goes on)."""
    n_keep = 0
    a_next = 0
    for b in range(n_act):
        if B_full[pts[b]] > -low:
            pts[n_keep] = pts[b]
            R[n_keep] = R[b]
            R2[n_keep] = R2[b]
            for m in range(lP.shape[1]):
                lP[n_keep, m] = lP[b, m]
            n_keep += 1
        if b == a:
            a_next = n_keep
    return n_keep, a_next


@jit
def _run_ends(hist, nrow):
    # run_end[r]: last row of the run of equal step sizes that row r belongs to
    run_end = np.zeros(nrow, dtype=np.int64)
    if nrow == 0:
        return run_end
    run_end[nrow - 1] = nrow - 1
    for r in range(nrow - 2, 0, -1):
        same = hist[r + 1, H_T] - hist[r, H_T] == hist[r, H_T] - hist[r - 1, H_T]
        run_end[r] = run_end[r + 1] if same else r
    return run_end


@jit
def _advance_rows(x, v, w2, n, a0, a1, hist, run_end, r0, r1, pow_dt, pow2):
    """Advance the modal states ``x[m], v[m]`` (``omega^2 = w2[m]``, ``m < n``) from row
    ``r0`` to row ``r1``.

    A run of ``k`` equal steps is applied as ``T^k`` from the binary powers
    ``pow2[m, b] = T_m^(2^b)`` of the propagators at the step ``pow_dt[0]``; they are
    rebuilt when a run of several steps has another step size (one per span at most).
    """
    rr = r0 + 1
    n_b = pow2.shape[1]
    top = 1 << (n_b - 1)
    while rr <= r1:
        k = min(run_end[rr], r1) - rr + 1
        dt = hist[rr, H_T] - hist[rr - 1, H_T]
        rr += k
        if not dt > 0.0:
            continue
        if dt != pow_dt[0]:
            if k == 1:
                for m in range(n):
                    T11, T12, T21, T22 = _propagator(dt, w2[m], a0 + a1 * w2[m])
                    xm, vm = x[m], v[m]
                    x[m] = T11 * xm + T12 * vm
                    v[m] = T21 * xm + T22 * vm
                continue
            _binary_powers(dt, w2, n, a0, a1, pow2)
            pow_dt[0] = dt
        for m in range(n):
            xm, vm = x[m], v[m]
            kk = k
            while kk > 0:
                b = n_b - 1
                if kk < top:  # the lowest set bit
                    b = 0
                    while not (kk >> b) & 1:
                        b += 1
                xm, vm = (pow2[m, b, 0] * xm + pow2[m, b, 1] * vm,
                          pow2[m, b, 2] * xm + pow2[m, b, 3] * vm)
                kk -= 1 << b
            x[m], v[m] = xm, vm
    hold(x, v, w2, hist, run_end, pow_dt, pow2)  # no reference counts per call (vsi.core._jit)


@jit_inline
def _binary_powers(dt, w2, n, a0, a1, pow2):
    """``pow2[m, b] = T_m^(2^b)`` (entries ``T11, T12, T21, T22``) for modes ``m < n``."""
    for m in range(n):
        T11, T12, T21, T22 = _propagator(dt, w2[m], a0 + a1 * w2[m])
        for b in range(pow2.shape[1]):
            pow2[m, b, 0], pow2[m, b, 1], pow2[m, b, 2], pow2[m, b, 3] = T11, T12, T21, T22
            T11, T12, T21, T22 = (T11 * T11 + T12 * T21, T11 * T12 + T12 * T22,
                                  T21 * T11 + T22 * T21, T21 * T12 + T22 * T22)


@jit
def _step_norm(dt, w2, c):
    """``|T - I|``, spectral norm in the energy coordinates ``(omega eta, v)``: the most one
    step of size ``dt`` (or less) can move a mode of amplitude 1."""
    T11, T12, T21, T22 = _propagator(dt, w2, c)
    w = np.sqrt(w2)
    a, b, c_, d = T11 - 1.0, T12 * w, T21 / w, T22 - 1.0
    # largest singular value of [[a, b], [c_, d]]
    s = a * a + b * b + c_ * c_ + d * d
    det = a * d - b * c_
    return np.sqrt(0.5 * (s + np.sqrt(max(s * s - 4.0 * det * det, 0.0))))


@jit
def _dot4(A, w, r, n):
    """``sum_{i < n} w_i A[r, i]`` with ``w_i = w[r, i]`` (``w`` 2-D), ``w[i]`` (1-D) or 1
    (``None``), in four interleaved partial sums: one running sum would be a chain of ``n``
    dependent additions on every row's path."""
    s0 = s1 = s2 = s3 = 0.0
    n4 = U(n - n % 4)
    for i in range(U(0), n4, U(4)):
        if w is None:
            s0 += A[r, i]
            s1 += A[r, i + U(1)]
            s2 += A[r, i + U(2)]
            s3 += A[r, i + U(3)]
        elif w.ndim == 1:
            s0 += w[i] * A[r, i]
            s1 += w[i + U(1)] * A[r, i + U(1)]
            s2 += w[i + U(2)] * A[r, i + U(2)]
            s3 += w[i + U(3)] * A[r, i + U(3)]
        else:
            s0 += w[r, i] * A[r, i]
            s1 += w[r, i + U(1)] * A[r, i + U(1)]
            s2 += w[r, i + U(2)] * A[r, i + U(2)]
            s3 += w[r, i + U(3)] * A[r, i + U(3)]
    for i in range(n4, U(n)):
        if w is None:
            s0 += A[r, i]
        elif w.ndim == 1:
            s0 += w[i] * A[r, i]
        else:
            s0 += w[r, i] * A[r, i]
    return (s0 + s1) + (s2 + s3)


@jit
def _advance(eta, eta_v, s, T, t_, n_modes):
    # one step of the first n_modes modes of span s with the propagators of its type
    for i in range(U(n_modes)):
        x, v = eta[s, i], eta_v[s, i]
        eta[s, i] = T[0, t_, i] * x + T[1, t_, i] * v
        eta_v[s, i] = T[2, t_, i] * x + T[3, t_, i] * v


@jit
def _bound(eta, eta_v, w2, peak):
    # an upper bound of |u2| on the span for all later times (module docstring)
    b = 0.0
    for i in range(eta.shape[0]):
        b += np.sqrt(eta[i] * eta[i] + eta_v[i] * eta_v[i] / w2[i]) * peak[i]
    return b


@jit
def _screen(eta, eta_v, w2, P, peak, low_modes, B_rest, B_full):
    """Pick the modes summed at every step (largest bound first) and bound, point by point,
    all modes (``B_full``) and the others (``B_rest``)."""
    nb = eta.shape[0]
    n_low = low_modes.shape[0]
    A = np.sqrt(eta * eta + eta_v * eta_v / w2)
    order = np.argsort(-(A * peak))
    is_low = np.zeros(nb, dtype=np.bool_)
    for m in range(nb):
        is_low[order[m]] = m < n_low
    for m in range(n_low):
        low_modes[m] = order[m]
    for j in range(P.shape[0]):
        full = rest = 0.0
        for i in range(nb):
            b = A[i] * abs(P[j, i])
            full += b
            if not is_low[i]:
                rest += b
        B_rest[j] = rest
        B_full[j] = full


# --- trains (vsi.core.train_integrator) ------------------------------------------------

@jit
def train_free_vibration(th, sh, nrow, span_rows, span_dofs, modes, mid_modes, q, vq, M_band,
                         K_band, a0, a1, tables):
    """The spans a train has left on a chain, in free vibration from the row each was left.

    ``th``, ``sh`` rows ``0..nrow-1`` as written by
    :func:`vsi.core.train_integrator.integrate_train`, whose ``span_rows[s, 1]`` is the row
    recorded as the last block left span ``s`` (-1: it did not) and whose final ``q``,
    ``vq`` hold each such span's state at that row. Adds to ``TH_KB``, ``TH_UB`` the spans'
    energies less the constants the time loop booked for them (each span's energies as it
    was left, in the same order), and to ``TH_DISS`` their dissipation; writes their midspan
    deflection and filtered acceleration into ``sh`` and updates ``span_peak`` (the
    midspans' peaks) and ``span_min_u2`` (each span's largest deflection, with the bounds of
    :func:`_track_span`), ``span_energy`` (at the row ``span_rows[s, 0]``, the first block's
    departure) and the run's ``info`` (``TI_MIN_U2``, ``TI_E_STRUCT`` at the exit).

    ``modes = (span_type, Phi, w2, P_eval)`` as for :func:`free_vibration`; ``mid_modes =
    (sel, n_sel, P_sel, A_sel)``: per type the modes that show at midspan (``sel[t,
    :n_sel[t]]``) with their midspan ``u2`` (``P_sel``) and filtered acceleration per unit
    modal acceleration (``A_sel``); ``tables = (span_min_u2, span_peak, span_energy,
    info)``.
    """
    span_type, Phi, w2, P_eval = modes
    sel, n_sel, P_sel, A_sel = mid_modes
    span_min_u2, span_peak, span_energy, info = tables
    n_spans = span_dofs.shape[0]
    n_types, nb = w2.shape
    leave = span_rows[:, 1]
    # every span left, even at the last row (nrow + 1: _modal_states skips the later ones)
    eta, eta_v = _modal_states(leave, nrow + 1, span_dofs, span_type, Phi, q, vq, M_band)
    e_kb, e_ub = _left_energies(leave, span_dofs, q, vq, M_band, K_band)
    _track_spans(th, nrow, leave, span_type, eta, eta_v, w2, a0, a1, P_eval, span_min_u2,
                 info)
    # the midspans' modal states, (span, selected mode)
    n_m = sel.shape[1]
    mx = np.zeros((n_spans, n_m))
    mv = np.zeros((n_spans, n_m))
    u_now = np.zeros(n_spans)
    Ts = np.zeros((4, n_types, n_m))
    Sqq, Sqv, Svv, behind, E_sum, Dm, Xm, R2, T, C, cdt = _moments(n_types, nb)
    diss = KBF = UBF = 0.0
    dt_T = -1.0
    damped = a0 > 0.0 or a1 > 0.0
    joined = 0  # spans 0 .. joined - 1 are behind (spans are left in order)
    for r in range(1, nrow):
        dt = th[r, TH_T] - th[r - 1, TH_T]
        if dt > 0.0:
            if dt != dt_T:
                _moment_propagators(dt, w2, a0, a1, T, C, R2, cdt)
                _gather(T, sel, n_sel, Ts)
                dt_T = dt
            diss = _step_moments(diss, damped, behind, T, C, R2, cdt, Sqq, Sqv, Svv, Dm, Xm)
            t_mid = th[r - 1, TH_T] + 0.5 * dt
            Y_mid = th[r - 1, TH_Y] + 0.5 * (th[r, TH_Y] - th[r - 1, TH_Y])
            for s in range(joined):
                t_ = span_type[s]
                u, a = _midspan_step(mx, mv, s, Ts, t_, n_sel[t_], P_sel, A_sel)
                u_now[s] = u
                sh[r, n_spans + s] = a / dt
                if abs(a / dt) > span_peak[s, 3]:
                    span_peak[s, 3] = abs(a / dt)
                    span_peak[s, 4] = t_mid
                    span_peak[s, 5] = Y_mid
        for s in range(joined):
            sh[r, s] = u_now[s]
            if -u_now[s] > span_peak[s, 0]:
                span_peak[s, 0] = -u_now[s]
                span_peak[s, 1] = th[r, TH_T]
                span_peak[s, 2] = th[r, TH_Y]
        while joined < n_spans and 0 <= leave[joined] <= r:
            s = joined
            joined += 1
            t_ = span_type[s]
            _join(eta, eta_v, s, t_, w2, damped, behind, Sqq, Sqv, Svv, E_sum, Dm, Xm)
            for j in range(n_sel[t_]):
                mx[s, j] = eta[s, sel[t_, j]]
                mv[s, j] = eta_v[s, sel[t_, j]]
            u_now[s] = sh[r, s]
            KBF += e_kb[s]
            UBF += e_ub[s]
        kb, ub = _moment_energies(damped, behind, w2, Sqq, Svv, E_sum, Dm)
        th[r, TH_KB] += 0.5 * kb - KBF
        th[r, TH_UB] += 0.5 * ub - UBF
        th[r, TH_DISS] += diss
    for s in range(n_spans):
        if span_rows[s, 0] >= 0:
            span_energy[s] = th[span_rows[s, 0], TH_KB] + th[span_rows[s, 0], TH_UB]
    if info[TI_STATUS] == EXITED:
        info[TI_E_STRUCT] = th[nrow - 1, TH_KB] + th[nrow - 1, TH_UB]


@jit
def _left_energies(leave, span_dofs, q, vq, M_band, K_band):
    """The kinetic and strain energy of each span left, from its state as it was left, as
    the time loop booked them (:func:`vsi.core.train_integrator._change`)."""
    n_spans = span_dofs.shape[0]
    e_kb, e_ub = np.zeros(n_spans), np.zeros(n_spans)
    Mv, Kq = np.zeros(q.shape[0]), np.zeros(q.shape[0])
    for s in range(n_spans):
        if leave[s] >= 0:
            kb2, ub2 = band_pair_matvec(M_band, K_band, vq, q, Mv, Kq, span_dofs[s, 0],
                                        span_dofs[s, 1])
            e_kb[s], e_ub[s] = 0.5 * kb2, 0.5 * ub2
    return e_kb, e_ub


@jit
def _track_spans(th, nrow, leave, span_type, eta, eta_v, w2, a0, a1, P_eval, span_min_u2,
                 info):
    """Each left span's largest deflection after it was left (:func:`_track_span`), and
    the run's smallest ``u2`` (``TI_MIN_U2``)."""
    peak, n_shows = _mode_peaks(P_eval, np.zeros(w2.shape[1]), 0)
    run_end = _run_ends(th, nrow)
    low = info[TI_MIN_U2]
    for s in range(leave.shape[0]):
        if 0 <= leave[s] < nrow - 1:
            t_ = span_type[s]
            span_min_u2[s] = _track_span(eta[s].copy(), eta_v[s].copy(), leave[s], nrow, th,
                                         run_end, w2[t_], a0, a1, P_eval[t_], peak[t_],
                                         n_shows[t_], span_min_u2[s])
        low = min(low, span_min_u2[s])
    info[TI_MIN_U2] = low


@jit
def _gather(T, sel, n_sel, Ts):
    # the propagators of the modes that show at midspan, per type
    for t_ in range(sel.shape[0]):
        for j in range(n_sel[t_]):
            for c in range(4):
                Ts[c, t_, j] = T[c, t_, sel[t_, j]]


@jit
def _midspan_step(mx, mv, s, Ts, t_, n, P_sel, A_sel):
    """One step of span ``s``'s modes that show at midspan: returns its midspan ``u2`` at
    the end of the step and ``dt`` times its filtered acceleration over the step."""
    u = a = 0.0
    for j in range(n):
        x, v = mx[s, j], mv[s, j]
        xn = Ts[0, t_, j] * x + Ts[1, t_, j] * v
        vn = Ts[2, t_, j] * x + Ts[3, t_, j] * v
        mx[s, j], mv[s, j] = xn, vn
        u += P_sel[t_, j] * xn
        a += A_sel[t_, j] * (vn - v)
    return u, a
