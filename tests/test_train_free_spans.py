"""A train on a chain of simply supported spans: only the spans under it are stepped.

By default (``free_spans="modal"``) the train kernel steps the DOF block from the last
block's span to the first block's; the spans ahead are at rest and cost nothing, a span every
block has left vibrates freely in its modes (:func:`vsi.core.free_spans.train_free_vibration`).
``free_spans="integrated"`` steps the whole chain at every step. Both are the same discrete
map, so every output must agree to the round-off of the modal basis: checked on every
history column (the deck's midspan deflections and filtered accelerations of every span
included), the span table, the block tables and the summary, for magnet blocks and wheels,
damped and undamped, with a block spacing equal to a span (simultaneous changes) among the
cases. Independently of either run, the first span's midspan deflection after the last block
has left it is fitted by a free response of that span's discrete model (the modes and the
midpoint rule's propagator computed here, as in ``tests/test_free_spans.py``), and a span the
train has not reached is exactly at rest.
"""

import sys

import numpy as np
import pytest
import scipy.linalg

import vsi
from test_free_spans import (first_span_modes, free_vibration_misfit, midpoint_propagator,
                             exact_propagator, rayleigh)

N_EL = 8                       # as in test_free_spans (its helpers use it)
L = 12.0
MU = 15000.0
EI = (2.0 * np.pi * 4.0 / (np.pi / 20.0) ** 2) ** 2 * MU   # f1 = 4 Hz at 20 m, 11.1 Hz here
EPS = np.finfo(float).eps
MAGNET = vsi.Vehicle(model="magnet_c", mass=2000.0, force_y=-20e3)
WHEEL = vsi.Vehicle(model="wheel", mass=3000.0, rotary_inertia=135.0, wheel_radius=0.3,
                    offset=0.9, force_y=-200e3)


def chain(n_spans, damping_ratio=0.0):
    return vsi.Guideway(spans=[L] * n_spans, EI=EI, EA=1e10, mass_per_length=MU,
                        layout="simply_supported", damping_ratio=damping_ratio)


def both(guideway, train, speed, **options):
    runs = [vsi.simulate(guideway, train, speed, elements_per_span=N_EL, free_spans=mode,
                         **options) for mode in ("modal", "integrated")]
    for r in runs:
        assert r.success, r.message
    return runs


def phase_budget(guideway, t_end):
    """Relative agreement the two forms can have after ``t_end`` (s) of free vibration.

    They differ through the modal basis alone: scipy's eigh puts each omega^2 within about
    eps * omega^2_max of the discrete map's (backward stable relative to |K|), so mode i's
    phase drifts by eps omega^2_max t / (2 omega_i), largest for the lowest mode; relative
    to each column (a deflection or an acceleration, whose modes share the drift's bound)
    that is the budget, times 10 for the few ulps of eigh's error and of the steps' times.
    Here (12 m spans, 8 elements: omega^2_max / omega^2_min = 1.3e6) 0.5 s gives 5e-8, far
    below a modelling error (the midpoint rule's own phase error per period, (omega dt)^2,
    is 1e-4 here)."""
    mesh = sys.modules["vsi.run.simulate"]._mesh(guideway, N_EL)
    lo, hi = mesh.span_dofs[0]
    w2 = scipy.linalg.eigh(mesh.dense(mesh.K_band)[lo:hi, lo:hi],
                           mesh.dense(mesh.M_band)[lo:hi, lo:hi], eigvals_only=True)
    return 10.0 * EPS * w2[-1] * t_end / (2.0 * np.sqrt(w2[0]))


def assert_same_run(modal, integrated, rel):
    """Every column of the history, span, block and force tables and every summary value
    agrees within ``rel`` of its largest magnitude; energies (J) within 1e-12 of the run's
    energy scale at least (those that are round-off in both runs, e.g. the Carnot losses of
    magnets at a support, ~1e-29 J); the ledger's residual, already relative to that scale
    and round-off in both, within 1e-9 absolutely."""
    E = integrated.summary["energy_scale"]

    def tol(name, ref):
        if name == "energy_residual":
            return 1e-9
        v = np.atleast_1d(np.asarray(ref, dtype=float))
        v = v[np.isfinite(v)]
        t = rel * float(np.abs(v).max()) if v.size else 0.0
        return max(t, 1e-12 * E) if vsi.UNITS.get(name) == "J" else t

    for table in ("history", "spans", "blocks", "block_forces"):
        a, b = getattr(modal, table), getattr(integrated, table)
        assert list(a.keys()) == list(b.keys()), table
        for name in b.keys():
            x, y = np.asarray(a[name]), np.asarray(b[name])
            if y.dtype.kind in "iub" or y.dtype == object:
                np.testing.assert_array_equal(x, y, err_msg=f"{table}.{name}")
            else:
                np.testing.assert_allclose(x, y, rtol=0.0, atol=tol(name, y), equal_nan=True,
                                           err_msg=f"{table}.{name}")
    assert modal.summary.keys() == integrated.summary.keys()
    for key, y in integrated.summary.items():
        if isinstance(y, (float, list)):
            np.testing.assert_allclose(modal.summary[key], y, rtol=0.0, atol=tol(key, y),
                                       equal_nan=True, err_msg=key)
        else:
            assert modal.summary[key] == y, key


