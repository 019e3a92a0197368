"""The tables and the summary of a run, from the arrays of either time loop.

Everything here is NumPy on a kernel's history array (one row per step). Both kernels'
histories begin with the same columns (``H_T .. H_ITER``, :mod:`vsi.core.layout`), and what
both report is written once: the summary's common keys (:func:`summary`, which
:func:`run_summary` and :func:`train_summary` complete), the span table's first columns
(:func:`span_table`), the node values and accelerations. The summary is computed from the
arrays directly; the columns, and the pandas ``DataFrame`` of
:attr:`vsi.SimulationResult.history` built from them, only when the history is first used,
because for a short run building them costs a good part of the run.
"""

from __future__ import annotations

import math

import numpy as np

from ..core import layout as core


def node_values(mid: np.ndarray) -> np.ndarray:
    """Node values of midpoint quantities: the mean of the two steps around each node, or
    the one that exists.

    ``mid[r]`` belongs to the step ending at row ``r`` (NaN after an impact or at the start).
    """
    nxt = np.empty_like(mid)
    nxt[:-1] = mid[1:]
    nxt[-1:] = np.nan
    with np.errstate(invalid="ignore"):
        mean = 0.5 * (mid + nxt)
    return np.where(np.isnan(mid), nxt, np.where(np.isnan(nxt), mid, mean))


def acceleration(t: np.ndarray, v_mid: np.ndarray) -> np.ndarray:
    """``Yddot`` at the nodes from the midpoint velocities ``dY/dt`` of the steps around them:
    the difference of the two over the time between the steps' midpoints."""
    a = np.full_like(t, np.nan)
    if len(t) > 2:
        t_mid = 0.5 * (t[1:] + t[:-1])  # midpoint of the step ending at row r (r >= 1)
        with np.errstate(invalid="ignore", divide="ignore"):
            a[1:-1] = (v_mid[2:] - v_mid[1:-1]) / (t_mid[1:] - t_mid[:-1])
    return a


def energy_residual(h: np.ndarray, E0: float) -> tuple[np.ndarray, float]:
    """The ledger's imbalance at every row of the kernel's rows ``h``, relative to the energy
    scale, and that scale: the larger of ``E0`` (the vehicle's entry kinetic energy) and the
    largest magnitude of the work done by the applied forces and by the drive."""
    c = core
    scale = max(E0, _nan_max(np.abs(h[:, c.H_WEXT])),
                _nan_max(np.abs(h[:, c.H_WDRV])), 1e-300)
    # a run whose energies left the floats (it ended diverged) has a NaN imbalance there
    with np.errstate(invalid="ignore", over="ignore"):
        balance = (h[:, c.H_KV] + h[:, c.H_KB] + h[:, c.H_UB] - h[:, c.H_WEXT] + h[:, c.H_JUMP]
                   - h[:, c.H_WDRV] - h[:, c.H_WIMP] + h[:, c.H_DISS] + h[:, c.H_IMPACT] - E0)
        return balance / scale, scale


def history_columns(h: np.ndarray, E0: float) -> dict[str, np.ndarray]:
    """The history's columns (name -> array, in order) from the kernel's rows ``h``; ``E0``
    is the vehicle's entry kinetic energy (:func:`energy_residual`)."""
    c = core
    kin_v, kin_b, strain = h[:, c.H_KV], h[:, c.H_KB], h[:, c.H_UB]
    residual, _ = energy_residual(h, E0)
    return {
        "t": h[:, c.H_T], "Y": h[:, c.H_Y], "Ydot": h[:, c.H_YDOT],
        "Yddot": acceleration(h[:, c.H_T], h[:, c.H_VMID]),
        "span": h[:, c.H_SPAN].astype(np.int64),
        "u2_contact": h[:, c.H_U2C], "u1_contact": h[:, c.H_U1C],
        "contact_force_x": node_values(h[:, c.H_FC1]),
        "contact_force_y": node_values(h[:, c.H_FC2]),
        "midspan_u2": h[:, c.H_MID], "y1": h[:, c.H_Y1], "y2": h[:, c.H_Y2],
        "kinetic_vehicle": kin_v, "kinetic_structure": kin_b, "strain_energy": strain,
        "energy_structure": kin_b + strain, "work_external": h[:, c.H_WEXT],
        "drive_force": node_values(h[:, c.H_P]), "drive_work": h[:, c.H_WDRV],
        "drive_impulse_work": h[:, c.H_WIMP], "dissipated_energy": h[:, c.H_DISS],
        "impact_energy_loss": h[:, c.H_IMPACT], "jump_work": h[:, c.H_JUMP],
        "energy_residual": residual, "numerical_dissipation": h[:, c.H_NUMDISS],
        "constraint_drift": h[:, c.H_DRIFT],
        "newton_iterations": h[:, c.H_ITER].astype(np.int64),
    }


