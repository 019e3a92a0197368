"""Snakemake script: draw the campaign figures (PNG) from the dataset."""

import os
import sys
from pathlib import Path

os.environ.setdefault("NUMBA_CACHE_DIR", os.path.abspath(snakemake.params.numba_cache))
ROOT = Path(snakemake.scriptdir).parents[1]
if (ROOT / "vsi" / "__init__.py").exists():
    sys.path.insert(0, str(ROOT))

from vsi.campaign.figures import draw_all  # noqa: E402

with open(snakemake.log[0], "w", encoding="utf-8") as sys.stderr:
    draw_all(snakemake.input.cases, snakemake.input.spans, snakemake.input.histories,
             dict(snakemake.output.items()), dict(snakemake.params.config))
