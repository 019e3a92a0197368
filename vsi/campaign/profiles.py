"""Track irregularities of a train campaign: the ``irregularity:`` entry, the seed axis, each
case's profile and what the datasets record of it.

The entry is one term or a list of terms, summed; a term is a mapping with ``kind`` and the
arguments of the ``vsi.Irregularity`` constructor of that kind (``KINDS``). A ``psd`` term's
random phases come from its ``seed``, or, with ``sweep.seed``, from the case's seed (every
``psd`` term of a sum gets the case's seed). With ``smooth_reference: true`` every combination
of the other axes gets one smooth-track case besides the profile cases, the cases of the
EN 1991-2 verdict. A case of a campaign with a profile carries ``seed`` (``NO_SEED`` where
none: a smooth case, or no ``psd`` term) and ``irregularity``, the profile's
``describe()`` as canonical JSON (``SMOOTH``, empty, on a smooth track), as
``simulate`` reports them (``summary["irregularity"]``, ``summary["irregularity_seed"]``).
"""

from __future__ import annotations

import functools
import json
import operator

import pandas as pd

#: kind: (constructor of vsi.Irregularity, required arguments, optional arguments)
KINDS = {
    "harmonic": ("harmonic", ("amplitude", "wavelength"), ("phase",)),
    "bump": ("bump", ("height", "length", "start"), ()),
    "dipped_joints": ("dipped_joints", ("depth", "length"), ()),
    "psd": ("from_psd", ("spectrum",), ("track_class", "wavelengths", "length", "seed")),
    "csv": ("from_csv", ("path",), ()),
}
SMOOTH = ""
NO_SEED = -1
#: A psd term's seed when neither the term nor the sweep gives one.
DEFAULT_SEED = 0
#: The columns a case of a campaign with a profile adds to the parameters.
COLUMNS = ("seed", "irregularity")


def terms(entry) -> list[dict]:
    """The terms of an ``irregularity:`` entry (none for ``None``)."""
    if entry is None:
        return []
    return [dict(t) for t in (entry if isinstance(entry, list) else [entry])]


def has_profile(config: dict) -> bool:
    return config.get("irregularity") is not None


def has_smooth_cases(config: dict) -> bool:
    """Does the campaign have smooth-track cases (no profile, or ``smooth_reference``)?"""
    return not has_profile(config) or bool(config.get("smooth_reference"))


def _where(entry, i: int) -> str:
    return f"irregularity[{i}]" if isinstance(entry, list) else "irregularity"


def config_errors(config: dict) -> list[str]:
    """What the schema cannot check: the seed axis and ``smooth_reference`` against the
    profile's kinds."""
    entry, sweep = config.get("irregularity"), config["sweep"]
    kinds = [t["kind"] for t in terms(entry)]
    errors = []
    if "seed" in sweep and "psd" not in kinds:
        errors.append(f"sweep.seed: only with a psd irregularity (the seed of its random "
                      f"phases); irregularity is {', '.join(kinds) or 'not given'}")
    if "seed" in sweep:
        errors += [f"{_where(entry, i)}.seed = {t['seed']!r}: not with sweep.seed, which "
                   "gives every case its seed" for i, t in enumerate(terms(entry))
                   if "seed" in t]
    if config.get("smooth_reference") and entry is None:
        errors.append("smooth_reference = True: needs an irregularity (the smooth track is "
                      "the reference of a profile)")
    return errors


def expand_seeds(sweep: dict) -> dict:
    """``sweep`` with ``seed: {count, first}`` written out as the list of its seeds."""
    seed = sweep.get("seed")
    if isinstance(seed, dict):
        first = int(seed.get("first", 0))
        sweep = {**sweep, "seed": list(range(first, first + int(seed["count"])))}
    return sweep


