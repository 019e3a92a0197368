"""The compliance window of the train step (:mod:`vsi.core.window`) against a dense inverse.

The window holds ``A^{-1}`` on the DOFs of the elements under a train, for the Jacobian of
a step. Its entries are checked against ``numpy.linalg.inv`` of the same step matrix on a
real guideway mesh (both layouts), its DOF table against the mesh's, and its bookkeeping
(a new window forgets the old one, a window too large for its storage is refused, when a
window still serves a step). On a chain whose spans have their own DOF blocks the window
keeps only the spans' diagonal blocks of ``S`` (the inverse has no entries between spans:
checked on the dense inverse), one group of indices per span. End to end: a train of ten
magnets, whose Jacobians come from the window, still converges in one correction a step, as
it does where they come from banded solves.
"""

import numpy as np
import pytest

import vsi
from vsi import Suspension, Train, Vehicle
from vsi.core import layout
from vsi.core.banded import band_cholesky
from vsi.core.blocks import block_fields, locate_block
from vsi.core.train_step import _jacobian, _unknowns
from vsi.core.window import G_HI, G_LO, build_window, new_table, window_covers
from vsi.fem.assembly import assemble, band_to_dense
from vsi.fem.shape import contact_table
from vsi.core.records import BLOCK
from vsi.run.kernel_input import block_table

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


def _build(mesh, L, split, first, last, axial, cap=None, wel=None, per_span=False):
    n = mesh.n_dofs
    cap = n if cap is None else cap
    Sw = np.full((cap + 1, cap), np.nan)
    wel = new_table(mesh.el_dofs.shape[0]) if wel is None else wel
    g = np.full((2, n), -1, dtype=np.int64)
    # the spans' own DOF blocks (a chain stepped span by span), or one block for all
    span_dofs = (mesh.span_dofs if per_span
                 else np.tile(np.array([0, n], dtype=np.int64), (len(mesh.span_start), 1)))
    ok = build_window(L, 0, split, n, mesh.el_dofs, first, last, axial, Sw, wel, g,
                      np.zeros(n), span_dofs, mesh.n_el)
    assert np.all(g[0] == -1)  # the work map is left clean
    return ok, Sw, wel


@pytest.mark.parametrize("layout_name, per_span", [("simply_supported", False),
                                                  ("simply_supported", True),
                                                  ("continuous", False)])
@pytest.mark.parametrize("axial", [False, True])
def test_window_is_the_inverse_on_its_dofs(layout_name, per_span, axial):
    mesh, A, L, split = _step_matrix(layout_name)
    first, last = 5, 10  # across the support between the spans
    ok, Sw, wel = _build(mesh, L, split, first, last, axial, per_span=per_span)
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
    # the groups: each span's elements (8 a span) with consecutive indices, or all of them
    group = np.full(n_w, -1)
    for e in range(first, last + 1):
        lo, hi = wel[e, G_LO], wel[e, G_HI]
        if not per_span:
            assert (lo, hi) == (0, n_w)
        assert np.all(wel[e, :10][wel[e, :10] >= 0] >= lo)
        assert np.all(wel[e, :10][wel[e, :10] >= 0] < hi)
        group[lo:hi] = e // 8 if per_span else 0
    same = group[:, None] == group[None, :]
    assert np.all(group >= 0) and same.all() != per_span
    # what the window leaves out is zero: no coupling between the spans of a chain
    assert np.abs(expected[~same]).max(initial=0.0) <= 1e-14 * np.abs(expected).max()
    np.testing.assert_allclose(Sw[:n_w, :n_w][same], expected[same], rtol=1e-9,
                               atol=1e-12 * np.abs(expected).max())


def _check_inverse(mesh, A, Sw, wel):
    """S against the dense inverse, through the window's DOF table."""
    n_el = mesh.el_dofs.shape[0]
    n_w = wel[n_el, layout.WIN_NDOF]
    to_global = np.full(n_w, -1)
    for e in range(n_el):
        for j in range(10):
            if wel[e, j] >= 0:
                to_global[wel[e, j]] = mesh.el_dofs[e, j]
    expected = np.linalg.inv(A)[np.ix_(to_global, to_global)]
    np.testing.assert_allclose(Sw[:n_w, :n_w], expected, rtol=1e-9,
                               atol=1e-12 * np.abs(expected).max())


def test_a_new_window_forgets_the_old_one():
    """Overlapping windows (the train moving on), a refused one between them."""
    mesh, A, L, split = _step_matrix("continuous")
    n_el = mesh.el_dofs.shape[0]
    _, _, wel = _build(mesh, L, split, 2, 8, True)
    ok, Sw, wel = _build(mesh, L, split, 5, 12, False, wel=wel)
    assert ok
    assert np.all(wel[:5] == -1) and np.all(wel[13:n_el] == -1)
    assert np.all(wel[5:13, 6:10] == -1)  # no axial DOFs this time
    assert np.all(wel[5:13, :6][mesh.el_dofs[5:13, :6] >= 0] >= 0)
    _check_inverse(mesh, A, Sw, wel)
    ok, _, wel = _build(mesh, L, split, 0, 15, True, cap=20, wel=wel)
    assert not ok and np.all(wel[:n_el] == -1)
    ok, Sw, wel = _build(mesh, L, split, 6, 9, True, wel=wel)
    assert ok and np.all(wel[:6] == -1) and np.all(wel[10:n_el] == -1)
    _check_inverse(mesh, A, Sw, wel)


def test_a_window_too_large_for_its_storage_is_refused():
    mesh, _, L, split = _step_matrix("continuous")
    ok, _, wel = _build(mesh, L, split, 0, 15, True, cap=20)
    assert not ok
    n_el = mesh.el_dofs.shape[0]
    assert wel[n_el, layout.WIN_NDOF] == 0
    assert np.all(wel[:n_el] == -1)


