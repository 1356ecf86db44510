"""Progress of ``vffnull run`` on stderr: a tqdm bar on a terminal, plain lines elsewhere.

Shown once the run has lasted :data:`DELAY` (1 s), so that short runs print nothing but their
summary; ``--quiet`` shows nothing.

- **A terminal** (the stream's ``isatty()``): a tqdm bar over the simulated time, redrawn in
  place at most every 0.1 s and fitted to the terminal's width as it changes:
  ``paper_case1  52.0%|#####   | t = 10.40/20.00 s [00:02<00:01, x5.0 real time]`` (simulated
  per wall-clock time since the bar appeared, as in the run's summary). The bar is left as
  it was when the run ends, however it ends, and a newline is written after it.
- **A pipe, a log file, CI**: one plain line each time the run passes a tenth of its duration
  (and at least every minute), never a carriage return:
  ``paper_case1:  52.0%  t = 10.40 of 20.00 s, 2 s elapsed, eta 2 s``; the time left is
  extrapolated from the ticks after the first (which loads, or compiles, the kernels). So does
  a terminal that reports a width of 0 columns (a pty without a window size), where tqdm would
  draw nothing.

The choice, measured: tqdm, which the sweep already uses (:mod:`vffnull.app.sweep.progress`),
rather than rich, which the project does not otherwise need. tqdm draws the bar, fits it to the
terminal's width as it changes and estimates the time left; this module adds what it does not
do: the plain lines for a stream that is not a terminal (tqdm would write its carriage-return
redraws into a file too), the delay and the real-time factor. The hand-written bar it replaces
(``Progress`` in :mod:`vffnull.app.report`, 34 lines, 38 with its imports, removed) wrote
carriage returns into files and had a fixed width of 30 characters.

The callback runs after every control tick, so it looks at the clock only every
:data:`TICK_STRIDE` ticks, and ``--quiet`` does not register it. Its cost per tick, measured by
``scripts/bench_progress.py`` (the callback alone fed a simulated run of 200,000 ticks, best of
5, on a shared 2-core machine): 0.15 to 0.25 us with the bar or the lines, of which 0.02 to
0.08 us is the bare Python call; the hand-written bar took 0.17 to 0.28 us in the same
sessions. A control tick of paper case 1 costs about 100 us: the bar adds 0.2 % to a run.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from typing import Any, TextIO

from vffnull.app.terminal import printable

__all__ = ["DELAY", "LINE_EVERY", "TICK_STRIDE", "RunProgress"]

DELAY = 1.0
"""Wall-clock time [s] before anything is shown."""
TICK_STRIDE = 64
"""The callback reads the clock every this many ticks (a power of 2)."""
LINE_EVERY = 60.0
"""Longest wall-clock time [s] between two plain lines."""
_REDRAW = 0.1  # shortest time [s] between two redraws of the bar
_BAR_FORMAT = (
    "{desc} {percentage:5.1f}%|{bar}| t = {n:.2f}/{total:.2f} s [{elapsed}<{remaining}{postfix}]"
)


class RunProgress:
    """A run's progress, called after every control tick with its ``TickInfo``.

    Args:
        label: The run's name (printed through :func:`~vffnull.app.terminal.printable`).
        enabled: False: show nothing.
        stream: Where to write (None: stderr).
        clock: Wall-clock time [s] (for tests).
    """

    def __init__(
        self,
        label: str,
        enabled: bool = True,
        stream: TextIO | None = None,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.label = printable(label)
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and self.stream is not None
        # (a terminal that reports no width, e.g. a pty without a window size: tqdm would
        # draw nothing there, so it gets the plain lines)
        self.terminal = self.enabled and _isatty(self.stream) and _columns(self.stream) > 0
        self.clock = clock
        self.start = clock()
        self.due = self.start + DELAY  # the bar: its next redraw; plain lines: the delay
        self.next_tenth = 0  # plain lines: the next tenth of the run that prints one
        self.last_line = self.start  # and when the last one was printed
        # plain lines: (wall-clock time, fraction done) at tick 1, after the first tick and
        # its plant step, whose kernel loading must not enter the time left
        self.since: tuple[float, float] | None = None
        self.bar: Any = None
        self.bar_start = (0.0, 0.0)  # wall-clock and simulated time when the bar appeared [s]

    def __call__(self, info: Any) -> None:
        """After a tick: redraw the bar, or print a line, if one is due."""
        k, last = info.k, info.n_ticks
        if (k & (TICK_STRIDE - 1) and k != last and k != 1) or not k or not self.enabled:
            return
        now = self.clock()
        if k == 1:  # the first tick (its kernel loading) is over: the time left counts from here
            self.since = (now, 1 / last)
            if k != last:
                return
        if now < self.due and (self.bar is None or k != last):
            return
        if self.terminal:
            self._redraw(info, now)
        else:
            self._line(info, now)

    def _redraw(self, info: Any, now: float) -> None:
        self.due = now + _REDRAW
        if self.bar is None:
            from tqdm import tqdm

            self.bar_start = (now, info.t)
            self.bar = tqdm(
                total=info.n_ticks * (info.t / info.k),  # the duration [s]
                initial=info.t,
                desc=self.label,
                bar_format=_BAR_FORMAT,
                file=self.stream,
                dynamic_ncols=True,
                mininterval=0.0,  # redrawn when this class says (every 0.1 s)
                miniters=0,
            )
            return
        wall, t = now - self.bar_start[0], info.t - self.bar_start[1]
        self.bar.set_postfix_str(f"x{t / wall:.1f} real time", refresh=False)
        self.bar.update(info.t - self.bar.n)

    def _line(self, info: Any, now: float) -> None:
        frac = info.k / max(info.n_ticks, 1)
        tenth = int(10 * frac)
        due = tenth >= self.next_tenth or now >= self.last_line + LINE_EVERY
        if not due and info.k != info.n_ticks:
            return
        # the next line at the next tenth, or at the one after if this is within 5 % of it
        self.next_tenth, self.last_line = int(10 * frac + 0.5) + 1, now
        elapsed = now - self.start
        wall0, frac0 = self.since if self.since is not None else (self.start, 0.0)
        eta = (now - wall0) * (1 - frac) / max(frac - frac0, 1e-9)
        duration = info.t / frac if frac else 0.0
        print(
            f"{self.label}: {100 * frac:5.1f}%  t = {info.t:.2f} of {duration:.2f} s, "
            f"{elapsed:.0f} s elapsed, eta {eta:.0f} s",
            file=self.stream,
            flush=True,
        )

    def close(self) -> None:
        """End the bar (it stays as it was, followed by a newline)."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _columns(stream: TextIO) -> int:
    """The terminal's width in columns (0 if it reports none)."""
    try:
        return os.get_terminal_size(stream.fileno()).columns
    except (AttributeError, ValueError, OSError):  # (no file descriptor: a test's stream)
        return 80


def _isatty(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no such method, or a closed stream
        return False
