"""Running one batch of cases: each case is one ``vsi.simulate`` call whose outcome, failed or
not, becomes a row of data; an exception inside a case is caught and recorded as status
``error`` so that the rest of the batch still runs."""

from __future__ import annotations

import math
import time
import traceback

import numpy as np
import pandas as pd

from .cases import PARAMETER_COLUMNS, TRAIN_PARAMETER_COLUMNS, build_inputs
from .profiles import COLUMNS as PROFILE_COLUMNS

# Summary keys copied into cases.parquet, in this order, after the parameters and case_id.
RESULT_COLUMNS = ("status", "message", "exit_speed", "velocity_ratio_exit", "velocity_drop_pct",
                  "energy_to_structure", "energy_fraction", "impact_energy_loss",
                  "max_deflection", "daf", "max_contact_force_ratio", "min_contact_force_ratio",
                  "contact_lost", "energy_residual", "wall_time_s")
EXTRA_COLUMNS = ("entry_kinetic_energy", "min_speed", "max_speed", "traverse_time", "drive_work",
                 "drive_impulse_work", "dissipated_energy", "jump_work",
                 "kinetic_vehicle_exit", "work_external_exit",
                 "static_max_deflection", "f1_hz", "speed_parameter", "contact_lost_at",
                 "n_steps")
SPAN_COLUMNS = ("case_id", "span", "speed_at_span_end", "cumulative_velocity_drop_pct",
                "energy_to_structure_cumulative", "max_deflection_in_span")
FLOAT_RESULTS = tuple(c for c in (*RESULT_COLUMNS, *EXTRA_COLUMNS)
                      if c not in ("status", "message", "contact_lost", "n_steps"))
#: A train campaign's cases also carry the deck's response (``vsi.simulate`` with a Train)
#: and the largest sprung-mass acceleration of its blocks (NaN for a train without one).
DECK_COLUMNS = ("max_deck_acceleration", "max_acceleration_midspan", "max_deflection_midspan",
                "static_deflection_midspan", "daf_midspan", "f_c_hz", "dissipated_suspension",
                "max_sprung_acceleration")
DECK_SPAN_COLUMNS = ("max_deflection_midspan", "max_deflection_midspan_t",
                     "max_deflection_midspan_Y", "max_acceleration_midspan",
                     "max_acceleration_midspan_t", "max_acceleration_midspan_Y",
                     "static_deflection_midspan", "daf_midspan", "f1_hz", "f_c_hz")
BLOCK_COLUMNS = ("case_id", "block", "position", "model", "static_load",
                 "max_contact_force_ratio", "min_contact_force_ratio", "contact_lost_at",
                 "impact_energy_loss", "max_sprung_acceleration")


def downsample(history: pd.DataFrame, points_per_span: int) -> pd.DataFrame:
    """At most ``points_per_span`` rows of every span, evenly spaced in step index; the first
    and last row of each span are kept."""
    if history.empty:
        return history
    if "span" not in history:  # a train's history: evenly spaced over the whole crossing
        idx = np.unique(np.linspace(0, len(history) - 1, min(len(history), points_per_span))
                        .round().astype(np.int64))
        return history.iloc[idx].reset_index(drop=True)
    keep = []
    spans = history["span"].to_numpy()
    start = 0
    for stop in [*np.flatnonzero(np.diff(spans) != 0) + 1, len(spans)]:
        n = stop - start
        idx = np.unique(np.linspace(start, stop - 1, min(n, points_per_span)).round()
                        .astype(np.int64))
        keep.append(idx)
        start = stop
    return history.iloc[np.concatenate(keep)].reset_index(drop=True)


def _number(x) -> float:
    """A summary value as a float; ``None`` (undefined) as NaN."""
    return math.nan if x is None else float(x)


def run_case(case: dict, solver: dict, points_per_span: int):
    """``(row, spans, history, blocks)`` of one case; never raises for a failing simulation.

    A train campaign's case keeps ``points_per_span`` history rows per span of its guideway
    (spread over the whole crossing) and its ``blocks`` table; a vehicle's has no blocks."""
    import vsi

    trained = "train_spec" in case
    params = TRAIN_PARAMETER_COLUMNS if trained else PARAMETER_COLUMNS
    params = (*params, *PROFILE_COLUMNS) if "irregularity" in case else params
    row = {k: case[k] for k in (*params, "case_id")}
    blocks = pd.DataFrame(columns=list(BLOCK_COLUMNS[1:]))
    start = time.perf_counter()
    try:
        if case.get("train_error") or case.get("irregularity_error"):
            raise ValueError(case.get("train_error") or case["irregularity_error"])
        guideway, vehicle = build_inputs(case)
        result = vsi.simulate(guideway, vehicle, entry_speed=case["entry_speed"],
                              motion=case["motion"], **solver)
        s = result.summary
        row["status"], row["message"] = str(result.status), str(result.message)
        for k in FLOAT_RESULTS:
            if k != "wall_time_s":
                row[k] = _number(s.get(k))
        # the ledger's last row: the vehicle's kinetic energy after it left the guideway
        last = result.history.iloc[-1] if len(result.history) else {}
        for k, col in (("kinetic_vehicle_exit", "kinetic_vehicle"),
                       ("work_external_exit", "work_external")):
            row[k] = _number(last.get(col)) if result.status == "exited" else math.nan
        row["contact_lost"] = bool(s.get("contact_lost", False))
        row["n_steps"] = int(s.get("n_steps", len(result.history)))
        spans = result.spans.copy()
        if trained:
            for k in DECK_COLUMNS:
                row[k] = _number(s.get(k))
            blocks = result.blocks.copy()
            sprung = blocks["max_sprung_acceleration"].to_numpy(dtype=float)
            row["max_sprung_acceleration"] = (float(np.nanmax(sprung))
                                              if np.isfinite(sprung).any() else math.nan)
            history = downsample(result.history, points_per_span * int(case["n_spans"]))
        else:
            history = downsample(result.history, points_per_span)
    except Exception as exc:  # noqa: BLE001 - a failing case is data, not a crash
        row["status"] = "error"
        row["message"] = f"{type(exc).__name__}: {exc}"
        row["traceback"] = traceback.format_exc()
        for k in (*FLOAT_RESULTS, *(DECK_COLUMNS if trained else ())):
            row[k] = math.nan
        row["contact_lost"], row["n_steps"] = False, 0
        spans, history = pd.DataFrame(columns=list(SPAN_COLUMNS[1:])), pd.DataFrame()
    row["wall_time_s"] = time.perf_counter() - start
    spans.insert(0, "case_id", case["case_id"])
    blocks.insert(0, "case_id", case["case_id"])
    if not history.empty:
        history.insert(0, "case_id", case["case_id"])
    return row, spans, history, blocks


