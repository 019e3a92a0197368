"""The verdict of a train campaign (EN 1991-2 Sec. 6.4.6, EN 1990 A2.4.4.2.1): per span of the
guideway and per combination of the other swept axes (the ``bridge`` axes: everything but
``train`` and the speed), the largest deck acceleration against the limit of the track form,
at which train and speed; the largest ``1 + phi'_dyn`` (``daf_midspan``) and deflection; and
the interaction's effect where ``model`` or ``motion`` is swept (paired differences).

EN 1991-2 defines the check on a smooth track: on a campaign with a track profile the verdict
and its paired differences are of the smooth-track cases only (``smooth_reference``); the
seed is the track's, not a bridge axis."""

from __future__ import annotations

import pandas as pd

from .profiles import smooth

#: Sweep axes that are not ``bridge`` axes.
SPEED_TRAIN_AXES = ("train", "entry_speed", "seed")
#: The reference of a paired comparison: moving forces, prescribed motion.
REFERENCE = {"model": "force", "motion": "prescribed"}


def limit(config: dict) -> float:
    """The deck acceleration limit of the campaign's track form (m/s^2)."""
    from ..reference.eurocode import ACCELERATION_LIMIT

    return ACCELERATION_LIMIT[config["track"]]


def bridge_axes(config: dict) -> list[str]:
    """The swept axes a verdict is given for, one row per combination (and span)."""
    return [k for k in config["sweep"] if k not in SPEED_TRAIN_AXES]


def _span_rows(cases: pd.DataFrame, spans: pd.DataFrame) -> pd.DataFrame:
    cols = ["case_id", "train", "speed_kmh", "resonance_order", "status",
            *[c for c in cases.columns if c not in spans.columns and c not in (
                "train", "speed_kmh", "resonance_order", "status", "case_id")]]
    return spans.merge(cases[cols], on="case_id", how="left", validate="many_to_one")


def verdict_table(cases: pd.DataFrame, spans: pd.DataFrame, config: dict) -> pd.DataFrame:
    """One row per bridge-axes combination and span: ``max_acceleration`` (m/s^2) with its
    ``acc_train``, ``acc_speed_kmh``; ``limit``, ``verdict`` (``pass``, ``fail``, or
    ``incomplete`` when the limit is not crossed but some case did not finish);
    ``max_daf`` with ``daf_train``, ``daf_speed_kmh``; ``max_deflection`` (m);
    ``n_cases`` and ``n_not_exited``."""
    axes = bridge_axes(config)
    lim = limit(config)
    rows = []
    cases = smooth(cases)
    ok_ids = set(cases.loc[cases["status"] == "exited", "case_id"])
    joined = _span_rows(cases, spans)
    for key, group_cases in (cases.groupby(axes, sort=False) if axes else [((), cases)]):
        key = key if isinstance(key, tuple) else (key,)
        ids = set(group_cases["case_id"])
        sp = joined[joined["case_id"].isin(ids & ok_ids)]
        n_bad = int((group_cases["status"] != "exited").sum())
        for s in sorted(sp["span"].unique()) or [1]:
            g = sp[sp["span"] == s]
            row = {**dict(zip(axes, key)), "span": int(s), "limit": lim,
                   "n_cases": len(ids), "n_not_exited": n_bad}
            if len(g) and g["max_acceleration_midspan"].notna().any():
                a = g.loc[g["max_acceleration_midspan"].idxmax()]
                d = g.loc[g["daf_midspan"].idxmax()]
                row.update(max_acceleration=float(a["max_acceleration_midspan"]),
                           acc_train=a["train"], acc_speed_kmh=float(a["speed_kmh"]),
                           max_daf=float(d["daf_midspan"]), daf_train=d["train"],
                           daf_speed_kmh=float(d["speed_kmh"]),
                           max_deflection=float(g["max_deflection_midspan"].max()))
                crossed = row["max_acceleration"] > lim
                row["verdict"] = "fail" if crossed else ("pass" if n_bad == 0 else "incomplete")
            else:
                row["verdict"] = "incomplete"
            rows.append(row)
    return pd.DataFrame(rows)


def resonance_table(cases: pd.DataFrame) -> pd.DataFrame:
    """One row per train and deck frequency ``f1_hz`` (of the exited cases): the coach length
    ``D`` (m; NaN for a train without one) and the campaign's resonance speeds (km/h)
    ``v1 ... v4`` (NaN outside the range or not asked for)."""
    from ..trains import NAMES, coach_length

    rows = []
    ok = cases[cases["f1_hz"].notna()].assign(f1_key=lambda d: d["f1_hz"].round(6))
    for (train, _), g in ok.groupby(["train", "f1_key"], sort=False):
        D = coach_length(train) if str(train).upper() in NAMES else float("nan")
        row = {"train": train, "coach_length": D, "f1_hz": float(g["f1_hz"].iloc[0])}
        for i in (1, 2, 3, 4):
            v = g.loc[g["resonance_order"] == i, "speed_kmh"]
            row[f"v{i}"] = float(v.iloc[0]) if len(v) else float("nan")
        rows.append(row)
    return pd.DataFrame(rows, columns=["train", "coach_length", "f1_hz", "v1", "v2", "v3",
                                       "v4"])


def paired_axes(config: dict) -> list[str]:
    """The swept axes of a paired comparison: ``model`` or ``motion`` with two values or more,
    one of them the reference (moving forces, prescribed motion) or else the first listed."""
    return [k for k in ("model", "motion") if len(config["sweep"].get(k, [])) >= 2]


def reference_value(config: dict, axis: str):
    values = config["sweep"][axis]
    return REFERENCE[axis] if REFERENCE[axis] in values else values[0]


def paired_differences(cases: pd.DataFrame, config: dict, axis: str) -> pd.DataFrame:
    """Every exited case whose ``axis`` is not the reference, with its reference twin (every
    other parameter equal): ``d_acceleration`` and ``d_daf``, the case's value less the
    twin's, besides ``train``, ``speed_kmh`` and ``axis``."""
    ref = reference_value(config, axis)
    others = [k for k in config["sweep"] if k not in (axis, "entry_speed")]
    key = [*others, "speed_kmh"]
    ok = smooth(cases)
    ok = ok[ok["status"] == "exited"]
    base = ok[ok[axis] == ref][[*key, "max_deck_acceleration", "daf_midspan"]]
    base = base.rename(columns={"max_deck_acceleration": "ref_acceleration",
                                "daf_midspan": "ref_daf"})
    pairs = ok[ok[axis] != ref].merge(base, on=key, how="inner")
    pairs["d_acceleration"] = pairs["max_deck_acceleration"] - pairs["ref_acceleration"]
    pairs["d_daf"] = pairs["daf_midspan"] - pairs["ref_daf"]
    return pairs
