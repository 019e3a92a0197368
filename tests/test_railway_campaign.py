"""Train campaigns (the railway bridge check): the new keys validated with messages naming
key and value, the speeds and resonance speeds against values worked out by hand, the damping
of Table 6.6 in cases.parquet, and a campaign of two trains at three speeds through the real
``snakemake`` whose verdict table agrees with the dataset's maxima."""

import re
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pytest
import yaml

from vsi.campaign import config as cc
from vsi.campaign.cases import batches, case_table
from workflow_support import assert_refused, train_campaign, train_config

PROJECT = Path(__file__).resolve().parents[1]
SCHEMA = cc.load_schema(PROJECT / "workflow" / "schemas" / "config.schema.yaml")
# f1 of a simply supported span, (pi / L)^2 sqrt(EI / m) / (2 pi): L = 20 m, EI = 1.5563e10,
# m = 15000 kg/m gives pi / 800 * sqrt(1.03753e6) = 3.92699e-3 * 1018.593 = 4.00000 Hz.
F1 = 4.0


def config(**changes) -> dict:
    """The default config with the train campaign's keys and ``changes`` (dotted keys)."""
    return train_config(**changes)


BAD = [
    ({"guideway.deck": "timber"}, ["guideway.deck", "'timber'", "prestressed_concrete"]),
    ({"guideway.deck": None}, ["guideway.deck", "eurocode", "prestressed_concrete"]),
    ({"track": "slab"}, ["track", "'slab'", "ballasted, direct_fastened"]),
    ({"speeds_kmh": {"start": 300.0, "stop": 200.0, "step": 5.0}},
     ["speeds_kmh.stop", "200.0", "must be >= speeds_kmh.start = 300.0"]),
    ({"speeds_kmh": {"start": 150.0, "stop": 200.0, "step": 0.0}},
     ["speeds_kmh.step", "must be > 0"]),
    ({"speeds_kmh": {"start": 150.0, "stop": 200.0}}, ["speeds_kmh", "step"]),
    ({"speeds_kmh": None, "resonances": True}, ["resonances", "needs speeds_kmh"]),
    ({"guideway.damping_ratio": "table"}, ["guideway.damping_ratio", "'table'", "eurocode"]),
    ({"guideway.damping_f2": "f_c"}, ["guideway.damping_f2", "'f_c'", "cutoff"]),
    ({"train": "HSLM-A11", "sweep": {}}, ["train", "HSLM-A11", "A1 ... A10"]),
    ({"sweep": {"train": ["HSLM-A1", {"name": "A2", "colour": 1}]}},
     ["train", "colour", "unknown"]),
    ({"sweep": {"train": ["HSLM-A1", "HSLM-A1"]}}, ["sweep.train", "distinct"]),
    ({"sweep": {"mass": [1.0, 2.0]}}, ["sweep.mass", "not an axis of a train campaign"]),
    ({"sweep": {"entry_speed": [50.0]}}, ["sweep.entry_speed", "not with speeds_kmh"]),
    ({"train": None}, ["speeds_kmh", "only for a train campaign"]),
]


@pytest.mark.parametrize("changes, words", BAD, ids=[",".join(c) for c, _ in BAD])
def test_bad_train_keys_are_rejected_with_a_message_naming_the_key(changes, words):
    assert_refused(config(**changes), SCHEMA, words)


def test_the_shipped_campaign_is_valid_and_has_the_ten_trains_at_55_speeds_and_resonances():
    base = yaml.safe_load((PROJECT / "config" / "config.yaml").read_text())
    user = yaml.safe_load((PROJECT / "config" / "hslm.yaml").read_text())
    merged = {**base, **user, "guideway": {**base["guideway"], **user["guideway"]}}
    cases = case_table(cc.validate(merged, SCHEMA))
    # 150, 155, ..., 420: 55 speeds; resonance speeds 4 D / i m/s (x 3.6 km/h) in range:
    # D = 18 ... 27 m: i = 1 for every train but A1 (259.2 km/h) ... i = 2 from D = 21 m
    # (151.2 km/h) on: 10 + 7 = 17 (by hand: 3.6 * 4 * D / 2 >= 150 for D >= 20.83 m)
    assert len(cases) == 10 * 55 + 17
    assert cases["damping_ratio"].eq(0.01).all()  # Table 6.6, prestressed concrete, L = 20 m