def cases_frame(rows: list[dict]) -> pd.DataFrame:
    """The cases table with its columns in the documented order and fixed dtypes."""
    trained = any("train" in r for r in rows)
    profiled = any("irregularity" in r for r in rows)
    params = TRAIN_PARAMETER_COLUMNS if trained else PARAMETER_COLUMNS
    params = (*params, *PROFILE_COLUMNS) if profiled else params
    deck = DECK_COLUMNS if trained else ()
    columns = [*params, "case_id", *RESULT_COLUMNS, *EXTRA_COLUMNS, *deck]
    df = pd.DataFrame([{c: r.get(c) for c in columns} for r in rows], columns=columns)
    for c in (*FLOAT_RESULTS, *deck):
        df[c] = df[c].astype("float64")
    df["contact_lost"] = df["contact_lost"].astype(bool)
    df["n_steps"] = df["n_steps"].astype("int64")
    if trained:
        for c in ("entry_speed", "speed_kmh", "train_length", "span_length", "EI", "EA",
                  "mass_per_length", "damping_ratio", "damping_f2"):
            df[c] = df[c].astype("float64")
        for c in ("n_spans", "n_axles", "resonance_order"):
            df[c] = df[c].astype("int64")
    if profiled:
        df["seed"] = df["seed"].astype("int64")
        df["irregularity"] = df["irregularity"].astype("object")
    return df


def blocks_frame(parts: list[pd.DataFrame]) -> pd.DataFrame:
    """All blocks rows (one per case and block), typed, in case and block order."""
    parts = [p for p in parts if len(p)]
    if not parts:
        return pd.DataFrame({c: pd.Series(dtype="float64") for c in BLOCK_COLUMNS}).astype(
            {"case_id": "object", "block": "int64", "model": "object"})
    df = pd.concat(parts, ignore_index=True)[list(BLOCK_COLUMNS)]
    df["block"] = df["block"].astype("int64")
    df["model"] = df["model"].astype("object")
    for c in BLOCK_COLUMNS[2:]:
        if c != "model":
            df[c] = df[c].astype("float64")
    return df.sort_values(["case_id", "block"], kind="stable").reset_index(drop=True)


def spans_frame(parts: list[pd.DataFrame]) -> pd.DataFrame:
    """All spans rows, typed, in case and span order."""
    parts = [p for p in parts if len(p)]
    if not parts:
        return pd.DataFrame({c: pd.Series(dtype="float64") for c in SPAN_COLUMNS})\
            .astype({"case_id": "object", "span": "int64"})
    df = pd.concat(parts, ignore_index=True)
    df = df[[*SPAN_COLUMNS, *[c for c in df.columns if c not in SPAN_COLUMNS]]]
    df["span"] = df["span"].astype("int64")
    for c in df.columns[2:]:
        df[c] = df[c].astype("float64")
    return df.sort_values(["case_id", "span"], kind="stable").reset_index(drop=True)


def run_batch(cases: list[dict], solver: dict, points_per_span: int, log=None,
              blocks: list | None = None):
    """Run every case of a batch; ``(cases, spans, histories)`` DataFrames. Each case's
    blocks table (train campaigns) is appended to ``blocks`` if given (``blocks_frame``
    joins them)."""
    rows, spans, histories = [], [], []
    for case in cases:
        row, sp, hist, bl = run_case(case, solver, points_per_span)
        if blocks is not None:
            blocks.append(bl)
        rows.append(row)
        spans.append(sp)
        if not hist.empty:
            histories.append(hist)
        if log is not None:
            log(f"{case['case_id']}: {row['status']} in {row['wall_time_s']:.2f} s"
                f" - {row['message']}" + (f"\n{row['traceback']}" if "traceback" in row else ""))
    history = pd.concat(histories, ignore_index=True) if histories else pd.DataFrame(
        {"case_id": pd.Series(dtype="object")})
    return cases_frame(rows), spans_frame(spans), history
