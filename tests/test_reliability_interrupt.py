"""Interruption loses nothing: the real ``snakemake --cores 2`` is killed (SIGKILL, the whole
process group) once the first batch is done; the same command then finishes the campaign,
recomputing only the batches that were missing, and the dataset equals an uninterrupted run's."""

import os
import signal
import subprocess
import time

import pytest

from workflow_support import (_TMP, TINY, assert_same_data, copy_workflow, env,
                              finished_batches, jobs_of, read_dataset, session_alive, snakemake,
                              snakemake_exe, tiny, tiny_one_per_batch, write_config)

pytestmark = pytest.mark.workflow
# four batches of one case; the uninterrupted reference is the same config run on one core
CONFIG = tiny(batch_size=1)
BATCHES = {f"b{i:03d}" for i in range(4)}


def test_a_killed_campaign_is_finished_by_the_same_command():
    work = copy_workflow(_TMP / "interrupt")
    write_config(work / "campaign.yaml", CONFIG)
    first_log = work / "first.log"
    with open(first_log, "w") as log:
        proc = subprocess.Popen([snakemake_exe(), "--cores", "2", "--configfile", "campaign.yaml"],
                                cwd=work, env=env(), stdout=log,
                                stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + 600
        while not finished_batches(first_log.read_text()):
            assert proc.poll() is None, "snakemake ended before a batch was reported done"
            assert time.monotonic() < deadline
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
    while session_alive(proc.pid):
        time.sleep(0.1)
    done = finished_batches(first_log.read_text())
    assert done and done != BATCHES, done
    out = work / "results" / TINY["campaign"]
    assert not (out / "cases.parquet").exists()
    kept = {b: (out / "batches" / b / "cases.parquet").stat().st_mtime_ns for b in done}

    second = snakemake(work, "--cores", "2", "--configfile", "campaign.yaml")
    rerun = set(jobs_of(second.stderr, "run_batch").values())
    assert rerun == BATCHES - done, (rerun, done)
    assert {b: (out / "batches" / b / "cases.parquet").stat().st_mtime_ns for b in done} == kept
    assert not list(out.rglob("*.tmp"))

    reference = tiny_one_per_batch() / "results" / TINY["campaign"]
    assert_same_data(read_dataset(out), read_dataset(reference))
