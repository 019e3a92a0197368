"""Multi-span guideways: frequencies of continuous beams, chains of independent spans, the
one-span case of both layouts, impact losses at the changes of span, and a long chain.

Expected values come from closed forms (two equal continuous spans split into simply
supported and clamped-pinned modes), from a dynamic-stiffness determinant of the continuous
beam written here, from single-span runs (a chain of simply supported spans is a set of
independent spans), and from the energy ledger written out from the reported numbers.
"""

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import brentq

import vsi

P = 600.0e3
EI, EA, A_P = 1.0e9, 5.0e9, 1250.0


def paper_wheel(**kw):
    args = dict(model="wheel", mass=3000.0, rotary_inertia=135.0, wheel_radius=0.3,
                offset=0.9, force_y=-P)
    args.update(kw)
    return vsi.Vehicle(**args)


FORCE = vsi.Vehicle(model="force", mass=0.0, force_y=-P)


# --- frequencies of continuous guideways --------------------------------------------------

def frequency_determinant(f, spans, EI, m):
    """Determinant of the boundary and support conditions of a continuous Bernoulli-Euler
    beam over ``n + 1`` supports, at frequency ``f`` (Hz); zero at its natural frequencies.

    On span ``s`` (local ``0 <= x <= L_s``, ``beta_s^4 = omega^2 m_s / EI_s``) the mode is
    ``w = a cos(beta x) + b sin(beta x) + c exp(-beta x) + d exp(beta (x - L_s))`` (bounded
    exponentials keep the matrix well conditioned). Conditions: ``w = 0`` at both ends of
    every span; ``w'' = 0`` at the two end supports; at each interior support the slope and
    the moment ``EI w''`` are continuous. Rows are scaled to be dimensionless.
    """
    spans, EI, m = (np.asarray(a, float) for a in (spans, EI, m))
    n = len(spans)
    beta = ((2.0 * np.pi * f) ** 2 * m / EI) ** 0.25

    def basis(s, x):
        b, e0, e1 = beta[s], np.exp(-beta[s] * x), np.exp(beta[s] * (x - spans[s]))
        c, sn = np.cos(b * x), np.sin(b * x)
        return (np.array([c, sn, e0, e1]), b * np.array([-sn, c, -e0, e1]),
                b * b * np.array([-c, -sn, e0, e1]))

    D = np.zeros((4 * n, 4 * n))
    r = 0
    for s in range(n):
        for x in (0.0, spans[s]):
            D[r, 4 * s:4 * s + 4] = basis(s, x)[0]
            r += 1
    D[r, :4] = basis(0, 0.0)[2] / beta[0] ** 2
    D[r + 1, -4:] = basis(n - 1, spans[-1])[2] / beta[-1] ** 2
    r += 2
    for s in range(n - 1):
        _, slope_l, curv_l = basis(s, spans[s])
        _, slope_r, curv_r = basis(s + 1, 0.0)
        D[r, 4 * s:4 * s + 8] = np.concatenate([slope_l, -slope_r]) / beta[s]
        D[r + 1, 4 * s:4 * s + 8] = (np.concatenate([EI[s] * curv_l, -EI[s + 1] * curv_r])
                                     / (EI[s] * beta[s] ** 2))
        r += 2
    return np.linalg.det(D)


def determinant_roots(spans, EI, m, n, f_max, df=0.01):
    """Lowest ``n`` roots (Hz) of :func:`frequency_determinant`: sign changes on a grid of
    ``df`` (well below the spacing of the roots here), refined by Brent's method."""
    fs = np.arange(df, f_max, df)
    d = np.array([frequency_determinant(f, spans, EI, m) for f in fs])
    idx = np.nonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0]
    roots = [brentq(frequency_determinant, fs[i], fs[i + 1], args=(spans, EI, m),
                    xtol=1e-13, rtol=1e-14) for i in idx]
    return np.array(roots[:n])


