"""The default step size: chosen per span from the speed at which the vehicle enters it.

``SolverOptions.dt``: by default each span gets ``min(1 / (64 f_ax), h / (128 v))`` with
``h`` its element length and ``v`` the speed at which the contact point enters it, so that
the passage over every element takes the same number of steps however the vehicle's speed
has changed; a ``dt`` given by the user is used on every span. The expected steps are
computed here from closed forms: the lowest axial frequency of a span pinned at one end and
free at the other, ``f_ax = sqrt(EA / m) / (4 L)``, and the element length ``L / n_el``.
"""

import math

import numpy as np
import pytest

import vsi

EA, MASS, N_EL = 5.0e9, 1250.0, 16
# steps are read back as differences of the recorded times t ~ 1 s: round-off eps * t on a
# step of 1e-4 s is a relative 2e-12 (and grows along the run)
RTOL = 1e-10


def chain(spans):
    return vsi.Guideway(spans=spans, EI=1.0e9, EA=EA, mass_per_length=MASS,
                        layout="simply_supported")


def steps_by_span(r):
    """``{span: (step sizes of its interior steps, speed entering it)}`` from the history.

    A span's first row is the one recorded after the change of span (or the start); its
    last step lands on the span's end and has its own size, so it is left out.
    """
    h = r.history
    t, span, ydot = h["t"].to_numpy(), h["span"].to_numpy(), h["Ydot"].to_numpy()
    out = {}
    for s in np.unique(span):
        rows = np.flatnonzero(span == s)
        if len(rows) < 4:
            continue
        dts = np.diff(t[rows[0]:rows[-1] + 1])
        out[int(s)] = (dts[:-1], ydot[rows[0]])
    return out


def expected_step(L, v, n_el=N_EL):
    f_ax = math.sqrt(EA / MASS) / (4.0 * L)
    return min(1.0 / (64.0 * f_ax), (L / n_el) / (128.0 * v))


def test_free_vehicle_slowing_down_keeps_its_steps_per_element(paper_wheel):
    """A wheel losing 5 % of its speed over 12 spans: each span's step follows its entry
    speed, and every span takes the same number of steps per element within the slowdown
    on that one span."""
    r = vsi.simulate(chain([24.0] * 12), paper_wheel, 100.0)
    assert r.success
    per_span = steps_by_span(r)
    assert len(per_span) == 12
    entry = [per_span[s][1] for s in sorted(per_span)]
    assert entry[-1] < 0.96 * entry[0]  # the case does slow down
    for s, (dts, v_in) in per_span.items():
        np.testing.assert_allclose(dts, expected_step(24.0, v_in), rtol=RTOL,
                                   err_msg=f"span {s}")
    assert r.summary["dt"] == pytest.approx(expected_step(24.0, 100.0), rel=1e-14)
    n_per_span = np.array([len(dts) + 2 for dts, _ in per_span.values()])
    assert n_per_span.max() - n_per_span.min() <= 0.02 * n_per_span.mean()


def test_spans_of_different_length_get_their_own_steps():
    """Prescribed motion (constant speed): the step scales with each span's elements."""
    force = vsi.Vehicle(model="force", mass=0.0, rotary_inertia=0.0, force_y=-600e3)
    spans = [24.0, 12.0, 36.0]
    r = vsi.simulate(chain(spans), force, 80.0, motion="prescribed")
    per_span = steps_by_span(r)
    for s, L in enumerate(spans, start=1):
        dts, v_in = per_span[s]
        assert v_in == 80.0
        np.testing.assert_allclose(dts, expected_step(L, 80.0), rtol=RTOL)


def test_structural_limit_caps_the_step_of_a_slow_vehicle():
    """At 1 m/s the passage over an element would allow 1.2e-2 s; the axial period caps the
    step at 1 / (64 f_ax)."""
    force = vsi.Vehicle(model="force", mass=0.0, rotary_inertia=0.0, force_y=-600e3)
    r = vsi.simulate(chain([24.0, 24.0]), force, 1.0, motion="prescribed")
    f_ax = math.sqrt(EA / MASS) / (4.0 * 24.0)
    for dts, _ in steps_by_span(r).values():
        np.testing.assert_allclose(dts, 1.0 / (64.0 * f_ax), rtol=RTOL)


def test_a_given_dt_is_used_on_every_span(paper_wheel):
    r = vsi.simulate(chain([24.0] * 4), paper_wheel, 100.0, dt=1.0e-4)
    for s, (dts, _) in steps_by_span(r).items():
        np.testing.assert_allclose(dts, 1.0e-4, rtol=RTOL, err_msg=f"span {s}")
    assert r.summary["dt"] == 1.0e-4