CASES = {
    # three magnets, the last one span behind the first: two blocks reach each support in
    # the same instant (one projection onto both), and the train covers two spans
    "magnets": (4, vsi.Train([MAGNET] * 3, [0.0, 2.5, L]), 70.0),
    "wheels": (3, vsi.Train([WHEEL] * 2, [0.0, 5.0]), 60.0),
    "wheels-span-apart": (3, vsi.Train([WHEEL] * 2, [0.0, L]), 60.0),
}


@pytest.mark.parametrize("damping_ratio", [0.0, 0.02])
@pytest.mark.parametrize("case", sorted(CASES))
def test_modal_equals_integrated(case, damping_ratio):
    n_spans, train, v0 = CASES[case]
    g = chain(n_spans, damping_ratio)
    modal, integrated = both(g, train, v0)
    t_end = float(np.asarray(integrated.history["t"])[-1])
    assert_same_run(modal, integrated, phase_budget(g, t_end))
    # observed: every column within 7e-11 of its largest value (the deck's accelerations;
    # budget 7e-8 to 9e-8), and the train's own motion identical (the stepped block's
    # banded solves give the bits of the whole chain's)
    assert modal.summary["exit_speed"] == pytest.approx(integrated.summary["exit_speed"],
                                                        rel=1e-12)
    # not vacuous: the first span is left early and keeps vibrating, with real energy
    # in the spans behind and a real speed loss
    s = integrated.summary
    assert s["velocity_drop_pct"] > 1e-6                  # observed 1.7e-6 to 4e-3 %
    mid = np.asarray(integrated.history["midspan_u2_1"])
    Y = np.asarray(integrated.history["Y"])
    p_last = float(train.positions[-1])
    behind = Y - p_last > L * (1.0 + 1e-9)                 # every block has left span 1
    assert behind.sum() > 500
    assert np.ptp(mid[behind]) > 0.05 * np.abs(mid).max()
    assert modal.summary["energy_residual"] < 1e-9         # observed 2e-14 to 5e-11


@pytest.mark.parametrize("damping_ratio", [0.0, 0.02])
def test_first_span_after_the_train_is_its_discrete_free_vibration(damping_ratio):
    # After the last magnet left span 1 (Y = 24 m) the train needs 36 m more: 0.5 s, 5.7
    # periods of the span's first mode, about 3000 steps, with its 13 symmetric modes of
    # bending (26 unknowns in the fit).
    g = chain(4, damping_ratio)
    n_spans, train, v0 = CASES["magnets"]
    r = vsi.simulate(g, train, v0, elements_per_span=N_EL)
    assert r.success, r.message
    h = r.history
    t, Y, u = (np.asarray(h[c]) for c in ("t", "Y", "midspan_u2_1"))
    rows = Y - float(train.positions[-1]) > L * (1.0 + 1e-9)
    assert rows.sum() > 2000 and np.abs(u[rows]).max() > 1e-6   # observed 2.3e-5 m
    w2, p_mid = first_span_modes(g)
    a0, a1 = rayleigh(g)
    misfit = free_vibration_misfit(t[rows], u[rows], w2, p_mid, a0, a1, midpoint_propagator)
    assert misfit < phase_budget(g, t[-1]), misfit          # observed 1.3e-10, budget 9e-8
    # the continuous-time response does not fit (observed 1.6e-3 undamped, 2e-4 damped):
    # the check tells the discrete map apart
    control = free_vibration_misfit(t[rows], u[rows], w2, p_mid, a0, a1, exact_propagator)
    assert control > 1e-6, control


@pytest.mark.parametrize("free_spans", ["modal", "integrated"])
def test_a_span_ahead_of_the_train_is_exactly_at_rest(free_spans):
    # Two magnets on four spans: until the first block reaches span 4 (Y = 36 m) its
    # midspan has not moved at all, and its filtered acceleration is zero (NaN at the rows
    # of a change of kinematics, which have no step); the modal run never steps it.
    g = chain(4, 0.02)
    r = vsi.simulate(g, vsi.Train([MAGNET] * 2, [0.0, 2.5]), 70.0, elements_per_span=N_EL,
                     free_spans=free_spans)
    assert r.success, r.message
    h = r.history
    Y = np.asarray(h["Y"])
    ahead = Y < 3.0 * L
    assert ahead.sum() > 1000
    u4, a4 = np.asarray(h["midspan_u2_4"])[ahead], np.asarray(h["midspan_acceleration_4"])[ahead]
    assert np.all(u4 == 0.0)
    assert np.all((a4 == 0.0) | np.isnan(a4)) and np.any(a4 == 0.0)
    # and it does move once the train is on it
    assert np.abs(np.asarray(h["midspan_u2_4"])[~ahead]).max() > 1e-6


def test_continuous_guideway_is_stepped_whole_either_way():
    g = vsi.Guideway(spans=[L] * 3, EI=EI, EA=1e10, mass_per_length=MU, layout="continuous",
                     damping_ratio=0.02)
    modal, integrated = both(g, vsi.Train([MAGNET] * 2, [0.0, 2.5]), 70.0)
    for name in integrated.history.keys():
        np.testing.assert_array_equal(np.asarray(modal.history[name]),
                                      np.asarray(integrated.history[name]), err_msg=name)
