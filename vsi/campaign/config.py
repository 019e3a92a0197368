"""Campaign configuration: numeric coercion, JSON-schema validation, defaults and the hash.

Every problem found is collected and reported at once, each message naming the key (as a
dotted path such as ``guideway.EI``), the value and what is allowed.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
from pathlib import Path

import jsonschema
import yaml

from .._validate import did_you_mean as _close_match
from .profiles import expand_seeds

_NUMBER = re.compile(r"^\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*$")


def did_you_mean(word, candidates) -> str:
    """`` (did you mean 'x'?)`` for a candidate equal but for case, else the closest one."""
    same = [c for c in candidates if str(c).lower() == str(word).lower()]
    return f" (did you mean {same[0]!r}?)" if same else _close_match(word, candidates)


class ConfigError(ValueError):
    """The campaign configuration is invalid; ``errors`` lists every problem found."""

    def __init__(self, errors: list[str]):
        self.errors = list(errors)
        super().__init__("invalid campaign configuration:\n"
                         + "\n".join(f"  - {e}" for e in self.errors))


def load_schema(path: str | Path) -> dict:
    """The JSON schema of a campaign, read from YAML."""
    with open(path, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def replace_sweep(config: dict, user_configs: list[dict]) -> dict:
    """``config`` with ``sweep`` taken whole from the last user config that defines one.

    Snakemake merges ``--configfile`` and ``--config`` into the default config key by key,
    which would add the default campaign's sweep axes to the user's; a user's ``sweep``
    replaces the default instead.
    """
    config = dict(config)
    for user in user_configs:
        if isinstance(user, dict) and "sweep" in user:
            config["sweep"] = copy.deepcopy(user["sweep"])
    return config


def _as_number(value, integer: bool):
    """``value`` as a number if it is a string that spells one (``"1.0e9"``), else unchanged."""
    if isinstance(value, str) and _NUMBER.match(value):
        x = float(value)
        if integer or (x.is_integer() and re.fullmatch(r"\s*[-+]?\d+\s*", value)):
            return int(x) if x.is_integer() else x
        return x
    if integer and isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def _resolve(schema: dict, root: dict) -> dict:
    if "$ref" in schema:
        node = root
        for part in schema["$ref"].lstrip("#/").split("/"):
            node = node[part]
        return {**node, **{k: v for k, v in schema.items() if k != "$ref"}}
    return schema


def _properties(schema: dict, value: dict, root: dict) -> dict | None:
    """The properties ``schema`` gives a mapping ``value``: its own, its ``allOf``'s and
    those of each ``then`` whose ``if`` names the value's ``const`` (an irregularity's kind)."""
    props = schema.get("properties")
    for sub in schema.get("allOf", ()):
        sub = _resolve(sub, root)
        test = sub.get("if", {}).get("properties", {})
        if "if" in sub and all(value.get(k) == t.get("const") for k, t in test.items()):
            props = {**(props or {}), **sub["then"].get("properties", {})}
        elif "if" not in sub:
            more = _properties(sub, value, root)
            props = props if more is None else {**(props or {}), **more}
    return props


def _coerce(value, schema: dict, root: dict):
    """Coerce numeric strings where ``schema`` asks for a number (following ``$ref``)."""
    schema = _resolve(schema, root)
    kind = schema.get("type")
    kinds = kind if isinstance(kind, list) else [kind]
    if "number" in kinds or "integer" in kinds:
        return _as_number(value, "number" not in kinds)
    if "array" in kinds and isinstance(value, list) and "items" in schema:
        return [_coerce(v, schema["items"], root) for v in value]
    if "object" in kinds and isinstance(value, dict):
        props = _properties(schema, value, root)
        if props is None:  # free-form numerical options (solver): coerce every numeric string
            return {k: _as_number(v, False) for k, v in value.items()}
        return {k: _coerce(v, props[k], root) if k in props else v for k, v in value.items()}
    return value


def _fill_defaults(config: dict, schema: dict) -> dict:
    out = dict(config)
    for key, sub in schema.get("properties", {}).items():
        if key not in out and "default" in sub:
            out[key] = copy.deepcopy(sub["default"])
        if sub.get("type") == "object" and "properties" in sub and isinstance(out.get(key), dict) \
                and key != "sweep":
            out[key] = _fill_defaults(out[key], sub)
    return out


def _key(path) -> str:
    parts = [str(p) for p in path]
    out = ""
    for p in parts:
        out += f"[{p}]" if p.isdigit() else (f".{p}" if out else p)
    return out or "(top level)"


def _describe(err: jsonschema.ValidationError) -> str:
    """A one-line message naming the key, the value and what is allowed."""
    key, v, value = _key(err.absolute_path), err.validator, err.instance
    s = err.schema
    if v == "additionalProperties":
        allowed = list(s.get("properties", {}))
        extra = [k for k in value if k not in allowed]
        where = f"{key}." if err.absolute_path else ""
        return "; ".join(f"{where}{k}: unknown key{did_you_mean(k, allowed)}; allowed keys: "
                         f"{', '.join(allowed)}" for k in extra)
    if v == "type":
        want = s["type"] if isinstance(s["type"], str) else " or ".join(s["type"])
        article = "an" if want[0] in "aeiou" else "a"
        hint = " (a list of values)" if want == "array" else ""
        return (f"{key} = {value!r}: expected {article} {want}{hint}, "
                f"got {type(value).__name__}")
    if v == "enum":
        return (f"{key} = {value!r}: allowed values: {', '.join(map(str, s['enum']))}"
                f"{did_you_mean(value, [str(e) for e in s['enum']])}")
    bounds = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=", "exclusiveMaximum": "<"}
    if v in bounds:
        return f"{key} = {value!r}: must be {bounds[v]} {s[v]:g}"
    if v == "required":
        missing = [k for k in s["required"] if k not in value]
        return (f"{key}: missing {', '.join(missing)} (required: "
                f"{', '.join(s['required'])})")
    if v == "minItems":
        return f"{key} = {value!r}: must be a non-empty list of values"
    if v == "uniqueItems":
        return f"{key} = {value!r}: values must be distinct"
    if v == "pattern":
        return (f"{key} = {value!r}: must be a plain name (letters, digits, '_', '-', '.'), "
                "used as the folder results/<campaign>/")
    return f"{key} = {value!r}: {err.message}"


def _non_finite(value, path) -> list[str]:
    if isinstance(value, float) and not math.isfinite(value):
        return [f"{_key(path)} = {value!r}: must be a finite number"]
    if isinstance(value, dict):
        return [e for k, v in value.items() for e in _non_finite(v, [*path, k])]
    if isinstance(value, list):
        return [e for i, v in enumerate(value) for e in _non_finite(v, [*path, i])]
    return []


def validate(config: dict, schema: dict, *, check_cases: bool = True) -> dict:
    """Return the coerced, completed configuration, or raise ``ConfigError`` with all errors.

    Checks, in order: the JSON schema (unknown keys, types, ranges, empty sweep axes),
    finiteness, then (``check_cases``) the solver options and every case's ``vsi.Guideway``
    and ``vsi.Vehicle``, which validate their own fields.
    """
    if not isinstance(config, dict):
        raise ConfigError([f"the configuration must be a mapping, got {type(config).__name__}"])
    config = _coerce(copy.deepcopy(config), schema, schema)
    validator = jsonschema.Draft202012Validator(schema)
    errors = [_describe(e) for e in sorted(validator.iter_errors(config),
                                            key=lambda e: [str(p) for p in e.absolute_path])]
    errors += _non_finite(config, [])
    if check_cases and isinstance(config.get("solver", {}), dict):
        errors += _solver_errors(config.get("solver", {}))
    if errors:
        raise ConfigError(list(dict.fromkeys(errors)))
    config = _fill_defaults(config, schema)
    config["sweep"] = expand_seeds(config["sweep"])
    if check_cases:
        errors = _semantic_errors(config)
        if errors:
            raise ConfigError(errors)
    return config


def _train_errors(config: dict) -> list[str]:
    """The train campaign's keys that the schema cannot check: combinations and ranges."""
    from .cases import GUIDEWAY_KEYS
    from .railway import TRAIN_AXES

    errors, trained = [], config.get("train") is not None
    g, sweep, kmh = config["guideway"], config["sweep"], config.get("speeds_kmh")
    if not trained:
        given = [k for k, on in (("speeds_kmh", kmh is not None), ("sweep.train", "train" in sweep),
                                 ("resonances", config.get("resonances")),
                                 ("guideway.damping_f2", g.get("damping_f2") is not None),
                                 ("irregularity", config.get("irregularity") is not None),
                                 ("smooth_reference", config.get("smooth_reference")),
                                 ("sweep.seed", "seed" in sweep))
                 if on]
        if g.get("damping_ratio") == "eurocode":
            given.append("guideway.damping_ratio = 'eurocode'")
        return [f"{k}: only for a train campaign (give train: an HSLM name, a CSV axle list "
            "or a mapping of blocks; one vehicle is a train of one block, train: {blocks: "
            "[{position: 0.0}], model: ...})" for k in given]
    if kmh is not None and kmh["stop"] < kmh["start"]:
        errors.append(f"speeds_kmh.stop = {kmh['stop']!r}: must be >= speeds_kmh.start = "
                      f"{kmh['start']!r}")
    if kmh is not None and "entry_speed" in sweep:
        errors.append("sweep.entry_speed: not with speeds_kmh (which gives the speeds)")
    if config.get("resonances") and kmh is None:
        errors.append("resonances = True: needs speeds_kmh (the range the resonance speeds "
                      "must lie in)")
    if g.get("damping_ratio") == "eurocode" and g.get("deck") is None:
        errors.append("guideway.deck = None: damping_ratio eurocode needs the deck of Table "
                      "6.6; allowed values: steel_composite, prestressed_concrete, "
                      "reinforced_concrete")
    allowed = [*TRAIN_AXES, "seed", *GUIDEWAY_KEYS]
    errors += [f"sweep.{k}: not an axis of a train campaign (a block's fields go in train:); "
               f"allowed axes: {', '.join(allowed)}" for k in sweep if k not in allowed]
    if "train" in sweep:
        names = [json.dumps(t, sort_keys=True) for t in sweep["train"]]
        if len(set(names)) < len(names):
            errors.append(f"sweep.train = {sweep['train']!r}: values must be distinct")
    return errors


