"""The campaign report: one self-contained HTML file (figures embedded as base64 PNG data URIs,
no scripts, no network) with a table of every case and its flags."""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..io import write_text_atomic
from . import profiles
from .figures import TITLES
from .maps import ACCURACY, accuracy_table
from .numbers import number, with_unit
from .profile_figures import seed_counts
from .verdict import (bridge_axes, limit, paired_axes, paired_differences, reference_value,
                      resonance_table, verdict_table)


def read_captions(folder: str | Path) -> dict[str, str]:
    """Figure captions from ``<name>.rst`` files (the ``snakemake --report`` captions), as
    plain text."""
    out = {}
    for path in Path(folder).glob("*.rst"):
        text = " ".join(path.read_text(encoding="utf-8").split())
        out[path.stem] = text.replace("``", "")
    return out

FAILED = ("diverged", "time_limit", "error")


def flags(cases: pd.DataFrame, threshold: float) -> pd.DataFrame:
    """Boolean flags of every case: contact lost, stalled, failed, residual above threshold."""
    res = cases["energy_residual"].abs()
    return pd.DataFrame({
        "contact_lost": cases["contact_lost"].astype(bool) | (cases["status"] == "contact_lost"),
        "stalled": cases["status"] == "stalled",
        "failed": cases["status"].isin(FAILED),
        "residual_high": res.gt(threshold) & np.isfinite(res),
    }, index=cases.index)


def _fmt(x) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else ""
    if isinstance(x, (float, np.floating)):
        return "" if math.isnan(x) else number(x)
    return html.escape(str(x))


CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 75em; color: #222; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
table { border-collapse: collapse; font-size: 0.8em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.4em; text-align: right; }
td.text { text-align: left; } td.message { text-align: left; min-width: 28em; }
tr.flagged, tr.fail { background: #fde8e8; } tr.pass { background: #e8f6e8; }
code { background: #f4f4f4; padding: 0 0.2em; }
"""


def write_report(cases_path: str, figure_paths: list[str], out_path: str, config: dict,
                 config_hash: str, captions: dict[str, str] | None = None,
                 spans_path: str | None = None) -> None:
    """Write the HTML report of a campaign to ``out_path`` (atomically); ``captions`` maps a
    figure name to its caption (default: its title). A train campaign's report opens with
    its verdict, from ``spans_path``."""
    import vsi

    cases = pd.read_parquet(cases_path)
    threshold = config["energy_residual_threshold"]
    f = flags(cases, threshold)
    counts = cases["status"].value_counts().to_dict()
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>vsi campaign {html.escape(config['campaign'])}</title>",
        f"<style>{CSS}</style></head><body>",
        f"<h1>vsi campaign <code>{html.escape(config['campaign'])}</code></h1>",
        f"<p>vsi {html.escape(vsi.__version__)}, config hash <code>{config_hash}</code>, "
        f"motion <code>{html.escape(config['motion'])}</code>. {len(cases)} cases: "
        + ", ".join(f"{n} {html.escape(str(s))}" for s, n in sorted(counts.items()))
        + f". Flags: {int(f['contact_lost'].sum())} lost contact, "
        f"{int(f['stalled'].sum())} stalled, {int(f['failed'].sum())} failed, "
        f"{int(f['residual_high'].sum())} with |energy residual| &gt; {threshold:g}.</p>",
        "<p>Sweep: " + "; ".join(
            f"<code>{html.escape(k)}</code> = {html.escape(with_unit(k, v))}"
            for k, v in config["sweep"].items()) + ". Figures that fix an axis use its middle "
        "value.</p>",
    ]
    if "train" in cases.columns and spans_path is not None:
        parts.append(verdict_section(cases, pd.read_parquet(spans_path), config))
    if profiles.has_profile(config):
        parts.append(profile_section(cases, config))
    for path in figure_paths:
        name = Path(path).stem
        if name == "accuracy_map":
            parts.append(_accuracy_section(cases))
        data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
        parts.append(f'<figure id="fig-{name}"><img alt="{html.escape(TITLES[name])}" '
                     f'src="data:image/png;base64,{data}">'
                     f"<figcaption><b>{html.escape(TITLES[name])}.</b> "
                     f"{html.escape((captions or {}).get(name, ''))}</figcaption></figure>")
    parts.append(_table(cases, f, config))
    parts.append("</body></html>")
    write_text_atomic("\n".join(parts) + "\n", out_path)


def _cells(values, tag="td") -> str:
    """Table cells: text left-aligned, numbers as an engineer writes them."""
    out = []
    for v in values:
        if isinstance(v, str):
            out.append(f'<{tag} class="text">{html.escape(v)}</{tag}>')
        else:
            out.append(f"<{tag}>{_fmt(v)}</{tag}>")
    return "".join(out)


def verdict_section(cases: pd.DataFrame, spans: pd.DataFrame, config: dict) -> str:
    """The verdict table (per span and bridge-axes combination), the resonance speeds and
    the paired comparison's summary, as HTML; of the smooth-track cases only."""
    judged, note = profiles.smooth(cases), ""
    if profiles.has_profile(config) and not len(judged):
        return ('<h2 id="verdict">Verdict: no smooth-track case to judge</h2><p>EN 1991-2 '
                "§6.4.6 defines the check on a smooth track, and every one of the "
                f"{len(cases)} cases of this campaign rides a track profile: "
                "<code>smooth_reference: true</code> adds a smooth-track case to every "
                "combination of the other axes. The cases on the profile are in the section "
                '<a href="#irregularity">Track irregularity</a>.</p>')
    if profiles.has_profile(config):
        note = (f"<p>Judged on the {len(judged)} smooth-track cases only, as EN 1991-2 "
                f"defines the check; the {len(cases) - len(judged)} cases on the track "
                'profile are not judged (<a href="#irregularity">Track irregularity</a>).'
                "</p>")
    table = verdict_table(cases, spans, config)
    axes = bridge_axes(config)
    head = [*axes, "span", "max deck acceleration (m/s²)", "at train", "at speed (km/h)",
            "limit (m/s²)", "verdict", "max 1 + φ'dyn", "1 + φ'dyn at train",
            "1 + φ'dyn at speed (km/h)", "max deflection (m)", "cases", "not exited"]
    keys = [*axes, "span", "max_acceleration", "acc_train", "acc_speed_kmh", "limit",
            "verdict", "max_daf", "daf_train", "daf_speed_kmh", "max_deflection", "n_cases",
            "n_not_exited"]
    rows = []
    for r in table.to_dict("records"):
        cells = _cells([r.get(k, math.nan) if k not in ("acc_train", "daf_train")
                        else str(r.get(k, "")) for k in keys])
        rows.append(f'<tr class="{r["verdict"]}">{cells}</tr>')
    res = resonance_table(cases)
    res_rows = "".join(
        "<tr>" + _cells([str(r["train"])]
                        + [r[k] for k in ("coach_length", "f1_hz", "v1", "v2", "v3", "v4")])
        + "</tr>"
        for r in res.to_dict("records"))
    worst = table["verdict"].isin(["fail"]).any()
    summary = ("fail: the limit is crossed" if worst else
               "pass" if (table["verdict"] == "pass").all() else "incomplete: some cases did "
               "not finish")
    out = [f'<h2 id="verdict">Verdict: {html.escape(summary)}</h2>',
           "<p>EN 1991-2 §6.4.6 with EN 1990 A2.4.4.2.1: per span, the largest vertical deck "
           "acceleration at midspan (the modes up to the cut-off <code>f_c</code>) over every "
           f"train and speed, against {limit(config):g} m/s² "
           f"(<code>track: {html.escape(config['track'])}</code>); the largest dynamic factor "
           "<code>1 + φ'dyn</code> (<code>daf_midspan</code>) and midspan deflection. A "
           "verdict is <code>incomplete</code> where the limit is not crossed but a case did "
           "not finish.</p>", note,
           f'<table id="verdict-table"><thead><tr>{_cells(head, "th")}</tr></thead>'
           f"<tbody>{''.join(rows)}</tbody></table>",
           '<h3 id="resonance-speeds">Resonance speeds</h3><p><code>v_i = f1 D / i</code> '
           "(km/h) inside the campaign's range, <code>f1</code> the deck's first bending "
           "frequency, <code>D</code> the coach length (HSLM trains; a CSV axle list or a list "
           "of blocks has none); blank: outside the range or not asked for "
           "(<code>resonances</code>).</p>",
           '<table id="resonance-table"><thead><tr>'
           + _cells(["train", "D (m)", "f1 (Hz)", "v1 (km/h)", "v2 (km/h)", "v3 (km/h)",
                     "v4 (km/h)"], "th") + f"</tr></thead><tbody>{res_rows}</tbody></table>"]
    for axis in paired_axes(config):
        pairs = paired_differences(cases, config, axis)
        if len(pairs):
            ref = reference_value(config, axis)
            d = pairs.loc[pairs["d_acceleration"].abs().idxmax()]
            out.append(f"<p>Paired by <code>{html.escape(axis)}</code> against "
                       f"<code>{html.escape(str(ref))}</code> ({len(pairs)} pairs): the largest "
                       f"change of the deck acceleration is {number(d['d_acceleration'])} m/s² "
                       f"({html.escape(str(d['train']))} at {number(d['speed_kmh'])} km/h, "
                       f"<code>{html.escape(axis)} = {html.escape(str(d[axis]))}</code>); "
                       "the verdict table gives the verdict of each.</p>")
    return "\n".join(out)


def profile_section(cases: pd.DataFrame, config: dict) -> str:
    """What the campaign's track profile is, the seeds its statistics rest on and why the
    verdict leaves it out, as HTML."""
    on = profiles.on_profile(cases)
    terms = "".join(
        f"<li><code>{html.escape(t['kind'])}</code>: " + (", ".join(
            f"<code>{html.escape(k)}</code> = {html.escape(str(v))}" for k, v in t.items()
            if k != "kind") or "no arguments") + "</li>"
        for t in profiles.terms(config["irregularity"]))
    seeds = sorted(set(on["seed"])) if len(on) else []
    seeds = [x for x in seeds if x != profiles.NO_SEED]
    lo, hi = seed_counts(cases, config, "max_deck_acceleration")
    rests = f"{lo} seed{'s' * (lo != 1)}" if lo == hi else (
        f"{lo} to {hi} seeds (cases that did not finish are left out)")
    approach = float((config.get("solver") or {}).get("approach_length") or 0.0)
    sum_ = isinstance(config["irregularity"], list)
    return ('<h2 id="irregularity">Track irregularity</h2>'
            f"<p>The track profile{', the sum of' if sum_ else ''}:</p><ul>{terms}</ul>"
            f"<p>{len(on)} cases ride it"
            + (f", with {len(seeds)} seeds of its random phases ({number(seeds[0])} to "
               f"{number(seeds[-1])}; column <code>seed</code> of "
               "<code>cases.parquet</code>)" if seeds else "")
            + f", {len(cases) - len(on)} the smooth track. The train starts with its first "
            f"block {number(approach)} m before the first span (<code>solver.approach_length"
            "</code>), and every block rides the profile, on the approach as on the spans. "
            "The figures on the profile show, per train and speed, the mean and the "
            "95th percentile over the seeds of the largest deck acceleration, contact-force "
            "ratio and sprung-mass acceleration (the 5th percentile of the smallest "
            "contact-force ratio), the smooth track dashed; every point of the deck "
            f"acceleration rests on {rests}. The EN 1991-2 verdict is of the "
            "smooth-track cases only, as the standard defines the check.</p>")


def _accuracy_section(cases: pd.DataFrame) -> str:
    """Heading and summary of the accuracy map: the pairs, and the largest differences."""
    table = accuracy_table(cases)
    lines = []
    for col, name in ACCURACY:
        d = table[f"{col}_rel_diff"].abs() if len(table) else pd.Series(dtype=float)
        if d.notna().any():
            worst = table.loc[d.idxmax()]
            lines.append(f"<li>{html.escape(name)}: largest difference {100 * d.max():.3g} % "
                         f"(<code>{html.escape(worst['case_id'])}</code> against "
                         f"<code>{html.escape(worst['twin_case_id'])}</code>); "
                         f"{int((d > 0.01).sum())} of {int(d.notna().sum())} pairs above 1 %, "
                         f"{int((d > 0.1).sum())} above 10 %</li>")
    return ('<h2 id="accuracy-map">Accuracy of prescribed motion</h2>'
            f"<p>{len(table)} free cases, each paired with its prescribed twin (every other "
            "parameter equal; column <code>twin_case_id</code> of "
            "<code>cases.parquet</code>).</p>" + (f"<ul>{''.join(lines)}</ul>" if lines else ""))


def _table(cases: pd.DataFrame, f: pd.DataFrame, config: dict) -> str:
    axes = list(config["sweep"])
    twin = ["twin_case_id"] if "twin_case_id" in cases and cases["twin_case_id"].notna().any() \
        else []
    cols = ["case_id", *twin, *axes, "status", "exit_speed", "velocity_drop_pct", "daf",
            "energy_to_structure", "energy_fraction", "energy_residual", "wall_time_s"]
    if "irregularity" in cases.columns:  # the track of each case: smooth, or the profile
        kinds = "+".join(t["kind"] for t in profiles.terms(config["irregularity"]))
        cases = cases.assign(track=np.where(cases["irregularity"] == profiles.SMOOTH,
                                            "smooth", kinds))
        axes = [*axes, "track", *(["seed"] if "seed" not in axes else [])]
    if "train" in cases.columns:
        axes = [a for a in axes if a != "train"]
        cols = ["case_id", *twin, "train", "speed_kmh", *axes, "status",
                "max_deck_acceleration", "daf_midspan", "max_deflection_midspan",
                "energy_residual", "wall_time_s"]
    flag_names = {"contact_lost": "contact lost", "stalled": "stalled", "failed": "failed",
                  "residual_high": "residual high"}
    head = "".join(f"<th>{html.escape(c)}</th>" for c in [*cols, *flag_names.values(),
                                                            "message"])
    rows = []
    for i, case in cases.iterrows():
        flagged = bool(f.loc[i].any())
        cells = "".join(f'<td class="text">{_fmt(case[c])}</td>'
                        if c in ("case_id", "twin_case_id", "status", "train", "track")
                        else f"<td>{_fmt(case[c])}</td>" for c in cols)
        cells += "".join(f"<td>{'yes' if f.loc[i, k] else ''}</td>" for k in flag_names)
        cells += f'<td class="message">{html.escape(str(case["message"]))}</td>'
        rows.append(f'<tr class="{"flagged" if flagged else ""}">{cells}</tr>')
    return (f'<h2>All cases</h2><p>Flagged rows are shaded.</p><table id="cases">'
            f"<thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>")
