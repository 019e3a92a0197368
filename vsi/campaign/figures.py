"""Campaign figures, drawn with matplotlib (Agg) to PNG files.

Figures that fix some sweep axes hold each at its *reference value*, the middle entry of its
list in the configuration; the time-history figures draw the ``report_cases`` (or an
automatic choice: every entry speed at the largest span count, other axes at reference).
"""

from __future__ import annotations

import os

import numpy as np
import pandas as pd

from . import deck_figures, maps, profile_figures
from .cases import reference
from .numbers import label

TITLES = {
    "speed_ratio": "Speed ratio against position (cf. the paper's Fig. 2)",
    "deflection": "Contact-point deflection over the static deflection (cf. Fig. 3)",
    "contact_force": "Contact force ratio against normalised time (cf. Fig. 4)",
    "cumulative_drop": "Cumulative velocity drop against span index",
    "exit_drop": "Exit velocity drop against entry speed",
    "energy": "Energy left in the structure against entry speed",
    "daf": "Dynamic amplification against the speed parameter",
    "energy_residual": "Energy-balance residual of every case",
    "energy_balance": "Where the vehicle's kinetic energy went, case by case",
    "accuracy_map": "Accuracy of prescribed motion: each case against its free twin",
    **deck_figures.TITLES,
    **profile_figures.TITLES,
}
#: The figures of a train campaign besides the deck's (the others draw one vehicle).
TRAIN_FIGURES = ("energy_residual",)
MAX_LINES = 6
MAX_HISTORY_CASES = 6


def names(config: dict) -> tuple[str, ...]:
    """The figures of a campaign: every one of ``TITLES``, but the accuracy map only where
    ``motion`` is swept over both motions."""
    if config.get("train") is not None:
        return (*deck_figures.names(config), *profile_figures.names(config), *TRAIN_FIGURES)
    both = set(config["sweep"].get("motion", [])) == {"free", "prescribed"}
    return tuple(n for n in TITLES if (n != "accuracy_map" or both)
                 and n not in deck_figures.TITLES and n not in profile_figures.TITLES)


def pyplot():
    """matplotlib's pyplot on the Agg backend, imported on first use (not by a dry run)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def series_axes(config: dict) -> list[str]:
    """Up to two swept axes other than ``entry_speed`` that distinguish the lines of a plot."""
    return [k for k in config["sweep"] if k != "entry_speed"][:2]


def _at_reference(cases: pd.DataFrame, config: dict, free: list[str]) -> pd.DataFrame:
    keep = np.ones(len(cases), dtype=bool)
    for k, v in reference(config).items():
        if k not in free:
            keep &= (cases[k] == v).to_numpy()
    return cases[keep]


def history_cases(cases: pd.DataFrame, config: dict) -> list[str]:
    """case_ids drawn in the time-history figures."""
    if config.get("report_cases"):
        return list(config["report_cases"])
    pick = cases
    if "n_spans" in config["sweep"]:
        pick = pick[pick["n_spans"] == max(config["sweep"]["n_spans"])]
    pick = _at_reference(pick, config, ["entry_speed", "n_spans"])
    ids = list(pick.sort_values("entry_speed", kind="stable")["case_id"])
    if len(ids) > MAX_HISTORY_CASES:
        ids = [ids[i] for i in np.linspace(0, len(ids) - 1, MAX_HISTORY_CASES).round()
               .astype(int)]
    return ids


def read_histories(path: str, case_ids: list[str]) -> pd.DataFrame:
    """Stored histories of ``case_ids`` (empty frame if there are none)."""
    files = [f for _, _, fs in os.walk(path) for f in fs if f.endswith(".parquet")]
    if not files or not case_ids:
        return pd.DataFrame(columns=["case_id", "t", "Y"])
    import pyarrow.dataset as ds

    data = ds.dataset(path, format="parquet", partitioning="hive")
    return data.to_table(filter=ds.field("case_id").isin(case_ids)).to_pandas()


def _label(row, axes) -> str:
    return ", ".join(label(k, row[k]) for k in axes)


def _empty(ax, text="no data"):
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="0.4")


def _histories_figure(ax, cases, hist, ids, y_of, x_of, boundaries: bool):
    drawn = False
    for cid in ids:
        h = hist[hist["case_id"] == cid].sort_values("t")
        if h.empty:
            continue
        case = cases.set_index("case_id").loc[cid]
        ax.plot(x_of(h, case), y_of(h, case), lw=1.2,
                label=f"{cid}: v0={case['entry_speed']:g} m/s, n={case['n_spans']}")
        drawn = True
    if boundaries and ids:
        sel = cases[cases["case_id"].isin(ids)]
        if len(sel):
            longest = sel.loc[(sel["n_spans"] * sel["span_length"]).idxmax()]
            for k in range(int(longest["n_spans"]) + 1):
                ax.axvline(k * longest["span_length"], color="0.6", ls=":", lw=0.8)
    if drawn:
        ax.legend(fontsize=7)
    else:
        _empty(ax)


def _lines_against_speed(ax, cases, config, y_col, scale=1.0):
    """One line per combination of the series axes: colour by the first, style by the second."""
    axes = series_axes(config)
    sub = _at_reference(cases, config, ["entry_speed", *axes])
    values = [sorted(sub[a].unique()) for a in axes]
    colours = pyplot().rcParams["axes.prop_cycle"].by_key()["color"]
    styles = ["-", "--", ":", "-."]
    groups = sub.groupby(axes, sort=True) if axes else [((), sub)]
    drawn = False
    for key, g in groups:
        key = key if isinstance(key, tuple) else (key,)
        g = g.sort_values("entry_speed")
        if not g[y_col].notna().any():
            continue
        colour = colours[values[0].index(key[0]) % len(colours)] if axes else None
        style = styles[values[1].index(key[1]) % len(styles)] if len(axes) > 1 else "-"
        ax.plot(g["entry_speed"], g[y_col] * scale, marker="o", ms=3, lw=1.2, color=colour,
                ls=style, label=_label(g.iloc[0], axes) if axes else None)
        drawn = True
    ax.set_xlabel("entry speed v0 (m/s)")
    if drawn and axes:
        ax.legend(fontsize=7)
    if not drawn:
        _empty(ax)


def _layout(fig) -> None:
    """Fixed margins, in inches, for the figure's grid of panels: ``tight_layout`` would draw
    every figure once more to measure it, a quarter of the figures' time."""
    width, height = fig.get_size_inches()
    rows = fig.axes[0].get_subplotspec().get_gridspec().nrows
    titled = any(ax.get_title() for ax in fig.axes)
    fig.subplots_adjust(left=1.0 / width, right=1.0 - 0.25 / width, bottom=0.7 / height,
                        top=1.0 - (0.75 if titled else 0.45) / height, wspace=0.35,
                        hspace=1.2 * rows / height)  # about 1 inch between rows


