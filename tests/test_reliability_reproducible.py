"""Reproducible: the same cases give the same numbers, row for row (wall times apart),
whatever the batch size and the number of cores."""

import pytest

from workflow_support import (TINY, assert_same_data, read_dataset, tiny_campaign,
                              tiny_one_per_batch)

pytestmark = pytest.mark.workflow


def test_batch_size_and_cores_do_not_change_the_data():
    two_per_batch = read_dataset(tiny_campaign() / "results" / TINY["campaign"])  # 2 cores
    one_per_batch = read_dataset(tiny_one_per_batch() / "results" / TINY["campaign"])  # 1 core
    assert_same_data(two_per_batch, one_per_batch)
    assert len(one_per_batch["cases"]) == 4
    assert (one_per_batch["cases"]["status"] == "exited").all()
