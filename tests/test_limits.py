"""Limit cases: a vehicle with a very large inertia along the guideway approaches prescribed
motion; a crawling force traces the static influence line; a vanishing mass gives the
moving force; damping drains energy from the guideway and the ledger still closes.

Expected values are closed forms written here (static deflections of one and two spans,
Fryba's series with Rayleigh damping), the other side of the limit run separately, and the
rates the limits must have (``1 / M_eff``, ``M``, ``alpha``).
"""

import numpy as np
import pytest

import vsi

L, EI, EA, A_P = 24.0, 1.0e9, 5.0e9, 1250.0      # the paper's beam
P = 600.0e3
U0 = P * L**3 / (48.0 * EI)                      # 0.1728 m
OMEGA1 = (np.pi / L) ** 2 * np.sqrt(EI / A_P)
F1 = OMEGA1 / (2.0 * np.pi)                      # 2.44 Hz
FORCE = vsi.Vehicle(model="force", mass=0.0, force_y=-P)


def one_span(**kw):
    return vsi.Guideway(spans=[L], EI=EI, EA=EA, mass_per_length=A_P,
                        layout="simply_supported", **kw)


def wheel(mass=3000.0, rotary_inertia=135.0):
    return vsi.Vehicle(model="wheel", mass=mass, rotary_inertia=rotary_inertia,
                       wheel_radius=0.3, offset=0.9, force_y=-P)


# --- a very heavy vehicle: free motion -> prescribed motion --------------------------------

def test_large_inertia_along_the_guideway_approaches_prescribed_motion():
    # What has to grow is the inertia of the nominal motion, M_eff = M + I_w / R^2, at a
    # fixed vertical inertia M (see the next test for why scaling M too does not work):
    # the energy the beam takes is then ~fixed, so the speed changes by ~W / (M_eff v0) and
    # every difference between free and prescribed runs falls like 1 / M_eff.
    g, v0 = one_span(), 50.0
    m_eff, variation, response, ledger, first_order = [], [], [], [], []
    for k in (10.0, 100.0, 1000.0):
        veh = wheel(rotary_inertia=135.0 * k)
        free = vsi.simulate(g, veh, v0, motion="free", elements_per_span=8)
        presc = vsi.simulate(g, veh, v0, motion="prescribed", elements_per_span=8)
        assert free.success and presc.success
        hf, hp = free.history.iloc[:-1], presc.history.iloc[:-1]   # on the guideway
        m_eff.append(veh.translational_inertia)
        variation.append((free.summary["max_speed"] - free.summary["min_speed"]) / v0)
        # Beam response at the same position of the vehicle, relative to its size.
        u_free = np.interp(hp["Y"], hf["Y"], hf["u2_contact"])
        response.append(np.abs(u_free - hp["u2_contact"]).max() / np.abs(hp["u2_contact"]).max())
        # The kinetic energy the free vehicle loses is, in the limit, the work the drive of
        # the prescribed run does (over the steps and in the impulse at the departure).
        drive = presc.summary["drive_work"] + presc.summary["drive_impulse_work"]
        v_end = free.history["Ydot"].iloc[-1]
        ledger.append(abs(0.5 * m_eff[-1] * (v0**2 - v_end**2) / drive - 1.0))
        first_order.append((v0 - v_end) * m_eff[-1] * v0 / drive)
    slopes = [np.polyfit(np.log(m_eff), np.log(x), 1)[0] for x in (variation, response, ledger)]
    # Observed slopes -0.99 to -1.00 (variation 4.4e-3, 5.2e-4, 5.3e-5; response 4.8e-4,
    # 5.7e-5, 5.8e-6; ledger 3.7e-4, 4.4e-5, 4.5e-6): within 0.05 of the rate 1.
    np.testing.assert_allclose(slopes, -1.0, atol=0.05)
    assert response[-1] < 1e-5 and ledger[-1] < 1e-5
    # Delta v -> W / (M_eff v0): observed ratio 1.0011, 1.0001, 1.00001.
    assert abs(first_order[-1] - 1.0) < 1e-4
    assert abs(first_order[-1] - 1.0) < abs(first_order[0] - 1.0)


