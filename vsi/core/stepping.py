"""What the two time loops share: the step size and the landing of a step on a change of
kinematics, the step matrix, the nominal step of a span, the rules that end a run after a
step, the growth of the histories and the envelope of the deflection.

A change of kinematics (the contact point reaching a span end; a block of a train reaching a
support or a joint, arriving or departing) must fall on a step boundary: the projection onto
the new kinematics happens between two steps. So each step first aims at the next change
(:func:`first_step`), and once Newton has converged on it the step is judged
(:func:`land`): it stands if it stays short of the change or ends on it; otherwise its size
is corrected by a secant on ``Y(t + dt) = target`` and the step is tried again. A step
Newton does not converge on is tried again at half the size, at most :data:`MAX_HALVINGS`
times (:func:`halve`).

Both time loops call these, the one-vehicle kernel (:mod:`vsi.core.integrator`) with the
end of the span under the contact point as ``target``, the train kernel with the next change
of any block. Units: ``Y``, ``target`` in m (the nominal motion's coordinate, that of the
contact point or of the first block), ``t``, ``dt`` in s, speeds in m/s.

The step-size and landing functions are ``jit_inline`` and touch no array: they return the
scalars they update (an inlined function cannot rebind its caller's variables), and the loop
compiles as if the code were written in it. The others are plain ``jit`` functions, called
once per step size, per step or per change of kinematics (:mod:`vsi.core._jit`).
"""

import numpy as np

from ._jit import hold, jit, jit_inline
from .banded import band_cholesky, band_quadratic
from .layout import CONTACT_LOST, DIVERGED, FAIL_LANDING, FAIL_NONFINITE, RUNNING, STALLED

# how many times a step is halved before the loop gives it up (FAIL_NEWTON)
MAX_HALVINGS = 6

# the verdicts of land on a converged step
(ACCEPT,  # the step stands: it stays short of the target, or ends on it
 SECANT,  # try the step again with the size the secant gives
 MISSED,  # the secant cannot reach the target (FAIL_LANDING)
 ) = range(3)


@jit_inline
def first_step(Y, speed, dt_nom, t_max, t, target):
    """The first size to try for the step from ``(t, Y)``, and whether it is to land.

    ``dt_nom`` (s): the nominal step, cut to the time left to ``t_max`` (s). ``speed`` (m/s):
    the rate of ``Y`` the step expects (``Ydot``, or the prescribed speed). A step that would
    come within 1.5 of its sizes of ``target`` (m) is aimed at it instead: the change of
    kinematics then ends a step of 0.5 to 1.5 nominal ones, since a tiny step would amplify
    round-off. Returns ``(dt, landing)``.
    """
    dt = min(dt_nom, t_max - t)
    landing = Y + 1.5 * speed * dt >= target
    if landing:
        dt = min((target - Y) / speed, 1.5 * dt_nom) if speed > 0.0 else dt
    return dt, landing


@jit_inline
def land(Yn, target, dt, dt_prev, Y_prev, landing, prescribed, Y_scale):
    """The verdict on a step of ``dt`` (s) that Newton converged on, ending at ``Yn`` (m).

    A step not meant to land stands if it ends short of ``target`` (m) or on it; one that
    overshoots (the speed grew during the step) becomes a landing step. A landing step stands
    once ``|Yn - target| <= 1e-11 Y_scale`` (``Y_scale`` (m): the shortest element);
    otherwise ``dt`` is corrected by a secant on ``Y(t + dt) = target`` through the previous
    try ``(dt_prev, Y_prev)``, which is ``(0, Y)`` before the first (``Y`` is smooth and
    nearly linear in ``dt``). Under prescribed motion every step stands: it was aimed
    exactly, ``Y`` does not depend on the contact.

    Returns ``(verdict, landing, dt, dt_prev, Y_prev)``: ``verdict`` one of :data:`ACCEPT`,
    :data:`SECANT` (try again with the returned ``dt``) and :data:`MISSED` (the secant's
    slope or the new ``dt`` is not positive); ``landing`` True if the step is now to land;
    the secant's last point, for the next call.
    """
    if prescribed or not landing:
        if Yn <= target or prescribed:
            return ACCEPT, landing, dt, dt_prev, Y_prev
        landing = True  # an unexpected overshoot: locate the target instead
    if abs(Yn - target) <= 1e-11 * Y_scale:
        return ACCEPT, landing, dt, dt_prev, Y_prev
    slope = (Yn - Y_prev) / (dt - dt_prev)
    if not slope > 0.0:
        return MISSED, landing, dt, dt, Yn
    dt_next = dt + (target - Yn) / slope
    if not dt_next > 0.0:
        return MISSED, landing, dt_next, dt, Yn
    return SECANT, landing, dt_next, dt, Yn


