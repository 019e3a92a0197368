"""``simulate``: one vehicle or a train crossing one guideway, free or prescribed nominal
motion.

This module turns the parameter objects into arrays (once per run; the table of blocks and
the run's scalars by :mod:`vsi.run.kernel_input`), calls the jitted time loop of
:mod:`vsi.core.integrator` (one vehicle) or :mod:`vsi.core.train_integrator` (a train, many
blocks under one nominal motion), and turns its arrays into a result (:mod:`vsi.run.history`).
No physics here beyond the choice of defaults and the book-keeping of the energy ledger.
"""

from __future__ import annotations

import functools
import json

import numpy as np

from .. import _validate as check
from ..core import integrator
from ..core import layout
from ..core.free_spans import free_vibration, train_free_vibration
from ..core.train_integrator import integrate_train
from .deck import deck_rows
from ..fem.assembly import Mesh, assemble
from ..fem.evaluate import basis_rows
from ..fem.modal import SpanModes, span_modes
from ..fem.shape import QUINTIC_SCALE, QUINTIC_TABLE, contact_table, evaluate
from ..guideway import Guideway
from .history import block_table as block_results
from .history import (force_table, history_columns, run_summary, span_table, train_history,
                      train_span_table, train_summary)
from .kernel_input import block_table, run_options
from ..reference.modes import _frequencies
from ..options import SolverOptions, step_limit
from .result import STATUS_NAMES, SimulationResult, status_message
from ..reference.statics import max_static_deflection, static_midspan_envelope
from ..train import Train
from ..vehicle import Vehicle

MOTIONS = ("free", "prescribed")
#: The bound of the entry speed (m/s).
SPEED_OF_LIGHT = 299792458.0


@functools.lru_cache(maxsize=64)
def _mesh(guideway: Guideway, n_el: int) -> Mesh:
    return assemble(guideway, n_el)


@functools.lru_cache(maxsize=64)
def _span_modes(guideway: Guideway, n_el: int) -> SpanModes:
    return span_modes(_mesh(guideway, n_el))


@functools.lru_cache(maxsize=64)
def _lowest(guideway: Guideway, n_el: int) -> tuple[float, float]:
    mesh = _mesh(guideway, n_el)
    return float(_frequencies(mesh, 1, "bending")[0]), float(_frequencies(mesh, 1, "axial")[0])


@functools.lru_cache(maxsize=64)
def _static_max(guideway: Guideway, force_y: float, n_el: int) -> float:
    return max_static_deflection(guideway, force_y, n_el)


