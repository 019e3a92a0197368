#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run the whole test suite. pytest's exit status is passed
# on unchanged, so "no tests collected" (5) fails like any other error.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/python -m pytest "$@"