def test_the_shipped_viaduct_campaign_is_valid_and_has_the_ten_trains_free_over_thirty_spans():
    base = yaml.safe_load((PROJECT / "config" / "config.yaml").read_text())
    user = yaml.safe_load((PROJECT / "config" / "viaduct.yaml").read_text())
    merged = {**base, **user, "guideway": {**base["guideway"], **user["guideway"]}}
    cfg = cc.validate(merged, SCHEMA)
    cases = case_table(cfg)
    # 250, 300, 350, 400 km/h and the first resonance speed 4 D m/s = 14.4 D km/h of each
    # train, D = 18 ... 27 m: 259.2 ... 388.8 km/h, all inside; the second (7.2 D <= 194.4)
    # none: 10 x (4 + 1) cases
    assert len(cases) == 50
    assert sorted(cases.loc[cases["resonance_order"] == 1, "speed_kmh"]) == pytest.approx([
        14.4 * D for D in range(18, 28)], rel=1e-5)
    assert cfg["motion"] == "free" and cfg["guideway"]["n_spans"] == 30
    assert set(cases["model"]) == {"magnet_c"}
    assert cases["damping_ratio"].eq(0.01).all()

def test_speeds_and_resonance_speeds_against_hand_values():
    cfg = cc.validate(config(**{"resonances": True, "sweep": {"train": ["HSLM-A1",
                                                                         "HSLM-A10"]}}), SCHEMA)
    cases = case_table(cfg)
    a1 = cases[cases["train"] == "HSLM-A1"]
    # A1 (D = 18 m): 72, 36, 24, 18 m/s = 259.2, 129.6, 86.4, 64.8 km/h: none in 150 ... 200
    assert list(a1["speed_kmh"]) == [150.0, 175.0, 200.0]
    assert list(a1["resonance_order"]) == [0, 0, 0]
    a10 = cases[cases["train"] == "HSLM-A10"]
    # A10 (D = 27 m): 108, 54 m/s, ...: 54 m/s = 194.4 km/h, order 2, between 175 and 200
    assert list(a10["resonance_order"]) == [0, 0, 2, 0]
    assert a10["speed_kmh"].tolist() == pytest.approx([150.0, 175.0, 194.4, 200.0], rel=1e-5)
    assert a10["entry_speed"].tolist() == pytest.approx([41.6667, 48.6111, 54.0, 55.5556],
                                                        rel=1e-5)
    assert (cases["n_axles"] == cases["train"].map({"HSLM-A1": 50, "HSLM-A10": 36})).all()
    # the inclusive end: 150, 155, ..., 420 has (420 - 150) / 5 + 1 = 55 speeds
    cfg = cc.validate(config(speeds_kmh={"start": 150, "stop": 420, "step": 5},
                             sweep={}, resonances=False), SCHEMA)
    assert len(case_table(cfg)) == 55 and case_table(cfg)["speed_kmh"].iloc[-1] == 420.0


def test_eurocode_damping_is_the_number_in_the_cases():
    cfg = cc.validate(config(**{"guideway.span_length": 10.0,
                                "guideway.additional_damping": True}), SCHEMA)
    # Table 6.6: 1.0 + 0.07 (20 - 10) = 1.7 %; eq. 6.13 at 10 m: (0.187 - 0.064) /
    # (1 - 0.441 - 0.44 + 0.255) = 0.123 / 0.374 = 0.328877 %
    assert case_table(cfg)["damping_ratio"].unique() == pytest.approx([0.017 + 0.00328877],
                                                                        rel=1e-5)
    cfg = cc.validate(config(**{"guideway.damping_f2": "cutoff"}), SCHEMA)
    # one simply supported span: f_c = max(30, 1.5 f1, f3) = f3 = 9 f1 = 36 Hz at 15 t/m,
    # 36 sqrt(3) = 62.354 Hz at 5 t/m
    f2 = case_table(cfg).groupby("mass_per_length")["damping_f2"].unique()
    assert f2[15000.0] == pytest.approx([36.0], rel=1e-5)
    assert f2[5000.0] == pytest.approx([36.0 * 3**0.5], rel=1e-5)


