"""Train campaigns on a track profile: the ``irregularity``, ``smooth_reference`` and
``sweep.seed`` keys refused with a message naming the key (a "did you mean" for a near
name), the seed axis written out and stored with each case's profile description, the band
statistics against numpy on a synthetic frame, the verdict and its figures on the smooth
track only, the report and the Parquet metadata; and a small campaign through the real
``snakemake`` whose cases agree with single runs of ``vsi.simulate``."""

import itertools
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import vsi
from vsi.campaign import config as cc
from vsi.campaign import profile_figures, verdict
from vsi.campaign.cases import case_table
from workflow_support import assert_refused, TRAINS, train_config

PROJECT = Path(__file__).resolve().parents[1]
SCHEMA = cc.load_schema(PROJECT / "workflow" / "schemas" / "config.schema.yaml")
PSD = {"kind": "psd", "spectrum": "fra", "track_class": 5, "wavelengths": [1.0, 80.0]}
HARMONIC = {"kind": "harmonic", "amplitude": 0.002, "wavelength": 20.0}
SPEEDS = [150.0, 175.0, 200.0]  # TRAINS' speeds_kmh, without resonances


def config(**changes) -> dict:
    """The default config with the small train campaign's keys (one train, three speeds, no
    resonance speeds, a sprung magnet train) and ``changes`` (dotted keys)."""
    return train_config({"resonances": False, "sweep": {}, "motion": "free",
                         "train": {"name": "HSLM-A1", "model": "magnet_c", "mass": 2000.0,
                                   "suspension": {"mass": 15329.0, "stiffness": 1.36e6,
                                                  "damping": 5.8e4, "force_y": 0.0}}},
                        **changes)


BAD = [
    # a random profile's period shorter than the run (HSLM-A1's 400 m on both sides of the
    # 20 m deck): refused at validation, as vsi.simulate would refuse every case
    ({"irregularity": {**PSD, "length": 100.0}},
     ["irregularity:", "the run needs the profile on", "repeats every 100 m"]),
    ({"irregularity": {**PSD, "kind": "pds"}},
     ["irregularity.kind", "'pds'", "allowed values: harmonic, bump, dipped_joints, psd, csv",
      "did you mean 'psd'"]),
    ({"irregularity": {"kind": "harmonic", "amplitude": 0.002, "wavelenght": 20.0}},
     ["irregularity.wavelenght", "unknown key", "did you mean 'wavelength'",
      "allowed keys: kind, amplitude, wavelength, phase"]),
    ({"irregularity": [HARMONIC, {"kind": "bump", "height": -0.003}]},
     ["irregularity[1]", "missing length, start"]),
    ({"irregularity": {"spectrum": "fra"}}, ["irregularity", "missing kind"]),
    ({"irregularity": {**PSD, "track_class": 9}}, ["irregularity.track_class", "must be <= 6"]),
    ({"irregularity": HARMONIC, "sweep": {"seed": [0, 1]}},
     ["sweep.seed", "only with a psd irregularity", "irregularity is harmonic"]),
    ({"sweep": {"seed": [0, 1]}}, ["sweep.seed", "only with a psd irregularity",
                                   "not given"]),
    ({"irregularity": {**PSD, "seed": 3}, "sweep": {"seed": [0, 1]}},
     ["irregularity.seed = 3", "not with sweep.seed"]),
    ({"irregularity": PSD, "sweep": {"seed": {"count": 0}}}, ["sweep.seed.count", ">= 1"]),
    ({"irregularity": PSD, "sweep": {"seed": {"first": 2}}}, ["sweep.seed", "missing count"]),
    ({"irregularity": PSD, "sweep": {"seed": [0, 0]}}, ["sweep.seed", "distinct"]),
    ({"irregularity": PSD, "sweep": {"seed": [0, -1]}}, ["sweep.seed[1]", "must be >= 0"]),
    ({"smooth_reference": True}, ["smooth_reference", "needs an irregularity"]),
    # the constructors' own checks, surfaced by building the first case's profile
    ({"irregularity": {"kind": "psd", "spectrum": "german_low", "track_class": 3}},
     ["irregularity (psd)", "track_class = 3", "no classes", "(case c0000"]),
    ({"irregularity": {"kind": "csv", "path": "no/such/profile.csv"}},
     ["irregularity (csv)", "no/such/profile.csv", "cannot read"]),
    ({"irregularity": {"kind": "dipped_joints", "depth": 0.002, "length": 2.0}},
     ["irregularity (dipped_joints)", "one span"]),
    # a vehicle campaign: a train of one block instead
    ({"train": None, "speeds_kmh": None, "irregularity": HARMONIC},
     ["irregularity: only for a train campaign", "a train of one block"]),
]


