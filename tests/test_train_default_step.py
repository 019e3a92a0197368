"""The default step of a train with inertia (``vsi.run.simulate.step_size``, issue 20): where
no block has an ``offset``, ``min(1 / (64 f_ax), 1 / (40 f_c), h / (train_steps_per_element
v0))``, 64 steps per element passage by default, and on the deck of ``config/hslm.yaml`` the
deck's acceleration and deflection, the contact-force extremes and the speed lost within 1 %
of a run at an eighth of that step (the study: ``benchmarks/step_convergence.py``,
``docs/step_convergence.md``). One vehicle, a train with an offset block and moving forces
keep their defaults."""

import math

import numpy as np
import pytest

import vsi
from vsi import Suspension, Train, Vehicle
from vsi.run.simulate import FORCE_STEPS_PER_PERIOD
from vsi.trains import hslm

L, F1, MU, EA, N_EL = 20.0, 4.0, 15000.0, 1.0e10, 16
EI = (2.0 * np.pi * F1 / (np.pi / L) ** 2) ** 2 * MU
F_AX = math.sqrt(EA / MU) / (4.0 * L)  # the span's lowest axial mode, pinned-free
H = L / N_EL


def deck():
    return vsi.Guideway(spans=[L], EI=EI, EA=EA, mass_per_length=MU,
                        layout="simply_supported", damping_ratio=0.01)


def bogie():
    """The README's bogie: two magnets 2.5 m apart under sprung masses."""
    return Train([Vehicle(model="magnet_c", mass=2000.0, force_y=-20e3)] * 2, [0.0, 2.5],
                 [Suspension(mass=8000.0, stiffness=1.2e6, damping=2e4, force_y=-78.5e3)] * 2)


@pytest.mark.parametrize("kmh", [100.0, 300.0])
def test_the_default_is_the_documented_rule(kmh):
    """At 100 km/h the deck's cut-off sets it (1 / (40 f_c)), at 300 km/h the passage over
    an element (h / (64 v)); one vehicle and a train of wheels with an offset keep
    min(1 / (64 f_ax), h / (128 v)), moving forces 1 / (40 f_c)."""
    g, v = deck(), kmh / 3.6
    r = vsi.simulate(g, hslm("A1", model="magnet_c"), v, "free", max_steps=1)
    f_c = r.summary["f_c_hz"]
    expected = min(1.0 / (64.0 * F_AX), 1.0 / (FORCE_STEPS_PER_PERIOD * f_c), H / (64.0 * v))
    assert r.summary["dt"] == pytest.approx(expected, rel=1e-6)
    assert (expected == H / (64.0 * v)) == (kmh == 300.0)
    finer = vsi.simulate(g, hslm("A1", model="magnet_c"), v, "free", max_steps=1,
                         train_steps_per_element=256.0)
    assert finer.summary["dt"] == pytest.approx(min(1.0 / (64.0 * F_AX), H / (256.0 * v)),
                                                rel=1e-6)
    vehicle_rule = min(1.0 / (64.0 * F_AX), H / (128.0 * v))
    one = vsi.simulate(g, Vehicle(model="magnet_c", mass=17e3, force_y=-170e3), v, "free",
                       max_steps=1)
    assert one.summary["dt"] == pytest.approx(vehicle_rule, rel=1e-6)
    offset = vsi.simulate(g, hslm("A1", model="wheel", offset=1.0), v, "free", max_steps=1)
    assert offset.summary["dt"] == pytest.approx(vehicle_rule, rel=1e-6)
    forces = vsi.simulate(g, hslm("A1"), v, "prescribed", max_steps=1)
    assert forces.summary["dt"] == pytest.approx(1.0 / (FORCE_STEPS_PER_PERIOD * f_c))


def test_train_steps_per_element_is_validated():
    with pytest.raises(ValueError, match="train_steps_per_element"):
        vsi.SolverOptions(train_steps_per_element=0.5)


def quantities(r):
    s = r.summary
    return {"acc": r.spans["max_acceleration_midspan"].to_numpy(),
            "defl": r.spans["max_deflection_midspan"].to_numpy(),
            "Fmax": r.blocks["max_contact_force_ratio"].to_numpy(),
            "Fmin": r.blocks["min_contact_force_ratio"].to_numpy(),
            "dv": s["entry_speed"] - s["exit_speed"]}


@pytest.mark.parametrize("train, kmh", [(hslm("A1", model="magnet_c"), 300.0),
                                         (bogie(), 100.0)], ids=["HSLM-A1-300", "bogie-100"])
def test_the_default_step_is_within_one_percent_of_an_eighth_of_it(train, kmh):
    """HSLM-A1 of magnets at 300 km/h (the element passage sets the step: at 8 steps per
    element the deck's acceleration is 2.4 % off) and the bogie at 100 km/h (the cut-off
    does: at 16 steps per element it is 2.9 % off). The smallest contact force is held in
    units of the static load (it may be near zero)."""
    g = deck()
    r = vsi.simulate(g, train, kmh / 3.6, "free")
    ref = vsi.simulate(g, train, kmh / 3.6, "free", dt=r.summary["dt"] / 8)
    assert r.status == ref.status == "exited"
    a, b = quantities(r), quantities(ref)
    for key in ("acc", "defl", "Fmax", "dv"):
        np.testing.assert_allclose(a[key], b[key], rtol=1e-2, err_msg=key)
    np.testing.assert_allclose(a["Fmin"], b["Fmin"], atol=1e-2, rtol=0, err_msg="Fmin")
