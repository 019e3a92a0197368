"""``simulate``: one vehicle crossing one guideway, free or prescribed nominal motion.

This module turns the parameter objects into arrays (once per run), calls the jitted time
loop of :mod:`vsi.core.integrator`, and turns its arrays into a result. No physics here
beyond the choice of defaults and the book-keeping of the energy ledger.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pandas as pd

from . import _validate as check
from .core import integrator as core
from .core.free_spans import free_vibration
from .fem.assembly import Mesh, assemble
from .fem.modal import SpanModes, span_modes
from .fem.shape import CUBIC_SCALE, CUBIC_TABLE, QUINTIC_SCALE, QUINTIC_TABLE, evaluate
from .guideway import Guideway
from .modes import _frequencies
from .options import SolverOptions
from .result import STATUS_NAMES, SimulationResult
from .statics import max_static_deflection
from .vehicle import Vehicle

MOTIONS = ("free", "prescribed")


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
    vehicle : Vehicle
    entry_speed : float
        ``Ydot(0)`` (m/s), > 0. The guideway is at rest at ``t = 0``.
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
    if not isinstance(vehicle, Vehicle):
        raise ValueError(f"vehicle = {vehicle!r}: expected a vsi.Vehicle")
    v0 = check.real("entry_speed", entry_speed, low=0.0, low_open=True)
    motion = check.choice("motion", motion, MOTIONS)
    if vehicle.model == "force" and motion == "free":
        raise ValueError("motion = 'free': the massless 'force' model has no inertia of its "
                         "own; use motion='prescribed'")
    opts = SolverOptions.from_kwargs(**options)

    n_el = opts.elements_per_span
    mesh = _mesh(guideway, n_el)
    f1, f_ax = _lowest(guideway, n_el)
    L_total = guideway.length
    h_min = float(mesh.h.min())
    dt = opts.dt or min(1.0 / (opts.steps_per_period * f_ax),
                        h_min / (opts.steps_per_element * v0))
    t_max = opts.t_max or opts.time_limit_factor * L_total / v0
    max_steps = opts.max_steps or int(2.0 * t_max / dt) + 1000

    veh = _vehicle_vector(vehicle, opts)
    q_scale = _deflection_scale(guideway, vehicle)
    opt = np.zeros(core.N_OPT)
    opt[core.O_V0], opt[core.O_DT], opt[core.O_TMAX] = v0, dt, t_max
    opt[core.O_MAXSTEPS], opt[core.O_TOL] = max_steps, opts.newton_tol
    opt[core.O_MAXIT] = opts.newton_max_iter
    opt[core.O_STOPLOSS] = float(opts.stop_on_contact_loss)
    opt[core.O_PRESCRIBED] = float(motion == "prescribed")
    opt[core.O_QSCALE], opt[core.O_YSCALE] = q_scale, h_min
    a0, a1 = _rayleigh(guideway.damping_ratio, f1)
    H_mid, e_mid = _midspan_basis(mesh)
    capacity = int(min(max_steps, 1.5 * L_total / (v0 * dt))) + 64

    chain = guideway.layout == "simply_supported" and guideway.n_spans > 1
    modal = chain and opts.free_spans == "modal"
    span_dofs = mesh.span_dofs if modal else np.tile([0, mesh.n_dofs], (guideway.n_spans, 1))
    (hist, info, span_speed, span_energy, span_min_u2, span_impact, leave_row, q,
     vq) = core.integrate(
        mesh.span_start, mesh.span_end, mesh.h, mesh.el_dofs, n_el, span_dofs,
        QUINTIC_TABLE, QUINTIC_SCALE.astype(np.float64), CUBIC_TABLE,
        CUBIC_SCALE.astype(np.float64), _element_midpoint_values(mesh), e_mid, H_mid,
        mesh.M_band, mesh.K_band, a0, a1, veh, opt, capacity)

    nrow = int(info[core.I_NROWS])
    if modal:
        sm = _span_modes(guideway, n_el)
        low = free_vibration(hist, nrow, leave_row, mesh.span_dofs, sm.span_type, sm.Phi,
                             sm.w2, sm.P_eval, sm.P_mid, q, vq, mesh.M_band, a0, a1,
                             span_min_u2)
        info[core.I_MIN_U2] = min(info[core.I_MIN_U2], low)
        left = leave_row >= 0
        span_energy[left] = hist[leave_row[left], core.H_KB] + hist[leave_row[left], core.H_UB]
        if int(info[core.I_STATUS]) == core.EXITED:
            info[core.I_E_STRUCT] = hist[nrow - 1, core.H_KB] + hist[nrow - 1, core.H_UB]
    status = STATUS_NAMES.get(int(info[core.I_STATUS]), "diverged")
    history = _history(hist[:nrow], vehicle, v0)
    scale = max(vehicle.entry_kinetic_energy(v0), history["work_external"].abs().max(),
                history["drive_work"].abs().max(), 1e-300)
    history["energy_residual"] = history["energy_residual"] / scale
    static_max = _static_max(guideway, vehicle.force_y, n_el)
    summary = _summary(status, info, history, span_speed, span_min_u2, vehicle, v0, scale,
                       static_max, f1, guideway, dt, n_el)
    spans = pd.DataFrame({
        "span": np.arange(1, guideway.n_spans + 1),
        "speed_at_span_end": span_speed,
        "cumulative_velocity_drop_pct": 100.0 * (1.0 - span_speed / v0),
        "energy_to_structure_cumulative": span_energy,
        "max_deflection_in_span": -span_min_u2,
        "impact_energy_loss": span_impact,
    })
    return SimulationResult(status, _message(status, info, t_max, max_steps), summary,
                            history, spans)


def _vehicle_vector(vehicle: Vehicle, opts: SolverOptions) -> np.ndarray:
    veh = np.zeros(core.N_VEH)
    wheel = vehicle.model == "wheel"
    veh[core.V_M] = vehicle.mass
    veh[core.V_IY] = vehicle.rotary_inertia / vehicle.wheel_radius**2 if wheel else 0.0
    veh[core.V_TR] = vehicle.torque / vehicle.wheel_radius if wheel else 0.0
    veh[core.V_RBAR] = vehicle.offset
    veh[core.V_F1], veh[core.V_F2] = vehicle.force_x, vehicle.force_y
    veh[core.V_ALPHA] = 0.0 if vehicle.model == "magnet_c" else 1.0
    veh[core.V_BETA] = -vehicle.offset
    veh[core.V_SO] = 1.0 if opts.contact == "second_order" else 0.0
    veh[core.V_WHEEL] = 1.0 if wheel else 0.0
    return veh


def _deflection_scale(guideway: Guideway, vehicle: Vehicle) -> float:
    """Static deflection scale (m) that sets Newton's tolerance on ``q``."""
    L = max(guideway.spans)
    w = abs(vehicle.force_y) * L**3 / (48.0 * min(guideway.EI))
    w += abs(vehicle.force_x) * L / min(guideway.EA)
    w += abs(vehicle.force_x) * vehicle.offset * L**2 / min(guideway.EI)  # moment Rbar F1
    return max(w, 1e-9 * L)


