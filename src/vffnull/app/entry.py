"""The ``vffnull`` command's entry point (:func:`entry`, also ``python -m vffnull``).

It installs the command's handlers of SIGINT and SIGTERM (:class:`~vffnull.app.interrupts.
Interrupts`) before it imports the command's modules, which take about a second (NumPy,
Pinocchio, numba): a Ctrl-C while they load ends in one line and exit code 130 too, not in an
import's traceback. This module imports nothing else of vffnull's at import time.
"""

from __future__ import annotations

import sys

from vffnull.app.interrupts import Interrupts, caused_by_interrupt

__all__ = ["entry"]


def entry() -> int:
    """Run the ``vffnull`` command with the process's arguments; returns its exit code.

    Its signal handlers stay until the process exits (a signal after the command is done
    changes nothing; see :func:`vffnull.app.cli.main`).
    """
    interrupts = Interrupts().install()
    try:
        from vffnull.app.cli import main
    except BaseException as exc:
        # (a signal that lands in an import can surface as another exception)
        if not interrupts.received and not caused_by_interrupt(exc):
            raise
        what = interrupts.signal_name or "SIGINT"
        print(f"vffnull: interrupted ({what}) while starting", file=sys.stderr)
        interrupts.finish()
        return interrupts.exit_code() or 130
    return main(keep_handlers=True, interrupts=interrupts)
