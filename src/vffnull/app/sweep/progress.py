"""Progress over a sweep's runs, on stderr.

On a terminal, a tqdm bar (runs done out of all, the rate, the ETA) with ``ok``, ``not ok`` and
``left`` counts, and one line for each run that did not end ok. Otherwise (a pipe, a log file,
CI) one plain line per finished run: its id, status, counts, time, ETA and overrides.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

from tqdm import tqdm

__all__ = ["SweepProgress"]


class SweepProgress:
    """Progress of one sweep.

    Args:
        total: Runs of the sweep.
        ok: Runs already done (resumed) that ended ok.
        not_ok: Runs already done that did not.
        enabled: False: print nothing.
        stream: Where to write (stderr).
    """

    def __init__(
        self, total: int, ok: int, not_ok: int, enabled: bool = True, stream: TextIO | None = None
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.total, self.ok, self.not_ok = total, ok, not_ok
        self.enabled = enabled and self.stream is not None
        self.new = 0
        self.start = time.perf_counter()
        self.bar: Any = None
        if self.enabled and self.stream.isatty():
            self.bar = tqdm(
                total=total,
                initial=ok + not_ok,
                unit="run",
                desc="sweep",
                file=self.stream,
                dynamic_ncols=True,
                smoothing=0.1,
            )
            self.bar.set_postfix_str(self._counts())

    @property
    def done(self) -> int:
        """Runs finished, resumed ones included."""
        return self.ok + self.not_ok

    def _counts(self) -> str:
        return f"ok {self.ok}, not ok {self.not_ok}, left {self.total - self.done}"

    def update(self, row: dict[str, Any], wall: float) -> None:
        """One run finished (its row, and its time in the worker [s])."""
        good = row["status"] == "ok"
        self.ok += good
        self.not_ok += not good
        self.new += 1
        if not self.enabled:
            return
        message = row["summary"].get("error")
        what = f"run {row['run']} {row['status']}"
        if self.bar is not None:
            self.bar.set_postfix_str(self._counts(), refresh=False)
            self.bar.update(1)
            if not good:
                self.bar.write(f"vffnull: {what}: {message}", file=self.stream)
            return
        left = self.total - self.done
        elapsed = time.perf_counter() - self.start
        eta = f", eta {elapsed / self.new * left:.0f} s" if left else ""
        line = (
            f"sweep: {what} ({self.done}/{self.total} done, {self.not_ok} not ok, {left} left; "
            f"{wall:.1f} s{eta}) {' '.join(row['set'])}"
        )
        if not good:
            line += f": {message}"
        print(line, file=self.stream, flush=True)

    def close(self) -> None:
        """End the bar."""
        if self.bar is not None:
            self.bar.close()