@pytest.mark.parametrize("changes, words", BAD, ids=[str(i) for i in range(len(BAD))])
def test_bad_irregularity_keys_are_refused_with_a_message_naming_the_key(changes, words):
    assert_refused(config(**changes), SCHEMA, words)


def test_the_seed_count_form_is_written_out_and_every_case_stores_its_seed_and_profile():
    cfg = cc.validate(config(irregularity=PSD, smooth_reference=True,
                             sweep={"seed": {"count": 4, "first": 3}}), SCHEMA, check_cases=False)
    assert cfg["sweep"]["seed"] == [3, 4, 5, 6]
    cases = case_table(cfg)
    # the smooth reference first on the seed axis, then the seeds; the speeds fastest
    expected = [(s, v) for s, v in itertools.product([-1, 3, 4, 5, 6], SPEEDS)]
    assert list(zip(cases["seed"], cases["speed_kmh"])) == expected
    assert cases["seed"].dtype == np.int64
    for _, case in cases.iterrows():
        if case["seed"] == -1:
            assert case["irregularity"] == ""
            continue
        profile = vsi.Irregularity.from_psd("fra", seed=int(case["seed"]), track_class=5,
                                            wavelengths=(1.0, 80.0))
        assert json.loads(case["irregularity"]) == json.loads(json.dumps(profile.describe()))
    # a list of seeds, no smooth reference: the same product, seeds as written
    cases = case_table(cc.validate(config(irregularity=PSD, sweep={"seed": [7, 2]}), SCHEMA,
                                   check_cases=False))
    assert list(cases["seed"]) == [7, 7, 7, 2, 2, 2]


def test_a_summed_profile_without_a_seed_axis_and_a_campaign_without_a_profile():
    cfg = cc.validate(config(irregularity=[HARMONIC, {**PSD, "seed": 11}]), SCHEMA,
                      check_cases=False)
    cases = case_table(cfg)
    assert len(cases) == 3 and set(cases["seed"]) == {11}
    expected = (vsi.Irregularity.harmonic(0.002, 20.0)
                + vsi.Irregularity.from_psd("fra", seed=11, track_class=5)).describe()
    assert json.loads(cases["irregularity"].iloc[0]) == json.loads(json.dumps(expected))
    # a harmonic only: no seed (-1), one case per speed
    cases = case_table(cc.validate(config(irregularity=HARMONIC), SCHEMA, check_cases=False))
    assert list(cases["seed"]) == [-1] * 3
    assert json.loads(cases["irregularity"].iloc[0])["kind"] == "harmonic"
    # no profile: the columns of before, none of the profile's
    cases = case_table(cc.validate(config(), SCHEMA))
    assert "seed" not in cases.columns and "irregularity" not in cases.columns


def synthetic_cases(rng, trains=("HSLM-A1", "HSLM-A2"), seeds=range(20)) -> pd.DataFrame:
    """Cases of two trains at two speeds on 20 seeds and the smooth track, with random
    responses, one case not exited and one NaN sprung acceleration."""
    rows = []
    for train, kmh in itertools.product(trains, (200.0, 300.0)):
        for seed in (-1, *seeds):
            rows.append({"train": train, "speed_kmh": kmh, "entry_speed": kmh / 3.6,
                         "seed": seed, "status": "exited", "f1_hz": 4.0,
                         "resonance_order": 0,
                         "irregularity": "" if seed < 0 else json.dumps({"seed": seed}),
                         "max_deck_acceleration": rng.uniform(1.0, 6.0),
                         "max_contact_force_ratio": rng.uniform(1.0, 1.5),
                         "min_contact_force_ratio": rng.uniform(0.4, 1.0),
                         "max_sprung_acceleration": rng.uniform(0.1, 1.0)})
    cases = pd.DataFrame(rows)
    cases.loc[5, "status"] = "diverged"       # HSLM-A1, 200 km/h, seed 4
    cases.loc[30, "max_sprung_acceleration"] = np.nan  # HSLM-A1, 300 km/h, seed 8
    cases["case_id"] = [f"c{i:04d}" for i in range(len(cases))]
    return cases


