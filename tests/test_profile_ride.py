"""Blocks riding a track profile (formulation note, Sec. 7): ``y2_k = phi2_k + r(S_k)``.

Expected values are closed forms (the energy of a block on rigid ground, the frequency
response of a sprung mass), limit cases (a zero profile, massless forces) and the ledger.
"""

import json

import numpy as np
import pytest

import vsi
from vsi import Guideway, Irregularity, Suspension, Train, Vehicle
from vsi.trains import hslm

DECK = dict(EI=1.5563e10, mass_per_length=15000.0)
G = 9.81


def _deck(n=1, layout="simply_supported", profile=None, **kw):
    return Guideway([20.0] * n, layout=layout, irregularity=profile, **DECK, **kw)


def test_a_free_block_on_the_rigid_approach_keeps_the_energy_of_its_closed_form():
    # y1 = Y, y2 = r(Y): E = 1/2 M (1 + r'^2) Ydot^2 - F2 r is conserved, so the speed at Y
    # is sqrt(2 (E0 + F2 r(Y)) / (M (1 + r'(Y)^2))): the block slows down climbing a crest
    A, lam, M, v0, La = 0.01, 10.0, 5000.0, 20.0, 100.0
    # a phase that puts a slope under the block at the start: its vertical velocity there,
    # r'(-La) v0, is part of the entry state (a start at rest vertically breaks the closed form)
    p = Irregularity.harmonic(A, lam, phase=np.pi / 3)
    F2 = -M * G
    r = vsi.simulate(_deck(profile=p), Vehicle(model="magnet_c", mass=M, force_y=F2), v0,
                     approach_length=La, t_max=3.0)  # 60 m: on the approach throughout
    h = r.history
    assert r.status == "time_limit" and h["Y"].max() < 0.0
    E0 = 0.5 * M * (1.0 + p.slope(-La) ** 2) * v0**2 - F2 * p.elevation(-La)
    Y = h["Y"].to_numpy()
    expected = np.sqrt(2.0 * (E0 + F2 * p.elevation(Y)) / (M * (1.0 + p.slope(Y) ** 2)))
    # the discrete map conserves its own energy exactly; against the continuous one it is
    # O(dt^2) (the vertical velocity's midpoint value), and the kernel's profile is the
    # spline of 32 points a wavelength (4e-6 of A)
    assert np.abs(h["Ydot"].to_numpy() - expected).max() < 1e-8 * v0
    # a crest of 2 A costs 2 A M g of 1/2 M v0^2: 5e-4 of the speed
    assert h["Ydot"].max() - h["Ydot"].min() > 4e-4 * v0
    assert abs(r.summary["energy_residual"]) < 1e-10


@pytest.mark.parametrize("ground", ["the rigid approach", "a very stiff guideway"])
def test_a_sprung_block_follows_the_frequency_response_of_its_suspension(ground):
    # prescribed motion: the block rides y2 = A cos(w t + phi) (on the approach exactly; on a
    # continuous guideway of EI = 1e14, u2 under the block is 1e-5 of A), and the sprung mass
    # m on k, c answers with |Z / R| = |k + i c w| / |k - m w^2 + i c w|
    A, lam, v = 0.004, 5.0, 20.0
    m, k, zeta = 1000.0, 1.0e6, 0.3
    c = 2.0 * zeta * np.sqrt(k * m)
    w = 2.0 * np.pi * v / lam
    susp = Suspension(mass=m, stiffness=k, damping=c)
    train = Train((Vehicle(model="magnet_c", mass=1000.0, force_y=-1000.0 * G),), (0.0,),
                  suspensions=(susp,))
    profile = Irregularity.harmonic(A, lam, phase=0.7)
    if ground == "the rigid approach":
        r = vsi.simulate(_deck(profile=profile), train, v, "prescribed", approach_length=80.0,
                         t_max=3.0)
        late = (r.history["t"] > 2.0).to_numpy()  # 10 time constants 1 / (zeta w_n) on
    else:
        g = Guideway([20.0] * 3, EI=1e14, mass_per_length=15000.0, layout="continuous",
                     irregularity=profile)
        r = vsi.simulate(g, train, v, "prescribed", approach_length=60.0)
        # on the guideway, from 0.5 s after the arrival (5 time constants) to the end
        late = ((r.history["t"] > 3.5) & (r.history["Y"] < 60.0)).to_numpy()
    h = r.history
    zdot2 = 2.0 * h["kinetic_sprung"].to_numpy()[late] / m - v**2
    stroke2 = 2.0 * h["spring_energy"].to_numpy()[late] / k  # (z - y2)^2: no static load
    den = abs(k - m * w**2 + 1j * c * w)
    # the midpoint rule's error at w dt = 0.025 is 5e-5; the guideway's deflection 1e-5
    assert np.sqrt(zdot2.max()) == pytest.approx(w * A * abs(k + 1j * c * w) / den, rel=2e-4)
    assert np.sqrt(stroke2.max()) == pytest.approx(A * m * w**2 / den, rel=2e-4)