def test_scaling_the_mass_too_does_not_approach_prescribed_motion():
    # With M and I_w both scaled by k (forces fixed) the limit is a different one: an
    # infinitely heavy body keeps its own trajectory y(t), so the constraint
    # y2 = Rbar + u2(Y) pins the beam at the contact point (a moving support, with contact
    # forces far beyond F2: -5.7 to 3.8 F2 at k = 10) and the beam's motion moves the contact
    # point along it. The relative speed variation does not fall like 1 / k (observed 0.0176
    # at k = 1, 0.0204 at k = 10, at 50 m/s); the limit of the previous test is the one that
    # approaches prescribed motion.
    g, v0 = one_span(), 50.0
    var = []
    for k in (1.0, 10.0):
        veh = wheel(mass=3000.0 * k, rotary_inertia=135.0 * k)
        s = vsi.simulate(g, veh, v0, elements_per_span=8).summary
        var.append((s["max_speed"] - s["min_speed"]) / v0)
    assert var[1] > 0.5 * var[0], var       # a 1 / k law would give 0.1


# --- a crawling force: the static influence line -------------------------------------------

def ss_static_under_load(a):
    """Deflection (m, down) under a force P at ``a`` on one simply supported span,
    ``P a^2 b^2 / (3 EI L)`` with ``b = L - a``."""
    return P * a**2 * (L - a) ** 2 / (3.0 * EI * L)


def two_span_static_under_load(Y):
    """Deflection (m, down) under a force P at ``Y`` on two equal continuous spans. With
    ``a`` the distance from the nearer end support, slope compatibility at the middle
    support gives the hogging moment ``M_B = P a (L^2 - a^2) / (4 L^2)``, and the loaded
    span deflects as a simply supported span under P minus the end moment's
    ``M_B a (L^2 - a^2) / (6 EI L)``."""
    a = np.where(Y <= L, Y, 2.0 * L - Y)
    M_B = P * a * (L**2 - a**2) / (4.0 * L**2)
    return ss_static_under_load(a) - M_B * a * (L**2 - a**2) / (6.0 * EI * L)


def test_crawling_force_traces_the_static_influence_line():
    # The dynamic part is the free vibration started at the entry, of relative amplitude
    # ~ alpha = v / (2 f1 L) (Fryba; 0.0043 at 0.5 m/s): the error bound is 1.5 alpha U0 and
    # it must halve with the speed. dt = 2 ms resolves the first period 200 times.
    errs = {}
    for v in (0.5, 1.0):
        alpha = v / (2.0 * F1 * L)
        r = vsi.simulate(one_span(), FORCE, v, motion="prescribed", elements_per_span=8,
                         dt=2e-3)
        assert r.success
        h = r.history.iloc[:-1]
        err = np.abs(-h["u2_contact"] - ss_static_under_load(h["Y"].to_numpy())).max() / U0
        assert err < 1.5 * alpha, (v, err, alpha)      # observed 0.99 alpha
        errs[v] = err
    assert errs[1.0] / errs[0.5] == pytest.approx(2.0, rel=0.1)   # observed 2.0

    g = vsi.Guideway(spans=[L, L], EI=EI, EA=EA, mass_per_length=A_P, layout="continuous")
    v = 0.5
    r = vsi.simulate(g, FORCE, v, motion="prescribed", elements_per_span=8, dt=2e-3)
    assert r.success
    h = r.history.iloc[:-1]
    Y = h["Y"].to_numpy()
    closed = two_span_static_under_load(Y)
    alpha = v / (2.0 * F1 * L)                         # f1 of two equal spans = one span's
    err = np.abs(-h["u2_contact"].to_numpy() - closed).max() / U0
    assert err < 1.5 * alpha, (err, alpha)             # observed 0.67 alpha
    # vsi's own static solver on the same guideway agrees with the closed form to its mesh
    # error. Nodal deflections are exact (the Green's function of a nodal deflection is C^2
    # piecewise cubic, inside the quintic space); under a load between nodes the error is
    # O(h^3): observed 3.7e-5 of U0 at 8 elements, 4.6e-6 at 16.
    pick = slice(None, None, 97)
    static = np.diag(vsi.static_deflection(g, -P, Y[pick], Y[pick], elements_per_span=16))
    np.testing.assert_allclose(-static, closed[pick], rtol=0, atol=1e-5 * U0)
    # ... and the largest static deflection (it lies under the load, at a = 15 L / 32: a grid
    # of 2401 x 2401 load and point positions on the closed form confirms it) agrees to the
    # 8-element mesh error of the run (observed 1.6e-5 relative).
    a = np.linspace(0.0, L, 24001)
    assert r.summary["static_max_deflection"] == pytest.approx(
        two_span_static_under_load(a).max(), rel=1e-4)