def test_the_band_statistics_are_numpy_s_mean_and_95th_percentile_over_the_seeds():
    cases = synthetic_cases(np.random.default_rng(1))
    for column, q in (("max_deck_acceleration", 95.0), ("min_contact_force_ratio", 5.0),
                      ("max_sprung_acceleration", 95.0)):
        stats = profile_figures.band_statistics(cases, column, q)
        assert len(stats) == 4
        for _, row in stats.iterrows():
            mask = ((cases["train"] == row["train"]) & (cases["speed_kmh"] == row["speed_kmh"])
                    & (cases["seed"] >= 0) & (cases["status"] == "exited")
                    & cases[column].notna())
            x = cases.loc[mask, column].to_numpy()
            assert row["n_seeds"] == len(x)
            assert row["mean"] == pytest.approx(np.mean(x), rel=1e-14)
            assert row[f"p{q:g}"] == pytest.approx(np.percentile(x, q), rel=1e-14)
    # by hand on five values: mean 3, the 95th percentile 4.8 (linear between 4 and 5)
    five = pd.DataFrame({"train": "T", "speed_kmh": 100.0, "status": "exited",
                         "irregularity": "{}", "v": [5.0, 1.0, 4.0, 2.0, 3.0]})
    (row,) = profile_figures.band_statistics(five, "v", 95.0).to_dict("records")
    assert (row["mean"], row["p95"], row["n_seeds"]) == (3.0, pytest.approx(4.8), 5)
    # the deck acceleration's points rest on 19 (a case did not finish) to 20 seeds
    cfg = config(irregularity=PSD, smooth_reference=True, sweep={"seed": list(range(20))})
    assert profile_figures.seed_counts(cases, cfg, "max_deck_acceleration") == (19, 20)


def test_the_band_figure_draws_the_mean_the_percentile_and_the_smooth_track():
    from vsi.campaign.figures import pyplot

    cases = synthetic_cases(np.random.default_rng(2), trains=("HSLM-A1",))
    cfg = config(irregularity=PSD, smooth_reference=True, sweep={"seed": list(range(20))})
    plt = pyplot()
    fig, ax = plt.subplots()
    profile_figures.draw_band(ax, cases, cfg, "profile_deck_acceleration")
    lines = {ln.get_label(): ln.get_ydata() for ln in ax.get_lines()}
    ok = cases[cases["status"] == "exited"]
    for kmh, mean in zip((200.0, 300.0), lines["HSLM-A1: largest, mean"]):
        x = ok.loc[(ok["speed_kmh"] == kmh) & (ok["seed"] >= 0), "max_deck_acceleration"]
        assert mean == pytest.approx(x.mean())
    smooth = cases[cases["seed"] < 0].sort_values("speed_kmh")["max_deck_acceleration"]
    assert list(lines["HSLM-A1: largest, smooth track"]) == pytest.approx(list(smooth))
    assert ax.get_title() == "19 to 20 seeds per point"
    plt.close(fig)


def test_the_figures_of_a_profile_campaign():
    from vsi.campaign.figures import names

    both = names(config(irregularity=PSD, smooth_reference=True, sweep={"seed": [0, 1]}))
    assert {"deck_acceleration", "profile_deck_acceleration", "profile_contact_force",
            "profile_sprung_acceleration"} <= set(both)
    # no smooth case: no envelope of the verdict's cases
    only = names(config(irregularity=PSD, sweep={"seed": [0, 1]}))
    assert "deck_acceleration" not in only and "profile_deck_acceleration" in only
    # an unsprung train has no sprung-mass band; no profile, no band at all
    unsprung = names(config(irregularity=PSD, train={"name": "HSLM-A1", "model": "magnet_c"}))
    assert "profile_contact_force" in unsprung and "profile_sprung_acceleration" not in unsprung
    assert not any(n.startswith("profile_") for n in names(config()))


