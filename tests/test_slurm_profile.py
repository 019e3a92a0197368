"""The SLURM profile without a cluster: Snakemake accepts every key of it, and its
``precommand`` names the node-local numba cache by user and vsi version."""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest
import yaml

import vsi
from workflow_support import PROJECT, TINY, copy_workflow, snakemake_exe, write_config

PROFILE = PROJECT / "profiles" / "slurm" / "profile.yaml"


def precommand_cache_dir(env: dict[str, str]) -> str:
    """NUMBA_CACHE_DIR after the profile's precommand, run by /bin/sh in the project folder."""
    command = yaml.safe_load(PROFILE.read_text())["precommand"]
    proc = subprocess.run(["/bin/sh", "-c", f'{command} && printf %s "$NUMBA_CACHE_DIR"'],
                          cwd=PROJECT, env=env, capture_output=True, text=True, check=True)
    return proc.stdout


def test_slurm_profile_puts_the_numba_cache_on_node_local_disk_by_version(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "VSI_NODE_CACHE")}
    expected = f"vsi-numba-{os.getuid()}/vsi-{vsi.__version__}"
    assert precommand_cache_dir(env) == f"/tmp/{expected}"
    assert precommand_cache_dir({**env, "VSI_NODE_CACHE": str(tmp_path)}) == (
        f"{tmp_path}/{expected}")
    # a cache the user chose is kept
    assert precommand_cache_dir({**env, "NUMBA_CACHE_DIR": str(tmp_path)}) == str(tmp_path)


@pytest.mark.workflow
def test_slurm_profile_is_accepted_by_snakemake(tmp_path):
    work = copy_workflow(tmp_path / "work")
    shutil.copytree(PROFILE.parent, work / "profiles" / "slurm")
    write_config(work / "campaign.yaml", TINY)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba-cache")
    proc = subprocess.run([snakemake_exe(), "--profile", "profiles/slurm", "--configfile",
                           "campaign.yaml", "--dry-run"], cwd=work, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert "Using profiles profiles/slurm" in proc.stderr
    # the two batches form one group job; the cheap rules stay local
    assert "group job batches" in (proc.stdout + proc.stderr).lower()
