"""Trains: many blocks under one nominal motion (formulation note, Sec. 6).

The one-block train against the one-vehicle kernel, the energy ledger of mixed and sprung
trains on both layouts, simultaneous changes of kinematics, and the inputs a train refuses.
"""

import numpy as np
import pytest

import vsi
from vsi import Suspension, Train, Vehicle

PAPER = dict(EI=1e9, EA=5e9, mass_per_length=1250.0)
WHEEL = Vehicle(model="wheel", mass=3000.0, rotary_inertia=135.0, wheel_radius=0.3, offset=0.9,
                force_y=-600e3)
MAGNET_C = Vehicle(model="magnet_c", mass=3000.0, force_y=-600e3)
KEYS = ("exit_speed", "energy_to_structure", "max_deflection", "impact_energy_loss",
        "max_contact_force_ratio")


@pytest.mark.parametrize("layout, spans, vehicle, motion", [
    ("simply_supported", [24.0, 24.0, 24.0], WHEEL, "free"),
    ("simply_supported", [24.0, 24.0, 24.0], WHEEL, "prescribed"),
    ("continuous", [24.0, 24.0], WHEEL, "free"),
    ("continuous", [24.0, 24.0], MAGNET_C, "free"),
    ("simply_supported", [24.0], MAGNET_C, "prescribed"),
])
def test_one_block_train_is_the_vehicle(layout, spans, vehicle, motion):
    """The train kernel solves the same discrete equations as the one-vehicle kernel with
    other linear algebra (Newton on the multipliers rather than on the structure's DOFs near
    the contact): the two agree to what Newton's tolerance (1e-10) leaves, 1e-8 relative, at
    the same step (a train's default passes an element in 64 steps where it can, one vehicle's
    in 128: tests/test_train_default_step.py)."""
    g = vsi.Guideway(spans=spans, layout=layout, **PAPER)
    a = vsi.simulate(g, vehicle, 50.0, motion)
    b = vsi.simulate(g, Train.of(vehicle), 50.0, motion, train_steps_per_element=128.0)
    assert b.summary["dt"] == a.summary["dt"]
    assert a.status == b.status == "exited"
    for key in KEYS:
        assert b.summary[key] == pytest.approx(a.summary[key], rel=1e-8, abs=1e-9), key
    np.testing.assert_allclose(b.summary["span_exit_speeds"], a.summary["span_exit_speeds"],
                               rtol=1e-8)
    assert b.blocks["impact_energy_loss"].sum() == pytest.approx(
        a.summary["impact_energy_loss"], rel=1e-8)


def test_positions_as_list_tuple_or_array_give_the_same_run():
    g = vsi.Guideway(spans=[24.0], layout="simply_supported", **PAPER)
    runs = [vsi.simulate(g, Train([MAGNET_C, MAGNET_C], p), 60.0, "free")
            for p in ([0.0, 7.5], (0.0, 7.5), np.array([0.0, 7.5]))]
    for r in runs[1:]:
        assert r.summary["exit_speed"] == runs[0].summary["exit_speed"]
        assert r.summary["energy_to_structure"] == runs[0].summary["energy_to_structure"]


def _sprung(model, damping):
    v = Vehicle(model=model, mass=1500.0, force_y=-150e3,
                **({"rotary_inertia": 60.0, "wheel_radius": 0.45, "offset": 0.5}
                   if model == "wheel" else {"offset": 0.5} if model == "magnet_a" else {}))
    return v, Suspension(mass=4000.0, stiffness=2.0e6, damping=damping, force_y=-40e3)


@pytest.mark.parametrize("layout", ["simply_supported", "continuous"])
@pytest.mark.parametrize("speed", [1.0, 100.0])
@pytest.mark.parametrize("sprung", [False, True])
def test_ledger_closes_for_trains(layout, speed, sprung):
    """Mixed models, with and without suspensions (and dashpots and structural damping with
    them): the ledger closes to < 1e-6 of the energy scale, the dissipations are booked
    and positive, and every block's entry and joint impacts add up to the total."""
    g = vsi.Guideway(spans=[12.0, 12.0], layout=layout, damping_ratio=0.02 if sprung else 0.0,
                     **PAPER)
    models = ("wheel", "magnet_a", "magnet_b", "magnet_c")
    pairs = [_sprung(m, 8e3 if sprung else 0.0) for m in models]
    train = Train([v for v, _ in pairs], [0.0, 2.5, 9.0, 11.5],
                  [s for _, s in pairs] if sprung else None)
    r = vsi.simulate(g, train, speed, "free")
    assert r.status == "exited", r.message
    h = r.history
    assert np.nanmax(np.abs(h["energy_residual"])) < 1e-6
    assert r.summary["energy_residual"] < 1e-6
    if sprung:
        assert r.summary["dissipated_suspension"] > 0.0
        assert r.summary["dissipated_energy"] > 0.0
        assert np.all(np.diff(h["dissipated_suspension"]) >= 0.0)
    else:
        assert r.summary["dissipated_suspension"] == 0.0
    assert r.blocks["impact_energy_loss"].sum() == pytest.approx(
        r.summary["impact_energy_loss"], rel=1e-12)
    assert (r.blocks["impact_energy_loss"] >= 0.0).all()


