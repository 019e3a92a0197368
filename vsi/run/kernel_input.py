"""The parameter objects turned into the kernels' typed entry (:mod:`vsi.core.records`).

One function per record, shared by both kernels: :func:`block_table` (a vehicle is a train's
one-block case) and :func:`run_options`. No physics here.
"""

from __future__ import annotations

import numpy as np

from ..core.records import BLOCK, RunOptions
from ..train import Train


def block_table(train: Train, second_order: bool = False) -> np.ndarray:
    """The kernel's table of blocks, shape ``(n_blocks,)`` of :data:`vsi.core.records.BLOCK`.

    ``second_order``: the contact functions' second-order terms (one vehicle only; the train
    kernel uses the linear ones).
    """
    bp = np.zeros(train.n_blocks, dtype=BLOCK)
    for k, (v, s, p) in enumerate(zip(train.vehicles, train.suspensions, train.positions)):
        wheel = v.model == "wheel"
        b = bp[k]
        b["M"] = v.mass
        b["Iy"] = v.rotary_inertia / v.wheel_radius**2 if wheel else 0.0
        b["TR"] = v.torque / v.wheel_radius if wheel else 0.0
        b["Rbar"] = v.offset
        b["F1"], b["F2"] = v.force_x, v.force_y
        b["alpha"] = 0.0 if v.model == "magnet_c" else 1.0
        b["beta"] = -v.offset
        b["so"] = 1.0 if second_order else 0.0
        b["pos"] = p
        if s is not None:
            b["m_s"], b["k_s"] = s.mass, s.stiffness
            b["c_s"], b["F_s"] = s.damping, s.force_y
        b["wheel"] = wheel
    return bp


def run_options(*, v0, dt, t_max, max_steps, newton_tol, newton_max_iter,
                stop_on_contact_loss, prescribed, q_scale, Y_scale, dt_axial,
                steps_per_element, load_scale=0.0, n_el=0, Y0=0.0, profile=None) -> RunOptions:
    """:class:`vsi.core.records.RunOptions` with every field cast to its type, so that every
    run compiles to (and loads) the same kernel. ``profile``: ``(s0, ds, coef)`` of the
    track profile's table (:mod:`vsi.core.profile`; the kernel takes ``coef`` itself), None
    on a smooth track."""
    s0, ds = (0.0, 1.0) if profile is None else (profile[0], profile[1])
    return RunOptions(float(v0), float(dt), float(t_max), int(max_steps), float(newton_tol),
                      int(newton_max_iter), bool(stop_on_contact_loss), bool(prescribed),
                      float(q_scale), float(Y_scale), float(dt_axial),
                      float(steps_per_element), float(load_scale), int(n_el), float(Y0),
                      profile is not None, float(s0), float(ds))