def summary(status: str, v0: float, E0: float, last: np.ndarray, *, exit_speed: float,
            e_struct: float, traverse_time: float, speed_on: np.ndarray,
            span_speed: np.ndarray, residual: np.ndarray, scale: float, drift: float,
            max_deflection: float, static_max: float, daf: float, f1: float, guideway,
            force_ratio: tuple[float, float], lost_at: float | None, n_steps: int, dt: float,
            n_el: int, dissipated_suspension: float | None = None) -> dict:
    """The keys every run's summary has (units in ``vsi.UNITS``), in order: ``last`` is the
    kernel's last history row (its common columns, the ledger's totals), ``E0`` the entry
    kinetic energy, ``speed_on`` the speeds while on the guideway, ``force_ratio`` the largest
    and smallest contact force over the static load (NaN: none), ``lost_at`` where contact was
    first lost (None: never). ``dissipated_suspension`` follows ``dissipated_energy`` where
    given (a train's suspensions)."""
    c = core
    out = {
        "status": status,
        "entry_speed": v0,
        "exit_speed": exit_speed,
        "velocity_ratio_exit": exit_speed / v0,
        "velocity_drop_pct": 100.0 * (1.0 - exit_speed / v0),
        "min_speed": _nan_min(speed_on),
        "max_speed": _nan_max(speed_on),
        "traverse_time": traverse_time,
        "span_exit_speeds": [float(x) for x in span_speed],
        "energy_to_structure": e_struct,
        "entry_kinetic_energy": E0,
        "energy_fraction": e_struct / E0 if E0 > 0 else math.nan,
        "impact_energy_loss": float(last[c.H_IMPACT]),
        "jump_work": float(last[c.H_JUMP]),
        "drive_work": float(last[c.H_WDRV]),
        "drive_impulse_work": float(last[c.H_WIMP]),
        "dissipated_energy": float(last[c.H_DISS]),
    }
    if dissipated_suspension is not None:
        out["dissipated_suspension"] = dissipated_suspension
    out.update({
        "energy_residual": _nan_max(np.abs(residual)),
        "energy_scale": scale,
        "constraint_drift": drift,
        "numerical_dissipation": float(last[c.H_NUMDISS]),
        "max_deflection": max_deflection,
        "static_max_deflection": static_max,
        "daf": daf,
        "f1_hz": f1,
        "speed_parameter": v0 / (2.0 * f1 * guideway.spans[0]),
        "max_contact_force_ratio": force_ratio[0],
        "min_contact_force_ratio": force_ratio[1],
        "contact_lost": lost_at is not None,
        "contact_lost_at": lost_at,
        "n_steps": n_steps,
        "dt": dt,
        "elements_per_span": n_el,
    })
    return out