# --- a vanishing mass: the moving force ----------------------------------------------------

def test_vanishing_mass_gives_the_moving_force():
    # Two continuous spans at 100 m/s, identical steps; the wheel's inertia forces are
    # M y_ddot, so every difference from the massless force must fall like M.
    g = vsi.Guideway(spans=[L, L], EI=EI, EA=EA, mass_per_length=A_P, layout="continuous")
    opts = dict(motion="prescribed", elements_per_span=8, dt=1e-4)
    ref = vsi.simulate(g, vsi.Vehicle(model="force", mass=0.0, offset=0.9, force_y=-P),
                       100.0, **opts)
    masses = np.array([30.0, 3.0, 0.3])
    d_contact, d_energy, d_force = [], [], []
    for m in masses:
        r = vsi.simulate(g, wheel(mass=m, rotary_inertia=0.045 * m), 100.0, **opts)
        assert len(r.history) == len(ref.history)
        d_contact.append(np.abs(r.history["u2_contact"] - ref.history["u2_contact"]).max() / U0)
        d_energy.append(abs(r.summary["energy_to_structure"]
                            / ref.summary["energy_to_structure"] - 1.0))
        d_force.append(np.nanmax(np.abs(r.history["contact_force_y"] / -P - 1.0)))
    for d in (d_contact, d_energy, d_force):
        # Observed exactly linear: 2.9e-3, 2.9e-4, 2.9e-5 (contact deflection), 2.1e-3,
        # 2.1e-4, 2.1e-5 (energy), 1.0e-2, 1.0e-3, 1.0e-4 (contact force).
        assert np.polyfit(np.log(masses), np.log(d), 1)[0] == pytest.approx(1.0, abs=0.05)
    assert d_contact[-1] < 1e-4 and d_force[-1] < 1e-3


# --- damping -------------------------------------------------------------------------------

def damped_series(t, v, zeta, n_terms=100):
    """Fryba's series with Rayleigh damping ``C = a0 M + a1 K`` of ratio ``zeta`` at ``f1``
    and ``4 f1``. Sine modes diagonalise both, so mode ``j`` has the ratio
    ``z_j = a0 / (2 w_j) + a1 w_j / 2`` and obeys ``q'' + 2 z w q' + w^2 q = F sin(W t)``,
    ``q(0) = q'(0) = 0``: the steady part ``Im(F e^{iWt} / (w^2 - W^2 + 2i z w W))`` plus the
    free part on the roots ``w (-z +- sqrt(z^2 - 1))`` (complex, so overdamped high modes
    need no separate case). Returns ``(q, qdot, w)``, shapes ``(nt, n)``, ``(nt, n)``, ``(n,)``.
    """
    t = np.asarray(t, float)[:, None]
    j = np.arange(1, n_terms + 1, dtype=float)
    w, W, F = j**2 * OMEGA1, j * np.pi * v / L, 2.0 * P / (A_P * L)
    wa, wb = OMEGA1, 4.0 * OMEGA1
    a0, a1 = 2.0 * zeta * wa * wb / (wa + wb), 2.0 * zeta / (wa + wb)
    z = a0 / (2.0 * w) + a1 * w / 2.0
    H = F / (w**2 - W**2 + 2j * z * w * W)
    q_p, qd_p = np.imag(H * np.exp(1j * W * t)), np.imag(1j * W * H * np.exp(1j * W * t))
    root = np.sqrt(z**2 - 1.0 + 0j)
    r1, r2 = w * (-z + root), w * (-z - root)
    c1 = (-W * np.real(H) + r2 * np.imag(H)) / (r1 - r2)
    c2 = -np.imag(H) - c1
    q = q_p + np.real(c1 * np.exp(r1 * t) + c2 * np.exp(r2 * t))
    qd = qd_p + np.real(c1 * r1 * np.exp(r1 * t) + c2 * r2 * np.exp(r2 * t))
    return q, qd, w


