"""Cases of a campaign: the cartesian product of the sweep axes, their ids, twins and batches.

``case_id`` is ``c`` and the zero-padded index of the case in sweep order (the axes in the
order written, the last varying fastest), e.g. ``c0007``. Batches are a deterministic function
of the configuration (never of the cores a run gets, so that a campaign can be resumed
anywhere): there are as many as it takes for every batch to hold at most ``batch_size`` cases
and about ``batch_work_s`` seconds of estimated work (``vsi.campaign.cost``), and at least
``min_batches``; the cases, most expensive first (ties by index), each go to the least loaded
batch ``b000, b001, ...`` (zero-padded to a common width) that has room, so that every batch
costs about the same.
"""

from __future__ import annotations

import heapq
import itertools
import json
import math

import pandas as pd

from . import profiles, railway
from .cost import batch_runtime_min as _runtime_min
from .cost import estimated_cost_s

VEHICLE_KEYS = ("model", "mass", "rotary_inertia", "wheel_radius", "offset",
                "force_x", "force_y", "torque")
GUIDEWAY_KEYS = ("layout", "span_length", "n_spans", "EI", "EA", "mass_per_length",
                 "damping_ratio")
PARAMETER_COLUMNS = ("motion", "entry_speed", *VEHICLE_KEYS, *GUIDEWAY_KEYS)
#: The parameters of a train campaign's case (``vsi.campaign.railway``).
TRAIN_PARAMETER_COLUMNS = ("motion", "entry_speed", "speed_kmh", "resonance_order", "train",
                           "model", "n_axles", "train_length", *GUIDEWAY_KEYS, "damping_f2")
MAX_CASES = 100_000