def simulate(guideway: Guideway, vehicle: Vehicle, entry_speed: float,
             motion: str = "free", **options) -> SimulationResult:
    """Simulate ``vehicle`` entering ``guideway`` at ``Y = 0`` with ``Ydot = entry_speed``.

    Parameters
    ----------
    guideway : Guideway
    vehicle : Vehicle or Train
        One building block, or a train of them under one nominal motion (its first block's
        contact point at ``Y``; see :class:`vsi.Train`).
    entry_speed : float
        ``Ydot(0)`` (m/s), > 0 and below the speed of light, ``SPEED_OF_LIGHT`` (its kinetic
        energy leaves the floats at 1e154 m/s). The guideway is at rest at ``t = 0``.
    motion : {"free", "prescribed"}
        ``free``: ``Y(t)`` is an unknown of the coupled system. ``prescribed``:
        ``Ydot = entry_speed`` throughout; the summary then reports the driving force's work.
    **options
        Numerical options, see :class:`vsi.SolverOptions`.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        For any invalid argument, before any computation.
    """
    if not isinstance(guideway, Guideway):
        raise ValueError(f"guideway = {guideway!r}: expected a vsi.Guideway")
    if not isinstance(vehicle, (Vehicle, Train)):
        raise ValueError(f"vehicle = {vehicle!r}: expected a vsi.Vehicle or a vsi.Train")
    v0 = check.real("entry_speed", entry_speed, low=0.0, low_open=True, high=SPEED_OF_LIGHT,
                    high_open=True)
    motion = check.choice("motion", motion, MOTIONS)
    if isinstance(vehicle, Vehicle) and vehicle.model == "force" and motion == "free":
        raise ValueError("motion = 'free': the massless 'force' model has no inertia of its "
                         "own; use motion='prescribed'")
    opts = SolverOptions.from_kwargs(**options)
    if isinstance(vehicle, Vehicle) and (guideway.irregularity is not None
                                         or opts.approach_length > 0.0):
        # a profile and a run-in are the train kernel's: a vehicle runs as its one-block train
        if opts.contact != "linear":
            raise ValueError(f"contact = {opts.contact!r}: a run over a track profile or with "
                             "a run-in (approach_length) uses the linear contact functions; "
                             "allowed: linear")
        vehicle = Train.of(vehicle)
    if isinstance(vehicle, Train):
        n_el = opts.elements_per_span
        structure = guideway.structure
        f1, f_ax = _lowest(structure, n_el)
        return simulate_train(guideway, vehicle, v0, motion, opts, _mesh(structure, n_el),
                              _contact_table(structure, n_el),
                              _evaluation_rows(structure, n_el)[0], f1, f_ax,
                              _rayleigh(structure, f1))

    n_el = opts.elements_per_span
    mesh = _mesh(guideway, n_el)
    f1, f_ax = _lowest(guideway, n_el)
    L_total = guideway.length
    h_min = float(mesh.h.min())
    # the step: given, or per span (SolverOptions.dt); dt is the first span's, dt_min the
    # shortest a span could get at the entry speed (it sizes the limits and the buffer)
    dt_ax = 1.0 / (opts.steps_per_period * f_ax)
    if opts.dt:
        dt = dt_min = opts.dt
    else:
        dt = min(dt_ax, float(mesh.h[0]) / (opts.steps_per_element * v0))
        dt_min = min(dt_ax, h_min / (opts.steps_per_element * v0))
    t_max = opts.t_max or opts.time_limit_factor * L_total / v0
    max_steps = step_limit(opts, t_max, dt_min, v0, f_ax,
                           f"the crossing of {L_total:.6g} m (spans)")

    veh = block_table(Train.of(vehicle), opts.contact == "second_order")
    run = run_options(v0=v0, dt=dt, t_max=t_max, max_steps=max_steps,
                      newton_tol=opts.newton_tol, newton_max_iter=opts.newton_max_iter,
                      stop_on_contact_loss=opts.stop_on_contact_loss,
                      prescribed=motion == "prescribed",
                      q_scale=_deflection_scale(guideway, vehicle), Y_scale=h_min,
                      dt_axial=dt_ax, steps_per_element=0.0 if opts.dt else opts.steps_per_element)
    a0, a1 = _rayleigh(guideway, f1)
    H_el, H_mid, e_mid = _evaluation_rows(guideway, n_el)
    # the history's first size (it doubles when short): a few million rows at the most
    capacity = int(min(max_steps, 1.5 * L_total / (v0 * dt_min), 1 << 22)) + 64

    chain = guideway.layout == "simply_supported" and guideway.n_spans > 1
    modal = chain and opts.free_spans == "modal"
    span_dofs = mesh.span_dofs if modal else np.tile([0, mesh.n_dofs], (guideway.n_spans, 1))
    # a chain stepped whole interleaves its spans' families: no split of the block there
    span_split = mesh.span_split if modal or not chain else np.full(guideway.n_spans, -1)
    out = integrator.integrate(
        mesh.span_start, mesh.span_end, mesh.h, mesh.el_dofs, n_el, span_dofs, span_split,
        _contact_table(guideway, n_el), H_el, e_mid, H_mid,
        mesh.M_band, mesh.K_band, a0, a1, veh, run, capacity)
    hist, info, leave_row = out.hist, out.info, out.leave_row
    span_speed, span_energy, span_min_u2 = out.span_speed, out.span_energy, out.span_min_u2
    nrow = int(info[layout.I_NROWS])
    if modal:
        sm = _span_modes(guideway, n_el)
        low = free_vibration(hist, nrow, leave_row, mesh.span_dofs, sm.span_type, sm.Phi,
                             sm.w2, sm.P_eval, sm.P_mid, out.q, out.vq, mesh.M_band, a0, a1,
                             span_min_u2)
        info[layout.I_MIN_U2] = min(info[layout.I_MIN_U2], low)
        left = leave_row >= 0
        span_energy[left] = hist[leave_row[left], layout.H_KB] + hist[leave_row[left], layout.H_UB]
        if int(info[layout.I_STATUS]) == layout.EXITED:
            info[layout.I_E_STRUCT] = hist[nrow - 1, layout.H_KB] + hist[nrow - 1, layout.H_UB]
    status = STATUS_NAMES.get(int(info[layout.I_STATUS]), "diverged")
    rows, E0 = hist[:nrow], vehicle.entry_kinetic_energy(v0)
    summary = run_summary(status, info, rows, span_speed, vehicle, v0,
                          _static_max(guideway, vehicle.force_y, n_el), f1, guideway, dt,
                          n_el)
    summary.update(profile_summary(guideway, 0.0))
    spans = span_table(guideway.n_spans, v0, span_speed, span_energy, span_min_u2,
                       out.span_impact)
    message = status_message(status, t=info[layout.I_T], Y=info[layout.I_Y], t_max=t_max,
                             max_steps=max_steps, fail_t=info[layout.I_FAIL_T],
                             cause=info[layout.I_FAIL_CAUSE], lost_at=info[layout.I_LOST_AT])
    return SimulationResult(status, message, summary,
                            functools.partial(history_columns, rows, E0), spans)


