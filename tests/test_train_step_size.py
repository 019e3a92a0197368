"""The default step of a train of moving forces (``vsi.run.simulate.step_size``): the
deck's acceleration and deflection within 1 % of their converged values on HSLM-A1, off and
at resonance. Blocks with inertia: tests/test_train_default_step.py."""

import numpy as np
import pytest

import vsi
from vsi.run.simulate import FORCE_STEPS_PER_PERIOD
from vsi.trains import hslm

L, F1, MU = 20.0, 4.0, 15000.0
EI = (2.0 * np.pi * F1 / (np.pi / L) ** 2) ** 2 * MU


@pytest.mark.parametrize("kmh", [200.0, 259.2, 300.0, 400.0])
def test_moving_force_default_step_is_converged_to_one_percent(kmh):
    g = vsi.Guideway(spans=[L], EI=EI, EA=1e10, mass_per_length=MU, layout="simply_supported",
                     damping_ratio=0.01)
    r = vsi.simulate(g, hslm("A1"), kmh / 3.6, "prescribed")
    assert r.summary["dt"] == pytest.approx(1.0 / (FORCE_STEPS_PER_PERIOD * r.summary["f_c_hz"]))
    ref = vsi.simulate(g, hslm("A1"), kmh / 3.6, "prescribed", dt=r.summary["dt"] / 8)
    for key in ("max_deck_acceleration", "max_deflection_midspan"):
        assert r.summary[key] == pytest.approx(ref.summary[key], rel=1e-2), key