def draw_all(cases_path: str, spans_path: str, histories_path: str, outputs: dict,
             config: dict) -> None:
    """Write every figure of ``TITLES`` to ``outputs[name]`` (PNG)."""
    plt = pyplot()
    cases = pd.read_parquet(cases_path)
    if config.get("train") is not None:
        return _draw_train_figures(plt, cases, outputs, config)
    spans = pd.read_parquet(spans_path)
    ids = [c for c in history_cases(cases, config) if c in set(cases["case_id"])]
    hist = read_histories(histories_path, ids)
    threshold = config["energy_residual_threshold"]

    def new(name, ncols=1):
        fig, axs = plt.subplots(1, ncols, figsize=(6.4 * ncols, 4.0), squeeze=False)
        fig.suptitle(TITLES[name], fontsize=10)
        return fig, axs[0]

    figs = {}
    fig, (ax,) = new("speed_ratio")
    _histories_figure(ax, cases, hist, ids, lambda h, c: h["Ydot"] / c["entry_speed"],
                      lambda h, c: h["Y"], boundaries=True)
    ax.set(xlabel="position Y (m); dotted: supports", ylabel="speed ratio Ydot / v0")
    figs["speed_ratio"] = fig

    fig, (ax,) = new("deflection")
    _histories_figure(ax, cases, hist, ids,
                      lambda h, c: h["u2_contact"] / c["static_max_deflection"],
                      lambda h, c: h["Y"], boundaries=True)
    ax.set(xlabel="position Y (m); dotted: supports",
           ylabel="u2 at contact / largest static deflection")
    figs["deflection"] = fig

    fig, (ax,) = new("contact_force")
    _histories_figure(ax, cases, hist, ids, lambda h, c: h["contact_force_y"] / c["force_y"],
                      lambda h, c: h["t"] * c["entry_speed"] / (c["n_spans"] * c["span_length"]),
                      boundaries=False)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set(xlabel="normalised time t v0 / L_total", ylabel="contact force ratio Fc_y / F2")
    figs["contact_force"] = fig

    fig, (ax,) = new("cumulative_drop")
    pick = cases
    if "n_spans" in config["sweep"]:
        pick = pick[pick["n_spans"] == max(config["sweep"]["n_spans"])]
    pick = _at_reference(pick, config, ["entry_speed", "n_spans"])
    joined = spans.merge(pick[["case_id", "entry_speed"]], on="case_id")
    for v0, g in joined.groupby("entry_speed", sort=True):
        ax.plot(g["span"], g["cumulative_velocity_drop_pct"], "o-", ms=3, label=f"v0={v0:g} m/s")
    if len(joined):
        ax.legend(fontsize=7)
        ax.set_xticks(sorted(joined["span"].unique()))
    else:
        _empty(ax)
    ax.set(xlabel="span index", ylabel="cumulative velocity drop (%)")
    figs["cumulative_drop"] = fig

    series = series_axes(config)
    if "entry_speed" in config["sweep"] and series and \
            np.prod([len(config["sweep"][k]) for k in series]) > MAX_LINES:
        figs["exit_drop"] = maps.draw_exit_drop_maps(plt, cases, config, series,
                                                     TITLES["exit_drop"])
    else:
        fig, (ax,) = new("exit_drop")
        _lines_against_speed(ax, cases, config, "velocity_drop_pct")
        ax.set_ylabel("velocity drop at exit (%)")
        figs["exit_drop"] = fig

    fig, (ax1, ax2) = new("energy", 2)
    _lines_against_speed(ax1, cases, config, "energy_to_structure")
    ax1.set_ylabel("energy to structure (J)")
    _lines_against_speed(ax2, cases, config, "energy_fraction", scale=100.0)
    ax2.set_ylabel("share of entry kinetic energy (%)")
    figs["energy"] = fig

    fig, (ax,) = new("daf")
    ok = cases[np.isfinite(cases["daf"]) & np.isfinite(cases["speed_parameter"])]
    colour = "n_spans" if "n_spans" in config["sweep"] else None
    if len(ok):
        for key, g in (ok.groupby(colour, sort=True) if colour else [(None, ok)]):
            ax.plot(g["speed_parameter"], g["daf"], "o", ms=4,
                    label=f"n_spans={key}" if colour else None)
        if colour:
            ax.legend(fontsize=7)
    else:
        _empty(ax)
    ax.set(xlabel="speed parameter v0 / (2 f1 L)", ylabel="DAF = max deflection / static")
    figs["daf"] = fig

    fig, (ax,) = new("energy_residual")
    _draw_residual(ax, cases, threshold)
    figs["energy_residual"] = fig

    fig, (ax,) = new("energy_balance")
    maps.draw_energy_balance(ax, cases)
    figs["energy_balance"] = fig

    if "accuracy_map" in outputs:
        figs["accuracy_map"] = maps.draw_accuracy_map(plt, cases, config,
                                                      TITLES["accuracy_map"])
    _save(plt, figs, outputs)