def test_massless_forces_do_not_feel_the_profile():
    train = hslm("HSLM-A1", model="force")
    smooth = vsi.simulate(_deck(), train, 70.0, "prescribed")
    rough = vsi.simulate(_deck(profile=Irregularity.harmonic(0.005, 8.0)), train, 70.0,
                         "prescribed")
    for col in ("midspan_u2", "midspan_acceleration_1", "energy_structure"):
        np.testing.assert_array_equal(rough.history[col], smooth.history[col])


@pytest.mark.parametrize("layout, n", [("simply_supported", 2), ("continuous", 2)])
def test_a_profile_of_zero_elevation_gives_a_smooth_tracks_numbers_exactly(layout, n):
    susp = Suspension(mass=2000.0, stiffness=2e6, damping=2e4, force_y=-2000.0 * G)
    train = Train(tuple(Vehicle(model="wheel", mass=1500.0, force_y=-1e5, wheel_radius=0.45,
                                rotary_inertia=60.0) for _ in range(3)), (0.0, 2.5, 17.5),
                  suspensions=(susp, None, susp))
    kw = dict(approach_length=5.0)
    smooth = vsi.simulate(_deck(n, layout), train, 60.0, **kw)
    flat = vsi.simulate(_deck(n, layout, Irregularity.harmonic(0.0, 6.0)), train, 60.0, **kw)
    for col in smooth.history.columns:
        np.testing.assert_array_equal(flat.history[col], smooth.history[col], err_msg=col)
    np.testing.assert_array_equal(flat.block_forces["contact_force_y"],
                                  smooth.block_forces["contact_force_y"])
    for key, value in smooth.summary.items():
        if key != "irregularity":
            assert flat.summary[key] == value or (value != value and flat.summary[key] != value)


@pytest.mark.parametrize("layout", ["simply_supported", "continuous"])
@pytest.mark.parametrize("motion", ["free", "prescribed"])
def test_the_ledger_closes_on_a_rough_track(layout, motion):
    susp = Suspension(mass=2000.0, stiffness=2e6, damping=2e4, force_y=-2000.0 * G)
    train = Train((Vehicle(model="magnet_c", mass=2000.0, force_y=-1.5e5),
                   Vehicle(model="wheel", mass=1500.0, force_y=-1e5, wheel_radius=0.45,
                           rotary_inertia=60.0),
                   Vehicle(model="wheel", mass=1500.0, force_y=-1e5, wheel_radius=0.45)),
                  (0.0, 3.0, 11.0), suspensions=(None, susp, susp))
    profile = (Irregularity.harmonic(0.003, 7.0, 0.3)
               + Irregularity.bump(-0.004, 2.0, 13.0))
    r = vsi.simulate(_deck(3, layout, profile, damping_ratio=0.02), train, 55.0, motion,
                     approach_length=12.0)
    assert r.status == "exited"
    assert np.abs(r.history["energy_residual"]).max() < 1e-10
    assert r.summary["max_deck_acceleration"] > 0.0


def test_a_run_in_on_a_smooth_track_only_delays_the_crossing():
    train = hslm("HSLM-A1", model="magnet_c", mass=2000.0)
    train = Train(train.vehicles[:5], train.positions[:5])
    g = _deck(2)
    now = vsi.simulate(g, train, 60.0)
    later = vsi.simulate(g, train, 60.0, approach_length=30.0)
    assert later.summary["approach_length"] == 30.0
    assert later.summary["exit_speed"] == pytest.approx(now.summary["exit_speed"], rel=1e-12)
    assert later.summary["traverse_time"] == pytest.approx(now.summary["traverse_time"] + 0.5,
                                                           rel=1e-9)
    assert later.summary["max_deck_acceleration"] == pytest.approx(
        now.summary["max_deck_acceleration"], rel=1e-9)


