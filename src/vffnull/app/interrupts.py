"""SIGINT (Ctrl-C) and SIGTERM during ``vffnull run``: stop the simulation, keep its data.

:class:`Interrupts` turns both signals into :class:`KeyboardInterrupt` and remembers which
came first, for the exit code (128 + the signal's number: 130 for SIGINT, 143 for SIGTERM).
Where the exception is raised depends on the phase of the command:

* while loading and assembling, at once (nothing has been computed yet);
* during the simulation (:meth:`Interrupts.at_ticks`), at the end of the current control tick,
  from the tick callback :meth:`Interrupts.check`: the simulator catches it there and returns
  what it computed, with status ``"interrupted"``. (Raised at an arbitrary point, it could land
  inside a compiled kernel's call back into Python and surface as a ``SystemError``.) A second
  signal raises at once;
* while the outputs are written (:meth:`Interrupts.deferred`), a first signal of the command
  does not stop the writing: the set is finished, then the command exits. Any further signal
  aborts the writing at once; the writer then removes the files of the unfinished set (see
  :class:`vffnull.app.outputs.OutputFolder`), and later signals are ignored until it is done,
  so that the clean-up itself is never cut short;
* once the command has returned (:meth:`Interrupts.finish`), signals are ignored: its exit
  code stands (the ``vffnull`` command keeps its handlers until the process exits, since a
  signal's default action there would end it with 130 or 143 after a complete run).

The exception raised is :class:`Interrupted`, a subclass of :class:`KeyboardInterrupt` (every
``except KeyboardInterrupt`` catches it). A plain KeyboardInterrupt that lands while Python
evaluates a string (``exec`` or ``eval``: ``collections.namedtuple``, ``dataclasses`` and some
libraries do so) marks the process as ended by an unhandled Ctrl-C, even when the command
catches it afterwards: under ``python -m vffnull.app.cli`` the process then kills itself with
SIGINT at exit, whatever exit code the command returned. CPython's check compares the
exception's type with KeyboardInterrupt itself, so a subclass keeps the command's exit code.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Iterator
from types import FrameType
from typing import Any

__all__ = ["Interrupted", "Interrupts", "caused_by_interrupt", "line_break"]

_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM received by a command (see the module docstring for why it is not a
    plain KeyboardInterrupt)."""


def caused_by_interrupt(exc: BaseException) -> bool:
    """Whether ``exc`` is, or was raised while handling, a :class:`KeyboardInterrupt` (e.g. a
    ``SystemError`` of a compiled function whose Python callback was interrupted)."""
    seen: set[int] = set()
    current: BaseException | None = exc
    while current is not None and id(current) not in seen:
        if isinstance(current, KeyboardInterrupt):
            return True
        seen.add(id(current))
        current = current.__cause__ or current.__context__
    return False


def line_break() -> str:
    """A newline to end a progress bar's line on a terminal before a message ('' on a pipe or
    in a file, whose progress lines are whole lines)."""
    try:
        return "\n" if sys.stderr.isatty() else ""
    except (AttributeError, ValueError):  # (no stderr, or a closed one)
        return ""


class Interrupts:
    """The command's handlers of SIGINT and SIGTERM (see the module docstring).

    Attributes:
        received: The signals received so far, in order.
    """

    def __init__(self) -> None:
        self.received: list[int] = []
        self._previous: dict[int, Any] = {}
        self._phase = "load"
        self._pending = False
        self._aborting = False
        #: whether a second signal aborted the writing of the outputs
        self.aborted_writing = False

    def install(self) -> Interrupts:
        """Install the handlers (in the main thread only; elsewhere this does nothing)."""
        if threading.current_thread() is threading.main_thread():
            for sig in _SIGNALS:
                self._previous[sig] = signal.signal(sig, self._handle)
        return self

    def restore(self) -> None:
        """Put the previous handlers back."""
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self._phase == "done":
            return  # (the command has done its work: the exit code stands)
        self.received.append(signum)
        first = len(self.received) == 1
        if self._aborting:
            return
        if self._phase == "ticks" and first:
            self._pending = True  # raised by check() at the end of this tick
            return
        if self._phase == "write":
            if first:
                sys.stderr.write(
                    f"{line_break()}vffnull: {signal.Signals(signum).name} received: finishing "
                    "the output files (send it again to abort them)\n"
                )
                return
            self._aborting = True
            self.aborted_writing = True
        raise Interrupted

    def check(self, info: object = None) -> None:
        """Tick callback: raise the KeyboardInterrupt of a signal received during the tick."""
        if self._pending:
            self._pending = False
            raise Interrupted

    @contextlib.contextmanager
    def _in(self, phase: str) -> Iterator[None]:
        before, self._phase = self._phase, phase
        try:
            yield
        finally:
            self._phase = before
            self._pending = False

    @contextlib.contextmanager
    def at_ticks(self) -> Iterator[None]:
        """While simulating: a first signal stops the run at the end of its current tick.

        A signal received before (while loading) whose exception did not stop the command
        (raised inside an import, it can come out as another exception that a library
        catches) stops it here, before the first tick.
        """
        if self.received:
            raise Interrupted
        with self._in("ticks"):
            yield

    def deferred(self) -> contextlib.AbstractContextManager[None]:
        """While the outputs are written: a first signal waits for the end of the block."""
        return self._in("write")

    def finish(self) -> None:
        """The command is done: signals from now on are ignored (its exit code stands; the
        process is about to exit, and a signal's default action would end it with another)."""
        self._phase = "done"

    @property
    def signal_name(self) -> str | None:
        """The name of the first signal received (``"SIGINT"``, ``"SIGTERM"``), or None."""
        return signal.Signals(self.received[0]).name if self.received else None

    def exit_code(self) -> int | None:
        """128 + the first signal's number (130 SIGINT, 143 SIGTERM), or None if none came."""
        return 128 + self.received[0] if self.received else None