def _draw_train_figures(plt, cases, outputs, config) -> None:
    figs = {}
    for name in outputs:
        wide = name in ("interaction", "train_energy")
        fig, axs = plt.subplots(1, 2 if wide else 1, figsize=(12.8 if wide else 6.4, 4.0),
                                squeeze=False)
        fig.suptitle(TITLES[name], fontsize=10)
        if name in deck_figures.ENVELOPES:
            deck_figures.draw_envelope(axs[0][0], cases, config, name)
        elif name in profile_figures.BANDS:
            profile_figures.draw_band(axs[0][0], cases, config, name)
        elif name == "train_energy":
            deck_figures.draw_train_energy(axs[0], cases, config)
        elif wide:
            deck_figures.draw_interaction(axs[0], cases, config)
        else:
            _draw_residual(axs[0][0], cases, config["energy_residual_threshold"])
        figs[name] = fig
    _save(plt, figs, outputs)


def _save(plt, figs, outputs) -> None:
    from ..io import atomic_path

    for name, fig in figs.items():
        if name not in outputs:
            plt.close(fig)
            continue
        _layout(fig)
        with atomic_path(outputs[name]) as tmp:
            fig.savefig(tmp, format="png", dpi=100)
        plt.close(fig)


def _draw_residual(ax, cases, threshold) -> None:
    res = cases["energy_residual"].abs().to_numpy()
    x = np.arange(len(cases))
    finite = np.isfinite(res)
    high = finite & (res > threshold)
    ax.semilogy(x[finite & ~high], np.maximum(res[finite & ~high], 1e-18), "o", ms=3,
                label="within threshold")
    if high.any():
        ax.semilogy(x[high], res[high], "o", ms=4, color="tab:red", label="above threshold")
    if threshold > 0:
        ax.axhline(threshold, color="tab:red", ls="--", lw=0.8, label=f"threshold {threshold:g}")
    ax.legend(fontsize=7)
    ax.set(xlabel="case index (case_id order)", ylabel="|energy residual|")
