"""Cases of a campaign: the cartesian product of the sweep axes, their ids, cost and batches.

``case_id`` is ``c`` and the zero-padded index of the case in sweep order (the axes in the
order written, the last varying fastest), e.g. ``c0007``. Batches are a deterministic function
of the configuration: the cases, most expensive first (ties by index), each go to the least loaded
of ``ceil(n_cases / batch_size)`` batches ``b000, b001, ...`` (zero-padded to a common width)
that has room, so that every batch costs about the same.
"""

from __future__ import annotations

import heapq
import itertools
import math

import pandas as pd

VEHICLE_KEYS = ("model", "mass", "rotary_inertia", "wheel_radius", "offset",
                "force_x", "force_y", "torque")
GUIDEWAY_KEYS = ("layout", "span_length", "n_spans", "EI", "EA", "mass_per_length",
                 "damping_ratio")
PARAMETER_COLUMNS = ("motion", "entry_speed", *VEHICLE_KEYS, *GUIDEWAY_KEYS)
MAX_CASES = 100_000

# Measured with 16 elements per span (two jobs on a busy 2-core machine): about
# 0.2 s x n_spans^2, nearly independent of the speed and the stiffness (the number of steps
# grows with n_spans, the work of a step with the number of unknowns, and both with the
# elements per span). A batch job adds a fixed start-up (interpreter, imports, kernels).
SECONDS_PER_SPAN_SQUARED = 0.2
BATCH_STARTUP_S = 30.0


def case_table(config: dict) -> pd.DataFrame:
    """One row per case: every input parameter, then ``case_id``; in sweep order."""
    base = {"motion": config["motion"], "entry_speed": config["entry_speed"],
            **{k: config["vehicle"][k] for k in VEHICLE_KEYS},
            **{k: config["guideway"][k] for k in GUIDEWAY_KEYS}}
    axes = list(config["sweep"].items())
    rows = []
    for values in itertools.product(*(v for _, v in axes)):
        row = dict(base)
        row.update(zip((k for k, _ in axes), values))
        rows.append(row)
    width = max(4, len(str(len(rows) - 1)))
    df = pd.DataFrame(rows, columns=list(PARAMETER_COLUMNS))
    df["case_id"] = [f"c{i:0{width}d}" for i in range(len(df))]
    for k in ("entry_speed", "mass", "rotary_inertia", "wheel_radius", "offset", "force_x",
              "force_y", "torque", "span_length", "EI", "EA", "mass_per_length",
              "damping_ratio"):
        df[k] = df[k].astype("float64")
    df["n_spans"] = df["n_spans"].astype("int64")
    return df


def build_inputs(case: dict):
    """``(Guideway, Vehicle)`` of one case; raises ``ValueError`` on an invalid field."""
    from .. import Guideway, Vehicle

    guideway = Guideway(spans=[case["span_length"]] * int(case["n_spans"]), EI=case["EI"],
                        EA=case["EA"], mass_per_length=case["mass_per_length"],
                        layout=case["layout"], damping_ratio=case["damping_ratio"])
    vehicle = Vehicle(**{k: case[k] for k in VEHICLE_KEYS})
    return guideway, vehicle


def estimated_cost_s(cases: pd.DataFrame, elements_per_span: int = 16) -> pd.Series:
    """Estimated wall time of each case (s): ``0.2 s x (n_spans x elements_per_span / 16)^2``."""
    return SECONDS_PER_SPAN_SQUARED * (cases["n_spans"].astype(float) * elements_per_span / 16)**2


def assign_batches(cases: pd.DataFrame, batch_size: int) -> pd.Series:
    """Batch id of every case (aligned with ``cases``): the cases, most expensive first (ties
    by index), each go to the least loaded batch that has room."""
    n_batches = max(1, math.ceil(len(cases) / batch_size))
    cost = estimated_cost_s(cases).to_numpy()
    order = sorted(range(len(cases)), key=lambda i: (-cost[i], i))
    width = max(3, len(str(n_batches - 1)))
    room = [(0.0, k) for k in range(n_batches)]  # (load, batch) of the batches with room
    count, batch = [0] * n_batches, [""] * len(cases)
    for i in order:  # longest first, each to the least loaded batch with room
        load, k = heapq.heappop(room)
        count[k] += 1
        batch[i] = f"b{k:0{width}d}"
        if count[k] < batch_size:
            heapq.heappush(room, (load + cost[i], k))
    return pd.Series(batch, index=cases.index, name="batch")


def batches(config: dict) -> dict[str, list[dict]]:
    """``{batch_id: [case, ...]}`` in batch order, each batch's cases in case order."""
    cases = case_table(config)
    cases["batch"] = assign_batches(cases, config["batch_size"])
    out = {}
    for b in sorted(cases["batch"].unique()):
        part = cases[cases["batch"] == b].drop(columns="batch")
        out[b] = [{k: (v.item() if hasattr(v, "item") else v) for k, v in r.items()}
                  for r in part.to_dict("records")]
    return out


def batch_runtime_min(batch_cases: list[dict]) -> int:
    """Requested runtime of a batch job (minutes): twice the estimate, at least 10."""
    cost = float(estimated_cost_s(pd.DataFrame(batch_cases)).sum()) if batch_cases else 0.0
    return max(10, math.ceil(2.0 * (BATCH_STARTUP_S + cost) / 60.0))


def estimated_disk_bytes(config: dict, n_history_columns: int = 30) -> int:
    """Upper estimate of the bytes a campaign writes (uncompressed 8-byte values)."""
    cases = case_table(config)
    history_rows = int((cases["n_spans"] * (config["history_points_per_span"] + 1)).sum())
    span_rows = int(cases["n_spans"].sum())
    # batch parts and the collected dataset hold each row once each; figures and report ~2 MB
    return 2 * 8 * (history_rows * n_history_columns + span_rows * 6 + len(cases) * 50) \
        + 2_000_000