def _deflection_scale(guideway: Guideway, vehicle: Vehicle) -> float:
    """Static deflection scale (m) that sets Newton's tolerance on ``q``."""
    L = max(guideway.spans)
    w = abs(vehicle.force_y) * L**3 / (48.0 * min(guideway.EI))
    w += abs(vehicle.force_x) * L / min(guideway.EA)
    w += abs(vehicle.force_x) * vehicle.offset * L**2 / min(guideway.EI)  # moment Rbar F1
    return max(w, 1e-9 * L)


def _rayleigh(guideway: Guideway, f1: float) -> tuple[float, float]:
    """``C = a0 M + a1 K`` with the guideway's damping ratio at ``f1`` and at its
    ``damping_f2`` (default ``4 f1``)."""
    zeta = guideway.damping_ratio
    if zeta == 0.0:
        return 0.0, 0.0
    f2 = 4.0 * f1 if guideway.damping_f2 is None else guideway.damping_f2
    if not f2 > f1:
        raise ValueError(f"damping_f2 = {guideway.damping_f2!r}: must be above the lowest "
                         f"bending frequency f1 = {f1:.6g} Hz")
    w1, w2 = 2.0 * np.pi * f1, 2.0 * np.pi * f2
    return 2.0 * zeta * w1 * w2 / (w1 + w2), 2.0 * zeta / (w1 + w2)


@functools.lru_cache(maxsize=64)
def _contact_table(guideway: Guideway, n_el: int) -> np.ndarray:
    return contact_table(_mesh(guideway, n_el).h)


