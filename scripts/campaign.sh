#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run the default campaign to results/default/report.html.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/snakemake --cores 2 "$@"
