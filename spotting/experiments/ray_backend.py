"""Running the experiment jobs as Ray tasks: one machine's cores or a whole cluster.

The experiment jobs of :func:`spotting.experiments.jobs.run_jobs` are independent (``reproduce``'s
test × configuration × user, UC2017 LOUO's configuration × held-out user, its enrollment's k ×
user; each derives its seeds from those), so they map onto Ray tasks one to one.
Ray is optional (``pip install 'glove-teleop[cluster]'``); the process pool stays the default.

- Local: ``ray_address=None`` starts a private Ray instance with ``jobs`` CPUs and stops it after.
- Cluster: ``ray_address="ray://HEAD:10001"`` (Ray Client) or ``"auto"`` / ``"HEAD:6379"`` on a
  node of the cluster connects to it and leaves it running. Every node needs this package (the same
  version) installed in the Python that runs the Ray workers.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from spotting.errors import SpottingError

log = logging.getLogger(__name__)


def run_on_ray(
    job: Callable[..., Any],
    args: Sequence[tuple[Any, ...]],
    jobs: int,
    address: str | None = None,
) -> Iterator[Any]:
    """Submit ``job(*a)`` for every ``a`` in ``args`` as a Ray task (1 CPU, single-threaded
    BLAS); yield the results as they finish.

    Raises:
        SpottingError: Ray is not installed.
    """
    try:
        import ray
    except ImportError:
        raise SpottingError(
            "backend 'ray' needs Ray: pip install 'glove-teleop[cluster]' (or ray==2.61.0)"
        ) from None
    env = {"env_vars": {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}}
    started = not ray.is_initialized()
    if started:
        if address is None:
            ray.init(
                num_cpus=jobs,
                include_dashboard=False,
                log_to_driver=False,
                runtime_env=env,
                logging_level=logging.WARNING,
            )
        else:
            ray.init(address=address, runtime_env=env, log_to_driver=False)
        log.info("Ray: %s CPUs", ray.cluster_resources().get("CPU"))
    try:
        task = ray.remote(num_cpus=1)(job)
        pending = [task.remote(*a) for a in args]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
    finally:
        if started:
            ray.shutdown()