def test_the_cost_of_a_train_grows_with_its_steps_and_blocks_and_batches_share_it():
    from vsi.campaign.cost import CASE_S, estimated_cost_s

    cfg = cc.validate(config(speeds_kmh={"start": 150, "stop": 300, "step": 150},
                             resonances=False, min_batches=2, batch_work_s=1000.0,
                             batch_size=1000, sweep={"train": ["HSLM-A1", "HSLM-A10"]}), SCHEMA)
    cases = case_table(cfg)
    cost = estimated_cost_s(cases, cfg["solver"]).to_numpy() - CASE_S
    a1_150, a1_300, a10_150, _ = cost
    # twice the speed, half the steps (the same travel, the same step 1 / (40 f_c))
    assert a1_150 / a1_300 == pytest.approx(2.0, rel=1e-9)
    # A1: 50 axles over 20 + 397.525 m; A10: 36 axles over 20 + 386.525 m (2 x 18.7625 +
    # 27 x 13): more steps and more blocks
    assert a1_150 > a10_150 * (417.525 / 406.525)
    parts = batches(cfg)
    assert len(parts) == 2 and {len(p) for p in parts.values()} == {2}


# --- the campaign through the real snakemake ---

class Tables(HTMLParser):
    """Header and rows of the tables with an id."""

    def __init__(self):
        super().__init__()
        self.tables, self.current, self.cell, self.row_class = {}, None, None, None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "table" and attrs.get("id"):
            self.current = self.tables.setdefault(attrs["id"], [])
        elif self.current is not None and tag == "tr":
            self.current.append({"_class": attrs.get("class") or "", "_cells": []})
        elif self.current is not None and tag in ("td", "th"):
            self.cell = ""

    def handle_data(self, data):
        if self.cell is not None:
            self.cell += data

    def handle_endtag(self, tag):
        if self.current is not None and tag in ("td", "th"):
            self.current[-1]["_cells"].append(self.cell.strip())
            self.cell = None
        elif tag == "table":
            self.current = None


def table(html_path: Path, name: str) -> list[dict]:
    parser = Tables()
    parser.feed(html_path.read_text(encoding="utf-8"))
    header, *body = parser.tables[name]
    return [{**dict(zip(header["_cells"], r["_cells"])), "_class": r["_class"]} for r in body]


@pytest.fixture(scope="module")
def out():
    return train_campaign() / "results" / "trains"


@pytest.mark.workflow
def test_the_dataset_has_the_train_columns_blocks_and_midspan_histories(out):
    cases = pd.read_parquet(out / "cases.parquet")
    # 2 decks x 2 trains x 3 speeds, and the resonance speeds in range: A10 at 194.4 km/h on
    # the 15 t/m deck (f1 = 4 Hz, 4 x 27 / 2 m/s); on the 5 t/m deck (f1 = 4 sqrt(3) Hz)
    # A10 at 6.928 x 27 / 4 m/s = 168.36 km/h (A1's nearest, 6.928 x 18 / 3 = 149.6 km/h,
    # lies just below the range)
    assert len(cases) == 14 and (cases["status"] == "exited").all()
    res = cases[cases["resonance_order"] > 0].sort_values("speed_kmh")
    assert res["speed_kmh"].tolist() == pytest.approx([168.36, 194.4], rel=1e-3)
    assert res["resonance_order"].tolist() == [4, 2]
    for col in ("train", "n_axles", "train_length", "speed_kmh", "max_deck_acceleration",
                "daf_midspan", "static_deflection_midspan", "f_c_hz"):
        assert col in cases.columns
    # HSLM-A1: 2 x 18 + 14 = 50 axles, 397.525 m from the first to the last (EN 1991-2 E.1)
    a1 = cases[cases["train"] == "HSLM-A1"].iloc[0]
    assert a1["n_axles"] == 50 and a1["train_length"] == pytest.approx(397.525)
    blocks = pd.read_parquet(out / "blocks.parquet")
    per_case = blocks.groupby("case_id").size()
    assert per_case.to_dict() == dict(zip(cases["case_id"], cases["n_axles"]))
    spans = pd.read_parquet(out / "spans.parquet")
    assert {"max_acceleration_midspan", "daf_midspan", "f_c_hz"} <= set(spans.columns)
    hist = pd.read_parquet(out / "histories")
    assert "midspan_acceleration_1" in hist.columns and hist["train"].notna().all()


