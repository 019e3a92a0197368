"""Reproducible: the same cases give the same numbers, row for row (wall times apart),
whatever the batch size and the number of cores."""

import pytest

from workflow_support import (_TMP, TINY, assert_same_data, copy_workflow, read_dataset,
                              snakemake, tiny, tiny_campaign, write_config)

pytestmark = pytest.mark.workflow


def test_batch_size_and_cores_do_not_change_the_data():
    reference = read_dataset(tiny_campaign() / "results" / "tiny")  # batch_size 2, 2 cores
    work = copy_workflow(_TMP / "reproducible")
    write_config(work / "campaign.yaml", tiny(batch_size=1))
    snakemake(work, "--cores", "1", "--configfile", "campaign.yaml")
    other = read_dataset(work / "results" / TINY["campaign"])
    assert_same_data(reference, other)
    assert len(other["cases"]) == 4 and (other["cases"]["status"] == "exited").all()
