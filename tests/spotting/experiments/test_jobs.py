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


def test_pool_workers_die_with_a_killed_parent(tmp_path):
    """A parent killed by SIGKILL (no cleanup of its own) leaves no worker running."""
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    root = Path(__file__).resolve().parents[3]
    code = (
        "from spotting.experiments.jobs import run_jobs\n"
        "from tests.support.jobs_fixture import write_pid_and_sleep\n"
        f"args = [({str(tmp_path)!r}, i, 120.0) for i in range(2)]\n"
        "list(run_jobs(write_pid_and_sleep, args, jobs=2))\n"
    )
    parent = subprocess.Popen(
        [sys.executable, "-c", code],
        cwd=root,
        env={**os.environ, "PYTHONPATH": str(root)},
        stderr=subprocess.DEVNULL,  # the killed parent's resource tracker warns of its semaphores
    )
    try:
        deadline = time.monotonic() + 120  # spawning two interpreters on a loaded machine
        while len(list(tmp_path.glob("pid-*"))) < 2:
            assert parent.poll() is None, "the parent ended before its workers started"
            assert time.monotonic() < deadline, "the workers did not start"
            time.sleep(0.1)
        pids = [int(p.read_text()) for p in tmp_path.glob("pid-*")]
    finally:
        parent.send_signal(signal.SIGKILL)
        parent.wait(30)

    def alive(pid: int) -> bool:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        # a zombie is dead: it waits only for its (new) parent to reap it
        try:
            return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
        except OSError:
            return False

    deadline = time.monotonic() + 60
    while any(alive(p) for p in pids):
        assert time.monotonic() < deadline, f"workers {pids} outlived their parent"
        time.sleep(0.1)