@pytest.mark.workflow
def test_the_verdict_table_holds_the_dataset_maxima_and_says_fail_where_the_limit_is_crossed(
        out):
    cases = pd.read_parquet(out / "cases.parquet")
    spans = pd.read_parquet(out / "spans.parquet").merge(
        cases[["case_id", "train", "speed_kmh", "mass_per_length"]], on="case_id")
    rows = table(out / "report.html", "verdict-table")
    assert len(rows) == 2  # one per deck mass (one span each)
    verdicts = set()
    for row in rows:
        mass = float(row["mass_per_length"])
        g = spans[spans["mass_per_length"] == mass]
        worst = g.loc[g["max_acceleration_midspan"].idxmax()]
        assert float(row["max deck acceleration (m/s²)"]) == pytest.approx(
            worst["max_acceleration_midspan"], rel=5e-4)
        assert row["at train"] == worst["train"]
        assert float(row["at speed (km/h)"]) == pytest.approx(worst["speed_kmh"], rel=5e-4)
        assert float(row["max 1 + φ'dyn"]) == pytest.approx(g["daf_midspan"].max(), rel=5e-4)
        assert float(row["limit (m/s²)"]) == 3.5  # ballasted track
        expected = "fail" if worst["max_acceleration_midspan"] > 3.5 else "pass"
        assert row["verdict"] == expected and row["_class"] == expected
        verdicts.add(row["verdict"])
    assert verdicts == {"pass", "fail"}  # the heavy deck passes, the light one does not
    text = (out / "report.html").read_text(encoding="utf-8")
    assert re.search(r'<h2 id="verdict">Verdict: fail', text)
    # the verdict comes before every figure
    assert text.index('id="verdict"') < text.index("<figure")


@pytest.mark.workflow
def test_the_resonance_table_names_each_train_and_its_coach_length(out):
    rows = table(out / "report.html", "resonance-table")
    assert {r["train"]: float(r["D (m)"]) for r in rows} == {"HSLM-A1": 18.0,
                                                            "HSLM-A10": 27.0}
    assert len(rows) == 4  # each train on each deck
    a10 = {round(float(r["f1 (Hz)"]), 2): r for r in rows if r["train"] == "HSLM-A10"}
    assert float(a10[4.0]["v2 (km/h)"]) == pytest.approx(194.4, rel=1e-4)
    assert float(a10[6.93]["v4 (km/h)"]) == pytest.approx(168.36, rel=1e-3)
    assert a10[4.0]["v1 (km/h)"] == ""  # 388.8 km/h: outside the range


