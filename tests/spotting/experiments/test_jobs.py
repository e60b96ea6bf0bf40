"""Tests of spotting/experiments/jobs.py: the one dispatcher of the experiment jobs."""

from __future__ import annotations

import math
import os

import pytest

from spotting.errors import SpottingError
from spotting.experiments.jobs import run_jobs


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"jobs": 0}, "who: jobs must be a positive integer, got 0"),
        ({"jobs": True}, "who: jobs must be a positive integer, got True"),
        ({"backend": "dask"}, "who: backend must be one of \\('process', 'ray'\\), got 'dask'"),
    ],
)
def test_bad_jobs_or_backend_is_refused_when_called_before_any_job_runs(kw, message):
    ran: list[int] = []
    with pytest.raises(SpottingError, match=message):
        run_jobs(ran.append, [(1,)], who="who", **kw)  # no iteration: the call itself raises
    assert ran == []


def test_one_job_at_a_time_runs_in_this_process_in_order():
    ran: list[int] = []
    assert list(run_jobs(ran.append, [(3,), (1,), (2,)])) == [None, None, None]
    assert ran == [3, 1, 2]
    assert list(run_jobs(math.pow, [])) == []


def test_worker_processes_start_with_single_threaded_blas_and_the_variable_is_restored(
    monkeypatch,
):
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "7")
    work = [("OPENBLAS_NUM_THREADS",)] * 3
    assert list(run_jobs(os.getenv, work, jobs=2)) == ["1", "1", "1"]
    assert os.environ["OPENBLAS_NUM_THREADS"] == "7"
    monkeypatch.delenv("OPENBLAS_NUM_THREADS")
    assert sorted(run_jobs(math.pow, [(2, 3), (3, 2)], jobs=2)) == [8.0, 9.0]
    assert "OPENBLAS_NUM_THREADS" not in os.environ