def track_values(config: dict) -> list:
    """The values of a case's track: ``None`` for the smooth reference, else a seed (for a
    profile without a psd term, ``NO_SEED``)."""
    psd = any(t["kind"] == "psd" for t in terms(config["irregularity"]))
    seeds = config["sweep"].get("seed") or [
        next((t["seed"] for t in terms(config["irregularity"]) if "seed" in t), DEFAULT_SEED)
        if psd else NO_SEED]
    return ([None] if config.get("smooth_reference") else []) + list(seeds)


def case_spec(entry, seed: int) -> str:
    """Canonical JSON of a case's terms, every psd term with ``seed`` unless it gives its own
    (only without ``sweep.seed``)."""
    out = [{**t, "seed": int(t.get("seed", seed))} if t["kind"] == "psd" else t
           for t in terms(entry)]
    return json.dumps(out, sort_keys=True)


# a few profiles only: each holds its samples and spline (5 MB for the default 5 km period),
# and a batch runs its cases seed after seed (1024 of them held 212 MB at 40 seeds)
@functools.lru_cache(maxsize=4)
def build(spec_json: str, guideway):
    """The ``vsi.Irregularity`` of a case's terms (``case_spec``), their sum; ``guideway``,
    the case's smooth ``vsi.Guideway``, for dipped joints; CSV paths relative to the folder
    the workflow runs in. Raises ``ValueError`` naming the term."""
    import vsi

    cls = getattr(vsi, "Irregularity", None)
    if cls is None:
        raise ValueError("irregularity: this version of vsi has no track irregularities "
                         "(vsi.Irregularity)")
    entry = json.loads(spec_json)
    profiles = []
    for i, term in enumerate(entry):
        args = {k: v for k, v in term.items() if k != "kind"}
        name = KINDS[term["kind"]][0]
        try:
            if term["kind"] == "dipped_joints":
                profiles.append(cls.dipped_joints(guideway, **args))
            elif term["kind"] == "psd":
                spectrum = args.pop("spectrum")
                if "wavelengths" in args:
                    args["wavelengths"] = tuple(args["wavelengths"])
                profiles.append(cls.from_psd(spectrum, **args))
            else:
                profiles.append(getattr(cls, name)(**args))
        except (ValueError, TypeError, OSError) as exc:
            where = f"irregularity[{i}]" if len(entry) > 1 else "irregularity"
            raise ValueError(f"{where} ({term['kind']}): {exc}") from None
    return functools.reduce(operator.add, profiles)


def description(irregularity) -> str:
    """A profile's ``describe()`` as canonical JSON, the ``irregularity`` column."""
    return json.dumps(irregularity.describe(), sort_keys=True)


def metadata(config: dict) -> dict | None:
    """What the Parquet metadata records of the profile (its terms: kind and arguments; the
    seeds are per row), or None for a campaign without one."""
    if not has_profile(config):
        return None
    return {"terms": [{"kind": t["kind"], "arguments": {k: v for k, v in t.items()
                                                        if k != "kind"}}
                      for t in terms(config["irregularity"])],
            "sum": isinstance(config["irregularity"], list),
            "smooth_reference": bool(config.get("smooth_reference")),
            "seed": "per row: column seed (-1: none, a smooth case or no psd term)",
            "description": "per row: column irregularity (the profile's describe() as "
                           "JSON; empty: a smooth track)",
            "approach_length": float((config.get("solver") or {}).get("approach_length")
                                     or 0.0)}


def smooth(cases: pd.DataFrame) -> pd.DataFrame:
    """The smooth-track cases (every case of a campaign without a profile)."""
    if "irregularity" not in cases.columns:
        return cases
    return cases[cases["irregularity"].fillna(SMOOTH) == SMOOTH]


def on_profile(cases: pd.DataFrame) -> pd.DataFrame:
    """The cases on a track profile (none without one)."""
    if "irregularity" not in cases.columns:
        return cases.iloc[:0]
    return cases[cases["irregularity"].fillna(SMOOTH) != SMOOTH]
