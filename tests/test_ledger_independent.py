"""The energy ledger checked against what its own formula cannot guarantee.

The ledger closes by construction for any kinematics the kernel follows, so these checks
recompute its lines from elsewhere: the energy left in the structure from the final ``q,
qdot`` of the kernel with the assembled ``M_b`` and ``K`` (dense quadratic forms here), for
one vehicle and for a train, whose blocks' and sprung masses' energies are computed here from
their final state and their parameters; the work across the jumps of position from the
spans' end slopes and end displacements (nodal DOFs of the Hermite elements), and the size
of the velocities' consistency correction from its bound by the constraint drift and its
order in ``dt``.
"""

import numpy as np
import pytest

import vsi
import vsi.run.simulate
from vsi import Suspension, Train, Vehicle
from vsi.core import integrator
from vsi.core.layout import S_G2, S_VZ, S_Z
from vsi.fem.assembly import assemble

M, RBAR = 3000.0, 0.9


def wheel(**kw):
    return vsi.Vehicle(model="wheel", mass=M, rotary_inertia=135.0, wheel_radius=0.3,
                       offset=RBAR, force_y=-600e3, **kw)


def chain(n_spans, **kw):
    return vsi.Guideway(spans=[24.0] * n_spans, EI=1e9, EA=5e9, mass_per_length=1250.0,
                        layout="simply_supported", **kw)


@pytest.fixture
def final_state(monkeypatch):
    """The kernel's final ``(q, qdot)`` of the next run (on a chain: each span's state when
    the vehicle left it), taken from the call :func:`vsi.simulate` makes."""
    state = {}
    real = integrator.integrate

    def spy(*args):
        out = real(*args)
        state["q"], state["vq"] = out[-2].copy(), out[-1].copy()
        return out

    monkeypatch.setattr(integrator, "integrate", spy)
    return state


@pytest.fixture
def train_final_state(monkeypatch):
    """The train kernel's final ``q``, ``qdot`` and blocks' state of the next run."""
    state = {}
    real = vsi.run.simulate.integrate_train

    def spy(*args):
        out = real(*args)
        state["q"], state["vq"], state["st"] = out.q.copy(), out.vq.copy(), out.state.copy()
        return out

    monkeypatch.setattr(vsi.run.simulate, "integrate_train", spy)
    return state


@pytest.mark.parametrize("n_spans, layout", [(1, "simply_supported"), (3, "simply_supported"),
                                             (2, "continuous")])
def test_energy_to_structure_from_the_final_state(final_state, n_spans, layout):
    n_el = 8
    g = vsi.Guideway(spans=[24.0] * n_spans, layout=layout)
    r = vsi.simulate(g, wheel(), 100.0, elements_per_span=n_el)
    assert r.success, r.message
    mesh = assemble(g, n_el)
    Mb, K = mesh.dense(mesh.M_band), mesh.dense(mesh.K_band)
    q, vq = final_state["q"], final_state["vq"]
    assert len(q) == mesh.n_dofs
    energy = 0.5 * vq @ Mb @ vq + 0.5 * q @ K @ q
    # undamped: a span left behind keeps the energy it had when it was left
    assert r.summary["energy_to_structure"] == pytest.approx(energy, rel=1e-10)
    # and with it the ledger of the vehicle, F1 = T = 0: what its nominal motion lost is the
    # structure's energy plus the Carnot losses and the consistency correction (3e-6 to
    # 9e-3 J here), to the ledger's round-off: observed up to 3e-11 of the energy scale
    v_end = r.history["Ydot"].iloc[-1]
    lost = 0.5 * wheel().translational_inertia * (100.0**2 - v_end**2)
    kept = energy + r.summary["impact_energy_loss"] + r.summary["numerical_dissipation"]
    assert abs(lost - kept) < 1e-10 * r.summary["energy_scale"], lost - kept


def test_jump_work_is_the_force_times_the_jumps_of_position(final_state):
    # y1 = Y + u1 - Rbar u2_S jumps wherever the contact point changes span: at the joint
    # and at the departure g1 goes from u1 - Rbar u2_S at the end of the span it leaves to 0
    # (the next span at rest, or rigid ground); the entry, onto a span at rest, changes
    # nothing, and g2 = u2 vanishes on the supports. So jump_work = -F1 sum_s g1(end of s),
    # with each span's end values from its state when it was left: the nodal DOFs u_b and
    # w'_b of its last element.
    F1, n_el = 20e3, 8
    g = chain(2)
    r = vsi.simulate(g, wheel(force_x=F1), 50.0, elements_per_span=n_el)
    assert r.success, r.message
    mesh = assemble(g, n_el)
    q = final_state["q"]
    g1_end = []
    for s in range(2):
        last = mesh.el_dofs[(s + 1) * n_el - 1]
        u_b, slope_b = last[8], last[4]
        assert u_b >= 0 and slope_b >= 0                 # a roller: u free; w' free
        g1_end.append(q[u_b] - RBAR * q[slope_b])
    expected = -F1 * sum(g1_end)
    # the slope at a span end is ~1e-2 and the roller moves: a real jump of work
    assert abs(expected) > 10.0, g1_end
    assert r.summary["jump_work"] == pytest.approx(expected, rel=1e-9)


