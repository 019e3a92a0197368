"""The step size of the time loops and the landing of a step on a change of kinematics.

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

Every function is ``jit_inline`` and touches no array: it returns the scalars it updates (an
inlined function cannot rebind its caller's variables), and the loop compiles as if the code
were written in it.
"""

from ._jit import jit_inline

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