@functools.lru_cache(maxsize=64)
def _evaluation_rows(guideway: Guideway, n_el: int) -> tuple[np.ndarray, np.ndarray, int]:
    """Quintic shape functions at every element's midpoint (one row per span, shape
    ``(n_spans, 6)``), and at the first span's midspan with its element index."""
    mesh = _mesh(guideway, n_el)
    H_el = np.vstack([evaluate(QUINTIC_TABLE, QUINTIC_SCALE, [0.5], h, 0)[0] for h in mesh.h])
    S_mid = 0.5 * (mesh.span_start[0] + mesh.span_end[0])
    j = min(int((S_mid - mesh.span_start[0]) / mesh.h[0]), mesh.n_el - 1)
    xi = (S_mid - mesh.span_start[0]) / mesh.h[0] - j
    return H_el, evaluate(QUINTIC_TABLE, QUINTIC_SCALE, [xi], mesh.h[0], 0)[0], j


# --- trains ------------------------------------------------------------------------------

#: Steps per period of the cut-off frequency for a train of massless moving forces (see
#: ``step_size``): the accuracy the deck's acceleration needs, measured in
#: ``tests/test_train_step_size.py``.
FORCE_STEPS_PER_PERIOD = 40.0


#: A mode shows at a midspan where its deflection or its filtered acceleration there exceeds
#: this fraction of the largest mode's: the others (the antisymmetric modes, and for the
#: acceleration those above the cut-off) are zero there up to the round-off of the modes.
SHOWS = 1e-12


@functools.lru_cache(maxsize=64)
def _midspan_modes(guideway: Guideway, n_el: int) -> tuple:
    """Per span type of a chain (:func:`vsi.fem.modal.span_modes`), the modes that show at
    its midspan, ``sel[t, :n_sel[t]]``, with their ``u2`` there (``P_sel``) and their
    filtered acceleration per unit modal acceleration (``A_sel``, :mod:`vsi.run.deck`)."""
    mesh, sm = _mesh(guideway, n_el), _span_modes(guideway, n_el)
    deck = deck_rows(mesh)
    n_types, nb = sm.w2.shape
    P, A = np.zeros((n_types, nb)), np.zeros((n_types, nb))
    for t in range(n_types):
        s = int(np.flatnonzero(sm.span_type == t)[0])
        lo, hi = mesh.span_dofs[s]
        S_mid = 0.5 * (mesh.span_start[s] + mesh.span_end[s])
        P[t] = basis_rows(mesh, [S_mid], s)[0, lo:hi] @ sm.Phi[t]
        A[t] = deck.R_acc[s, lo:hi] @ sm.Phi[t]
    keep = ((np.abs(P) > SHOWS * np.abs(P).max(axis=1, keepdims=True))
            | (np.abs(A) > SHOWS * np.abs(A).max(axis=1, keepdims=True)))
    n_sel = keep.sum(axis=1).astype(np.int64)
    sel = np.zeros((n_types, max(int(n_sel.max()), 1)), dtype=np.int64)
    P_sel, A_sel = np.zeros(sel.shape), np.zeros(sel.shape)
    for t in range(n_types):
        idx = np.flatnonzero(keep[t])
        sel[t, :len(idx)], P_sel[t, :len(idx)], A_sel[t, :len(idx)] = idx, P[t, idx], A[t, idx]
    return sel, n_sel, P_sel, A_sel


@functools.lru_cache(maxsize=64)
def _static_envelope(guideway: Guideway, train: Train, n_el: int) -> np.ndarray:
    # the same for every speed of a campaign's sweep
    return static_midspan_envelope(guideway, train, n_el)