@jit_inline
def halve(dt, halvings, landing):
    """A step of ``dt`` (s) that Newton did not converge on, halved ``halvings`` times
    already: ``(retry, dt, halvings, landing)``, the step halved and no longer aimed at the
    change of kinematics, or ``retry`` False (and the rest unchanged) after
    :data:`MAX_HALVINGS` halvings: the step has failed."""
    if halvings >= MAX_HALVINGS:
        return False, dt, halvings, landing
    return True, dt * 0.5, halvings + 1, False


# --- the step matrix, the nominal step of a span, the events after a step, the buffers ------

@jit_inline
def after_attempt(conv, finite, Yn, target, dt, halvings, landing, dt_prev, Y_prev, cause,
                  prescribed, Y_scale):
    """What follows a Newton attempt at a step of ``dt`` (s) ending at ``Yn`` (m): the event
    rules of both loops. A converged step is judged by :func:`land`; one Newton did not
    converge on is halved (:func:`halve`). ``finite``: whether the attempt's unknowns stayed
    finite; ``cause`` (``FAIL_*``), why the step would fail, is set to ``FAIL_NONFINITE``
    by a non-finite attempt and kept through the retries, and to ``FAIL_LANDING`` by a step
    the secant cannot land. Returns ``(stands, retry, dt, halvings, landing, dt_prev,
    Y_prev, cause)``: the step stands, or is to be tried again with the returned ``dt``, or
    neither (it has failed, for ``cause``)."""
    if not conv:
        if not finite:
            cause = FAIL_NONFINITE
        retry, dt, halvings, landing = halve(dt, halvings, landing)
        return False, retry, dt, halvings, landing, dt_prev, Y_prev, cause
    verdict, landing, dt, dt_prev, Y_prev = land(Yn, target, dt, dt_prev, Y_prev, landing,
                                                 prescribed, Y_scale)
    if verdict == MISSED:
        cause = FAIL_LANDING
    return verdict == ACCEPT, verdict == SECANT, dt, halvings, landing, dt_prev, Y_prev, cause


@jit
def factor_step_matrix(M_band, K_band, a0, a1, dt, A_band, LA, lo, hi):
    """The step matrix ``A = (2/dt^2 + a0/dt) M_b + (1/2 + a1/dt) K`` (``dt`` in s, Rayleigh
    coefficients ``a0`` in 1/s, ``a1`` in s) on the DOF block ``[lo, hi)`` into ``A_band``
    and its Cholesky factor into ``LA``; False where the factorisation meets a pivot that is
    not positive (a non-finite entry: the loop reports ``FAIL_NONFINITE``)."""
    for d in range(M_band.shape[0]):
        for j in range(lo, hi):
            A_band[d, j] = ((2.0 / dt**2 + a0 / dt) * M_band[d, j]
                            + (0.5 + a1 / dt) * K_band[d, j])
    return band_cholesky(A_band, LA, lo, hi)