def run_summary(status, info, h, span_speed, vehicle, v0, static_max, f1, guideway, dt,
                n_el) -> dict:
    """The summary of a one-vehicle run (:func:`summary`) from the kernel's rows ``h``: the
    values the history's columns (:func:`history_columns`) would give."""
    c = core
    exited = status == "exited"
    n_on = len(h) - 1 if exited else len(h)  # an exit's last row is departed
    ke0 = vehicle.entry_kinetic_energy(v0)
    max_defl = -float(info[c.I_MIN_U2])
    residual, scale = energy_residual(h, ke0)
    ratio = node_values(h[:, c.H_FC2]) / vehicle.force_y if vehicle.force_y != 0.0 else None
    ratio_ok = ratio is not None and bool(np.isfinite(ratio).any())
    return summary(
        status, v0, ke0, h[-1],
        exit_speed=float(info[c.I_EXIT_SPEED]) if exited else math.nan,
        e_struct=float(info[c.I_E_STRUCT]) if exited else math.nan,
        traverse_time=float(info[c.I_T]) if exited else math.nan,
        speed_on=h[:n_on, c.H_YDOT], span_speed=span_speed, residual=residual, scale=scale,
        drift=_nan_max(h[:, c.H_DRIFT]), max_deflection=max_defl, static_max=static_max,
        daf=max_defl / static_max if static_max > 0 else math.nan, f1=f1, guideway=guideway,
        force_ratio=((_nan_max(ratio), _nan_min(ratio)) if ratio_ok
                     else (math.nan, math.nan)),
        lost_at=float(info[c.I_LOST_AT]) if info[c.I_LOST] > 0.5 else None,
        n_steps=int((h[:, c.H_ITER] > 0).sum()), dt=dt, n_el=n_el)


def span_table(n_spans: int, v0: float, span_speed, span_energy, span_min_u2,
               span_impact) -> dict:
    """The span table's columns every run has, one row per span (``vsi.UNITS``): the speed
    as the contact point (a train's first block) leaves the span, the velocity drop and the
    energy in the structure then, the largest deflection in the span and the impact losses
    at its end."""
    return {
        "span": np.arange(1, n_spans + 1),
        "speed_at_span_end": span_speed,
        "cumulative_velocity_drop_pct": 100.0 * (1.0 - span_speed / v0),
        "energy_to_structure_cumulative": span_energy,
        "max_deflection_in_span": -span_min_u2,
        "impact_energy_loss": span_impact,
    }


# --- trains: the history, span, block and force tables and the summary ------------------

def energy_balance(th: np.ndarray, E0: float) -> tuple[np.ndarray, float]:
    """The ledger's imbalance at every row, relative to the energy scale (the larger of the
    entry kinetic energy ``E0`` and the largest work of the applied forces or the drive),
    and that scale. The entry state's energy (the suspensions' springs included) is row 0's."""
    scale = max(E0, _nan_max(np.abs(th[:, core.TH_WEXT])), _nan_max(np.abs(th[:, core.TH_WDRV])),
                1e-300)
    # a run whose energies left the floats (it ended diverged) has a NaN imbalance there
    with np.errstate(invalid="ignore", over="ignore"):
        e = (th[:, core.TH_KV] + th[:, core.TH_KS] + th[:, core.TH_US] + th[:, core.TH_KB]
             + th[:, core.TH_UB])
        balance = (e - th[:, core.TH_WEXT] + th[:, core.TH_JUMP] - th[:, core.TH_WDRV]
                   - th[:, core.TH_WIMP] + th[:, core.TH_DISS] + th[:, core.TH_DISSS]
                   + th[:, core.TH_IMPACT] - e[0])
        return balance / scale, scale


