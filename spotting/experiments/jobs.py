"""Running independent jobs: in this process, on a pool of worker processes, or as Ray tasks.

The one dispatcher of the experiments (``reproduce``'s test × configuration × user, UC2017 LOUO's
configuration × held-out user, enrollment's k × user). A job is a module-level function and a
tuple of picklable arguments; it must derive its seeds from its arguments, so that its result
depends neither on ``jobs`` nor on the backend.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Any, TypeVar

from spotting.errors import SpottingError
from spotting.experiment_settings import BACKENDS as BACKENDS

R = TypeVar("R")


def check_jobs(jobs: object, backend: object, who: str) -> None:
    """Validate ``jobs`` (a positive integer) and ``backend`` (one of :data:`BACKENDS`).

    Raises:
        SpottingError: ``"{who}: jobs must be a positive integer, got ..."`` or
            ``"{who}: backend must be one of ('process', 'ray'), got ..."``.
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise SpottingError(f"{who}: jobs must be a positive integer, got {jobs!r}")
    if backend not in BACKENDS:
        raise SpottingError(f"{who}: backend must be one of {BACKENDS}, got {backend!r}")


def run_jobs(
    fn: Callable[..., R],
    args_list: Iterable[tuple[Any, ...]],
    jobs: int = 1,
    backend: str = "process",
    ray_address: str | None = None,
    *,
    who: str = "run_jobs",
) -> Iterator[R]:
    """``fn(*a)`` for every ``a`` in ``args_list``; yields the results as they finish.

    - ``jobs`` = 1 (or a single job), process backend: one after the other in this process, in
      the order given.
    - ``jobs`` > 1, process backend: on ``min(jobs, len(args_list))`` worker processes, spawned
      (they inherit nothing but the environment), with ``OPENBLAS_NUM_THREADS=1`` set while they
      start (restored afterwards), submitted in the order given. The workers die with this
      process, however it ends (SIGKILL included: :func:`_die_with_parent`).
    - ``backend="ray"``: as Ray tasks (:func:`spotting.experiments.ray_backend.run_on_ray`), on a
      local Ray instance of ``jobs`` CPUs or on the cluster at ``ray_address``.

    ``jobs`` and ``backend`` are checked when this is called, before any job runs (``who`` names
    the caller in the error).

    Raises:
        SpottingError: a bad ``jobs`` or ``backend`` (see :func:`check_jobs`); Ray not installed.
    """
    check_jobs(jobs, backend, who)
    return _dispatch(fn, list(args_list), jobs, backend, ray_address)


def _dispatch(
    fn: Callable[..., R],
    args_list: list[tuple[Any, ...]],
    jobs: int,
    backend: str,
    ray_address: str | None,
) -> Iterator[R]:
    if not args_list:
        return
    if backend == "ray":
        from spotting.experiments.ray_backend import run_on_ray

        yield from run_on_ray(fn, args_list, jobs, ray_address)
    elif jobs == 1 or len(args_list) == 1:
        for a in args_list:
            yield fn(*a)
    else:
        import multiprocessing
        import os
        from concurrent.futures import ProcessPoolExecutor, as_completed

        # Spawned workers start single-threaded (OpenBLAS reads this at import) and inherit nothing
        # else.
        old = os.environ.get("OPENBLAS_NUM_THREADS")
        os.environ["OPENBLAS_NUM_THREADS"] = "1"
        try:
            with ProcessPoolExecutor(
                max_workers=min(jobs, len(args_list)),
                mp_context=multiprocessing.get_context("spawn"),
                initializer=_die_with_parent,
                initargs=(os.getpid(),),
            ) as pool:
                futures = [pool.submit(fn, *a) for a in args_list]
                for f in as_completed(futures):
                    yield f.result()
        finally:
            if old is None:
                os.environ.pop("OPENBLAS_NUM_THREADS", None)
            else:
                os.environ["OPENBLAS_NUM_THREADS"] = old


WATCH_PARENT_S = 0.5
"""How often a worker checks that the process that started it is still there [s]."""


def _die_with_parent(parent_pid: int) -> None:
    """A pool worker's initializer: end this worker when its parent ends, so that a killed
    ``reproduce`` or ``campaign`` leaves no worker running. On Linux the kernel sends SIGTERM the
    moment the parent dies (``PR_SET_PDEATHSIG``); everywhere, a daemon thread checks the
    parent's pid every :data:`WATCH_PARENT_S` and exits the worker when it changed."""
    import os
    import signal
    import sys
    import threading
    import time

    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGTERM), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):  # pragma: no cover - the thread below still watches
            pass
    if os.getppid() != parent_pid:  # the parent died before the watch was set
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(WATCH_PARENT_S)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="watch-parent", daemon=True).start()