@pytest.mark.parametrize("zeta", [0.02, 0.05])
def test_damped_moving_force_matches_the_damped_series(zeta):
    for alpha in (0.25, 0.5, 1.0):
        v = alpha * 2.0 * F1 * L
        n_steps = int(round(1000 / alpha))              # dt = 1 / (2000 f1)
        r = vsi.simulate(one_span(damping_ratio=zeta), FORCE, v, motion="prescribed",
                         elements_per_span=8, dt=L / v / n_steps)
        assert r.success
        h = r.history.iloc[:-1]
        q, _, _ = damped_series(h["t"].to_numpy(), v, zeta)
        ref = q @ np.sin(np.arange(1, q.shape[1] + 1) * np.pi / 2.0)
        # Observed 1.5e-6 to 6.5e-6 of U0 (damping removes the high modes that dominate the
        # undamped error of ~5e-5); 3e-5 is the undamped budget less the time error.
        err = np.abs(-h["midspan_u2"].to_numpy() - ref).max() / U0
        assert err < 3e-5, (alpha, err)
        # Energy left in the span when the force leaves: (A_p L / 4) sum(qdot^2 + w^2 q^2).
        qT, qdT, w = damped_series([L / v], v, zeta)
        energy = 0.25 * A_P * L * np.sum(qdT**2 + (w * qT) ** 2)
        assert r.summary["energy_to_structure"] == pytest.approx(energy, rel=2e-5)  # obs. 4e-6
        # A massless force: the drive's work is what the beam keeps plus what it dissipated.
        s = r.summary
        assert s["drive_work"] == pytest.approx(
            s["energy_to_structure"] + s["dissipated_energy"], rel=1e-9)


@pytest.mark.parametrize("layout", ["simply_supported", "continuous"])
def test_damping_closes_the_ledger_and_drains_the_guideway(layout):
    energies, dissipated = [], []
    for zeta in (0.0, 0.02, 0.05):
        g = vsi.Guideway(spans=[24.0, 24.0, 24.0], layout=layout, damping_ratio=zeta)
        r = vsi.simulate(g, wheel(), 100.0, elements_per_span=6)
        assert r.success, r.message
        s = r.summary
        assert s["energy_residual"] < 1e-6, (zeta, s["energy_residual"])   # observed < 1e-10
        energies.append(s["energy_to_structure"])
        dissipated.append(s["dissipated_energy"])
        diss = r.history["dissipated_energy"].to_numpy()
        assert np.all(np.diff(diss) >= 0.0)          # q_dot^T C q_dot >= 0 at every step
    assert dissipated[0] == 0.0
    assert 0.0 < dissipated[1] < dissipated[2], dissipated
    assert energies[0] > energies[1] > energies[2], energies
    # Observed: 2 % damping keeps 81 % (chain) / 82 % (continuous) of the undamped energy.
    assert 0.6 < energies[1] / energies[0] < 0.95, energies