def train_history(th: np.ndarray, sh: np.ndarray, E0: float, n_spans: int) -> dict:
    """The history's columns (name -> array): one row per step, two at a change of a block's
    kinematics. ``midspan_u2_<s>`` and ``midspan_acceleration_<s>`` (the acceleration up to
    the cut-off over the step ending at the row) for every span ``s`` from 1."""
    residual, _ = energy_balance(th, E0)
    kin_b, strain = th[:, core.TH_KB], th[:, core.TH_UB]
    cols = {
        "t": th[:, core.TH_T], "Y": th[:, core.TH_Y], "Ydot": th[:, core.TH_YDOT],
        "Yddot": acceleration(th[:, core.TH_T], th[:, core.TH_VMID]),
        "blocks_on_guideway": th[:, core.TH_NON].astype(np.int64),
        "midspan_u2": sh[:, 0],
        "kinetic_vehicle": th[:, core.TH_KV], "kinetic_sprung": th[:, core.TH_KS],
        "spring_energy": th[:, core.TH_US],
        "kinetic_structure": kin_b, "strain_energy": strain, "energy_structure": kin_b + strain,
        "work_external": th[:, core.TH_WEXT],
        "drive_force": node_values(th[:, core.TH_P]), "drive_work": th[:, core.TH_WDRV],
        "drive_impulse_work": th[:, core.TH_WIMP], "dissipated_energy": th[:, core.TH_DISS],
        "dissipated_suspension": th[:, core.TH_DISSS],
        "impact_energy_loss": th[:, core.TH_IMPACT], "jump_work": th[:, core.TH_JUMP],
        "energy_residual": residual, "numerical_dissipation": th[:, core.TH_NUMDISS],
        "newton_iterations": th[:, core.TH_ITER].astype(np.int64),
    }
    for s in range(n_spans):
        cols[f"midspan_u2_{s + 1}"] = sh[:, s]
        cols[f"midspan_acceleration_{s + 1}"] = sh[:, n_spans + s]
    return cols


def force_table(th: np.ndarray, bh: np.ndarray, n_blocks: int, positions=None,
                profile=None) -> dict:
    """Every block's contact forces in long format (``t``, ``block`` from 1,
    ``contact_force_x``, ``contact_force_y``, N): node values, rows where the block is on the
    guideway; and ``profile_elevation`` (m), the track's profile under the block's contact
    point ``Y - p_k`` (``positions``), as the kernel saw it (``profile``: its table
    ``(s0, ds, coef)``, :mod:`vsi.core.profile`; 0 on a smooth track)."""
    t = th[:, core.TH_T]
    parts = {"t": [], "block": [], "contact_force_x": [], "contact_force_y": [],
             "profile_elevation": []}
    for k in range(n_blocks):
        fx, fy = node_values(bh[:, k]), node_values(bh[:, n_blocks + k])
        on = np.isfinite(fy)
        parts["t"].append(t[on])
        parts["block"].append(np.full(int(on.sum()), k + 1, dtype=np.int64))
        parts["contact_force_x"].append(fx[on])
        parts["contact_force_y"].append(fy[on])
        if profile is None:
            parts["profile_elevation"].append(np.zeros(int(on.sum())))
        else:
            from ..irregularity import table_elevation

            S = th[on, core.TH_Y] - positions[k]
            parts["profile_elevation"].append(table_elevation(S, *profile))
    return {key: np.concatenate(v) if v else np.zeros(0) for key, v in parts.items()}