def _semantic_errors(config: dict) -> list[str]:
    from .cases import MAX_CASES, build_inputs, case_table
    from .profiles import config_errors

    errors = _train_errors(config)
    errors += config_errors(config) if not errors else []
    if errors:
        return errors
    n = math.prod(len(v) for v in config["sweep"].values())
    if n > MAX_CASES:
        return errors + [f"sweep: {n} cases; at most {MAX_CASES} are allowed per campaign"]
    try:
        cases = case_table(config)
    except ValueError as exc:
        return [f"guideway.{exc}"]
    if len(cases) > MAX_CASES:
        return [f"speeds_kmh: {len(cases)} cases; at most {MAX_CASES} are allowed per campaign"]
    trained = "train" in cases.columns
    for row in cases.to_dict("records"):
        axes = {k: row[k] for k in config["sweep"]}
        where = ", ".join(f"{k}={v}" for k, v in axes.items()) or "the base case"
        if row.get("train_error"):
            errors.append(f"train = {row['train']!r}: {row['train_error']} (case "
                          f"{row['case_id']}: {where})")
            continue
        if isinstance(row.get("irregularity_error"), str):
            errors.append(f"{row['irregularity_error']} (case {row['case_id']}: {where})")
            continue
        try:
            _check_profile_range(*build_inputs(row), config.get("solver") or {})
        except ValueError as exc:
            if _field(exc).startswith("irregularity"):
                errors.append(f"{exc} (case {row['case_id']}: {where})")
                continue
            group = "train" if trained and _field(exc) not in config["guideway"] else (
                "vehicle" if not trained and _field(exc) in config["vehicle"] else "guideway")
            errors.append(f"{group}.{exc} (case {row['case_id']}: {where})")
        if row["model"] == "force" and row["motion"] != "prescribed":
            errors.append(f"motion = {row['motion']!r}: the 'force' model needs motion: "
                          f"prescribed (case {row['case_id']})")
    known = set(cases["case_id"])
    errors += [f"report_cases: unknown case_id {c!r}{did_you_mean(c, known)}"
               for c in config["report_cases"] if c not in known]
    # one message per distinct problem, not one per case
    seen, out = set(), []
    for e in errors:
        stem = e.split(" (case ")[0]
        if stem not in seen:
            seen.add(stem)
            out.append(e)
    return out


