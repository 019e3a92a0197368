"""The history buffer: a run longer than the buffer it was given records the same rows.

``vsi.simulate`` sizes the kernel's history from the expected number of steps; a run that
takes more (a vehicle slowed down, a time limit) continues in a copy twice as long, which the
time loop makes between runs of steps (``vsi.core.integrator.integrate``). Here the kernel
is handed a buffer of ten rows, so that it grows many times, on one span and across changes
of span, and every history column and summary value must be the same bits as with the
buffer sized by ``vsi.simulate``.
"""

import numpy as np
import pytest

import vsi
from vsi.core import integrator

VEHICLE = vsi.Vehicle(model="wheel", mass=3000.0, rotary_inertia=135.0, wheel_radius=0.3,
                      offset=0.9, force_y=-600e3)


@pytest.mark.parametrize("n_spans", [1, 3])
def test_a_growing_history_records_the_same_rows(monkeypatch, n_spans):
    g = vsi.Guideway(spans=[24.0] * n_spans, EI=1e9, EA=5e9, mass_per_length=1250.0,
                     layout="simply_supported")
    sized = vsi.simulate(g, VEHICLE, 100.0)
    integrate = integrator.integrate
    capacities = []

    def ten_rows(*args):  # the last argument is the buffer's capacity in rows
        capacities.append(args[-1])
        return integrate(*args[:-1], 10)

    monkeypatch.setattr(integrator, "integrate", ten_rows)  # as vsi.simulate calls it
    grown = vsi.simulate(g, VEHICLE, 100.0)
    assert capacities and capacities[0] > len(sized.history)  # the sized run did not grow
    assert len(grown.history) == len(sized.history) > 2000 * n_spans
    for col in sized.history.columns:
        np.testing.assert_array_equal(grown.history[col].to_numpy(),
                                      sized.history[col].to_numpy(), err_msg=col)
    np.testing.assert_equal(grown.summary, sized.summary)  # NaN equals NaN here
