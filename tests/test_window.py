"""The compliance window of the train step (:mod:`vsi.core.window`) against a dense inverse.

The window holds ``A^{-1}`` on the DOFs of the elements under a train, for the Jacobian of
a step. Its entries are checked against ``numpy.linalg.inv`` of the same step matrix on a
real guideway mesh (both layouts), its DOF table against the mesh's, and its bookkeeping
(a new window forgets the old one, a window too large for its storage is refused, when a
window still serves a step). End to end: a train of ten magnets, whose Jacobians come from
the window, still converges in one correction a step, as it does where they come from
banded solves.
"""

import numpy as np
import pytest

import vsi
from vsi import Train, Vehicle
from vsi.core import layout
from vsi.core.banded import band_cholesky
from vsi.core.window import build_window, new_table, window_covers
from vsi.fem.assembly import assemble, band_to_dense

DT = 2e-4  # s


def _step_matrix(layout_name):
    g = vsi.Guideway(spans=[12.0, 12.0], EI=1e9, EA=5e9, mass_per_length=1250.0,
                     layout=layout_name)
    mesh = assemble(g, 8)
    A = 2.0 / DT**2 * mesh.M_band + 0.5 * mesh.K_band
    L = np.empty_like(A)
    assert band_cholesky(A, L, 0, mesh.n_dofs)
    split = -1 if layout_name == "simply_supported" else int(mesh.span_split[0])
    return mesh, band_to_dense(A), L, split


def _build(mesh, L, split, first, last, axial, cap=None, wel=None):
    n = mesh.n_dofs
    cap = n if cap is None else cap
    Sw = np.full((cap + 1, cap), np.nan)
    wel = new_table(mesh.el_dofs.shape[0]) if wel is None else wel
    g = np.full((2, n), -1, dtype=np.int64)
    ok = build_window(L, 0, split, n, mesh.el_dofs, first, last, axial, Sw, wel, g,
                      np.zeros(n))
    assert np.all(g[0] == -1)  # the work map is left clean
    return ok, Sw, wel


@pytest.mark.parametrize("layout_name", ["simply_supported", "continuous"])
@pytest.mark.parametrize("axial", [False, True])
def test_window_is_the_inverse_on_its_dofs(layout_name, axial):
    mesh, A, L, split = _step_matrix(layout_name)
    first, last = 5, 10  # across the support between the spans
    ok, Sw, wel = _build(mesh, L, split, first, last, axial)
    assert ok
    n_el = mesh.el_dofs.shape[0]
    n_w = wel[n_el, layout.WIN_NDOF]
    assert (wel[n_el, layout.WIN_FIRST], wel[n_el, layout.WIN_LAST]) == (first, last)
    assert wel[n_el, layout.WIN_AXIAL] == int(axial)
    # the DOF table: every free DOF the contact reads on the window's elements, once
    to_global = np.full(n_w, -1)
    for e in range(n_el):
        for j in range(10):
            i, w = mesh.el_dofs[e, j], wel[e, j]
            wanted = first <= e <= last and i >= 0 and (j < 6 or axial)
            assert (w >= 0) == wanted, (e, j)
            if wanted:
                assert to_global[w] in (-1, i)
                to_global[w] = i
    assert np.all(to_global >= 0) and len(set(to_global)) == n_w
    inv = np.linalg.inv(A)
    expected = inv[np.ix_(to_global, to_global)]
    np.testing.assert_allclose(Sw[:n_w, :n_w], expected, rtol=1e-9,
                               atol=1e-12 * np.abs(expected).max())


def test_a_new_window_forgets_the_old_one():
    mesh, _, L, split = _step_matrix("continuous")
    _, _, wel = _build(mesh, L, split, 2, 6, True)
    ok, _, wel = _build(mesh, L, split, 9, 12, False, wel=wel)
    assert ok
    n_el = mesh.el_dofs.shape[0]
    assert np.all(wel[:9] == -1) and np.all(wel[13:n_el] == -1)
    assert np.all(wel[9:13, 6:] == -1)  # no axial DOFs this time


def test_a_window_too_large_for_its_storage_is_refused():
    mesh, _, L, split = _step_matrix("continuous")
    ok, _, wel = _build(mesh, L, split, 0, 15, True, cap=20)
    assert not ok
    n_el = mesh.el_dofs.shape[0]
    assert wel[n_el, layout.WIN_NDOF] == 0
    assert np.all(wel[:n_el] == -1)


def test_when_a_window_serves_a_step():
    mesh, _, L, split = _step_matrix("continuous")
    n_el = mesh.el_dofs.shape[0]
    _, _, wel = _build(mesh, L, split, 3, 8, False)
    bp = np.zeros((3, layout.N_BP))
    bp[:, layout.B_M] = 1000.0
    eb = np.array([[7, 7], [5, 5], [3, 3]])
    rng = np.array([0, 3])
    assert window_covers(DT, DT, bp, eb, rng, wel) == (True, 3, 7, False)
    assert not window_covers(DT / 2, DT, bp, eb, rng, wel)[0]  # another factor
    eb[0] = 8  # the front block has no element to spare ahead
    assert not window_covers(DT, DT, bp, eb, rng, wel)[0]
    eb[0] = 7
    bp[1, layout.B_ALPHA] = 1.0  # a block that reads u1: the window has no axial DOFs
    assert window_covers(DT, DT, bp, eb, rng, wel) == (False, 3, 7, True)
    bp[:, layout.B_M] = 0.0  # massless forces: no window needed
    assert window_covers(DT, DT, bp, eb, rng, wel)[2] == -1
    assert wel[n_el, layout.WIN_NDOF] > 0


@pytest.mark.parametrize("model", ["magnet_c", "wheel"])
def test_a_train_converges_as_with_exact_compliances(model):
    """Ten blocks on a span at dt = 5e-5 s, Jacobians from the window. A magnet's chord
    Jacobian is then exact enough that every step but the landings needs one correction
    and the evaluation after it (two iterations counted), as measured with the compliance
    from banded solves (11407 of the 11433 steps; the rest are landings); a wrong
    compliance would need more. The wheels' axial coupling needs a third at most."""
    g = vsi.Guideway(spans=[24.0], EI=1e9, EA=5e9, mass_per_length=1250.0,
                     layout="simply_supported")
    extra = {"rotary_inertia": 50.0, "wheel_radius": 0.45, "offset": 0.3} \
        if model == "wheel" else {}
    block = Vehicle(model=model, mass=3000.0, force_y=-60e3, **extra)
    r = vsi.simulate(g, Train([block] * 10, [0.5 * i for i in range(10)]), 50.0, "free",
                     dt=5e-5)
    assert r.status == "exited"
    it = r.history["newton_iterations"].to_numpy()
    assert np.max(it) <= (2 if model == "magnet_c" else 3)
    assert r.summary["energy_residual"] < 1e-11
