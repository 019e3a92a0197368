"""Figures of a train campaign: the deck's envelopes against speed (one line per train, the
envelope over trains, the acceleration limit) and the paired differences of the interaction.

Axes other than ``train``, the speed and (for the paired figure) the compared axis are held at
their reference value, the middle entry of their list (``vsi.campaign.cases.reference``). On a
campaign with a track profile they draw the smooth-track cases, those of the verdict (none
without ``smooth_reference``: then they are not drawn).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from . import profiles, verdict
from .cases import reference

TITLES = {
    "deck_acceleration": "Largest deck acceleration against speed, per train and enveloped",
    "deck_deflection": "Largest midspan deflection against speed, per train and enveloped",
    "deck_daf": "Dynamic factor 1 + phi'_dyn against speed, per train and enveloped",
    "interaction": "How the interaction changes the deck's response: paired differences",
    "train_energy": "The speed each train loses, and where its kinetic energy went",
}
ENVELOPES = {"deck_acceleration": ("max_deck_acceleration", 1.0,
                                   "largest deck acceleration (m/s²)"),
             "deck_deflection": ("max_deflection_midspan", 1e3,
                                 "largest midspan deflection (mm)"),
             "deck_daf": ("daf_midspan", 1.0, "1 + φ'dyn = max dynamic / max static")}


def names(config: dict) -> tuple[str, ...]:
    """The deck figures of a train campaign: the paired one only where ``model`` or ``motion``
    is swept over two values or more, the train's energy only where some cases run in free
    motion; none where a track profile has no smooth reference."""
    if not profiles.has_smooth_cases(config):
        return ()
    motions = set(config["sweep"].get("motion", [config["motion"]]))
    return tuple(n for n in TITLES if (n != "interaction" or verdict.paired_axes(config))
                 and (n != "train_energy" or "free" in motions))


#: the ledger's destinations of the kinetic energy a train loses in free motion: column,
#: label (J in cases.parquet)
DESTINATIONS = (("dissipated_energy", "the deck's damping"),
                ("impact_energy_loss", "impacts at the changes of span"),
                ("energy_to_structure", "left in the structure"),
                ("dissipated_suspension", "the suspensions' dampers"))


def draw_train_energy(axs, cases: pd.DataFrame, config: dict) -> None:
    """Left: the speed lost (% of the entry speed) against speed, one line per train (free
    motion). Right: for each train at the speed where it loses the most, its lost kinetic
    energy split by the ledger into the deck's damping, the impacts at the changes of span,
    the energy left in the structure and the suspensions' dampers (MJ, stacked)."""
    sub = held(profiles.smooth(cases), config, ["train", "entry_speed"])
    if "motion" in sub.columns:
        sub = sub[sub["motion"] == "free"]
    left, right = axs
    if not len(sub):
        for ax in axs:
            ax.text(0.5, 0.5, "no data", ha="center", va="center", transform=ax.transAxes)
        return
    for train, g in sub.groupby("train", sort=False):
        g = g.sort_values("speed_kmh")
        left.plot(g["speed_kmh"], g["velocity_drop_pct"], lw=0.9, marker=".", label=str(train))
    left.set(xlabel="speed (km/h)", ylabel="speed lost (% of the entry speed)")
    left.legend(fontsize=6, ncol=2)
    worst = sub.loc[sub.groupby("train", sort=False)["velocity_drop_pct"].idxmax()]
    x = np.arange(len(worst))
    bottom = np.zeros(len(worst))
    for col, label in DESTINATIONS:
        if col not in worst.columns:
            continue
        v = np.nan_to_num(worst[col].to_numpy(dtype=float)) / 1e6
        right.bar(x, v, bottom=bottom, label=label)
        bottom += v
    right.set_xticks(x, [f"{t}\n{s:.0f}" for t, s in zip(worst["train"], worst["speed_kmh"])],
                     fontsize=6)
    right.set(ylabel="kinetic energy lost (MJ)",
              xlabel="train and speed (km/h) of its largest loss")
    right.legend(fontsize=6)


def held(cases: pd.DataFrame, config: dict, free: list[str]) -> pd.DataFrame:
    """Exited cases with every swept axis but ``free`` at its reference value (not the seed:
    a smooth-track case has none)."""
    keep = (cases["status"] == "exited").to_numpy().copy()
    for k, v in reference(config).items():
        if k not in free and k in cases.columns and k not in ("train", "seed"):
            keep &= (cases[k] == v).to_numpy()
    return cases[keep]


def envelope(sub: pd.DataFrame, column: str) -> tuple[np.ndarray, np.ndarray]:
    """The upper envelope of the trains' lines (piecewise linear in speed), on the union of
    their speeds: ``(speed_kmh, value)``."""
    speeds = np.unique(sub["speed_kmh"].to_numpy())
    top = np.full(speeds.shape, -np.inf)
    for _, g in sub.groupby("train", sort=False):
        g = g.sort_values("speed_kmh")
        x, y = g["speed_kmh"].to_numpy(), g[column].to_numpy()
        inside = (speeds >= x[0]) & (speeds <= x[-1])
        top[inside] = np.maximum(top[inside], np.interp(speeds[inside], x, y))
    return speeds, top


def draw_envelope(ax, cases: pd.DataFrame, config: dict, name: str) -> None:
    column, scale, ylabel = ENVELOPES[name]
    sub = held(profiles.smooth(cases), config, ["train", "entry_speed"])
    sub = sub[np.isfinite(sub[column])]
    for train, g in sub.groupby("train", sort=False):
        g = g.sort_values("speed_kmh")
        ax.plot(g["speed_kmh"], g[column] * scale, lw=0.9, alpha=0.8, label=str(train))
    if len(sub):
        x, y = envelope(sub, column)
        ax.plot(x, y * scale, color="k", lw=2.0, label="envelope")
    if name == "deck_acceleration":
        ax.axhline(verdict.limit(config), color="tab:red", ls="--", lw=1.2,
                   label=f"limit {verdict.limit(config):g} m/s² ({config['track']})")
    ax.set(xlabel="speed (km/h)", ylabel=ylabel)
    if len(sub):
        ax.legend(fontsize=6, ncol=2)
    else:
        ax.text(0.5, 0.5, "no data", ha="center", va="center", transform=ax.transAxes)


def draw_interaction(axs, cases: pd.DataFrame, config: dict) -> None:
    """Left: the deck acceleration's paired difference against speed; right: the dynamic
    factor's; one line per train and compared value."""
    for ax, (col, ylabel) in zip(axs, (("d_acceleration", "Δ largest deck acceleration (m/s²)"),
                                       ("d_daf", "Δ (1 + φ'dyn)"))):
        drawn = False
        for axis in verdict.paired_axes(config):
            ref = verdict.reference_value(config, axis)
            free = ["train", "entry_speed", *verdict.paired_axes(config)]
            pairs = verdict.paired_differences(held(profiles.smooth(cases), config, free),
                                               config, axis)
            for (train, value), g in pairs.groupby(["train", axis], sort=False):
                g = g.sort_values("speed_kmh")
                ax.plot(g["speed_kmh"], g[col], lw=1.0, marker="o", ms=2,
                        label=f"{train}: {axis} {value} − {ref}")
                drawn = True
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set(xlabel="speed (km/h)", ylabel=ylabel)
        if drawn:
            ax.legend(fontsize=6)