@jit
def damping_work(M_band, K_band, dq, a0, a1, dt, lo, hi):
    """The energy (J) the Rayleigh damping ``C = a0 M_b + a1 K`` dissipates over a step of
    ``dt`` (s) that moves the structure by ``dq`` on ``[lo, hi)``: ``dt v_mid^T C v_mid``
    with ``v_mid = dq / dt``."""
    return (a0 * band_quadratic(M_band, dq, lo, hi) + a1 * band_quadratic(K_band, dq, lo, hi)) / dt


@jit
def span_step(h, speed, steps_per_element, dt_ax, dt_prev):
    """The nominal step on a span: ``min(dt_ax, h / (steps_per_element speed))``, so that
    the contact point's passage over each element takes the same number of steps whatever
    the vehicle's speed there (``dt_prev`` where that is not finite)."""
    dt = h / (steps_per_element * speed) if speed > 0.0 else np.inf
    if dt_ax > 0.0:
        dt = min(dt, dt_ax)
    return dt if np.isfinite(dt) and dt > 0.0 else dt_prev


@jit_inline
def status_after_step(Y, vY, E_struct, lost, t, cause, fail_t, run):
    """Whether the run goes on after a step ending at time ``t`` (s) in the state ``(Y,
    vY)`` (m, m/s) with the structure's energy ``E_struct`` (J): returns ``(status, cause,
    fail_t)``, with ``status`` ``RUNNING`` or why the run ends: a non-finite state
    (``DIVERGED``; ``cause`` then ``FAIL_NONFINITE`` and ``fail_t`` the time), a loss of
    contact (``lost``) with ``run.stop_on_contact_loss`` (``CONTACT_LOST``), or ``Ydot <=
    0`` under free motion (``STALLED``); ``cause`` and ``fail_t`` are otherwise returned
    unchanged."""
    if not (np.isfinite(Y) and np.isfinite(vY) and np.isfinite(E_struct)):
        return DIVERGED, FAIL_NONFINITE, t
    if lost and run.stop_on_contact_loss:
        return CONTACT_LOST, cause, fail_t
    if not run.prescribed and vY <= 0.0:
        return STALLED, cause, fail_t
    return RUNNING, cause, fail_t


@jit
def grow(hist, nrow, rows):
    # the history with room for ``rows`` rows after its first ``nrow``: doubled when short
    if nrow + rows <= hist.shape[0]:
        return hist
    new = np.empty((max(2 * hist.shape[0], nrow + rows), hist.shape[1]))
    new[:nrow] = hist[:nrow]
    return new


@jit
def grow_nan(a, nrow, rows):
    # grow, the new rows NaN (the blocks' forces are written on the guideway only)
    if nrow + rows <= a.shape[0]:
        return a
    new = np.full((max(2 * a.shape[0], nrow + rows), a.shape[1]), np.nan)
    new[:nrow] = a[:nrow]
    return new


@jit
def min_deflection(q, el_dofs, Hmid, n_el, span_min_u2, u2_contact, s, el_lo, el_hi):
    """Smallest (most downward) ``u2`` at the nodes and element midpoints of elements
    ``el_lo .. el_hi - 1`` and at the contact point."""
    low = 0.0
    sp = el_lo // n_el  # the span of element e, counted up (no division in the loop)
    e_next = (sp + 1) * n_el
    for e in range(el_lo, el_hi):
        if e == e_next:
            sp += 1
            e_next += n_el
        ia = el_dofs[e, 0]
        wa = q[ia] if ia >= 0 else 0.0
        wm = 0.0
        for k in range(6):
            i = el_dofs[e, k]
            if i >= 0:
                wm += Hmid[sp, k] * q[i]
        w = min(wa, wm)
        if w < span_min_u2[sp]:
            span_min_u2[sp] = w
        low = min(low, w)
    if 0 <= s < span_min_u2.shape[0] and u2_contact < span_min_u2[s]:
        span_min_u2[s] = u2_contact
    hold(q, el_dofs, Hmid, span_min_u2)
    return min(low, u2_contact)
