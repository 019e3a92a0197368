"""Cases, batches and one batch's run: deterministic ids and batches, down-sampling as
configured, and failures kept as data."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import vsi
from vsi.campaign import batch as cb
from vsi.campaign import config as cc
from vsi.campaign.cases import assign_batches, batches, case_table

PROJECT = Path(__file__).resolve().parents[1]
SCHEMA = cc.load_schema(PROJECT / "workflow" / "schemas" / "config.schema.yaml")


def config(**changes):
    base = yaml.safe_load((PROJECT / "config" / "config.yaml").read_text())
    base.update(changes)
    return cc.validate(base, SCHEMA)


def test_cases_are_the_cartesian_product_in_sweep_order():
    cfg = config(sweep={"n_spans": [1, 3], "entry_speed": [10.0, 20.0, 30.0]})
    cases = case_table(cfg)
    assert list(cases["case_id"]) == [f"c{i:04d}" for i in range(6)]
    assert list(zip(cases["n_spans"], cases["entry_speed"])) == [
        (1, 10.0), (1, 20.0), (1, 30.0), (3, 10.0), (3, 20.0), (3, 30.0)]
    # axes not swept keep their base value
    assert (cases["EI"] == cfg["guideway"]["EI"]).all() and (cases["motion"] == "free").all()


@pytest.mark.parametrize("batch_size", [1, 7, 16, 60, 100])
def test_batches_cover_every_case_once_and_are_a_function_of_the_config(batch_size):
    cfg = config(batch_size=batch_size)
    first, again = batches(cfg), batches(cfg)
    assert first == again
    ids = [c["case_id"] for b in first.values() for c in b]
    assert sorted(ids) == list(case_table(cfg)["case_id"])
    assert len(first) == -(-60 // batch_size)
    assert max(len(b) for b in first.values()) <= batch_size


def test_batches_share_the_expensive_cases():
    cases = case_table(config())
    b = assign_batches(cases, 16)
    # measured: the work of a case grows with the square of its span count (steps x unknowns)
    cost = cases["n_spans"] ** 2
    per_batch = cost.groupby(b).sum()
    assert per_batch.max() / per_batch.min() < 1.1


def test_downsample_keeps_at_most_the_configured_rows_per_span():
    span = np.repeat([1, 2, 3], [1000, 7, 500])
    history = pd.DataFrame({"t": np.arange(span.size) * 1e-3, "span": span})
    out = cb.downsample(history, 50)
    counts = out.groupby("span").size()
    assert counts.to_dict() == {1: 50, 2: 7, 3: 50}
    # first and last step of every span are kept, and rows are original rows in order
    for s, g in history.groupby("span"):
        kept = out[out["span"] == s]["t"]
        assert kept.iloc[0] == g["t"].iloc[0] and kept.iloc[-1] == g["t"].iloc[-1]
    assert out["t"].is_monotonic_increasing and out["t"].isin(history["t"]).all()


def test_a_case_that_raises_does_not_take_the_batch_with_it(monkeypatch):
    cfg = config(sweep={"entry_speed": [50.0, 60.0, 70.0]}, solver={"elements_per_span": 4})
    cases = batches(cfg)["b000"]
    real = vsi.simulate

    def flaky(guideway, vehicle, entry_speed, **kw):
        if entry_speed == 60.0:
            raise FloatingPointError("overflow in a kernel")
        return real(guideway, vehicle, entry_speed=entry_speed, **kw)

    monkeypatch.setattr(vsi, "simulate", flaky)
    rows, spans, hist = cb.run_batch(cases, cfg["solver"], 10)
    assert list(rows["status"]) [1] == "error"
    assert "FloatingPointError: overflow in a kernel" == rows["message"].iloc[1]
    assert rows["exit_speed"].isna().iloc[1]
    others = rows.drop(index=1)
    assert (others["status"] != "error").all() and others["exit_speed"].notna().all()
    assert set(spans["case_id"]) == set(others["case_id"])
    assert set(hist["case_id"]) == set(others["case_id"])