def _rayleigh(zeta: float, f1: float) -> tuple[float, float]:
    """``C = a0 M + a1 K`` with ratio ``zeta`` at ``f1`` and at ``4 f1``."""
    if zeta == 0.0:
        return 0.0, 0.0
    w1, w2 = 2.0 * np.pi * f1, 8.0 * np.pi * f1
    return 2.0 * zeta * w1 * w2 / (w1 + w2), 2.0 * zeta / (w1 + w2)


def _element_midpoint_values(mesh: Mesh) -> np.ndarray:
    """Quintic shape functions at ``xi = 1/2`` for each span, shape ``(n_spans, 6)``."""
    return np.vstack([evaluate(QUINTIC_TABLE, QUINTIC_SCALE, [0.5], h, 0)[0] for h in mesh.h])


def _midspan_basis(mesh: Mesh) -> tuple[np.ndarray, int]:
    S_mid = 0.5 * (mesh.span_start[0] + mesh.span_end[0])
    j = min(int((S_mid - mesh.span_start[0]) / mesh.h[0]), mesh.n_el - 1)
    xi = (S_mid - mesh.span_start[0]) / mesh.h[0] - j
    return evaluate(QUINTIC_TABLE, QUINTIC_SCALE, [xi], mesh.h[0], 0)[0], j


