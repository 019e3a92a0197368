"""The campaign's Parquet outputs: per-batch parts, then ``cases.parquet``, ``spans.parquet``,
``blocks.parquet`` (one row per case and block of a train) and the hive-partitioned
``histories/`` dataset (``histories/n_spans=<n>/part-0.parquet``).

Every file is written under a temporary name in its own directory and renamed into place; the
histories dataset is assembled in a hidden temporary folder and renamed as a whole.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq

from ..io import write_parquet_atomic
from .batch import blocks_frame, cases_frame, spans_frame
from .cases import twins
from .numbers import INPUT_UNITS

PARTITION_KEY = "n_spans"


def units() -> dict[str, str]:
    """Column units: the campaign's inputs and the solver's results (``vsi.UNITS``)."""
    from ..run.result import UNITS

    return {**INPUT_UNITS, **UNITS}


def _span_units(df: pd.DataFrame) -> dict[str, str]:
    """Units of the per-span history columns (``midspan_u2_<s>``, ``midspan_acceleration_<s>``)."""
    out = {}
    for c in df.columns:
        stem = str(c).rsplit("_", 1)[0]
        if stem in ("midspan_u2", "midspan_acceleration") and str(c).rsplit("_", 1)[-1].isdigit():
            out[c] = "m" if stem == "midspan_u2" else "m/s^2"
    return out


def write_batch(cases: pd.DataFrame, spans: pd.DataFrame, history: pd.DataFrame,
                paths: dict[str, str], extra: dict, blocks: pd.DataFrame | None = None) -> None:
    """Write one batch's parts (``blocks`` where ``paths`` names it; empty if not given);
    ``cases`` last, so its presence means a whole batch."""
    u = {**units(), **_span_units(history)}
    if "blocks" in paths:
        write_parquet_atomic(blocks_frame([] if blocks is None else [blocks]), paths["blocks"],
                             units=u, extra=extra)
    write_parquet_atomic(history, paths["histories"], units=u, extra=extra)
    write_parquet_atomic(spans, paths["spans"], units=u, extra=extra)
    write_parquet_atomic(cases, paths["cases"], units=u, extra=extra)


def _read(paths) -> list[pd.DataFrame]:
    return [pq.read_table(p).to_pandas() for p in paths]


def collect(batch_cases: list[str], batch_spans: list[str], batch_histories: list[str],
            out_cases: str, out_spans: str, out_histories: str, config: dict,
            extra: dict, batch_blocks: list[str] = (), out_blocks: str | None = None) -> None:
    """Assemble the batch parts into the campaign dataset, in case order."""
    u = units()
    cases = cases_frame([r for df in _read(batch_cases) for r in df.to_dict("records")])
    cases = cases.sort_values("case_id", kind="stable").reset_index(drop=True)
    cases["twin_case_id"] = twins(cases)
    spans = spans_frame(_read(batch_spans))
    if out_blocks is not None:
        write_parquet_atomic(blocks_frame(_read(batch_blocks)), out_blocks, units=u,
                             extra=extra)
    write_parquet_atomic(cases, out_cases, units=u, extra=extra)
    write_parquet_atomic(spans, out_spans, units=u, extra=extra)

    parts = [df for df in _read(batch_histories) if len(df)]
    if parts:
        u = {**u, **_span_units(parts[0])}
    keys = [PARTITION_KEY, *[k for k in config["sweep"] if k != PARTITION_KEY]]
    if "train" in cases.columns:  # a train campaign: which train, at which speed, which seed
        keys += [k for k in ("train", "speed_kmh", "seed") if k not in keys and k in cases]
    out = Path(out_histories)
    tmp = _new_dir(out)
    try:
        if parts:
            history = pd.concat(parts, ignore_index=True)
            meta = cases[["case_id", *dict.fromkeys(keys)]]
            history = history.merge(meta, on="case_id", how="left", validate="many_to_one")
            cols = ["case_id", *[k for k in keys if k != PARTITION_KEY]]
            history = history[[*cols, *[c for c in history.columns if c not in cols]]]
            history = history.sort_values(["case_id", "t"], kind="stable")
            for n, part in history.groupby(PARTITION_KEY, sort=True):
                part = part.drop(columns=PARTITION_KEY).reset_index(drop=True)
                write_parquet_atomic(part, tmp / f"{PARTITION_KEY}={int(n)}" / "part-0.parquet",
                                     units=u, extra=extra)
        _replace_dir(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _new_dir(target: Path) -> Path:
    """A hidden temporary folder next to ``target``, with the permissions ``mkdir`` would
    give (``mkdtemp`` makes it private, 0700, and the rename would keep that)."""
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)
    return tmp


def _replace_dir(new: Path, target: Path) -> None:
    """Rename ``new`` to ``target``, moving an existing ``target`` aside first."""
    old = None
    if target.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old.", dir=target.parent))
        os.replace(target, old / target.name)
    os.replace(new, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)

