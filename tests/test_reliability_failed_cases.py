"""Failed cases are data: a case that stalls is a row with its status and message, the
campaign finishes and the report flags it; the energy-residual threshold of the config sets
which cases the report flags, and changing it redraws the report without recomputing."""

import math

import numpy as np
import pandas as pd
import pytest

from workflow_support import report_table, run_campaign, snakemake, tiny, write_config

pytestmark = pytest.mark.workflow

# A braking torque of 5e4 N m stops the 3 t wheel entering at 25 m/s within the first span
# (its kinetic energy, 1.4 MJ, is less than the torque's work over the span, 80 x 5e4 J).
CONFIG = tiny(campaign="failures", sweep={"entry_speed": [25.0, 125.0],
                                          "torque": [0.0, -5.0e4]}, batch_size=4)


@pytest.fixture(scope="module")
def work():
    return run_campaign("failures", CONFIG)


def test_a_stalled_case_is_a_row_with_its_status_and_message(work):
    cases = pd.read_parquet(work / "results" / "failures" / "cases.parquet")
    assert len(cases) == 4
    stalled = cases[(cases["entry_speed"] == 25.0) & (cases["torque"] == -5.0e4)].iloc[0]
    assert stalled["status"] == "stalled"
    assert "stalled" in stalled["message"]
    assert math.isnan(stalled["exit_speed"])
    # the rest of the (single) batch ran on
    assert (cases.drop(index=stalled.name)["status"] == "exited").all()


def test_the_report_lists_the_flagged_cases(work):
    out = work / "results" / "failures"
    cases = pd.read_parquet(out / "cases.parquet").set_index("case_id")
    rows = {r["case_id"]: r for r in report_table(out / "report.html")}
    assert set(rows) == set(cases.index)
    for cid, case in cases.iterrows():
        is_stalled = case["status"] == "stalled"
        assert (rows[cid]["stalled"] == "yes") == is_stalled
        assert (rows[cid]["contact lost"] == "yes") == bool(case["contact_lost"])
        assert rows[cid]["status"] == case["status"]
        assert ("flagged" in rows[cid]["_class"]) == (is_stalled or bool(case["contact_lost"]))


def test_the_residual_threshold_flags_cases_and_only_redraws_the_report(work):
    out = work / "results" / "failures"
    cases = pd.read_parquet(out / "cases.parquet")
    residual = cases["energy_residual"].abs().to_numpy()
    assert np.nanmax(residual) < CONFIG.get("energy_residual_threshold", 1.0e-6)
    assert not any(r["residual high"] for r in report_table(out / "report.html"))
    # a threshold between the smallest and the largest residual
    low, high = np.nanmin(residual), np.nanmax(residual)
    assert low < high
    threshold = float(math.sqrt(low * high))
    batches = {p: p.stat().st_mtime_ns for p in (out / "batches").rglob("*.parquet")}
    write_config(work / "campaign.yaml", {**CONFIG, "energy_residual_threshold": threshold})
    proc = snakemake(work, "--cores", "2", "--configfile", "campaign.yaml")
    assert "rule run_batch" not in proc.stderr
    assert {p: p.stat().st_mtime_ns for p in batches} == batches
    expected = set(cases.loc[cases["energy_residual"].abs() > threshold, "case_id"])
    rows = report_table(out / "report.html")
    assert {r["case_id"] for r in rows if r["residual high"] == "yes"} == expected
    assert all("flagged" in r["_class"] for r in rows if r["case_id"] in expected)
