"""Snakemake script: write the self-contained HTML report (figures embedded, table of cases)."""

import os
import sys
from pathlib import Path

os.environ.setdefault("NUMBA_CACHE_DIR", os.path.abspath(snakemake.params.numba_cache))
ROOT = Path(snakemake.scriptdir).parents[1]
if (ROOT / "vsi" / "__init__.py").exists():
    sys.path.insert(0, str(ROOT))

from vsi.campaign.report import read_captions, write_report  # noqa: E402

with open(snakemake.log[0], "w", encoding="utf-8") as sys.stderr:
    write_report(snakemake.input.cases, list(snakemake.input.figures), snakemake.output[0],
                 dict(snakemake.params.config), snakemake.params.config_hash,
                 captions=read_captions(Path(snakemake.scriptdir).parent / "report"))