def _solver_errors(solver: dict) -> list[str]:
    """The numerical options, checked by the solver's own ``SolverOptions``."""
    from .. import SolverOptions

    make = getattr(SolverOptions, "from_kwargs", SolverOptions)
    try:
        make(**solver)
    except (TypeError, ValueError) as exc:
        text = str(exc)
        return [text.replace("solver options:", "solver:", 1)
                if text.startswith("solver options:") else f"solver.{text}"]
    return []


def _check_profile_range(guideway, vehicle, solver: dict) -> None:
    """A case's track profile covers every point its run reaches (what ``vsi.simulate``
    checks before it runs), or a ``ValueError`` naming the range it needs."""
    if getattr(guideway, "irregularity", None) is None:
        return
    from ..run.simulate import profile_range
    from ..train import Train

    train = vehicle if isinstance(vehicle, Train) else Train.of(vehicle)
    h_min = min(guideway.spans) / int(solver.get("elements_per_span", 16))
    try:
        guideway.irregularity.check_range(*profile_range(
            guideway, train, float(solver.get("approach_length", 0.0)), h_min))
    except ValueError as exc:
        raise ValueError(f"irregularity: {exc}") from None


def _field(exc: Exception) -> str:
    return str(exc).split(" ", 1)[0].split("[", 1)[0]


def is_train_campaign(config: dict) -> bool:
    """Does the campaign run a train (``train:`` given) rather than one vehicle?"""
    return config.get("train") is not None


def config_hash(config: dict) -> str:
    """A short SHA-256 of the validated configuration (canonical JSON)."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]

