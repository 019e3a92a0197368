"""Estimated wall time of a case: steps times the work of a step, plus a fixed part.

A step costs ``STEP_S + DOF_S x n_stepped`` (one banded solve and one banded product over the
stepped unknowns, plus Newton on the DOFs under the contact); the run takes, per span,

    steps = max(steps_per_element x elements_per_span, steps_per_period x f_ax x L / v0)

(the default step resolves the passage over an element and the lowest axial period, span by
span), or ``L / (v0 dt)`` for a given ``dt``. ``n_stepped`` is every unknown of a continuous
guideway but one span's on a chain of simply supported spans, whose spans left behind follow
in their modes. ``f_ax = sqrt(EA / A_p) / (4 L_ax)`` is the lowest axial frequency of a bar
fixed at one end, ``L_ax`` the whole guideway (continuous) or one span (chain).

A train (a case with ``n_axles``) is stepped from its first block ``approach_length`` before
the first span (solver option, default 0) until its last block has left,
``(approach_length + L_total + train_length) / (v0 dt)`` steps, each
``TRAIN_STEP_S + DOF_S x n_stepped + BLOCK_S x n_on`` (every block on the guideway loads it
and has its contact evaluated each step; Newton on the multipliers makes a block with inertia
``INERTIA_FACTOR`` times dearer, and its dense Jacobian adds ``INERTIA_PAIR_S x n_on^2``; a
block on the approach or departure costs nothing). ``n_on`` is the blocks on the guideway
on average over the travel, ``n_axles L_total / travel``; ``n_stepped``
every unknown of a continuous guideway, on a chain those of the spans under the train,
``min(n_spans, train_length / L + 1)``. Its step is ``1 / (40 f_c)`` for massless moving
forces under prescribed motion; for blocks with inertia the finest of ``1 / (40 f_c)``, the
axial rule above and ``train_steps_per_element`` (64) per element passage (a block with an
``offset``: ``steps_per_element``, as :func:`vsi.run.simulate.step_size`). The constants
were fitted to the default campaign's cases on the 2-core reference machine
(``benchmarks/campaign.py`` prints the measured costs next to these estimates).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

STEP_S = 3.0e-6  # s per step, whatever the size of the guideway
DOF_S = 22e-9  # s per step and stepped unknown
CASE_S = 0.005  # s per case: building the guideway, the history, the down-sampling
TRAIN_STEP_S = 5.0e-6  # s per step of a train, besides its unknowns and blocks
BLOCK_S = 0.2e-6  # s per step and block of a train of moving forces
INERTIA_FACTOR = 10.0  # a block with inertia (Newton on its multiplier) against a moving force
#: s per step and square of the blocks with inertia on the guideway: the dense Jacobian of
#: their multipliers and its rows (measured: HSLM-A1 as magnets at 300 km/h costs 6.7, 21 and
#: 387 us a step over 1, 3 and 30 spans of 20 m, with 2.4, 6.6 and 30 blocks on on average)
INERTIA_PAIR_S = 0.38e-6
FORCE_STEPS_PER_PERIOD = 40.0  # steps per period of the deck's cut-off f_c (moving forces)
#: Start-up of a batch job (interpreter, imports, loading the kernels), s; measured about 2 s.
BATCH_STARTUP_S = 2.0


def _option(solver: dict, key: str, default: float) -> float:
    value = solver.get(key)
    return float(default if value is None else value)


def estimated_cost_s(cases: pd.DataFrame, solver: dict | None = None) -> pd.Series:
    """Estimated wall time of every case (s), aligned with ``cases``."""
    solver = solver or {}
    n_el = _option(solver, "elements_per_span", 16)
    n = cases["n_spans"].to_numpy(dtype=float)
    L = cases["span_length"].to_numpy(dtype=float)
    v0 = cases["entry_speed"].to_numpy(dtype=float)
    chain = (cases["layout"] == "simply_supported").to_numpy() & (n > 1)
    if solver.get("dt"):
        steps_per_span = L / (v0 * float(solver["dt"]))
    else:
        c = np.sqrt(cases["EA"].to_numpy(dtype=float)
                    / cases["mass_per_length"].to_numpy(dtype=float))
        f_ax = c / (4.0 * np.where(chain, L, n * L))
        steps_per_span = np.maximum(_option(solver, "steps_per_element", 128.0) * n_el,
                                    _option(solver, "steps_per_period", 64.0) * f_ax * L / v0)
    unknowns = (5.0 * n_el + 3.0) * np.where(chain, 1.0, n)
    cost = CASE_S + n * steps_per_span * (STEP_S + DOF_S * unknowns)
    if "n_axles" in cases.columns:
        steps_per_m = steps_per_span / L
        if not solver.get("dt"):
            offset = cases["offset"].to_numpy(dtype=float) if "offset" in cases.columns else 0.0
            per_el = np.where(offset > 0.0, _option(solver, "steps_per_element", 128.0),
                              _option(solver, "train_steps_per_element", 64.0))
            steps_per_m = np.maximum(per_el * n_el / L,
                                     _option(solver, "steps_per_period", 64.0) * f_ax / v0)
        cost = _train_cost(cases, solver, n_el, steps_per_m)
    return pd.Series(cost, index=cases.index, name="estimated_cost_s")


def _train_cost(cases: pd.DataFrame, solver: dict, n_el: float,
                steps_per_m: np.ndarray) -> np.ndarray:
    """Estimated wall time (s) of every case of a train campaign; ``steps_per_m`` the steps
    per metre of a train with inertia by the resolution of the element passage and of the
    axial mode (the cut-off's is added here)."""
    from .railway import frequencies_of

    n = cases["n_spans"].to_numpy(dtype=float)
    L = cases["span_length"].to_numpy(dtype=float)
    v0 = cases["entry_speed"].to_numpy(dtype=float)
    axles = cases["n_axles"].to_numpy(dtype=float)
    travel = _option(solver, "approach_length", 0.0) + n * L \
        + np.nan_to_num(cases["train_length"].to_numpy(dtype=float))
    force = (cases["model"] == "force").to_numpy() & (cases["motion"] == "prescribed").to_numpy()
    if solver.get("dt"):
        steps = travel / (v0 * float(solver["dt"]))
    else:
        f_c = np.array([frequencies_of(c, int(n_el))[1] for c in cases.to_dict("records")])
        by_fc = travel * FORCE_STEPS_PER_PERIOD * f_c / v0
        steps = np.where(force, by_fc, np.maximum(by_fc, travel * steps_per_m))
    chain = (cases["layout"] == "simply_supported").to_numpy() & (n > 1)
    length = np.nan_to_num(cases["train_length"].to_numpy(dtype=float))
    stepped = np.where(chain, np.minimum(n, length / L + 1.0), n)
    on = axles * n * L / travel
    per_step = TRAIN_STEP_S + DOF_S * (5.0 * n_el + 3.0) * stepped \
        + np.where(force, BLOCK_S * on, BLOCK_S * INERTIA_FACTOR * on + INERTIA_PAIR_S * on**2)
    return CASE_S + steps * per_step


def batch_runtime_min(cost_s: float) -> int:
    """Runtime a batch job asks the scheduler for (minutes): twice the estimate, at least 10."""
    return max(10, math.ceil(2.0 * (BATCH_STARTUP_S + cost_s) / 60.0))
