"""The Ray executor (``--ray [ADDRESS]``): the same runs as the local pool, as Ray tasks.

Without an address a local Ray instance is started (``--workers`` CPUs, no dashboard) and
stopped at the end; with one (``ray://host:10001``, ``host:6379`` or ``auto``) the sweep
connects to that cluster and only disconnects at the end. Each task is
:func:`~vffnull.app.sweep.task.execute` on one CPU, so the rows are the local pool's to the
last bit; Ray reuses its worker processes, and with them the robots they loaded. The nodes
need vffnull (the same version, ``pip install vffnull[ray]``) and the scenario's files at the
same absolute paths as on this machine (a shared filesystem, or the same checkout); the
outputs come back to this process, which writes them, so the output folder need not be shared.

Ray is an optional dependency: without it this module says how to install it.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Generator, Sequence
from typing import Any

from vffnull.app.sweep.spec import SweepError
from vffnull.app.sweep.task import RunResult, RunTask, execute

__all__ = ["INSTALL_HINT", "import_ray", "ray_results"]

INSTALL_HINT = "--ray needs Ray, an optional dependency: pip install 'vffnull[ray]'"
_IN_FLIGHT_PER_CPU = 2


def import_ray() -> Any:
    """The ``ray`` module.

    Raises:
        SweepError: Ray is not installed (the message says how to install it).
    """
    try:
        import ray
    except ImportError:
        raise SweepError(INSTALL_HINT) from None
    return ray


def _lost(task: RunTask, exc: BaseException) -> RunResult:
    message = str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__
    return RunResult(
        task.run_id,
        "failed",
        f"Ray could not run it: {message}; rerun the sweep to retry it",
        None,
        (),
        0.0,
    )


def ray_results(
    tasks: Sequence[RunTask], workers: int, address: str | None
) -> Generator[RunResult, None, None]:
    """Run the tasks as Ray tasks; yield each result as it comes.

    Args:
        tasks: The runs.
        workers: CPUs of the local instance (ignored with an address: the cluster's CPUs).
        address: A cluster's address, or None to start a local instance.

    Closing the generator (or a KeyboardInterrupt while it waits) cancels the tasks and
    stops the local instance (or disconnects from the cluster).
    """
    ray = import_ray()
    if address is None:
        ray.init(
            num_cpus=workers,
            include_dashboard=False,
            log_to_driver=False,
            logging_level=logging.WARNING,
        )
    else:
        try:
            ray.init(address=address, log_to_driver=False, logging_level=logging.WARNING)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            raise SweepError(f"--ray {address}: cannot connect to the Ray cluster: {exc}") from None
    pending: dict[Any, RunTask] = {}
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(execute)
        cpus = int(ray.cluster_resources().get("CPU", workers)) or 1
        queue = list(reversed(tasks))
        while queue or pending:
            while queue and len(pending) < _IN_FLIGHT_PER_CPU * cpus:
                task = queue.pop()
                pending[remote.remote(task)] = task
            ready, _ = ray.wait(list(pending), num_returns=1)
            ref = ready[0]
            task = pending.pop(ref)
            try:
                result = ray.get(ref)
            except ray.exceptions.RayError as exc:
                result = _lost(task, exc)
            yield result
    finally:
        for ref in pending:
            with contextlib.suppress(Exception):  # already finished, or gone
                ray.cancel(ref, force=True)
        ray.shutdown()
