"""Snakemake script: assemble the batch parts into cases.parquet, spans.parquet, histories/."""

import json
import os
import sys
from pathlib import Path

os.environ.setdefault("NUMBA_CACHE_DIR", os.path.abspath(snakemake.params.numba_cache))
ROOT = Path(snakemake.scriptdir).parents[1]
if (ROOT / "vsi" / "__init__.py").exists():
    sys.path.insert(0, str(ROOT))

from vsi.campaign.dataset import collect  # noqa: E402

with open(snakemake.log[0], "w", encoding="utf-8") as sys.stderr:
    config = dict(snakemake.params.config)
    collect(list(snakemake.input.cases), list(snakemake.input.spans),
            list(snakemake.input.histories), snakemake.output.cases, snakemake.output.spans,
            snakemake.output.histories, config,
            extra={"config_hash": snakemake.params.config_hash, "campaign": config["campaign"],
                   "config": json.dumps(config, sort_keys=True)})