def step_size(train: Train, prescribed: bool, v0: float, h_min: float, f_ax: float,
              f_c: float, opts: SolverOptions, profile_cell: float | None = None) -> float:
    """The default step (s) of a train.

    A train of massless moving forces under prescribed motion excites the structure only
    through its loads, and the deck's response is judged up to the cut-off ``f_c``:
    ``1 / (FORCE_STEPS_PER_PERIOD f_c)``. A train with inertia on the guideway:
    ``min(time_step_cap, h / (n v0))`` with ``n`` its steps per element passage
    (:func:`train_steps_per_element`, :func:`time_step_cap`). Blocks whose contact point is
    their centre of mass (``offset = 0``: magnets, wheels without ``Rbar``, with or without
    a suspension): the deck's modes up to ``f_c`` resolved as for moving forces, the lowest
    axial mode as for one vehicle, the passage over an element in ``train_steps_per_element``
    (default 64) steps, against the one-vehicle kernel's 128: the deck's acceleration and
    deflection, the contact-force extremes and the speed lost within 0.5 % of a run at an
    eighth of the step, and within 1 % at 32 steps (``benchmarks/step_convergence.py``,
    ``docs/step_convergence.md``). A
    train with a block with an ``offset`` keeps the one-vehicle default: its contact forces
    (and on a chain its deck acceleration) are not within 1 % of an eighth of the step even
    there, so nothing measured supports a coarser one. On a track profile whose table has
    cells of ``profile_cell`` (m; a 32nd of its shortest wave, :attr:`vsi.Irregularity.
    resolution`), at least two steps a cell: 64 a shortest wave (:func:`profile_steps`).
    """
    if opts.dt:
        return opts.dt
    if prescribed and train.massless:
        return 1.0 / (FORCE_STEPS_PER_PERIOD * f_c)
    return min(time_step_cap(train, f_ax, f_c, opts),
               h_min / (profile_steps(train_steps_per_element(train, opts), h_min,
                                      profile_cell) * v0))


#: Steps a cell of a profile's table, at least (two: 64 a shortest wave). Measured on a
#: sprung magnet at 50 m/s over harmonics of 0.5, 1 and 3 m against runs at four and eight
#: times the steps: on the 1 m wave (the shortest of the spectra's default band) the contact
#: force's extremes within 0.3 to 0.4 % of the static load and the deck's and the sprung
#: mass's acceleration within 0.1 % at 64 steps a wave, against up to 1.5 % at 26; on the
#: 0.5 m wave (100 Hz, the contact force swinging by 4.4 static loads) 1.8 % of the static
#: load at 64 a wave, against 8 % at 25 (the train default on 1.25 m elements).
PROFILE_STEPS_PER_CELL = 2.0


def profile_steps(n: float, h: float, profile_cell: float | None) -> float:
    """Steps per element passage ``n``, raised where the track's profile needs more: at least
    ``PROFILE_STEPS_PER_CELL`` steps a cell of its table (elements of ``h``, m)."""
    if profile_cell is None:
        return n
    return max(n, PROFILE_STEPS_PER_CELL * h / profile_cell)


def _no_offset(train: Train) -> bool:
    return all(v.offset == 0.0 for v in train.vehicles)


def train_steps_per_element(train: Train, opts: SolverOptions) -> float:
    """Steps per element passage of the default step of a train with inertia:
    ``opts.train_steps_per_element`` where no block has an ``offset``, else the one-vehicle
    ``opts.steps_per_element`` (see :func:`step_size`)."""
    return opts.train_steps_per_element if _no_offset(train) else opts.steps_per_element


def time_step_cap(train: Train, f_ax: float, f_c: float, opts: SolverOptions) -> float:
    """The largest default step (s) of a train with inertia at any speed:
    ``1 / (steps_per_period f_ax)``, and where no block has an ``offset`` at most
    ``1 / (FORCE_STEPS_PER_PERIOD f_c)``. The time loop sizes the step of each span it enters
    from it, the speed and :func:`train_steps_per_element` (its ``span_step``)."""
    cap = 1.0 / (opts.steps_per_period * f_ax)
    return min(cap, 1.0 / (FORCE_STEPS_PER_PERIOD * f_c)) if _no_offset(train) else cap


