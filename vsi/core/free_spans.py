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
  spans of one type (same length and section): ``S <- T S T^T`` per mode;
* the first span's midspan deflection (a history column) follows that span alone;
* the largest deflection of a span after the vehicle left it is tracked only while it can
  still grow: ``|u2(x)| <= sum_i A_i |phi_i(x)|`` with the modal amplitudes
  ``A_i = sqrt(eta_i^2 + v_i^2 / omega_i^2)``, which the midpoint rule never lets grow (it
  conserves each undamped mode's energy and damping only removes energy), so a span whose
  bound is below the largest deflection it already had can be dropped for good, and so can
  each point of a tracked span whose own bound is. At the other points the ``N_LOW`` modes of
  largest bound are stepped and summed every step and the rest is bounded: only where that
  sum, less the bound of the rest, could beat the span's largest deflection are the other
  modes brought up to date (a run of equal steps as one matrix power) and the full sum
  formed. The result is that of summing every mode at every point and step.
"""

import numpy as np

from ._jit import jit
from .banded import band_matvec
from .integrator import H_DISS, H_KB, H_KBF, H_MID, H_T, H_UB, H_UBF

# re-check the deflection bound of tracked spans every so many rows (it decays with damping)
BOUND_EVERY = 64
# modes summed at every step at the points of a tracked span (the rest is bounded)
N_LOW = 6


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
    n_pts = P_eval.shape[1]
    # modal state of every span when it was left
    eta = np.zeros((n_spans, nb))
    eta_v = np.zeros((n_spans, nb))
    Mq = np.zeros(q.shape[0])
    Mv = np.zeros(q.shape[0])
    peak = np.zeros((n_types, nb))  # max |u2| of each mode over the evaluation points
    # the modes with a deflection at all come first (vsi.fem.modal; the axial ones have
    # none): only they are followed span by span
    n_shows = np.zeros(n_types, dtype=np.int64)
    for t_ in range(n_types):
        for i in range(nb):
            m = 0.0
            for j in range(n_pts):
                m = max(m, abs(P_eval[t_, j, i]))
            peak[t_, i] = m
            if m > 0.0 or (t_ == span_type[0] and P_mid[i] != 0.0):
                n_shows[t_] = i + 1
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
    # second moments per type and mode: sum over spans behind of eta^2, eta v, v^2
    Sqq = np.zeros((n_types, nb))
    Sqv = np.zeros((n_types, nb))
    Svv = np.zeros((n_types, nb))
    behind = np.zeros(n_types, dtype=np.int64)
    tracked = np.zeros(n_spans, dtype=np.bool_)
    n_low = min(N_LOW, nb)
    low_modes = np.zeros((n_spans, n_low), dtype=np.int64)
    B_rest = np.zeros((n_spans, n_pts))
    active = np.zeros((n_spans, n_pts), dtype=np.bool_)
    B_full = np.zeros((n_spans, n_pts))
    B_span = np.zeros(n_spans)
    # the low modes of each tracked span, stepped every row on their own (contiguous), and
    # the row up to which its full modal state is current (caught up when a point needs it)
    lo_x = np.zeros((n_spans, n_low))
    lo_v = np.zeros((n_spans, n_low))
    lo_T = np.zeros((n_spans, n_low, 4))
    lo_P = np.zeros((n_spans, n_pts, n_low))
    synced = leave_row.copy()
    diss = 0.0
    # the propagators of the last step size (nearly every step has the nominal one), one
    # contiguous array per entry so that the update of the moments vectorises
    T = np.zeros((4, n_types, nb))
    C = np.zeros((9, n_types, nb))
    cdt = np.zeros((n_types, nb))
    dt_T = -1.0
    damped = a0 > 0.0 or a1 > 0.0
    for r in range(1, nrow):
        dt = hist[r, H_T] - hist[r - 1, H_T]
        if dt > 0.0:
            if dt != dt_T:
                for t_ in range(n_types):
                    for i in range(nb):
                        c = a0 + a1 * w2[t_, i]
                        T11, T12, T21, T22 = _propagator(dt, w2[t_, i], c)
                        T[0, t_, i], T[1, t_, i], T[2, t_, i], T[3, t_, i] = T11, T12, T21, T22
                        cdt[t_, i] = c / dt
                        # S <- T S T^T on the moments (qq, qv, vv)
                        C[0, t_, i] = T11 * T11
                        C[1, t_, i] = 2.0 * T11 * T12
                        C[2, t_, i] = T12 * T12
                        C[3, t_, i] = T11 * T21
                        C[4, t_, i] = T11 * T22 + T12 * T21
                        C[5, t_, i] = T12 * T22
                        C[6, t_, i] = T21 * T21
                        C[7, t_, i] = 2.0 * T21 * T22
                        C[8, t_, i] = T22 * T22
                dt_T = dt
                for s in range(n_spans):
                    if tracked[s]:
                        _low_propagators(lo_T[s], T, span_type[s], low_modes[s])
            for t_ in range(n_types):
                if behind[t_] == 0:
                    continue
                if damped:
                    for i in range(nb):
                        d1 = T[0, t_, i] - 1.0
                        T12 = T[1, t_, i]
                        diss += cdt[t_, i] * (d1 * d1 * Sqq[t_, i] + 2.0 * d1 * T12 * Sqv[t_, i]
                                              + T12 * T12 * Svv[t_, i])
                for i in range(nb):
                    qq, qv, vv = Sqq[t_, i], Sqv[t_, i], Svv[t_, i]
                    Sqq[t_, i] = C[0, t_, i] * qq + C[1, t_, i] * qv + C[2, t_, i] * vv
                    Sqv[t_, i] = C[3, t_, i] * qq + C[4, t_, i] * qv + C[5, t_, i] * vv
                    Svv[t_, i] = C[6, t_, i] * qq + C[7, t_, i] * qv + C[8, t_, i] * vv
            if 0 <= leave_row[0] < r:
                _advance(eta, eta_v, 0, T, span_type[0], n_shows[span_type[0]])
                synced[0] = r
            for s in range(1, n_spans):
                if tracked[s]:
                    for m in range(n_low):
                        x, v = lo_x[s, m], lo_v[s, m]
                        lo_x[s, m] = lo_T[s, m, 0] * x + lo_T[s, m, 1] * v
                        lo_v[s, m] = lo_T[s, m, 2] * x + lo_T[s, m, 3] * v
        for s in range(n_spans):
            if leave_row[s] == r and r < nrow - 1:
                t_ = span_type[s]
                behind[t_] += 1
                for i in range(nb):
                    Sqq[t_, i] += eta[s, i] * eta[s, i]
                    Sqv[t_, i] += eta[s, i] * eta_v[s, i]
                    Svv[t_, i] += eta_v[s, i] * eta_v[s, i]
                B_span[s] = _bound(eta[s], eta_v[s], w2[t_], peak[t_])
                tracked[s] = B_span[s] > -span_min_u2[s]
                if tracked[s]:
                    _screen(eta[s], eta_v[s], w2[t_], P_eval[t_], peak[t_], low_modes[s],
                            B_rest[s], B_full[s])
                    for j in range(n_pts):
                        active[s, j] = B_full[s, j] > -span_min_u2[s]
                    for m in range(n_low):
                        i = low_modes[s, m]
                        lo_x[s, m] = eta[s, i]
                        lo_v[s, m] = eta_v[s, i]
                        for j in range(n_pts):
                            lo_P[s, j, m] = P_eval[t_, j, i]
                    _low_propagators(lo_T[s], T, t_, low_modes[s])
        # deflections of the spans that may still exceed their largest so far
        for s in range(n_spans):
            if not tracked[s] or leave_row[s] >= r:
                continue
            t_ = span_type[s]
            for j in range(n_pts):
                if not active[s, j]:
                    continue
                if s > 0:
                    u = 0.0
                    for m in range(n_low):
                        u += lo_P[s, j, m] * lo_x[s, m]
                    if u - B_rest[s, j] >= span_min_u2[s]:
                        continue  # the other modes cannot bring this point below the minimum
                    if synced[s] < r:
                        _catch_up(eta, eta_v, s, hist, synced[s], r, T, dt_T, w2[t_], a0, a1,
                                  t_, n_shows[t_])
                        synced[s] = r
                u = 0.0
                for i in range(n_shows[t_]):
                    u += P_eval[t_, j, i] * eta[s, i]
                if u < span_min_u2[s]:
                    span_min_u2[s] = u
            if r % BOUND_EVERY == 0:
                # the bounds hold for all later times, the minimum only falls: prune
                tracked[s] = B_span[s] > -span_min_u2[s]
                for j in range(n_pts):
                    active[s, j] = active[s, j] and B_full[s, j] > -span_min_u2[s]
        if 0 <= leave_row[0] < r:
            u = 0.0
            t0 = span_type[0]
            for i in range(n_shows[t0]):
                u += P_mid[i] * eta[0, i]
            hist[r, H_MID] = u
        kb = ub = 0.0
        for t_ in range(n_types):
            if behind[t_] == 0:
                continue
            for i in range(nb):
                kb += Svv[t_, i]
                ub += w2[t_, i] * Sqq[t_, i]
        hist[r, H_KB] += 0.5 * kb - hist[r, H_KBF]
        hist[r, H_UB] += 0.5 * ub - hist[r, H_UBF]
        hist[r, H_DISS] += diss
    return span_min_u2.min()


@jit
def _advance(eta, eta_v, s, T, t_, n_modes):
    # one step of the first n_modes modes of span s with the propagators of its type
    for i in range(n_modes):
        x, v = eta[s, i], eta_v[s, i]
        eta[s, i] = T[0, t_, i] * x + T[1, t_, i] * v
        eta_v[s, i] = T[2, t_, i] * x + T[3, t_, i] * v


@jit
def _low_propagators(lo_T, T, t_, low_modes):
    for m in range(low_modes.shape[0]):
        for c in range(4):
            lo_T[m, c] = T[c, t_, low_modes[m]]


@jit
def _catch_up(eta, eta_v, s, hist, r0, r1, T, dt_T, w2, a0, a1, t_, n_modes):
    """Advance the first ``n_modes`` modes of span ``s`` from row ``r0`` to row ``r1``; a
    run of ``k`` steps of one size is applied as ``T^k`` (by repeated squaring)."""
    rr = r0 + 1
    while rr <= r1:
        dt = hist[rr, H_T] - hist[rr - 1, H_T]
        k = 1
        while rr + k <= r1 and hist[rr + k, H_T] - hist[rr + k - 1, H_T] == dt:
            k += 1
        rr += k
        if not dt > 0.0:
            continue
        for i in range(n_modes):
            if dt == dt_T:
                T11, T12, T21, T22 = T[0, t_, i], T[1, t_, i], T[2, t_, i], T[3, t_, i]
            else:
                T11, T12, T21, T22 = _propagator(dt, w2[i], a0 + a1 * w2[i])
            if k > 1:
                T11, T12, T21, T22 = _power(T11, T12, T21, T22, k)
            x, v = eta[s, i], eta_v[s, i]
            eta[s, i] = T11 * x + T12 * v
            eta_v[s, i] = T21 * x + T22 * v


@jit
def _power(T11, T12, T21, T22, k):
    # k-th power of a 2 x 2 matrix by repeated squaring
    P11, P12, P21, P22 = 1.0, 0.0, 0.0, 1.0
    while k > 0:
        if k & 1:
            P11, P12, P21, P22 = (P11 * T11 + P12 * T21, P11 * T12 + P12 * T22,
                                  P21 * T11 + P22 * T21, P21 * T12 + P22 * T22)
        T11, T12, T21, T22 = (T11 * T11 + T12 * T21, T11 * T12 + T12 * T22,
                              T21 * T11 + T22 * T21, T21 * T12 + T22 * T22)
        k >>= 1
    return P11, P12, P21, P22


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