def test_two_equal_continuous_spans_frequencies_closed_form():
    # Antisymmetric modes: a simply supported span. Symmetric modes: a clamped-pinned span,
    # tan(lam) = tanh(lam), f = lam^2 sqrt(EI / A_p) / (2 pi L^2).
    L = 24.0
    g = vsi.Guideway(spans=[L, L], EI=EI, EA=EA, mass_per_length=A_P)
    ss = (np.arange(1, 4) * np.pi / L) ** 2 * np.sqrt(EI / A_P) / (2.0 * np.pi)
    lam = [brentq(lambda x: np.tan(x) - np.tanh(x), (k + 0.25) * np.pi - 0.3,
                  (k + 0.25) * np.pi + 0.3) for k in (1, 2, 3)]
    assert lam[0] == pytest.approx(3.9266023, abs=1e-7)          # the tabulated root
    cp = np.array(lam) ** 2 * np.sqrt(EI / A_P) / (2.0 * np.pi * L**2)
    expected = np.sort(np.concatenate([ss, cp]))
    f = vsi.natural_frequencies(g, n=6, elements_per_span=16)
    # Quintic elements: ~1e-9 at 16 per span (observed <= 8e-10); 1e-7 is the budget.
    np.testing.assert_allclose(f, expected, rtol=1e-7)
    assert np.all(np.diff(f) > 0.0)


@pytest.mark.parametrize("spans, EI_s, m_s", [
    ([20.0, 28.0, 24.0], [EI] * 3, [A_P] * 3),
    ([20.0, 28.0], [1.0e9, 2.0e9], [1250.0, 1500.0]),            # moment continuity weak
    ([20.0, 28.0, 24.0], [1.0e9, 2.0e9, 1.2e9], [1250.0, 1500.0, 1100.0]),
])
def test_continuous_frequencies_against_determinant(spans, EI_s, m_s):
    g = vsi.Guideway(spans=spans, EI=EI_s, EA=EA, mass_per_length=m_s)
    expected = determinant_roots(spans, EI_s, m_s, 6, f_max=40.0)
    assert len(expected) == 6
    f = vsi.natural_frequencies(g, n=6, elements_per_span=16)
    # Observed agreement 1e-9 to 1.4e-9 (the root finder's and eigensolver's precision).
    np.testing.assert_allclose(f, expected, rtol=1e-7)


# --- a chain of simply supported spans is a set of independent spans ----------------------

def test_chain_of_simply_supported_spans_equals_single_spans():
    spans = [20.0, 24.0, 30.0]
    EI_s, m_s = [0.8e9, 1.0e9, 1.5e9], [1100.0, 1250.0, 1400.0]
    v = 60.0                       # alpha ~ 0.5 on the middle span
    # 64 steps per metre: every span is a whole number of equal steps, so each span sees the
    # same step sequence alone as in the chain.
    opts = dict(motion="prescribed", elements_per_span=8, dt=1.0 / (64.0 * v))
    chain = vsi.simulate(vsi.Guideway(spans=spans, EI=EI_s, EA=EA, mass_per_length=m_s,
                                      layout="simply_supported"), FORCE, v, **opts)
    assert chain.success
    singles = [vsi.simulate(vsi.Guideway(spans=[L], EI=e, EA=EA, mass_per_length=m,
                                         layout="simply_supported"), FORCE, v, **opts)
               for L, e, m in zip(spans, EI_s, m_s)]
    # Undamped and independent: a span keeps its energy after the force has left, so the
    # increments of the cumulative energy are the single-span energies.
    increments = np.diff(np.concatenate(
        [[0.0], chain.spans["energy_to_structure_cumulative"].to_numpy()]))
    single_energy = np.array([r.summary["energy_to_structure"] for r in singles])
    # Same arithmetic up to the order of summation: 1e-9 relative is round-off with room.
    np.testing.assert_allclose(increments, single_energy, rtol=1e-9)
    # The peak of each span happens while the force is on it (alpha ~ 0.5), so the free
    # vibration that follows in the chain does not raise it.
    np.testing.assert_allclose(chain.spans["max_deflection_in_span"].to_numpy(),
                               [r.summary["max_deflection"] for r in singles], rtol=1e-9)
    assert chain.summary["drive_work"] == pytest.approx(
        sum(r.summary["drive_work"] for r in singles), rel=1e-9)
    # A massless force has no velocity to change at a joint: no impact loss.
    assert np.all(np.abs(chain.spans["impact_energy_loss"]) < 1e-12 * single_energy.min())
    # And the spans are really different: their energies differ by more than 2x.
    assert single_energy.max() > 2.0 * single_energy.min()


