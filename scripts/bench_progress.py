"""Cost per control tick of ``vffnull run``'s progress callback, in a simulated run.

The callback is fed the ticks of a run of ``--ticks`` ticks (1 ms each) as the simulator would
(``k``, ``n_ticks``, ``t``), already past the delay before anything is shown, so that every
tick is one where the bar could be drawn; its output goes to a string. Printed: microseconds
per tick, best of ``--repeat``, for the bar on a terminal, the plain lines, ``--quiet``, and a
callback that does nothing (the floor of a Python call).

    .venv/bin/python scripts/bench_progress.py [--ticks 200000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import io
import time
from types import SimpleNamespace
from typing import Any

from vffnull.app.progress import DELAY, RunProgress


class _Sink(io.StringIO):
    def __init__(self, terminal: bool) -> None:
        super().__init__()
        self.terminal = terminal

    def isatty(self) -> bool:
        return self.terminal


def _time(make: Any, infos: list[SimpleNamespace], repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        callback, close = make()
        begin = time.perf_counter()
        for info in infos:
            callback(info)
        best = min(best, time.perf_counter() - begin)
        close()
    return best / len(infos) * 1e6


def _progress(mode: str) -> tuple[Any, Any]:
    progress = RunProgress("run", mode != "quiet", _Sink(mode == "terminal"))
    progress.start -= DELAY  # shown from the first tick
    progress.due = progress.last_line = progress.start
    progress.due += DELAY
    return progress, progress.close


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    infos = [SimpleNamespace(k=k, n_ticks=args.ticks, t=k * 1e-3) for k in range(args.ticks + 1)]
    for mode in ("terminal", "plain", "quiet"):
        us = _time(lambda mode=mode: _progress(mode), infos, args.repeat)
        print(f"{mode:9s} {us:.3f} us/tick")
    floor = _time(lambda: ((lambda info: None), (lambda: None)), infos, args.repeat)
    print(f"{'nothing':9s} {floor:.3f} us/tick")


if __name__ == "__main__":
    main()