def test_the_results_say_which_profile_was_used():
    p = Irregularity.from_psd("fra", track_class=5, seed=7, wavelengths=(2.0, 60.0))
    v = Vehicle(model="magnet_c", mass=3000.0, force_y=-3e4)
    r = vsi.simulate(_deck(profile=p), v, 50.0)
    assert r.blocks is not None  # a vehicle on a profile runs as its one-block train
    assert json.loads(r.summary["irregularity"]) == json.loads(json.dumps(p.describe()))
    assert r.summary["irregularity_seed"] == 7
    smooth = vsi.simulate(_deck(), v, 50.0)
    assert smooth.summary["irregularity"] == "" and smooth.summary["irregularity_seed"] == -1
    # the profile under the block, as the kernel saw it: the profile's own spline
    f = r.block_forces
    Y = np.interp(f["t"], r.history["t"], r.history["Y"])
    np.testing.assert_allclose(f["profile_elevation"], p.elevation(Y), rtol=0,
                               atol=1e-9 + 1e-6 * p.rms)


def test_bad_input_is_refused_before_the_run():
    v = Vehicle(model="wheel", mass=3000.0, force_y=-3e4, wheel_radius=0.45)
    rough = _deck(profile=Irregularity.harmonic(0.001, 5.0))
    with pytest.raises(ValueError, match="approach_length = -1.0: must be >= 0"):
        vsi.simulate(_deck(), v, 50.0, approach_length=-1.0)
    with pytest.raises(ValueError, match="contact = 'second_order'.*allowed: linear"):
        vsi.simulate(rough, v, 50.0, contact="second_order")
    with pytest.raises(ValueError, match="irregularity = 0.001: expected a vsi.Irregularity"):
        _deck(profile=0.001)


def test_a_measured_profile_shorter_than_the_run_is_refused(tmp_path):
    path = tmp_path / "profile.csv"
    s = np.arange(-5.0, 15.0, 0.25)
    path.write_text("position_m,elevation_m\n"
                    + "".join(f"{a},{0.001 * np.sin(a)}\n" for a in s))
    g = _deck(profile=Irregularity.from_csv(path))
    with pytest.raises(ValueError, match="profile"):
        vsi.simulate(g, Vehicle(model="magnet_c", mass=3000.0, force_y=-3e4), 50.0)


def test_the_default_step_resolves_the_shortest_wave_of_the_profile():
    # at least two steps a cell of the profile's table, a 32nd of its shortest wave: 64 steps
    # a wave, dt = lam / (64 v), where the train's own rule (h / (64 v) on 1.25 m elements)
    # would give 25 a wave on a 0.5 m wave
    lam, v = 0.5, 50.0
    train = Train((Vehicle(model="magnet_c", mass=2000.0, force_y=-1e5),), (0.0,),
                  suspensions=(Suspension(mass=8000.0, stiffness=1.2e6, damping=2e4,
                                          force_y=-78.5e3),))
    g = _deck(2, profile=Irregularity.harmonic(0.0005, lam))
    r = vsi.simulate(g, train, v)
    assert r.summary["dt"] == pytest.approx(lam / (64.0 * v), rel=1e-12)
    assert vsi.simulate(_deck(2), train, v).summary["dt"] == pytest.approx(1.25 / (64 * v))
    # and on the 1 m wave, the shortest of the spectra's default band (a 50 Hz excitation that
    # swings the contact force by +-1.1 static loads), the contact force's extremes are
    # within 1 % of the static load of a run at four times the steps (observed 0.3 and 0.4 %;
    # 1.3 and 1.5 % at 26 steps a wave)
    g = _deck(2, profile=Irregularity.harmonic(0.001, 1.0))
    r = vsi.simulate(g, train, v)
    fine = vsi.simulate(g, train, v, dt=r.summary["dt"] / 4)
    for key in ("min_contact_force_ratio", "max_contact_force_ratio"):
        assert abs(r.summary[key] - fine.summary[key]) < 0.01, key


def test_the_profiles_taylor_series_keeps_the_curvature():
    # Newton's later iterates carry the profile from its first by r + r' d + r'' d^2 / 2
    # (train_step.ride_at); the curvature's term is far below what any run can show (the
    # iterates move by 1e-7 of a cell), so it is held here to the series itself
    from vsi.core.train_step import R_1, R_S1, R_SS1, ride_at

    Fb = np.zeros((1, 5, 6))
    Fb[0, 4, R_1], Fb[0, 4, R_S1], Fb[0, 4, R_SS1] = 0.3, 0.2, 4.0
    r, rs = ride_at(Fb, 0, 0.01)
    assert r == pytest.approx(0.3 + 0.2 * 0.01 + 0.5 * 4.0 * 0.01**2, rel=1e-14)
    assert rs == pytest.approx(0.2 + 4.0 * 0.01, rel=1e-14)