def spans_of(cases: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame({"case_id": cases["case_id"], "span": 1,
                         "max_acceleration_midspan": cases["max_deck_acceleration"],
                         "daf_midspan": 1.0 + 0.1 * cases["max_deck_acceleration"],
                         "max_deflection_midspan": 1e-3})


def test_the_verdict_judges_the_smooth_track_only():
    rng = np.random.default_rng(3)
    cases = synthetic_cases(rng)
    smooth = cases["seed"] < 0
    cases.loc[smooth, "max_deck_acceleration"] = [1.0, 2.0, 3.0, 2.5]  # the largest: 3.0
    cases.loc[~smooth, "max_deck_acceleration"] = 9.0  # the profile cases would fail
    cfg = config(irregularity=PSD, smooth_reference=True, sweep={"seed": list(range(20))})
    assert verdict.bridge_axes(cfg) == []  # the seed is the track's
    (row,) = verdict.verdict_table(cases, spans_of(cases), cfg).to_dict("records")
    assert row["max_acceleration"] == 3.0 and row["verdict"] == "pass"
    assert (row["acc_train"], row["acc_speed_kmh"]) == ("HSLM-A2", 200.0)
    assert row["n_cases"] == 4
    # only profile cases: nothing to judge, and the report says so
    from vsi.campaign.report import verdict_section

    prof = cases[~smooth]
    text = verdict_section(prof, spans_of(prof), config(irregularity=PSD,
                                                        sweep={"seed": list(range(20))}))
    assert "Verdict: no smooth-track case to judge" in text
    text = verdict_section(cases, spans_of(cases), cfg)
    assert "Judged on the 4 smooth-track cases only" in text and "80 cases on the track" in text


def test_the_report_and_the_parquet_metadata_of_a_profile_campaign(tmp_path):
    """In-process, from a synthetic dataset: the report's verdict, profile section and band
    figures; the datasets' metadata records the profile's terms."""
    import pyarrow.parquet as pq

    from vsi.campaign.batch import cases_frame
    from vsi.campaign.dataset import write_batch
    from vsi.campaign.figures import draw_all, names
    from vsi.campaign.jobs import collect_job
    from vsi.campaign.report import write_report
    from workflow_support import report_table

    cfg = cc.validate(config(irregularity=PSD, smooth_reference=True,
                             sweep={"seed": {"count": 20}}, speeds_kmh={
                                 "start": 200.0, "stop": 300.0, "step": 100.0},
                             solver={}), SCHEMA, check_cases=False)
    cases = case_table(cfg)
    synthetic = synthetic_cases(np.random.default_rng(4), trains=("HSLM-A1",))
    rows = [{**c, **{k: s[k] for k in ("status", "max_deck_acceleration",
                                       "max_contact_force_ratio", "min_contact_force_ratio",
                                       "max_sprung_acceleration")},
             "message": "", "contact_lost": False, "n_steps": 1, "energy_residual": 0.0,
             "f1_hz": 4.0, "velocity_drop_pct": 0.01, "energy_to_structure": 1e3}
            for c, (_, s) in zip(cases.to_dict("records"),
                                 synthetic.sort_values(["seed", "speed_kmh"]).iterrows())]
    frame = cases_frame(rows)
    paths = {k: str(tmp_path / "b" / f"{k}.parquet") for k in ("cases", "spans", "histories",
                                                                 "blocks")}
    write_batch(frame, spans_of(frame).assign(
        speed_at_span_end=np.nan, cumulative_velocity_drop_pct=np.nan,
        energy_to_structure_cumulative=np.nan, max_deflection_in_span=np.nan),
        pd.DataFrame({"case_id": pd.Series(dtype=object)}), paths, extra={})
    out = {k: str(tmp_path / f"{k}.parquet") for k in ("cases", "spans", "blocks")}
    out["histories"] = str(tmp_path / "histories")
    collect_job([paths["cases"]], [paths["spans"]], [paths["histories"]], out, cfg, "0" * 16,
                str(tmp_path / "collect.log"), [paths["blocks"]])
    meta = json.loads(pq.read_schema(out["cases"]).metadata[b"vsi"])
    assert meta["irregularity"]["terms"] == [{"kind": "psd", "arguments": {
        "spectrum": "fra", "track_class": 5, "wavelengths": [1.0, 80.0]}}]
    assert meta["irregularity"]["smooth_reference"] is True
    assert "per row" in meta["irregularity"]["seed"] and meta["units"]["seed"] == "1"
    stored = pd.read_parquet(out["cases"])
    assert list(stored["seed"]) == list(cases["seed"])
    assert list(stored["irregularity"]) == list(cases["irregularity"])

    figures = {n: str(tmp_path / "figures" / f"{n}.png") for n in names(cfg)}
    draw_all(out["cases"], out["spans"], out["histories"], figures, cfg)
    write_report(out["cases"], list(figures.values()), str(tmp_path / "report.html"), cfg,
                 "0" * 16, spans_path=out["spans"])
    text = (tmp_path / "report.html").read_text()
    assert text.count("<img ") == len(figures) and 'id="fig-profile_contact_force"' in text
    assert '<h2 id="irregularity">Track irregularity</h2>' in text
    assert "with 20 seeds of its random phases (0 to 19" in text
    smooth = synthetic[synthetic["seed"] < 0]["max_deck_acceleration"].max()
    assert "Judged on the 2 smooth-track cases only" in text
    assert f"{smooth:.4g}"[:4] in text.split('id="verdict-table"')[1].split("</table>")[0]
    table = report_table(tmp_path / "report.html")
    assert [r["track"] for r in table[:3]] == ["smooth", "smooth", "psd"]
    assert [r["seed"] for r in table[:3]] == ["-1", "-1", "0"]


def test_the_cost_model_counts_the_approach():
    from vsi.campaign.cost import CASE_S, DOF_S, TRAIN_STEP_S, estimated_cost_s

    cfg = cc.validate(config(train="HSLM-A1", motion="prescribed"), SCHEMA)
    cases = case_table(cfg)
    # moving forces: (travel / v0) 40 f_c steps, each TRAIN_STEP_S + DOF_S x 83 + BLOCK_S
    # x n_on with n_on = 50 x 20 / travel: the approach adds 100 m of steps at the fixed
    # cost and the stepped unknowns' (the blocks' cost per step falls as it rises in steps)
    base = estimated_cost_s(cases, {}).to_numpy() - CASE_S
    more = estimated_cost_s(cases, {"approach_length": 100.0}).to_numpy() - CASE_S
    f_c = 36.0  # f3 = 9 f1 of one simply supported span
    per_step = TRAIN_STEP_S + DOF_S * 83
    added = 100.0 * 40 * f_c / cases["entry_speed"].to_numpy() * per_step
    assert more - base == pytest.approx(added, rel=1e-4)


def test_the_shipped_irregularity_campaign_has_20_seeds_and_a_smooth_case_at_4_speeds():
    base = yaml.safe_load((PROJECT / "config" / "config.yaml").read_text())
    user = yaml.safe_load((PROJECT / "config" / "irregularity.yaml").read_text())
    merged = {**base, **user, "guideway": {**base["guideway"], **user["guideway"]}}
    cfg = cc.validate(merged, SCHEMA, check_cases=True)
    cases = case_table(cfg)
    # 200, 300, 400 km/h and HSLM-A1's f1 D = 4 Hz x 18 m = 72 m/s = 259.2 km/h
    speeds = [200.0, 259.2, 300.0, 400.0]
    assert len(cases) == 4 * 21 and cases["speed_kmh"].tolist()[:4] == pytest.approx(speeds,
                                                                                    rel=1e-5)
    assert cases["seed"].tolist() == [s for s in range(-1, 20) for _ in speeds]
    assert cfg["solver"]["approach_length"] == 100.0 and cfg["motion"] == "free"
    # HSLM-A1's load: 2 t of magnet and 15.329 t sprung an axle, P / g = 170 kN / 9.81
    train = json.loads(cases["train_spec"].iloc[0])
    assert train["mass"] + train["suspension"]["mass"] == pytest.approx(170e3 / 9.81, rel=1e-4)


# --- a small campaign through the real snakemake ---

#: Two bogies of sprung magnets over the 20 m deck on three FRA class 5 profiles and the smooth
#: track, at two speeds, with a run-in of 20 m: 8 cases of a few thousand steps each.
ROUGH = {
    "campaign": "rough",
    "motion": "free",
    "train": {"blocks": [{"position": 0.0}, {"position": 2.5}, {"position": 15.0},
                         {"position": 17.5}],
              "model": "magnet_c", "mass": 2000.0, "force_y": -20.0e3,
              "suspension": {"mass": 8000.0, "stiffness": 1.2e6, "damping": 2.0e4,
                             "force_y": -78.5e3}},
    "track": "ballasted",
    "guideway": TRAINS["guideway"],
    "speeds_kmh": {"start": 200.0, "stop": 300.0, "step": 100.0},
    "irregularity": {"kind": "psd", "spectrum": "fra", "track_class": 5,
                     "wavelengths": [2.0, 80.0]},
    "smooth_reference": True,
    "sweep": {"seed": {"count": 3}},
    "solver": {"approach_length": 20.0},
    "batch_size": 4,
    "history_points_per_span": 20,
}


@pytest.fixture(scope="module")
def rough():
    from workflow_support import run_campaign

    return run_campaign("rough", ROUGH) / "results" / "rough"


@pytest.mark.workflow
def test_a_profile_campaign_runs_each_seed_as_a_single_simulate_would(rough):
    import pyarrow.parquet as pq

    from vsi.trains import train_from_spec

    cases = pd.read_parquet(rough / "cases.parquet")
    assert len(cases) == 8 and (cases["status"] == "exited").all()
    assert list(cases["seed"]) == [-1, -1, 0, 0, 1, 1, 2, 2]
    g = vsi.Guideway(spans=[20.0], EI=1.5563e10, EA=1.0e10, mass_per_length=15000.0,
                     layout="simply_supported", damping_ratio=0.01)
    train = train_from_spec(ROUGH["train"])
    for seed in (-1, 1):
        case = cases[(cases["seed"] == seed) & (cases["speed_kmh"] == 300.0)].iloc[0]
        profile = None if seed < 0 else vsi.Irregularity.from_psd(
            "fra", seed=seed, track_class=5, wavelengths=(2.0, 80.0))
        r = vsi.simulate(vsi.Guideway(**{**{f: getattr(g, f) for f in (
            "spans", "EI", "EA", "mass_per_length", "layout", "damping_ratio")},
            "irregularity": profile}), train, 300 / 3.6, "free", approach_length=20.0)
        assert case["irregularity"] == r.summary["irregularity"]
        for col in ("max_deck_acceleration", "max_contact_force_ratio",
                    "min_contact_force_ratio"):
            assert case[col] == pytest.approx(r.summary[col], rel=1e-12, abs=1e-15), col
        assert case["max_sprung_acceleration"] == pytest.approx(
            r.blocks["max_sprung_acceleration"].max(), rel=1e-12)
    # the profile is felt: every seed's sprung masses move otherwise than on the smooth track
    smooth = cases[cases["seed"] < 0].set_index("speed_kmh")["max_sprung_acceleration"]
    for _, case in cases[cases["seed"] >= 0].iterrows():
        assert abs(case["max_sprung_acceleration"] / smooth[case["speed_kmh"]] - 1) > 1e-3
    meta = json.loads(pq.read_schema(rough / "spans.parquet").metadata[b"vsi"])
    assert meta["irregularity"]["terms"][0]["arguments"]["spectrum"] == "fra"
    assert meta["irregularity"]["approach_length"] == 20.0
    hist = pd.read_parquet(rough / "histories")
    assert set(hist["seed"]) == {-1, 0, 1, 2}


@pytest.mark.workflow
def test_the_profile_campaign_s_report_judges_the_smooth_track_and_bands_the_seeds(rough):
    from test_railway_campaign import table

    text = (rough / "report.html").read_text()
    cases = pd.read_parquet(rough / "cases.parquet")
    (row,) = table(rough / "report.html", "verdict-table")
    smooth = cases[cases["seed"] < 0]
    assert float(row["max deck acceleration (m/s²)"]) == pytest.approx(
        smooth["max_deck_acceleration"].max(), rel=5e-4)
    assert "Judged on the 2 smooth-track cases only" in text
    assert "with 3 seeds of its random phases (0 to 2" in text
    for name in ("profile_deck_acceleration", "profile_contact_force",
                 "profile_sprung_acceleration", "deck_acceleration"):
        assert f'id="fig-{name}"' in text
