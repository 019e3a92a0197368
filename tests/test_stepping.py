"""The step size and the landing rules of the time loops (vsi.core.stepping), called directly.

Closed forms: a step aimed at a target at constant speed takes ``(target - Y) / speed``; a
secant on a ``Y(dt)`` that is exactly linear lands in one correction.
"""

import pytest

from vsi.core.layout import (CONTACT_LOST, DIVERGED, FAIL_LANDING, FAIL_NEWTON, FAIL_NONFINITE,
                             RUNNING, STALLED)
from vsi.run.kernel_input import run_options
from vsi.core.stepping import (ACCEPT, MAX_HALVINGS, MISSED, SECANT, after_attempt, first_step,
                               halve, land, status_after_step)


def test_first_step_is_nominal_far_from_the_target():
    assert first_step(0.0, 10.0, 1e-3, 5.0, 0.0, 1.0) == (1e-3, False)


def test_first_step_is_cut_to_the_time_limit():
    dt, landing = first_step(0.0, 10.0, 1e-3, 1.0, 1.0 - 2e-4, 1.0)
    assert dt == pytest.approx(2e-4, rel=1e-9) and not landing


@pytest.mark.parametrize("gap_steps", [0.6, 1.0, 1.4])
def test_first_step_aims_at_a_target_within_one_and_a_half_steps(gap_steps):
    speed, dt_nom = 10.0, 1e-3
    target = 2.0 + gap_steps * speed * dt_nom
    dt, landing = first_step(2.0, speed, dt_nom, 5.0, 0.0, target)
    assert landing and dt == pytest.approx(gap_steps * dt_nom, rel=1e-12)


def test_first_step_without_speed_keeps_its_size():
    assert first_step(1.0, 0.0, 1e-3, 5.0, 0.0, 1.0) == (1e-3, True)


def test_a_step_short_of_the_target_stands():
    assert land(0.99, 1.0, 1e-3, 0.0, 0.98, False, False, 0.1) == (ACCEPT, False, 1e-3, 0.0,
                                                                     0.98)


def test_under_prescribed_motion_every_converged_step_stands():
    verdict, landing, dt, _, _ = land(1.2, 1.0, 1e-3, 0.0, 0.98, True, True, 0.1)
    assert verdict == ACCEPT and landing and dt == 1e-3


def test_an_overshoot_becomes_a_landing_and_the_secant_lands_a_linear_motion():
    # Y(dt) = Y0 + v dt: the overshooting step is corrected to (target - Y0) / v at once
    Y0, v, target = 0.98, 10.0, 1.0
    dt = 3e-3
    verdict, landing, dt2, dt_prev, Y_prev = land(Y0 + v * dt, target, dt, 0.0, Y0, False,
                                                  False, 0.1)
    assert verdict == SECANT and landing
    assert dt2 == pytest.approx((target - Y0) / v, rel=1e-12)
    assert (dt_prev, Y_prev) == (dt, Y0 + v * dt)
    verdict, *_ = land(Y0 + v * dt2, target, dt2, dt_prev, Y_prev, landing, False, 0.1)
    assert verdict == ACCEPT


@pytest.mark.parametrize("Yn", [0.97, 0.98])
def test_a_secant_without_positive_slope_misses(Yn):
    verdict, landing, *_ = land(Yn, 1.0, 1e-3, 0.0, 0.98, True, False, 0.1)
    assert verdict == MISSED and landing


def test_a_secant_to_a_negative_step_misses():
    # two tries far past the target on a shallow line: it meets the target before t
    verdict, _, dt, _, _ = land(1.5, 1.0, 2e-3, 1.9e-3, 1.49, True, False, 0.1)
    assert verdict == MISSED and not dt > 0.0


def test_halving_stops_after_its_limit():
    dt, halvings, landing = 1e-3, 0, True
    for k in range(MAX_HALVINGS):
        retry, dt, halvings, landing = halve(dt, halvings, landing)
        assert retry and halvings == k + 1 and not landing
    assert dt == 1e-3 / 2**MAX_HALVINGS
    assert halve(dt, halvings, True) == (False, dt, halvings, True)


def test_after_an_attempt_a_failed_step_is_halved_and_a_non_finite_one_remembered():
    # not converged, finite: halved, the cause unchanged
    out = after_attempt(False, True, 0.0, 1.0, 1e-3, 0, True, 0.0, 0.0, FAIL_NEWTON, False, 0.1)
    assert out == (False, True, 5e-4, 1, False, 0.0, 0.0, FAIL_NEWTON)
    # not finite: the cause is kept through the retries that follow, however they end
    out = after_attempt(False, False, 0.0, 1.0, 1e-3, 0, True, 0.0, 0.0, FAIL_NEWTON, False, 0.1)
    assert out[:2] == (False, True) and out[7] == FAIL_NONFINITE
    out = after_attempt(False, True, 0.0, 1.0, 1e-3, MAX_HALVINGS, False, 0.0, 0.0,
                        FAIL_NONFINITE, False, 0.1)
    assert out[:2] == (False, False) and out[7] == FAIL_NONFINITE


def test_after_an_attempt_a_converged_step_follows_the_landing_verdict():
    args = (1e-3, 0, False, 0.0, 0.0, FAIL_NEWTON, False, 0.1)
    stands = after_attempt(True, True, 0.5, 1.0, *args)
    assert stands[:2] == (True, False) and stands[7] == FAIL_NEWTON
    # past the target: a landing, tried again with the secant's size
    secant = after_attempt(True, True, 1.5, 1.0, 2e-3, 0, True, 0.0, 0.0, FAIL_NEWTON, False, 0.1)
    v, _, dt, _, _ = land(1.5, 1.0, 2e-3, 0.0, 0.0, True, False, 0.1)
    assert v == SECANT and secant[:3] == (False, True, dt)
    missed = after_attempt(True, True, 1.5, 1.0, 2e-3, 0, True, 1.9e-3, 1.49, FAIL_NEWTON, False,
                           0.1)
    assert missed[:2] == (False, False) and missed[7] == FAIL_LANDING


def _run(stop, prescribed):
    return run_options(v0=1.0, dt=1e-3, t_max=1.0, max_steps=10, newton_tol=1e-10,
                       newton_max_iter=8, stop_on_contact_loss=stop, prescribed=prescribed,
                       Y_scale=0.1, q_scale=1e-3, load_scale=1.0, dt_axial=1e-3,
                       steps_per_element=0.0)


@pytest.mark.parametrize("Y, vY, E, lost, stop, prescribed, expected", [
    (1.0, 1.0, 1.0, False, True, False, RUNNING),
    (float("nan"), 1.0, 1.0, False, True, False, DIVERGED),
    (1.0, 1.0, float("inf"), False, True, False, DIVERGED),
    (1.0, 1.0, 1.0, True, True, False, CONTACT_LOST),
    (1.0, 1.0, 1.0, True, False, False, RUNNING),
    (1.0, 0.0, 1.0, False, True, False, STALLED),
    (1.0, -1.0, 1.0, False, True, True, RUNNING),
])
def test_the_status_after_a_step(Y, vY, E, lost, stop, prescribed, expected):
    status, cause, fail_t = status_after_step(Y, vY, E, lost, 0.25, FAIL_NEWTON, float("nan"),
                                              _run(stop, prescribed))
    assert status == expected
    if expected == DIVERGED:
        assert (cause, fail_t) == (FAIL_NONFINITE, 0.25)
    else:
        assert cause == FAIL_NEWTON and fail_t != fail_t
