"""Text for the terminal: what a scenario, URDF or path holds is printed, never obeyed.

Names, descriptions, paths and the messages that quote them come from the user's files.
Printed raw, an escape sequence in them could set the terminal's title, clear the screen or
hide the rest of a line, a newline could forge a second message, and a byte that is not UTF-8
could make printing fail. :func:`printable` writes every such character as an escape
(``\\x1b``, ``\\x0a``, ``\\u202e``), with the rule of :func:`vffnull.obstacles.names.printable`,
so that each message stays one visible line.
"""

from __future__ import annotations

import logging

__all__ = ["OneLineFormatter", "printable"]


def printable(text: object) -> str:
    """``str(text)`` with its control characters escaped (safe on one terminal line)."""
    from vffnull.obstacles.names import printable as escape  # not at import: it loads coal

    return escape(str(text))


class OneLineFormatter(logging.Formatter):
    """``vffnull: warning: <message>`` on one line, the message passed through
    :func:`printable`; a record of another package's logger names it
    (``vffnull: warning: numba.core: <message>``), so that its words are not taken for
    vffnull's."""

    def format(self, record: logging.LogRecord) -> str:
        """The record as one printable line."""
        level = "warning" if record.levelno < logging.ERROR else "error"
        name = record.name
        ours = name == "root" or name == "vffnull" or name.startswith("vffnull.")
        origin = "" if ours else f"{printable(name)}: "
        return f"vffnull: {level}: {origin}{printable(record.getMessage())}"