def test_simultaneous_changes_are_one_projection():
    """Two wheels one span length apart on a chain reach the joint and the entry together:
    each such instant is one change (two history rows at one time), booked to both."""
    g = vsi.Guideway(spans=[24.0, 24.0], layout="simply_supported", **PAPER)
    train = Train([WHEEL, WHEEL], [0.0, 24.0])
    r = vsi.simulate(g, train, 50.0, "free")
    assert r.status == "exited"
    t = r.history["t"].to_numpy()
    changes = np.count_nonzero(np.diff(t) == 0.0)
    # first block: joint, departure; second: entry (with the first's joint), joint (with the
    # first's departure), departure: three instants, not five
    assert changes == 3
    assert r.summary["energy_residual"] < 1e-6
    assert (r.blocks["impact_energy_loss"] > 0.0).all()


def test_prescribed_force_train_drive_work_is_the_energy_left():
    """Massless moving forces: the drive's work is what the structure holds at the exit (no
    vehicle kinetic energy, no impacts)."""
    g = vsi.Guideway(spans=[24.0], layout="simply_supported", **PAPER)
    P = Vehicle(model="force", mass=0.0, force_y=-300e3)
    r = vsi.simulate(g, Train([P, P, P], [0.0, 3.0, 11.0]), 40.0, "prescribed")
    assert r.status == "exited"
    s = r.summary
    assert s["drive_work"] + s["drive_impulse_work"] == pytest.approx(
        s["energy_to_structure"], rel=1e-9)
    assert s["energy_residual"] < 1e-9


def test_refused_inputs():
    g = vsi.Guideway(spans=[24.0], layout="simply_supported", **PAPER)
    P = Vehicle(model="force", mass=0.0, force_y=-300e3)
    with pytest.raises(ValueError, match="motion = 'free'.*massless"):
        vsi.simulate(g, Train([P, P], [0.0, 3.0]), 40.0, "free")
    with pytest.raises(ValueError, match="contact = 'second_order'"):
        vsi.simulate(g, Train([MAGNET_C], [0.0]), 40.0, "free", contact="second_order")
    with pytest.raises(ValueError, match="expected a vsi.Vehicle or a vsi.Train"):
        vsi.simulate(g, [MAGNET_C], 40.0)


def test_block_forces_long_format():
    g = vsi.Guideway(spans=[24.0], layout="simply_supported", **PAPER)
    r = vsi.simulate(g, Train([MAGNET_C, MAGNET_C], [0.0, 6.0]), 60.0, "free")
    f = r.block_forces
    assert list(f.columns) == ["t", "block", "contact_force_x", "contact_force_y",
                               "profile_elevation"]
    assert (f["profile_elevation"] == 0.0).all()  # a smooth track
    assert set(f["block"]) == {1, 2}
    # the second block is on the span from t = 6/60 s (about) until about (24 + 6)/60 s
    t2 = f.loc[f["block"] == 2, "t"]
    assert t2.min() == pytest.approx(6.0 / 60.0, rel=0.05)
    ratio = f["contact_force_y"] / -600e3
    assert ratio.max() == pytest.approx(r.blocks["max_contact_force_ratio"].max(), rel=1e-12)


def test_readme_entry_cost_of_a_second_wheel():
    """The README's numbers (Trains, "What a block's entry costs"), at the precision it
    states: two paper wheels 12 m apart at 50 m/s over the paper's span."""
    g = vsi.Guideway(spans=[24.0], layout="simply_supported", **PAPER)
    r = vsi.simulate(g, Train([WHEEL, WHEEL], [0.0, 12.0]), 50.0)
    loss = r.blocks["impact_energy_loss"]
    assert round(loss[1]) == 3598 and round(loss[0]) == 3157
    assert round(r.summary["energy_to_structure"]) == 2484
    assert round(vsi.simulate(g, WHEEL, 50.0).summary["energy_to_structure"]) == 69012


def test_failure_causes_are_told_apart():
    """A train whose Newton cannot converge in one iteration and a train on a guideway whose
    step matrix is not finite end ``diverged`` with distinct messages."""
    g = vsi.Guideway(spans=[24.0], layout="simply_supported", **PAPER)
    r = vsi.simulate(g, Train([MAGNET_C, MAGNET_C], [0.0, 3.0]), 50.0, newton_max_iter=1,
                     newton_tol=1e-14)
    assert r.status == "diverged" and "Newton did not converge" in r.message
    r = vsi.simulate(g, Train([MAGNET_C], [0.0]), 50.0, "prescribed",
                     dt=1e-160, max_steps=50)
    assert r.status == "diverged" and "non-finite" in r.message