def test_the_readme_figures_of_the_shipped_check():
    """The README's numbers for config/hslm.yaml, at the digits it states, from single runs
    of the governing cases (the campaign itself takes a minute)."""
    import vsi
    from vsi.trains import hslm

    g = vsi.Guideway(spans=[20.0], EI=1.5563e10, EA=1.0e10, mass_per_length=15000.0,
                     layout="simply_supported", damping_ratio=0.01)
    f1 = vsi.natural_frequencies(g, 1)[0]
    # HSLM-A9 at its first resonance f1 D = 4 x 26 m/s = 374.4 km/h
    r = vsi.simulate(g, hslm("HSLM-A9"), f1 * 26.0, "prescribed")
    assert round(f1 * 26.0 * 3.6, 1) == 374.4
    assert round(r.summary["max_deck_acceleration"], 1) == 44.8
    r = vsi.simulate(g, hslm("HSLM-A7"), 345 / 3.6, "prescribed")
    assert round(r.summary["daf_midspan"], 2) == 9.96
    # the largest deflection: HSLM-A10 at its first resonance, 4 x 27 m/s = 388.8 km/h
    r = vsi.simulate(g, hslm("HSLM-A10"), f1 * 27.0, "prescribed")
    assert round(1e3 * r.summary["max_deflection_midspan"]) == 74
    # the largest below 230 km/h: HSLM-A5 at its second resonance, f1 x 22 / 2 m/s
    r = vsi.simulate(g, hslm("HSLM-A5"), f1 * 11.0, "prescribed")
    assert round(f1 * 11.0 * 3.6, 1) == 158.4
    assert round(r.summary["max_deck_acceleration"], 1) == 6.5


def test_a_train_case_that_fails_is_a_row_with_its_status_and_no_blocks(monkeypatch):
    import vsi
    from vsi.campaign import batch as cb

    cfg = cc.validate(config(sweep={"train": ["HSLM-A1", "HSLM-A10"]}, resonances=False,
                             speeds_kmh={"start": 300.0, "stop": 300.0, "step": 5.0},
                             min_batches=1, batch_size=10), SCHEMA)
    cases = batches(cfg)["b000"]
    real = vsi.simulate

    def flaky(guideway, train, entry_speed, **kw):
        if train.n_blocks == 36:  # HSLM-A10: 2 x 11 + 14 axles
            raise FloatingPointError("overflow in a kernel")
        return real(guideway, train, entry_speed=entry_speed, **kw)

    monkeypatch.setattr(vsi, "simulate", flaky)
    blocks = []
    rows, spans, hist = cb.run_batch(cases, cfg["solver"], 10, blocks=blocks)
    assert rows["status"].tolist() == ["exited", "error"]
    assert rows["message"].iloc[1] == "FloatingPointError: overflow in a kernel"
    assert rows["max_deck_acceleration"].isna().tolist() == [False, True]
    assert rows["train"].tolist() == ["HSLM-A1", "HSLM-A10"]
    table = cb.blocks_frame(blocks)
    assert set(table["case_id"]) == {rows["case_id"].iloc[0]} and len(table) == 50
    # a train's history keeps points_per_span rows per span over the whole crossing
    assert len(hist) == 10 and set(hist["case_id"]) == {rows["case_id"].iloc[0]}


def test_a_free_train_campaign_draws_the_speed_lost_and_where_the_energy_went(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from vsi.campaign import deck_figures, figures

    assert "train_energy" not in figures.names(config())  # moving forces, prescribed
    cfg = config(motion="free")
    assert "train_energy" in figures.names(cfg)
    # the stack is the ledger's destinations: a case of 1 + 2 + 3 + 4 MJ stacks to 10 MJ
    cases = pd.DataFrame({"train": ["HSLM-A1", "HSLM-A1"], "speed_kmh": [250.0, 300.0],
                          "entry_speed": [250 / 3.6, 300 / 3.6], "status": "exited",
                          "motion": "free", "velocity_drop_pct": [0.2, 0.1],
                          "dissipated_energy": [1e6, 0.0], "impact_energy_loss": [2e6, 0.0],
                          "energy_to_structure": [3e6, 0.0], "dissipated_suspension": [4e6, 0.0]})
    plt = figures.pyplot()
    fig, axs = plt.subplots(1, 2)
    deck_figures.draw_train_energy(axs, cases, cfg)
    tops = [p.get_y() + p.get_height() for p in axs[1].patches]
    plt.close(fig)
    assert max(tops) == pytest.approx(10.0)