def test_numerical_dissipation_is_bounded_by_the_drift_and_falls_as_dt_squared():
    # At each change of span the velocities are first made consistent with the kinematics
    # they leave (a projection onto the same kinematics); its loss is at most the distance
    # to the admissible velocity (J xdot, xdot): 1/2 M |ydot - J xdot|^2 per component, so
    # numerical_dissipation <= n_changes M drift_max^2. Two elements per span, so that the
    # steps resolve every mode (test_energy.test_time_step_convergence_order).
    g = chain(2)
    dts = np.array([4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5])
    diss = []
    for dt in dts:
        s = vsi.simulate(g, wheel(), 100.0, elements_per_span=2, dt=dt).summary
        n_changes = 3                                    # entry, joint, departure
        assert 0.0 <= s["numerical_dissipation"] <= n_changes * M * s["constraint_drift"]**2
        diss.append(s["numerical_dissipation"])
    order = np.polyfit(np.log(dts), np.log(diss), 1)[0]
    # Observed 3.3 (1.3e-4 J at 4e-4 s to 1.4e-8 J at 2.5e-5 s): a quadratic form of the
    # drift, itself O(dt^2) but of a phase that varies with where the step lands; the ledger
    # claims O(dt^2), which a fitted order of at least 2 holds.
    assert order > 2.0, (order, diss)


@pytest.mark.parametrize("layout, motion", [("simply_supported", "free"),
                                            ("continuous", "prescribed")])
def test_train_energy_from_its_final_state(train_final_state, layout, motion):
    """A train of the four models, three of them sprung (two with dashpots), over two damped
    spans: what it brought in (its entry kinetic energy and the springs' preload, plus the
    drive's work under prescribed motion) less what the ledger says was lost (structural
    and suspension damping, Carnot, consistency correction) is the energy of its final state,
    computed here: the structure's from ``q, qdot`` with the assembled ``M_b`` and ``K``, the
    blocks' from the exit speed and their masses (all on the rigid departure, ``y2 = 0``),
    the sprung masses' from their ``z, zdot``."""
    heavy = dict(mass=1500.0, force_y=-150e3)
    vehicles = [Vehicle(model="wheel", rotary_inertia=60.0, wheel_radius=0.45, offset=0.5,
                        **heavy),
                Vehicle(model="magnet_a", offset=0.5, **heavy),
                Vehicle(model="magnet_b", **heavy), Vehicle(model="magnet_c", **heavy)]
    damped = Suspension(mass=4000.0, stiffness=2.0e6, damping=8e3, force_y=-40e3)
    spring = Suspension(mass=3000.0, stiffness=1.5e6, force_y=-30e3)
    train = Train(vehicles, [0.0, 2.5, 9.0, 11.5], [damped, None, spring, damped])
    g = vsi.Guideway(spans=[12.0, 12.0], layout=layout, damping_ratio=0.02, EI=1e9, EA=5e9,
                     mass_per_length=1250.0)
    v0 = 60.0
    # the kernel's final q, qdot of every span: on a chain the default (free_spans="modal")
    # keeps a span every block has left as it was left and follows its free vibration
    # afterwards, so the whole chain is stepped here (tests/test_train_free_spans.py holds
    # the modal run to this one)
    r = vsi.simulate(g, train, v0, motion, free_spans="integrated")
    assert r.status == "exited", r.message
    s = r.summary
    mesh = assemble(g, s["elements_per_span"])
    Mb, K = mesh.dense(mesh.M_band), mesh.dense(mesh.K_band)
    q, vq, st = train_final_state["q"], train_final_state["vq"], train_final_state["st"]
    structure = 0.5 * vq @ Mb @ vq + 0.5 * q @ K @ q
    v_end = r.history["Ydot"].iloc[-1]
    final = structure
    entry = 0.0
    for k, (v, sus) in enumerate(zip(vehicles, train.suspensions)):
        assert st[k, S_G2] == 0.0  # on rigid ground
        # translation, the wheel's rotation theta = Y / R, the sprung mass moving with Y
        m = v.mass + (v.rotary_inertia / v.wheel_radius**2 if v.model == "wheel" else 0.0)
        m += sus.mass if sus else 0.0
        final += 0.5 * m * v_end**2
        entry += 0.5 * m * v0**2
        if sus:
            z, e = st[k, S_Z], -sus.force_y / sus.stiffness
            # its spring 1/2 k (z - y2 - e)^2 and the potential of its weight, -Fs z; the
            # entry in static equilibrium (z = y2 = 0)
            final += 0.5 * sus.mass * st[k, S_VZ]**2 + 0.5 * sus.stiffness * (z - e)**2
            final -= sus.force_y * z
            entry += 0.5 * sus.stiffness * e**2
    brought = entry + s["drive_work"] + s["drive_impulse_work"]
    lost = (s["dissipated_energy"] + s["dissipated_suspension"] + s["impact_energy_loss"]
            + s["numerical_dissipation"])
    assert lost > 1e-5 * s["energy_scale"]  # 5e2 ... 1.2e3 J of losses in 3.1e7 J
    # observed 7e-14 of the energy scale (3.1e7 J, the entry kinetic energy); 1e-11 of it is
    # 3e-4 J, 1e-5 of the structure's final energy (26 and 29 J) and 1e-5 of the smallest
    # loss, the Carnot loss (40 J on the continuous beam)
    assert abs(final - (brought - lost)) < 1e-11 * s["energy_scale"], (final, brought, lost)
    assert s["energy_to_structure"] == pytest.approx(structure, rel=1e-10)