def simulate_train(guideway: Guideway, train: Train, v0: float, motion: str,
                   opts: SolverOptions, mesh, table, H_el, f1: float, f_ax: float,
                   rayleigh) -> SimulationResult:
    """Run ``train`` over ``guideway`` (arguments validated by :func:`vsi.simulate`, which
    also hands over its cached ``mesh``, contact ``table``, element-midpoint rows ``H_el``,
    lowest frequencies and Rayleigh coefficients)."""
    if opts.contact != "linear":
        raise ValueError(f"contact = {opts.contact!r}: a Train uses the linear contact "
                         "functions; allowed: linear")
    if motion == "free" and train.massless:
        raise ValueError("motion = 'free': a train of massless 'force' blocks has no inertia "
                         "of its own; use motion='prescribed'")
    prescribed = motion == "prescribed"
    n_el = opts.elements_per_span
    structure = guideway.structure
    deck = deck_rows(mesh)
    h_min = float(mesh.h.min())
    Y0 = -opts.approach_length if opts.approach_length > 0.0 else 0.0  # not -0.0
    travel = guideway.length + train.length + opts.approach_length
    profile = profile_table(guideway, train, Y0, h_min)
    cell = None if profile is None or train.massless else profile[1]
    dt = step_size(train, prescribed, v0, h_min, f_ax, float(deck.f_c.max()), opts, cell)
    t_max = opts.t_max or opts.time_limit_factor * travel / v0
    max_steps = step_limit(opts, t_max, dt, v0, f_ax,
                           f"the travel of {travel:.6g} m (spans and the train's positions)")
    # the history's first size (it doubles when short): a few million rows at the most
    capacity = int(min(max_steps, 1.5 * travel / (v0 * dt), 1 << 22)) + 64 + 4 * train.n_blocks

    bp = block_table(train)
    loads = np.abs(train.static_loads)
    run = run_options(
        v0=v0, dt=dt, t_max=t_max, max_steps=max_steps, newton_tol=opts.newton_tol,
        newton_max_iter=opts.newton_max_iter, stop_on_contact_loss=opts.stop_on_contact_loss,
        prescribed=prescribed, Y_scale=h_min,
        # Newton's scale of the structure's corrections: the static deflection under the train
        q_scale=max(float(loads.sum()) * max(guideway.spans)**3 / (48.0 * min(guideway.EI)),
                    1e-9 * max(guideway.spans)),
        load_scale=max(float(loads.max()), float(np.abs(bp["F1"]).max()), 1.0),
        # the cap and the resolution of the step of each span the train enters (step_size)
        dt_axial=time_step_cap(train, f_ax, float(deck.f_c.max()), opts),
        steps_per_element=0.0 if (opts.dt or (prescribed and train.massless))
        else profile_steps(train_steps_per_element(train, opts), h_min, cell),
        n_el=n_el, Y0=Y0, profile=profile)
    a0, a1 = rayleigh
    chain = guideway.layout == "simply_supported" and guideway.n_spans > 1
    split = -1 if chain else int(mesh.span_split[0])
    # on a chain, only the spans under the train are stepped (unless "integrated"): the
    # spans' own DOF blocks; a continuous guideway is one block
    modal = chain and opts.free_spans == "modal"
    span_dofs = (mesh.span_dofs if modal
                 else np.tile(np.array([0, mesh.n_dofs], dtype=np.int64), (guideway.n_spans, 1)))
    out = integrate_train(mesh.span_start, mesh.span_end, mesh.h, mesh.el_dofs, n_el,
                          span_dofs, table, H_el, deck.H_mid, deck.e_mid, deck.R_acc,
                          deck.acc_rng, mesh.M_band, mesh.K_band, a0, a1, split, bp,
                          NO_PROFILE if profile is None else profile[2], run, capacity)
    info = out.info
    nrow = int(info[layout.TI_NROWS])
    if modal:
        sm = _span_modes(structure, n_el)
        train_free_vibration(out.hist, out.deck, nrow, out.span_rows, mesh.span_dofs,
                             (sm.span_type, sm.Phi, sm.w2, sm.P_eval),
                             _midspan_modes(structure, n_el), out.q, out.vq, mesh.M_band,
                             mesh.K_band, a0, a1,
                             (out.span_min_u2, out.span_peak, out.span_energy, info))
    th, sh, bh = out.hist[:nrow], out.deck[:nrow], out.forces[:nrow]
    code = int(info[layout.TI_STATUS])
    status = STATUS_NAMES.get(code, "diverged")
    static_mid = _static_envelope(structure, train, n_el if n_el % 2 == 0 else n_el + 1)
    spans = train_span_table(guideway, out.span_speed, out.span_energy, out.span_min_u2,
                             out.span_impact, out.span_peak, static_mid, deck, v0)
    blocks = block_results(train, bh, out.state)
    E0 = train.entry_kinetic_energy(v0)
    summary = train_summary(status, info, th, train, v0, out.span_speed, spans, blocks, f1,
                            guideway, dt, n_el, E0, code == layout.EXITED)
    summary.update(profile_summary(guideway, opts.approach_length))
    lost = blocks["contact_lost_at"]
    message = status_message(status, t=info[layout.TI_T], Y=info[layout.TI_Y], t_max=t_max,
                             max_steps=max_steps, fail_t=info[layout.TI_FAIL_T],
                             cause=info[layout.TI_FAIL_CAUSE],
                             lost_at=float(np.nanmin(lost)) if np.isfinite(lost).any() else np.nan,
                             train=True)
    return SimulationResult(status, message, summary,
                            functools.partial(train_history, th, sh, E0, guideway.n_spans),
                            spans, blocks=blocks,
                            block_forces=functools.partial(force_table, th, bh, train.n_blocks,
                                                           train.positions, profile))