@pytest.mark.parametrize("entry_speed", [50.0, 100.0])
def test_one_span_continuous_equals_one_span_simply_supported(entry_speed):
    # One span: both layouts pin u at S = 0 and leave it free at S = L; identical models.
    opts = dict(motion="free", elements_per_span=8)
    a = vsi.simulate(vsi.Guideway(spans=[24.0], layout="continuous"), paper_wheel(),
                     entry_speed, **opts)
    b = vsi.simulate(vsi.Guideway(spans=[24.0], layout="simply_supported"), paper_wheel(),
                     entry_speed, **opts)
    assert a.success and b.success
    assert a.summary.keys() == b.summary.keys()
    for key, value in a.summary.items():
        other = b.summary[key]
        if isinstance(value, float):
            assert value == pytest.approx(other, rel=1e-12, abs=1e-300, nan_ok=True), key
        else:
            assert value == other, key
    pd.testing.assert_frame_equal(a.history, b.history, rtol=1e-12, atol=1e-15)
    pd.testing.assert_frame_equal(a.spans, b.spans, rtol=1e-12, atol=1e-15)
    assert a.summary["velocity_drop_pct"] > 0.1     # a real speed loss was compared


# --- impact losses at the changes of span --------------------------------------------------

VEHICLES = {
    "wheel": paper_wheel(),
    "wheel_braking": paper_wheel(force_x=-50.0e3),
    "magnet_a": vsi.Vehicle(model="magnet_a", mass=3000.0, offset=0.9, force_y=-P),
    "magnet_b": vsi.Vehicle(model="magnet_b", mass=3000.0, force_y=-P),
    "magnet_c": vsi.Vehicle(model="magnet_c", mass=3000.0, force_y=-P),
}


@pytest.mark.parametrize("layout", ["simply_supported", "continuous"])
@pytest.mark.parametrize("motion", ["free", "prescribed"])
def test_impact_losses_are_never_negative(layout, motion):
    g = vsi.Guideway(spans=[24.0, 30.0, 24.0], EI=[1.0e9, 1.3e9, 1.0e9], layout=layout)
    for name, veh in VEHICLES.items():
        r = vsi.simulate(g, veh, 100.0, motion=motion, elements_per_span=6)
        assert r.success, (name, r.message)
        ke0 = veh.entry_kinetic_energy(100.0)
        losses = r.spans["impact_energy_loss"].to_numpy()
        # Carnot: 1/2 |w+ - w-|^2_D >= 0; round-off of the quadratic form is ~1e-16 of it.
        assert np.all(losses >= -1e-12 * ke0), (name, losses)
        assert np.all(np.diff(r.history["impact_energy_loss"].to_numpy()) >= -1e-12 * ke0)
        assert r.summary["impact_energy_loss"] == pytest.approx(losses.sum(), rel=1e-9)
        # The departure onto rigid ground always costs something (the beam's end slope
        # moves the vehicle vertically): at least 1e-5 of the entry energy here (observed
        # 3.6e-4 to 3.0e-3).
        assert losses[-1] > 1e-5 * ke0, (name, losses)
        assert r.summary["energy_residual"] < 1e-6, name


@pytest.mark.parametrize("model", ["wheel", "magnet_b"])
def test_continuous_interior_supports_cost_nothing_with_equal_EI(model):
    # With equal EI and EA the quintic/cubic basis is C^2 / C^1 across interior supports, so
    # the kinematics do not change there and the Carnot loss is zero up to round-off, at any
    # resolution; the departure's loss is finite.
    veh = VEHICLES[model]
    g = vsi.Guideway(spans=[24.0, 24.0, 24.0], layout="continuous")
    for n_el in (2, 4, 8):
        losses = vsi.simulate(g, veh, 100.0, elements_per_span=n_el).spans[
            "impact_energy_loss"].to_numpy()
        # Observed <= 1e-25 of the departure loss; 1e-12 allows for round-off.
        assert np.all(np.abs(losses[:-1]) < 1e-12 * losses[-1]), (n_el, losses)
        assert losses[-1] > 1e-3 * veh.entry_kinetic_energy(100.0)