def reference(config: dict) -> dict:
    """The reference value of every sweep axis: the middle entry of its list (the value the
    other axes are held at in a figure that sweeps one)."""
    return {k: v[len(v) // 2] for k, v in config["sweep"].items()}


def parameter_columns(cases: pd.DataFrame) -> tuple[str, ...]:
    """The parameter columns of a case table (a vehicle's or a train's campaign; with a
    track profile, its ``seed`` and ``irregularity``)."""
    out = TRAIN_PARAMETER_COLUMNS if "train" in cases.columns else PARAMETER_COLUMNS
    return (*out, *profiles.COLUMNS) if "irregularity" in cases.columns else out


def case_table(config: dict) -> pd.DataFrame:
    """One row per case: every input parameter, then ``case_id``; in sweep order."""
    if railway.is_train_campaign(config):
        return train_case_table(config)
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


def train_case_table(config: dict) -> pd.DataFrame:
    """The cases of a train campaign: the product of the sweep axes (``train`` a spec or a
    list of them), then, fastest, the speeds: ``speeds_kmh`` with each train's resonance
    speeds on the case's guideway (``vsi.campaign.railway.speeds``), or ``entry_speed``.
    With a track profile the seed is an axis (where ``sweep.seed`` is written, else the
    last), whose values ``smooth_reference`` opens with a smooth-track case
    (``vsi.campaign.profiles``)."""
    g = config["guideway"]
    n_el = int((config.get("solver") or {}).get("elements_per_span") or 16)
    kmh = config.get("speeds_kmh")
    axes = [(k, v) for k, v in config["sweep"].items() if not (kmh and k == "entry_speed")]
    profiled = profiles.has_profile(config)
    if profiled:
        track = ("seed", profiles.track_values(config))
        axes = [track if k == "seed" else (k, v) for k, v in axes]
        axes += [] if "seed" in config["sweep"] else [track]
    base = {"motion": config["motion"], "entry_speed": config["entry_speed"],
            "train": config["train"], "model": None,
            **{k: g[k] for k in GUIDEWAY_KEYS}, "damping_f2": g.get("damping_f2")}
    rows = []
    for values in itertools.product(*(v for _, v in axes)):
        row = dict(base)
        row.update(zip((k for k, _ in axes), values))
        spec = railway.spec_of(row["train"], row["model"])
        if row["damping_ratio"] == "eurocode":
            row["damping_ratio"] = railway.eurocode_damping(
                float(row["span_length"]), g["deck"], bool(g["additional_damping"]))
        f1 = f_c = None
        if kmh or row["damping_f2"] == "cutoff":
            f1, f_c = railway.frequencies_of(row, n_el)
        if row["damping_f2"] == "cutoff":
            row["damping_f2"] = f_c
        try:
            train = railway.build_train(json.dumps(spec, sort_keys=True))
            row.update(train=railway.train_label(spec, train), n_axles=train.n_blocks,
                       train_length=train.length, model=railway.block_model(train))
        except (ValueError, TypeError, OSError) as exc:
            row.update(train=str(row["train"]), n_axles=0, train_length=math.nan,
                       train_error=f"{type(exc).__name__}: {exc}")
        row["train_spec"] = json.dumps(spec, sort_keys=True)
        if profiled:
            _set_profile(row, config["irregularity"])
        if kmh:
            D = None if "train_error" in row else railway.coach_length(spec)
            for v, order in railway.speeds(kmh, f1, D, config["resonances"]):
                rows.append({**row, "entry_speed": v / railway.KMH, "speed_kmh": v,
                             "resonance_order": order})
        else:
            rows.append({**row, "speed_kmh": row["entry_speed"] * railway.KMH,
                         "resonance_order": 0})
    width = max(4, len(str(len(rows) - 1)))
    extra = [c for c in ("train_spec", "train_error", "irregularity_spec",
                         "irregularity_error") if any(c in r for r in rows)]
    params = [*TRAIN_PARAMETER_COLUMNS, *(profiles.COLUMNS if profiled else ())]
    df = pd.DataFrame(rows, columns=[*params, *extra])
    df["case_id"] = [f"c{i:0{width}d}" for i in range(len(df))]
    for k in ("entry_speed", "speed_kmh", "train_length", "span_length", "EI", "EA",
              "mass_per_length", "damping_ratio", "damping_f2"):
        df[k] = df[k].astype("float64")
    for k in ("n_spans", "n_axles", "resonance_order", *(("seed",) if profiled else ())):
        df[k] = df[k].astype("int64")
    return df


def _set_profile(row: dict, entry) -> None:
    """A train case's ``seed``, ``irregularity`` (the profile's description) and
    ``irregularity_spec`` (what builds it), from its track value in ``row["seed"]`` (None:
    the smooth reference); ``irregularity_error`` where the profile cannot be built."""
    if row["seed"] is None:
        row.update(seed=profiles.NO_SEED, irregularity=profiles.SMOOTH, irregularity_spec="")
        return
    row["irregularity_spec"] = profiles.case_spec(entry, row["seed"])
    try:
        row["irregularity"] = profiles.description(_profile(row))
    except ValueError as exc:
        row.update(irregularity=profiles.SMOOTH, irregularity_error=str(exc))


def _profile(case: dict):
    """The ``vsi.Irregularity`` of a case (its smooth guideway for dipped joints)."""
    spec = case["irregularity_spec"]
    joints = any(t["kind"] == "dipped_joints" for t in json.loads(spec))
    return profiles.build(spec, smooth_guideway(case) if joints else None)


def smooth_guideway(case: dict):
    """The ``vsi.Guideway`` of a case, without its track profile."""
    from .. import Guideway

    f2 = case.get("damping_f2")
    return Guideway(spans=[case["span_length"]] * int(case["n_spans"]), EI=case["EI"],
                    EA=case["EA"], mass_per_length=case["mass_per_length"],
                    layout=case["layout"], damping_ratio=case["damping_ratio"],
                    **({} if f2 is None or (isinstance(f2, float) and math.isnan(f2))
                       else {"damping_f2": f2}))


def build_inputs(case: dict):
    """``(Guideway, Vehicle)`` of one case, or ``(Guideway, Train)`` of a train campaign's
    (with the case's track profile, if any); raises ``ValueError`` on an invalid field."""
    import dataclasses

    from .. import Vehicle

    guideway = smooth_guideway(case)
    if case.get("irregularity_spec"):
        if "irregularity" not in {f.name for f in dataclasses.fields(guideway)}:
            raise ValueError("irregularity: this version of vsi.Guideway takes no track "
                             "profile")
        guideway = dataclasses.replace(guideway, irregularity=_profile(case))
    if "train_spec" in case:
        return guideway, railway.build_train(case["train_spec"])
    vehicle = Vehicle(**{k: case[k] for k in VEHICLE_KEYS})
    return guideway, vehicle


def n_batches(cases: pd.DataFrame, config: dict) -> int:
    """How many batches: enough for ``batch_size`` and ``batch_work_s``, at least
    ``min_batches`` (never more than there are cases)."""
    if len(cases) == 0:
        return 1
    work = float(estimated_cost_s(cases, config.get("solver")).sum())
    n = max(math.ceil(len(cases) / config["batch_size"]),
            math.ceil(work / config["batch_work_s"]), config["min_batches"])
    return max(1, min(n, len(cases)))


def assign_batches(cases: pd.DataFrame, batch_size: int, n_batches: int | None = None,
                   solver: dict | None = None) -> pd.Series:
    """Batch id of every case (aligned with ``cases``): the cases, most expensive first (ties
    by index), each go to the least loaded of ``n_batches`` batches (default
    ``ceil(n_cases / batch_size)``) that has room for another case."""
    if n_batches is None:
        n_batches = max(1, math.ceil(len(cases) / batch_size))
    cost = estimated_cost_s(cases, solver).to_numpy()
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
    cases["batch"] = assign_batches(cases, config["batch_size"], n_batches(cases, config),
                                    config.get("solver"))
    out = {}
    for b in sorted(cases["batch"].unique()):
        part = cases[cases["batch"] == b].drop(columns="batch")
        out[b] = [{k: (v.item() if hasattr(v, "item") else v) for k, v in r.items()}
                  for r in part.to_dict("records")]
    return out


def batch_runtime_min(batch_cases: list[dict], solver: dict | None = None) -> int:
    """Requested runtime of a batch job (minutes): twice the estimate, at least 10."""
    cost = (float(estimated_cost_s(pd.DataFrame(batch_cases), solver).sum())
            if batch_cases else 0.0)
    return _runtime_min(cost)


def twins(cases: pd.DataFrame) -> pd.Series:
    """``case_id`` of each case's twin under the other motion (every other parameter equal),
    or None where the campaign has no such case (``motion`` not swept)."""
    others = [c for c in parameter_columns(cases) if c != "motion"]
    key = cases[others].astype(str).fillna("nan").agg("|".join, axis=1)
    by_key = {(k, m): cid for k, m, cid in zip(key, cases["motion"], cases["case_id"])}
    other = {"free": "prescribed", "prescribed": "free"}
    return pd.Series([by_key.get((k, other[m])) for k, m in zip(key, cases["motion"])],
                     index=cases.index, name="twin_case_id", dtype="object")


def estimated_disk_bytes(config: dict, n_history_columns: int = 30) -> int:
    """Upper estimate of the bytes a campaign writes (uncompressed 8-byte values)."""
    cases = case_table(config)
    history_rows = int((cases["n_spans"] * (config["history_points_per_span"] + 1)).sum())
    span_rows = int(cases["n_spans"].sum())
    # batch parts and the collected dataset hold each row once each; figures and report ~2 MB
    return 2 * 8 * (history_rows * n_history_columns + span_rows * 6 + len(cases) * 50) \
        + 2_000_000


def describe(config: dict, batches_: dict[str, list[dict]]) -> str:
    """One line for the start of a run: cases, batches and their work, disk to write."""
    n_cases = sum(len(b) for b in batches_.values())
    n = len(batches_)
    work = float(estimated_cost_s(case_table(config), config.get("solver")).sum())
    mb = estimated_disk_bytes(config) / 1e6
    return (f"{n_cases} case{'s' * (n_cases != 1)} in {n} batch{'es' * (n != 1)} (about "
            f"{work / n:.1f} s of estimated work each; at most {config['batch_size']} cases "
            f"and about {config['batch_work_s']:g} s a batch, at least "
            f"{config['min_batches']}); about {mb:.1f} MB to write (upper estimate) under "
            f"results/{config['campaign']}/")