def test_when_a_window_serves_a_step():
    mesh, _, L, split = _step_matrix("continuous")
    _, _, wel = _build(mesh, L, split, 3, 8, False)
    bp = np.zeros(3, dtype=BLOCK)
    bp["M"] = 1000.0
    eb = np.array([[7, 7], [5, 5], [3, 3]])
    rng = np.array([0, 3])
    assert window_covers(DT, DT, bp, eb, rng, wel) == (True, 3, 7, False)
    assert not window_covers(DT / 2, DT, bp, eb, rng, wel)[0]  # another factor
    eb[0] = 8  # the front block has no element to spare ahead
    assert not window_covers(DT, DT, bp, eb, rng, wel)[0]
    eb[0] = 7
    bp[1]["alpha"] = 1.0  # a block that reads u1: the window has no axial DOFs
    assert window_covers(DT, DT, bp, eb, rng, wel) == (False, 3, 7, True)
    bp["M"] = 0.0  # massless forces: no window needed
    assert window_covers(DT, DT, bp, eb, rng, wel)[2] == -1


@pytest.mark.parametrize("layout_name, per_span", [("simply_supported", False),
                                                  ("simply_supported", True),
                                                  ("continuous", False)])
def test_the_jacobian_from_the_window_is_the_one_from_banded_solves(layout_name, per_span):
    """The same state, the chord Jacobian of the train step with its compliance columns from
    the window and from banded solves over the structure (the path the window replaces):
    a magnet, a sprung magnet, a wheel (which reads the axial DOFs) and a massless force,
    the end points of the step in different elements. With a window whose ``S`` is zero the
    compliance block must change: the window's path is the one taken."""
    mesh, _, L, split = _step_matrix(layout_name)
    n, n_el = mesh.n_dofs, mesh.el_dofs.shape[0]
    train = Train([Vehicle(model="magnet_c", mass=3000.0, force_y=-60e3),
                   Vehicle(model="magnet_c", mass=2000.0, force_y=-50e3),
                   Vehicle(model="wheel", mass=1500.0, force_y=-150e3, rotary_inertia=60.0,
                           wheel_radius=0.45, offset=0.5),
                   Vehicle(model="force", mass=0.0, force_y=-50e3)],
                  [0.0, 1.4, 2.9, 4.3],
                  suspensions=[None, Suspension(mass=4000.0, stiffness=2e6, damping=3e4,
                                                force_y=-40e3), None, None])
    bp = block_table(train)
    n_blk = train.n_blocks
    table = contact_table(mesh.h)
    bs = np.zeros(n_blk, dtype=np.int64)  # every block on span 0
    Vb = np.zeros((n_blk, 2, 6, 10))
    eb = np.full((n_blk, 2), -1, dtype=np.int64)
    Y0, dY = 10.45, 0.1  # element length 1.5 m: the first block crosses a node
    for k in range(n_blk):
        locate_block(Y0, k, 0, bp, bs, Vb, eb, mesh.span_start, mesh.h, 8, table)
        locate_block(Y0 + dY, k, 1, bp, bs, Vb, eb, mesh.span_start, mesh.h, 8, table)
    assert eb[0, 0] != eb[0, 1]
    rng_ = np.random.default_rng(7)
    X = rng_.normal(scale=1e-3, size=(3, n))
    Fb = np.zeros((n_blk, 5, 6))
    for k in range(n_blk):
        block_fields(k, 1, Vb, eb, mesh.el_dofs, X, 2, Fb, 1)
    st = np.zeros((n_blk, layout.N_BS))
    st[:, layout.S_G1Y], st[:, layout.S_G2Y] = 1.0, 1e-3
    act = np.zeros((n_blk, 3), dtype=np.int64)
    m, nu = _unknowns(bp, 0, n_blk, 1, act)
    assert (m, nu) == (3, 5)  # Y, lam2 of the magnets, lam1 and lam2 of the wheel
    # the window reaches onto span 1 (element 8): two groups where per_span
    ok, Sw, wel = _build(mesh, L, split, eb[:, 0].min(), eb[:, 1].max() + 1, True,
                         per_span=per_span)
    assert ok and eb[:, 1].max() + 1 == 8
    Sw[-1] = 0.0  # the work row

    def jacobian(on, S):
        wel[n_el, layout.WIN_ON] = on
        Jm = np.zeros((2 * n_blk + 1, 2 * n_blk + 1))
        Z = np.zeros((2 * n_blk, n))
        _jacobian(DT, 1e12, m, 1, act, bp, bs, Vb, eb, Fb, st, mesh.el_dofs, L, 0, split, n,
                  Z, S, wel, Jm, False)
        assert np.all(S[-1] == 0.0)  # the work row left clean
        return Jm[:nu, :nu]

    direct = jacobian(0, Sw)
    window = jacobian(1, Sw)
    np.testing.assert_allclose(window, direct, rtol=1e-9, atol=1e-9 * np.abs(direct).max())
    # the compliance block matters: -1 on the diagonal plus kM c^T A^-1 c of order one
    assert np.abs(direct[1:, 1:] + np.eye(nu - 1)).max() > 0.1
    zero = np.zeros_like(Sw)
    assert not np.allclose(jacobian(1, zero), direct, rtol=1e-3)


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
    # and no step was halved (a halved step is redone without the window): every step
    # but the landings on changes of kinematics (a few per block) has the given size
    steps = np.diff(r.history["t"].to_numpy())
    steps = steps[steps > 0.0]
    assert np.sum(np.abs(steps - 5e-5) > 1e-12) <= 4 * 10
    assert r.summary["energy_residual"] < 1e-11
