"""Wall time of the default campaign (60 cases) with ``snakemake --cores 2``, from a cold and
from a warm numba cache, and the share of the time spent outside ``vsi.simulate``.

Run from the project folder:  .venv/bin/python benchmarks/campaign.py [--cores 2]

Each run is in a fresh plain copy of the workflow in a temporary folder; the cold run starts
with an empty NUMBA_CACHE_DIR, the warm run reuses the cache the cold run left. The time
inside ``vsi.simulate`` is the sum of ``wall_time_s`` over the cases (each case's own timer).
"Outside" is the rest of the core-seconds the run had (``cores x wall``): interpreter start-up,
imports, loading or compiling kernels, Snakemake's scheduling, writing the dataset, the report.
A benchmark, not a test: nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

PROJECT = Path(__file__).resolve().parents[1]
FILES = ("Snakefile", "config", "workflow", "profiles/default", "vsi")


def copy_workflow(dest: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".snakemake", "results")
    for name in FILES:
        src = PROJECT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=ignore)
        else:
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)


def snakemake_exe() -> str:
    local = Path(sys.executable).parent / "snakemake"
    return str(local) if local.exists() else "snakemake"


def run(work: Path, cache: Path, cores: int) -> dict:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    start = time.perf_counter()
    subprocess.run([snakemake_exe(), "--cores", str(cores)], cwd=work, env=env, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    cases = pd.read_parquet(work / "results" / "default" / "cases.parquet")
    inside = float(cases["wall_time_s"].sum())
    return {"wall_s": round(wall, 1), "cases": len(cases), "simulate_s": round(inside, 1),
            "outside_share": round(1.0 - inside / (cores * wall), 3),
            "statuses": cases["status"].value_counts().to_dict()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cores", type=int, default=2)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="vsi-bench-") as tmp:
        tmp = Path(tmp)
        cache = tmp / "numba-cache"
        out = {}
        for label in ("cold", "warm"):
            work = tmp / label
            copy_workflow(work)
            out[label] = run(work, cache, args.cores)
            print(f"{label}: {out[label]}", file=sys.stderr)
    print(json.dumps({"cores": args.cores, "load_average": os.getloadavg()[0], **out},
                     indent=2))


if __name__ == "__main__":
    main()
