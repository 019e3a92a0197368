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
  bound is below the largest deflection it already had can be dropped for good.
"""

import numpy as np

from ._jit import jit
from .banded import band_matvec
from .integrator import H_DISS, H_KB, H_KBF, H_MID, H_T, H_UB, H_UBF

# re-check the deflection bound of tracked spans every so many rows (it decays with damping)
BOUND_EVERY = 64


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
    midspan). Updates ``span_min_u2`` and returns the smallest ``u2`` seen on spans behind.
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
    for t_ in range(n_types):
        for i in range(nb):
            m = 0.0
            for j in range(n_pts):
                m = max(m, abs(P_eval[t_, j, i]))
            peak[t_, i] = m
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
    diss = 0.0
    low = 0.0
    for r in range(1, nrow):
        dt = hist[r, H_T] - hist[r - 1, H_T]
        if dt > 0.0:
            for t_ in range(n_types):
                if behind[t_] == 0:
                    continue
                for i in range(nb):
                    c = a0 + a1 * w2[t_, i]
                    T11, T12, T21, T22 = _propagator(dt, w2[t_, i], c)
                    qq, qv, vv = Sqq[t_, i], Sqv[t_, i], Svv[t_, i]
                    if c > 0.0:
                        d1 = T11 - 1.0
                        diss += c / dt * (d1 * d1 * qq + 2.0 * d1 * T12 * qv + T12 * T12 * vv)
                    Sqq[t_, i] = T11 * T11 * qq + 2.0 * T11 * T12 * qv + T12 * T12 * vv
                    Sqv[t_, i] = T11 * T21 * qq + (T11 * T22 + T12 * T21) * qv + T12 * T22 * vv
                    Svv[t_, i] = T21 * T21 * qq + 2.0 * T21 * T22 * qv + T22 * T22 * vv
            for s in range(n_spans):
                if tracked[s] or (s == 0 and 0 <= leave_row[0] < r):
                    _advance(eta[s], eta_v[s], dt, w2[span_type[s]], a0, a1)
        for s in range(n_spans):
            if leave_row[s] == r and r < nrow - 1:
                t_ = span_type[s]
                behind[t_] += 1
                for i in range(nb):
                    Sqq[t_, i] += eta[s, i] * eta[s, i]
                    Sqv[t_, i] += eta[s, i] * eta_v[s, i]
                    Svv[t_, i] += eta_v[s, i] * eta_v[s, i]
                tracked[s] = _bound(eta[s], eta_v[s], w2[t_], peak[t_]) > -span_min_u2[s]
        # deflections of the spans that may still exceed their largest so far
        for s in range(n_spans):
            if not tracked[s] or leave_row[s] >= r:
                continue
            t_ = span_type[s]
            for j in range(n_pts):
                u = 0.0
                for i in range(nb):
                    u += P_eval[t_, j, i] * eta[s, i]
                if u < span_min_u2[s]:
                    span_min_u2[s] = u
                low = min(low, u)
            if r % BOUND_EVERY == 0:
                tracked[s] = _bound(eta[s], eta_v[s], w2[t_], peak[t_]) > -span_min_u2[s]
        if 0 <= leave_row[0] < r:
            u = 0.0
            for i in range(nb):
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
    return low


@jit
def _advance(eta, eta_v, dt, w2, a0, a1):
    for i in range(eta.shape[0]):
        T11, T12, T21, T22 = _propagator(dt, w2[i], a0 + a1 * w2[i])
        x, v = eta[i], eta_v[i]
        eta[i] = T11 * x + T12 * v
        eta_v[i] = T21 * x + T22 * v


@jit
def _bound(eta, eta_v, w2, peak):
    # an upper bound of |u2| on the span for all later times (module docstring)
    b = 0.0
    for i in range(eta.shape[0]):
        b += np.sqrt(eta[i] * eta[i] + eta_v[i] * eta_v[i] / w2[i]) * peak[i]
    return b