def _node_values(mid: np.ndarray) -> np.ndarray:
    """Node values of midpoint quantities: the mean of the two steps around each node.

    ``mid[r]`` belongs to the step ending at row ``r`` (NaN after an impact or at the start).
    """
    nxt = np.append(mid[1:], np.nan)
    both = np.vstack([mid, nxt])
    count = np.isfinite(both).sum(axis=0)
    total = np.nansum(both, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def _acceleration(t: np.ndarray, v_mid: np.ndarray) -> np.ndarray:
    """``Yddot`` at the nodes from the midpoint velocities ``dY/dt`` of the steps around them."""
    dt = np.diff(t, prepend=np.nan)
    t_mid = t - 0.5 * dt
    a = np.full_like(t, np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        a[:-1] = (v_mid[1:] - v_mid[:-1]) / (t_mid[1:] - t_mid[:-1])
    return a


def _history(h: np.ndarray, vehicle: Vehicle, v0: float) -> pd.DataFrame:
    c = core
    E0 = vehicle.entry_kinetic_energy(v0)
    kin_v, kin_b, strain = h[:, c.H_KV], h[:, c.H_KB], h[:, c.H_UB]
    balance = (kin_v + kin_b + strain - h[:, c.H_WEXT] + h[:, c.H_JUMP] - h[:, c.H_WDRV]
               - h[:, c.H_WIMP] + h[:, c.H_DISS] + h[:, c.H_IMPACT] - E0)
    return pd.DataFrame({
        "t": h[:, c.H_T], "Y": h[:, c.H_Y], "Ydot": h[:, c.H_YDOT],
        "Yddot": _acceleration(h[:, c.H_T], h[:, c.H_VMID]),
        "span": h[:, c.H_SPAN].astype(np.int64),
        "u2_contact": h[:, c.H_U2C], "u1_contact": h[:, c.H_U1C],
        "contact_force_x": _node_values(h[:, c.H_FC1]),
        "contact_force_y": _node_values(h[:, c.H_FC2]),
        "midspan_u2": h[:, c.H_MID], "y1": h[:, c.H_Y1], "y2": h[:, c.H_Y2],
        "kinetic_vehicle": kin_v, "kinetic_structure": kin_b, "strain_energy": strain,
        "energy_structure": kin_b + strain, "work_external": h[:, c.H_WEXT],
        "drive_force": _node_values(h[:, c.H_P]), "drive_work": h[:, c.H_WDRV],
        "drive_impulse_work": h[:, c.H_WIMP], "dissipated_energy": h[:, c.H_DISS],
        "impact_energy_loss": h[:, c.H_IMPACT], "jump_work": h[:, c.H_JUMP],
        "energy_residual": balance, "numerical_dissipation": h[:, c.H_NUMDISS],
        "constraint_drift": h[:, c.H_DRIFT],
        "newton_iterations": h[:, c.H_ITER].astype(np.int64),
    })


def _summary(status, info, hist, span_speed, span_min_u2, vehicle, v0, scale, static_max,
             f1, guideway, dt, n_el) -> dict:
    c = core
    exited = status == "exited"
    on = hist.iloc[:-1] if exited else hist  # the last row of an exit is after the departure
    exit_speed = float(info[c.I_EXIT_SPEED]) if exited else math.nan
    e_struct = float(info[c.I_E_STRUCT]) if exited else math.nan
    ke0 = vehicle.entry_kinetic_energy(v0)
    max_defl = -float(info[c.I_MIN_U2])
    ratio = hist["contact_force_y"] / vehicle.force_y if vehicle.force_y != 0.0 else None
    ratio_ok = ratio is not None and ratio.notna().any()
    return {
        "status": status,
        "entry_speed": v0,
        "exit_speed": exit_speed,
        "velocity_ratio_exit": exit_speed / v0,
        "velocity_drop_pct": 100.0 * (1.0 - exit_speed / v0),
        "min_speed": float(on["Ydot"].min()),
        "max_speed": float(on["Ydot"].max()),
        "traverse_time": float(info[c.I_T]) if exited else math.nan,
        "span_exit_speeds": [float(x) for x in span_speed],
        "energy_to_structure": e_struct,
        "entry_kinetic_energy": ke0,
        "energy_fraction": e_struct / ke0 if ke0 > 0 else math.nan,
        "impact_energy_loss": float(hist["impact_energy_loss"].iloc[-1]),
        "jump_work": float(hist["jump_work"].iloc[-1]),
        "drive_work": float(hist["drive_work"].iloc[-1]),
        "drive_impulse_work": float(hist["drive_impulse_work"].iloc[-1]),
        "dissipated_energy": float(hist["dissipated_energy"].iloc[-1]),
        "energy_residual": float(np.abs(hist["energy_residual"]).max()),
        "energy_scale": scale,
        "constraint_drift": float(hist["constraint_drift"].max()),
        "numerical_dissipation": float(hist["numerical_dissipation"].iloc[-1]),
        "max_deflection": max_defl,
        "static_max_deflection": static_max,
        "daf": max_defl / static_max if static_max > 0 else math.nan,
        "f1_hz": f1,
        "speed_parameter": v0 / (2.0 * f1 * guideway.spans[0]),
        "max_contact_force_ratio": float(ratio.max()) if ratio_ok else math.nan,
        "min_contact_force_ratio": float(ratio.min()) if ratio_ok else math.nan,
        "contact_lost": bool(info[c.I_LOST] > 0.5),
        "contact_lost_at": float(info[c.I_LOST_AT]) if info[c.I_LOST] > 0.5 else None,
        "n_steps": int((hist["newton_iterations"] > 0).sum()),
        "dt": dt,
        "elements_per_span": n_el,
    }


def _message(status, info, t_max, max_steps) -> str:
    t, Y = info[core.I_T], info[core.I_Y]
    if status == "exited":
        return f"The contact point passed the end of the last span at t = {t:.6g} s."
    if status == "stalled":
        return f"The vehicle stalled (Ydot <= 0) on the guideway at Y = {Y:.6g} m, t = {t:.6g} s."
    if status == "time_limit":
        return (f"Time or step limit reached (t_max = {t_max:.6g} s, max_steps = {max_steps}) "
                f"at Y = {Y:.6g} m, t = {t:.6g} s.")
    if status == "contact_lost":
        return (f"Contact lost: the wheel's vertical contact force changed sign at "
                f"Y = {info[core.I_LOST_AT]:.6g} m; stopped as requested.")
    return (f"The step from t = {info[core.I_FAIL_T]:.6g} s failed (Newton did not converge or "
            f"values became non-finite) at Y = {Y:.6g} m.")
