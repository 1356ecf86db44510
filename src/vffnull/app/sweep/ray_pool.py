"""The Ray executor (``--ray [ADDRESS]``): the same runs as the local pool, as Ray tasks.

Without an address a local Ray instance is started (``--workers`` CPUs, no dashboard) and
stopped at the end; with one (``host:6379``, ``auto``, or ``ray://host:10001``, which needs
``pip install 'ray[client]'``) the sweep connects to that cluster and only disconnects at the
end. :func:`connect_ray` does either before the sweep writes anything, so a failed connection
leaves the output folder as it was; a ``host:port`` where nothing answers is refused after
:data:`CONNECT_TIMEOUT`. Each task is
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
import signal
import socket
from collections.abc import Generator, Sequence
from typing import Any

from vffnull.app.sweep.spec import SweepError
from vffnull.app.sweep.task import RunResult, RunTask, execute

__all__ = ["CONNECT_TIMEOUT", "INSTALL_HINT", "connect_ray", "import_ray", "ray_results"]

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


#: how long [s] a HOST:PORT address may take to accept a TCP connection before the sweep
#: says nothing listens there (Ray itself retries for minutes)
CONNECT_TIMEOUT = 5.0


def _probe(address: str) -> None:
    """Refuse a ``HOST:PORT`` address where nothing accepts a connection within
    :data:`CONNECT_TIMEOUT` (``auto`` and ``ray://`` addresses are left to Ray)."""
    if address == "auto" or "://" in address:
        return
    host, sep, port = address.rpartition(":")
    if not sep or not host or not port.isdigit():
        return  # (Ray words its own error)
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=CONNECT_TIMEOUT):
            pass
    except OSError as exc:
        raise SweepError(
            f"--ray {address}: cannot connect to the Ray cluster: nothing answers at {address} "
            f"within {CONNECT_TIMEOUT:g} s ({exc.strerror or type(exc).__name__}); start it with "
            "`ray start --head`, or give --ray without an address for a local instance"
        ) from None


def connect_ray(workers: int, address: str | None) -> Any:
    """Start a local Ray instance with ``workers`` CPUs (``address`` None), or connect to the
    cluster at ``address``; returns the ``ray`` module. The process's own handlers of SIGINT
    and SIGTERM are put back afterwards (Ray's core installs its own, which dumps its stack
    and aborts on SIGTERM), so that a signal stops the sweep as it does without Ray.

    Raises:
        SweepError: Ray is not installed, or the cluster cannot be reached.
    """
    ray = import_ray()
    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        if address is None:
            ray.init(
                num_cpus=workers,
                include_dashboard=False,
                log_to_driver=False,
                logging_level=logging.WARNING,
            )
        else:
            _probe(address)
            try:
                ray.init(address=address, log_to_driver=False, logging_level=logging.WARNING)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                raise SweepError(
                    f"--ray {address}: cannot connect to the Ray cluster: {exc}"
                ) from None
    finally:
        for sig, handler in handlers.items():
            if handler is not None:
                with contextlib.suppress(ValueError, TypeError):  # (not the main thread)
                    signal.signal(sig, handler)
    return ray


def ray_results(tasks: Sequence[RunTask], workers: int) -> Generator[RunResult, None, None]:
    """Run the tasks as Ray tasks on the instance :func:`connect_ray` connected to; yield each
    result as it comes.

    Args:
        tasks: The runs.
        workers: CPUs to keep busy if the cluster does not say how many it has.

    Closing the generator (or a KeyboardInterrupt while it waits) cancels the tasks; the
    caller stops the local instance (or disconnects from the cluster) with ``ray.shutdown()``.
    """
    ray = import_ray()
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
