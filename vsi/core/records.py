"""The kernels' typed entry and exit: what a run receives besides the structure's arrays,
and what it returns.

- :data:`BLOCK`, the table of building blocks: one row per block with named fields, shared
  by both kernels (a single vehicle is the table's one-row case);
- :class:`RunOptions`, the scalars of a run under their names and types;
- :class:`Crossing` and :class:`TrainCrossing`, the arrays a run returns.

numba compiles a ``NamedTuple`` of scalars as a struct passed by value (no reference
counts: it holds no array) and a structured array's field as a load at a fixed offset, so
neither costs a step anything against the unnamed vectors they replace. The records out are
built once, at the kernel's exit.
"""

from typing import NamedTuple

import numpy as np

#: One row per building block, the first block first (units as in :class:`vsi.Vehicle` and
#: :class:`vsi.Suspension`). The index of a field never appears in the code: it is read as
#: ``blocks[k].M``.
BLOCK = np.dtype([
    ("M", "f8"),      # M_k, the block's mass (kg)
    ("Iy", "f8"),     # I_k / R_k^2, the wheel's rotary inertia on the nominal motion (kg)
    ("TR", "f8"),     # T_k / R_k, the torque's force on the nominal motion (N)
    ("Rbar", "f8"),   # Rbar_k, offset of the centre of mass above the beam's centroid (m)
    ("F1", "f8"),     # F1_k, applied force along the guideway (N)
    ("F2", "f8"),     # F2_k, applied force across the guideway, < 0 down (N)
    ("alpha", "f8"),  # coefficient of u1 in g1: 0 for magnet_c, else 1 (1)
    ("beta", "f8"),   # coefficient of u2_S in g1: -Rbar_k (m)
    ("so", "f8"),     # 1 for the second-order contact functions, else 0 (one vehicle only)
    ("pos", "f8"),    # p_k, distance behind the first block's contact point (m)
    ("m_s", "f8"),    # m_k, sprung mass (kg); 0: unsprung
    ("k_s", "f8"),    # k_k, suspension stiffness (N/m)
    ("c_s", "f8"),    # c_k, suspension damping (N s/m)
    ("F_s", "f8"),    # Fs_k, applied force on the sprung mass, < 0 down (N)
    ("wheel", "?"),   # a wheel (its contact can be lost), else a magnet or a force
], align=True)


class RunOptions(NamedTuple):
    """The scalars of one run (built by :func:`vsi.run.kernel_input.run_options`)."""

    v0: float                   # Ydot at entry; the speed held under prescribed motion (m/s)
    dt: float                   # the nominal step on the first span (s)
    t_max: float                # the run stops at this time (s)
    max_steps: int              # ... or after this many steps
    newton_tol: float           # Newton's tolerance, relative to the scales below (1)
    newton_max_iter: int        # Newton's iterations at the most, per try of a step
    stop_on_contact_loss: bool  # end the run where a wheel's contact force changes sign
    prescribed: bool            # Ydot held at v0 (else Y is free)
    q_scale: float              # the structure's deflection scale of Newton's test (m)
    Y_scale: float              # the shortest element, the scale of positions (m)
    dt_axial: float             # the step the axial modes need (s)
    steps_per_element: float    # steps per element at a span's entry speed; 0: dt throughout
    load_scale: float           # the scale of the contact multipliers in Newton's test (N)
    n_el: int                   # elements per span
    Y0: float                   # Y at t = 0: minus the approach length (m; 0: on span 1)
    profiled: bool              # the track has a profile (the table prof of the train kernel)
    prof_s0: float              # the profile table's first cell's start (m)
    prof_ds: float              # the profile table's cell width (m)


class Crossing(NamedTuple):
    """What the one-vehicle kernel (:func:`vsi.core.integrator.integrate`) returns."""

    hist: np.ndarray         # (capacity, N_HIST) the history, info[I_NROWS] valid rows
    info: np.ndarray         # (N_INFO,) the run's end (layout I_*)
    span_speed: np.ndarray   # (n_spans,) Ydot as the contact point leaves each span (m/s)
    span_energy: np.ndarray  # (n_spans,) energy in the structure then (J)
    span_min_u2: np.ndarray  # (n_spans,) smallest u2 on each span, any time (m)
    span_impact: np.ndarray  # (n_spans,) Carnot loss at each span's end (J)
    leave_row: np.ndarray    # (n_spans,) the row recorded as each span was left, -1: not
    q: np.ndarray            # (n_dofs,) the final structural state; on a chain each span's
    vq: np.ndarray           # (n_dofs,) state as it was left (m, rad; m/s, rad/s)


class TrainCrossing(NamedTuple):
    """What the train kernel (:func:`vsi.core.train_integrator.integrate_train`) returns."""

    hist: np.ndarray         # (capacity, N_TH) the history, info[TI_NROWS] valid rows
    deck: np.ndarray         # (capacity, 2 n_spans) every midspan's u2, then acceleration
    forces: np.ndarray       # (capacity, 2 n_blocks) contact forces along, across (N)
    info: np.ndarray         # (N_TI,) the run's end (layout TI_*)
    span_speed: np.ndarray   # (n_spans,) Ydot as the first block leaves each span (m/s)
    span_energy: np.ndarray  # (n_spans,) energy in the structure then (J)
    span_min_u2: np.ndarray  # (n_spans,) smallest u2 on each span, any time (m)
    span_impact: np.ndarray  # (n_spans,) Carnot losses at each span's supports (J)
    span_peak: np.ndarray    # (n_spans, 6) peak deflection, t, Y; peak |acceleration|, t, Y
    span_rows: np.ndarray    # (n_spans, 2) rows as the first, the last block left it, -1: not
    state: np.ndarray        # (n_blocks, N_BS) the blocks' final state (layout S_*)
    q: np.ndarray            # (n_dofs,) the final structural state; on a chain each span
    vq: np.ndarray           # (n_dofs,) left behind as it was left (m, rad; m/s, rad/s)
