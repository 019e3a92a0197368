"""The campaign's light jobs (collect, figures, report) as plain calls with a log file.

The workflow runs them inside the Snakemake process (``run:``), which has imported ``vsi``
already: a job costs its own work, not an interpreter's start-up and imports. Each writes one
line to its log saying what it wrote and how long it took.
"""

from __future__ import annotations

import json
import time
from pathlib import Path


def _named(outputs) -> dict:
    """A mapping of Snakemake's named outputs (a ``Namedlist``) or a plain mapping."""
    return dict(outputs.items())


def _log(path: str, text: str) -> None:
    from ..io import write_text_atomic

    write_text_atomic(text + "\n", path)


def collect_job(batch_cases: list[str], batch_spans: list[str], batch_histories: list[str],
                outputs: dict, config: dict, config_hash: str, log: str,
                batch_blocks: list[str] = ()) -> None:
    """The batch parts into ``cases.parquet``, ``spans.parquet``, ``blocks.parquet`` (where
    the outputs name it) and ``histories/``."""
    from .dataset import collect
    from .profiles import metadata

    outputs, start = _named(outputs), time.perf_counter()
    extra = {"config_hash": config_hash, "campaign": config["campaign"],
             "config": json.dumps(config, sort_keys=True)}
    if metadata(config) is not None:  # the track profile's terms; the seeds are per row
        extra["irregularity"] = metadata(config)
    collect(list(batch_cases), list(batch_spans), list(batch_histories), outputs["cases"],
            outputs["spans"], outputs["histories"], config, extra=extra,
            batch_blocks=list(batch_blocks), out_blocks=outputs.get("blocks"))
    _log(log, f"collected {len(batch_cases)} batches in {time.perf_counter() - start:.2f} s")


def figures_job(cases: str, spans: str, histories: str, outputs: dict, config: dict,
                log: str) -> None:
    """Every figure of the campaign (PNG)."""
    from .figures import draw_all

    outputs, start = _named(outputs), time.perf_counter()
    draw_all(cases, spans, histories, outputs, config)
    _log(log, f"drew {len(outputs)} figures in {time.perf_counter() - start:.2f} s")


def report_job(cases: str, figures: list[str], out: str, config: dict, config_hash: str,
               captions_dir: str | Path, log: str, spans: str | None = None) -> None:
    """The self-contained HTML report (a train campaign's verdict from ``spans``)."""
    from .report import read_captions, write_report

    start = time.perf_counter()
    write_report(cases, list(figures), out, config, config_hash,
                 captions=read_captions(captions_dir), spans_path=spans)
    _log(log, f"wrote {out} in {time.perf_counter() - start:.2f} s")
