"""Figures of a train campaign on a track profile: per train and speed, the mean and a
percentile over the seeds of the deck acceleration, the contact-force ratio and the
sprung-mass acceleration, drawn as a band from the mean to the percentile, with the
smooth-track case's line where there is one.

The statistics are over the exited cases on the profile, one per seed (a profile without a
``psd`` term is one "seed"), the other swept axes at their reference value; the percentile is
numpy's (linear interpolation between the sorted values): the 95th of a largest value, the
5th of a smallest (the contact force's unloading side).
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from . import profiles, verdict
from .deck_figures import held

TITLES = {
    "profile_deck_acceleration": "Deck acceleration on the profile: mean and 95th "
                                 "percentile over the seeds",
    "profile_contact_force": "Contact-force ratio on the profile: mean and 95 % bounds "
                             "over the seeds",
    "profile_sprung_acceleration": "Sprung-mass acceleration on the profile: mean and "
                                   "95th percentile over the seeds",
}
#: figure: its bands (column, percentile, what it is) and the y label
BANDS = {
    "profile_deck_acceleration": ((("max_deck_acceleration", 95.0, "largest"),),
                                  "largest deck acceleration (m/s²)"),
    "profile_contact_force": ((("max_contact_force_ratio", 95.0, "largest"),
                               ("min_contact_force_ratio", 5.0, "smallest")),
                              "contact force / static load"),
    "profile_sprung_acceleration": ((("max_sprung_acceleration", 95.0, "largest"),),
                                    "largest sprung-mass acceleration (m/s²)"),
}
GROUP = ("train", "speed_kmh")


def has_suspension(config: dict) -> bool:
    """Does some train of the campaign carry a sprung mass (``Suspension``)?"""
    from . import railway

    for spec in config["sweep"].get("train", [config["train"]]):
        for model in config["sweep"].get("model", [None]):
            try:
                train = railway.build_train(json.dumps(railway.spec_of(spec, model)))
            except (ValueError, TypeError, OSError):
                continue
            if any(s is not None for s in (train.suspensions or ())):
                return True
    return False


def names(config: dict) -> tuple[str, ...]:
    """The band figures of a campaign with a track profile (the sprung-mass one where a train
    has a suspension); none without a profile."""
    if not profiles.has_profile(config):
        return ()
    return tuple(n for n in TITLES
                 if n != "profile_sprung_acceleration" or has_suspension(config))


def band_statistics(cases: pd.DataFrame, column: str, q: float,
                    by: tuple[str, ...] = GROUP) -> pd.DataFrame:
    """One row per combination of ``by`` (sorted) over the exited cases on the profile with
    a finite ``column``: its ``mean``, its ``q``-th percentile ``p<q>`` and ``n_seeds``, the
    cases they rest on."""
    ok = profiles.on_profile(cases)
    ok = ok[(ok["status"] == "exited") & np.isfinite(ok[column].to_numpy(dtype=float))]
    rows = []
    for key, g in ok.groupby(list(by), sort=True):
        x = g[column].to_numpy(dtype=float)
        rows.append({**dict(zip(by, key)), "mean": float(x.mean()),
                     f"p{q:g}": float(np.percentile(x, q)), "n_seeds": len(x)})
    return pd.DataFrame(rows, columns=[*by, "mean", f"p{q:g}", "n_seeds"])


def seed_counts(cases: pd.DataFrame, config: dict, column: str) -> tuple[int, int]:
    """The fewest and the most seeds a point of ``column``'s band rests on (0, 0: none)."""
    stats = band_statistics(held(cases, config, ["train", "entry_speed", "seed"]), column,
                            95.0)
    n = stats["n_seeds"]
    return (int(n.min()), int(n.max())) if len(n) else (0, 0)


def draw_band(ax, cases: pd.DataFrame, config: dict, name: str) -> None:
    """The bands of figure ``name``: one colour per train, the mean (line and dots), the band
    to the percentile, the smooth track dashed; the deck acceleration limit."""
    from matplotlib import rcParams

    bands, ylabel = BANDS[name]
    sub = held(cases, config, ["train", "entry_speed", "seed"])
    ref = profiles.smooth(sub) if "irregularity" in sub.columns else sub.iloc[:0]
    colours = rcParams["axes.prop_cycle"].by_key()["color"]
    trains = list(dict.fromkeys(sub["train"]))
    counts = []
    for column, q, what in bands:
        stats = band_statistics(sub, column, q)
        counts += list(stats["n_seeds"])
        for train, g in stats.groupby("train", sort=False):
            c = colours[trains.index(train) % len(colours)]
            x, p = g["speed_kmh"].to_numpy(), g[f"p{q:g}"].to_numpy()
            ax.plot(x, g["mean"], color=c, lw=1.5, marker="o", ms=3,
                    label=f"{train}: {what}, mean")
            ax.fill_between(x, g["mean"], p, color=c, alpha=0.25, lw=0,
                            label=f"{train}: {what}, to the {q:g}th percentile")
            ax.plot(x, p, color=c, lw=0.7)
            r = ref[(ref["train"] == train) & np.isfinite(ref[column].to_numpy(dtype=float))]
            if len(r):
                r = r.sort_values("speed_kmh")
                ax.plot(r["speed_kmh"], r[column], color=c, ls="--", lw=1.0,
                        label=f"{train}: {what}, smooth track")
    if name == "profile_deck_acceleration":
        ax.axhline(verdict.limit(config), color="tab:red", ls=":", lw=1.2,
                   label=f"limit {verdict.limit(config):g} m/s² ({config['track']})")
    if name == "profile_contact_force":
        ax.axhline(1.0, color="0.5", lw=0.8)
    ax.set(xlabel="speed (km/h)", ylabel=ylabel)
    if counts:
        lo, hi = min(counts), max(counts)
        ax.set_title(f"{lo} seed{'s' * (lo != 1)} per point" if lo == hi else
                     f"{lo} to {hi} seeds per point", fontsize=9)
        ax.legend(fontsize=6, ncol=2)
    else:
        ax.text(0.5, 0.5, "no data", ha="center", va="center", transform=ax.transAxes)