def train_span_table(guideway, span_speed, span_energy, span_min_u2, span_impact, span_peak,
                     static_mid, deck, v0) -> dict:
    """A train's span table: the columns of :func:`span_table`, then the deck's response at
    midspan (EN 1991-2 Sec. 6.4.6)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        daf = np.where(static_mid > 0.0, span_peak[:, 0] / static_mid, np.nan)
    return {
        **span_table(guideway.n_spans, v0, span_speed, span_energy, span_min_u2, span_impact),
        "max_deflection_midspan": span_peak[:, 0],
        "max_deflection_midspan_t": span_peak[:, 1],
        "max_deflection_midspan_Y": span_peak[:, 2],
        "max_acceleration_midspan": span_peak[:, 3],
        "max_acceleration_midspan_t": span_peak[:, 4],
        "max_acceleration_midspan_Y": span_peak[:, 5],
        "static_deflection_midspan": static_mid,
        "daf_midspan": daf,
        "f1_hz": deck.f1,
        "f_c_hz": deck.f_c,
    }


def block_table(train, bh: np.ndarray, st: np.ndarray) -> dict:
    """One row per block: position, model, static load, extreme vertical contact-force ratios
    (over the block's whole static load), where a wheel lost contact, the Carnot losses booked
    to it and the largest ``|zddot|`` of its sprung mass (NaN where unsprung)."""
    n = train.n_blocks
    static = train.static_loads
    ratio_max, ratio_min = np.full(n, np.nan), np.full(n, np.nan)
    for k in range(n):
        on = np.flatnonzero(np.isfinite(bh[:, n + k]))
        if static[k] != 0.0 and len(on):
            # the rows from the block's arrival to its departure (NaN off the guideway)
            r = node_values(bh[on[0]:on[-1] + 1, n + k]) / static[k]
            ratio_max[k], ratio_min[k] = _nan_max(r), _nan_min(r)
    sprung = np.array([s is not None for s in train.suspensions])
    return {
        "block": np.arange(1, n + 1),
        "position": np.asarray(train.positions, dtype=float),
        "model": np.array([v.model for v in train.vehicles], dtype=object),
        "static_load": static,
        "max_contact_force_ratio": ratio_max,
        "min_contact_force_ratio": ratio_min,
        "contact_lost_at": st[:, core.S_LOST].copy(),
        "impact_energy_loss": st[:, core.S_IMP].copy(),
        "max_sprung_acceleration": np.where(sprung, st[:, core.S_AZ], np.nan),
    }


def train_summary(status, info, th, train, v0, span_speed, spans, blocks, f1, guideway, dt,
                  n_el, E0, exited) -> dict:
    """The summary of a train's run: the keys of every run (:func:`summary`) for the train as
    a whole, then ``n_blocks`` and the deck's maxima over the spans."""
    residual, scale = energy_balance(th, E0)
    lost = blocks["contact_lost_at"]
    lost_any = bool(np.isfinite(lost).any())
    static_max = _nan_max(spans["static_deflection_midspan"])
    out = summary(
        status, v0, E0, th[-1],
        exit_speed=float(info[core.TI_EXIT_SPEED]) if exited else math.nan,
        e_struct=float(info[core.TI_E_STRUCT]) if exited else math.nan,
        traverse_time=float(info[core.TI_T]) if exited else math.nan,
        speed_on=th[th[:, core.TH_NON] > 0, core.TH_YDOT], span_speed=span_speed,
        residual=residual, scale=scale, drift=math.nan,
        max_deflection=-float(info[core.TI_MIN_U2]), static_max=static_max,
        daf=_nan_max(spans["daf_midspan"]), f1=f1, guideway=guideway,
        force_ratio=(_nan_max(blocks["max_contact_force_ratio"]),
                     _nan_min(blocks["min_contact_force_ratio"])),
        lost_at=float(_nan_min(lost)) if lost_any else None,
        n_steps=int(info[core.TI_NSTEPS]), dt=dt, n_el=n_el,
        dissipated_suspension=float(th[-1, core.TH_DISSS]))
    out.update({
        "n_blocks": train.n_blocks,
        "max_deflection_midspan": _nan_max(spans["max_deflection_midspan"]),
        "max_acceleration_midspan": _nan_max(spans["max_acceleration_midspan"]),
        "max_deck_acceleration": _nan_max(spans["max_acceleration_midspan"]),
        "static_deflection_midspan": static_max,
        "daf_midspan": _nan_max(spans["daf_midspan"]),
        "f_c_hz": float(spans["f_c_hz"][0]),
    })
    return out


def _nan_max(x: np.ndarray) -> float:
    """pandas' skip-NaN maximum: NaN only where every value is NaN (``fmax`` ignores NaN,
    in one pass without copies)."""
    return float(np.fmax.reduce(x)) if len(x) else math.nan


def _nan_min(x: np.ndarray) -> float:
    """pandas' skip-NaN minimum (see :func:`_nan_max`)."""
    return float(np.fmin.reduce(x)) if len(x) else math.nan