#: The profile table of a smooth track (never read: ``RunOptions.profiled`` is False).
NO_PROFILE = np.zeros((1, 4))


def profile_table(guideway: Guideway, train: Train, Y0: float, h_min: float):
    """``(s0, ds, coef)``, the table of the guideway's profile over every point a block's
    contact reaches in the run (from the last block at the start, ``Y0 - train.length``, to
    the first as the last departs, ``L + train.length``, an element more either side), or
    None on a smooth track. A profile not defined there is refused before the run, with the
    range the run needs (:meth:`vsi.Irregularity.check_range`)."""
    irr = guideway.irregularity
    if irr is None:
        return None
    s_min, s_max = profile_range(guideway, train, -Y0, h_min)
    irr.check_range(s_min, s_max)
    s0, ds, coef = irr.kernel_table(s_min, s_max)
    return float(s0), float(ds), np.ascontiguousarray(coef, dtype=np.float64)


def profile_range(guideway: Guideway, train: Train, approach_length: float,
                  h_min: float) -> tuple[float, float]:
    """The track coordinates (m) a run's contact points reach, an element ``h_min`` more
    either side: from the last block at the start to the first as the last departs."""
    return (-approach_length - train.length - h_min,
            guideway.length + train.length + h_min)


def profile_summary(guideway: Guideway, approach_length: float) -> dict:
    """The summary's record of the track: ``irregularity`` (the profile's description as
    JSON, :meth:`vsi.Irregularity.describe`; ``""``: smooth), ``irregularity_seed`` (its
    random seed, -1: none) and ``approach_length`` (m)."""
    irr = guideway.irregularity
    desc = None if irr is None else irr.describe()
    return {"irregularity": "" if desc is None else json.dumps(desc, sort_keys=True),
            "irregularity_seed": _seed_of(desc), "approach_length": float(approach_length)}


def _seed_of(desc) -> int:
    """The first ``seed`` in a profile's description (a sum lists its parts), else -1."""
    if isinstance(desc, dict):
        if desc.get("seed") is not None:
            return int(desc["seed"])
        desc = list(desc.values())
    if isinstance(desc, list):
        for part in desc:
            seed = _seed_of(part)
            if seed >= 0:
                return seed
    return -1