def test_continuous_interior_losses_vanish_with_resolution_when_EI_jumps():
    # Where EI jumps, the curvature u2_SS jumps at the support and the wheel's y1_dot with it
    # (it contains Rbar u2_SS). The beam absorbs the jump with a velocity field confined to
    # the element next to the support, whose mass vanishes with h, so the loss vanishes with
    # resolution (a Bernoulli-Euler beam has no inertia for the slope at a point); the
    # departure's loss converges to a finite value.
    g = vsi.Guideway(spans=[24.0, 24.0, 24.0], EI=[1.0e9, 1.5e9, 1.0e9], layout="continuous")
    ratios, departure = [], []
    for n_el in (2, 4, 8):
        losses = vsi.simulate(g, VEHICLES["wheel"], 100.0, elements_per_span=n_el).spans[
            "impact_energy_loss"].to_numpy()
        ratios.append(losses[:-1] / losses[-1])
        departure.append(losses[-1])
    ratios = np.array(ratios)
    # Observed (support 1, support 2): 3e-6, 2.3e-4 at 2 elements; 6e-7, 8e-5 at 4;
    # 1e-7, 1.3e-5 at 8: a factor 2.8 to 6.4 per halving of h (order ~2.5).
    assert np.all(ratios > 0.0)
    assert np.all(ratios[1:] < ratios[:-1] / 2.5), ratios
    assert ratios[-1].max() < 3e-5, ratios
    # The departure's loss does not vanish: it changes by 0.9 % over the refinement (15333,
    # 15211, 15197 J; 2 % allows for the mesh's share in it).
    assert max(departure) / min(departure) - 1.0 < 0.02, departure
    assert min(departure) > 1e-4 * VEHICLES["wheel"].entry_kinetic_energy(100.0)


# --- a long chain ----------------------------------------------------------------------------

def test_long_chain_loses_speed_span_after_span():
    n_spans, v0 = 8, 100.0
    veh = paper_wheel()
    g = vsi.Guideway(spans=[24.0] * n_spans, layout="simply_supported")
    r = vsi.simulate(g, veh, v0, elements_per_span=6)
    assert r.success, r.message
    speeds = np.array(r.summary["span_exit_speeds"])
    drops = -np.diff(np.concatenate([[v0], speeds]))
    # Observed 0.39 to 0.66 m/s per span (the largest on the first): every span takes a
    # bite, and the bounds leave a factor ~2 either way for the mesh and the step.
    assert np.all(drops > 0.2) and np.all(drops < 1.0), drops
    cumulative = r.spans["cumulative_velocity_drop_pct"].to_numpy()
    assert np.all(np.diff(cumulative) > 0.0)
    np.testing.assert_allclose(cumulative, 100.0 * (1.0 - speeds / v0), rtol=1e-12)
    assert cumulative[-1] > 3.0                     # observed 3.8 % after 8 spans
    assert r.summary["energy_residual"] < 1e-6
    # The ledger from the reported numbers: with F1 = T = 0 and y2 back at Rbar, the kinetic
    # energy lost by the vehicle is the energy left in the spans plus the Carnot losses.
    v_final = r.history["Ydot"].iloc[-1]
    lost = 0.5 * veh.translational_inertia * (v0**2 - v_final**2)
    kept = r.summary["energy_to_structure"] + r.summary["impact_energy_loss"]
    assert lost == pytest.approx(kept, rel=1e-6)
    # Every span keeps a similar share (they are identical, entered at similar speeds).
    shares = np.diff(np.concatenate([[0.0], r.spans["energy_to_structure_cumulative"]]))
    assert shares.max() / shares.min() < 1.1, shares
