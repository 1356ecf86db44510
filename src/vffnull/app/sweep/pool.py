"""The local executor: a process pool (``concurrent.futures`` with the ``spawn`` start method).

Each worker process runs :func:`~vffnull.app.sweep.task.execute` for one run after another,
keeping its robot loaded between them. At most two runs per worker are in flight, so that a
worker never waits for its next run and Ctrl-C has little to cancel. Workers ignore SIGINT:
on Ctrl-C (a KeyboardInterrupt in the parent) the parent cancels what is queued and
terminates the workers; the runs they were computing are lost (no run folder is left half
written) and a rerun does them. If a worker process dies (a crash in a library), the runs
that were in flight come back ``"failed"`` with the reason, without a summary (so a rerun
retries them), and a new pool takes the remaining runs.
"""

from __future__ import annotations

import multiprocessing
import os
from collections import deque
from collections.abc import Generator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from vffnull.app.sweep.task import RunResult, RunTask, execute, ignore_sigint

__all__ = ["pool_results"]

_IN_FLIGHT_PER_WORKER = 2


def _lost(task: RunTask, why: str) -> RunResult:
    return RunResult(task.run_id, "failed", f"{why}; rerun the sweep to retry it", None, (), 0.0)


def _stop(pool: ProcessPoolExecutor, before: set[int]) -> None:
    """Cancel what is queued and terminate this pool's worker processes."""
    pool.shutdown(wait=False, cancel_futures=True)
    mine = [p for p in multiprocessing.active_children() if p.pid not in before]
    for process in mine:
        process.terminate()
    for process in mine:
        process.join(timeout=5)


def pool_results(tasks: Sequence[RunTask], workers: int) -> Generator[RunResult, None, None]:
    """Run the tasks on ``workers`` local processes; yield each result as it comes.

    Closing the generator (or a KeyboardInterrupt while it waits) stops the workers.
    """
    queue = deque(tasks)
    context = multiprocessing.get_context("spawn")
    while queue:
        before = {p.pid for p in multiprocessing.active_children() if p.pid is not None}
        size = min(workers, len(queue))
        pool = ProcessPoolExecutor(
            size, mp_context=context, initializer=ignore_sigint, initargs=(os.getpid(),)
        )
        in_flight: dict[Future[RunResult], RunTask] = {}
        finished = False
        try:
            broken = False
            while queue or in_flight:
                while queue and not broken and len(in_flight) < _IN_FLIGHT_PER_WORKER * size:
                    task = queue.popleft()
                    try:
                        in_flight[pool.submit(execute, task)] = task
                    except BrokenProcessPool:
                        queue.appendleft(task)
                        broken = True
                if not in_flight:
                    break
                done, _ = wait(in_flight, return_when=FIRST_COMPLETED)
                for future in done:
                    task = in_flight.pop(future)
                    try:
                        result = future.result()
                    except BrokenProcessPool as exc:
                        broken = True
                        result = _lost(task, f"the worker process running it died ({exc})")
                    except Exception as exc:
                        result = _lost(task, f"the worker could not run it: {exc!r}")
                    yield result
            finished = not broken
        finally:
            if finished:  # the workers exit while the parent writes the tables and the figure
                pool.shutdown(wait=False)
            else:
                _stop(pool, before)
