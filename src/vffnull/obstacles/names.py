"""Names that are safe to print, to use in file names and to inline in pages.

Obstacle names appear in terminal lines, in the replay page, in the scene tree of the viewer
(where ``/`` separates path parts) and in the arrays of the time series; a scenario name is also
the output folder's name. :func:`name_problem` says what is wrong with a name, or nothing;
:func:`printable` escapes any text for one terminal line.
"""

from __future__ import annotations

import unicodedata

__all__ = ["MAX_NAME_LENGTH", "NAME_RULE", "name_problem", "printable"]

#: The longest name of an obstacle or a scenario, in characters.
MAX_NAME_LENGTH = 64

#: What a name may be, in words.
NAME_RULE = (
    f"1 to {MAX_NAME_LENGTH} characters, not only spaces, without '/', '\\' or control characters"
)


def _is_control(ch: str) -> bool:
    """A character of a Unicode "other" category (Cc, Cf, Cs, Co, Cn): controls, format
    characters such as bidirectional overrides, surrogates, private use, unassigned."""
    return unicodedata.category(ch).startswith("C")


def name_problem(name: object) -> str | None:
    """What is wrong with an obstacle name, or None if it is a valid one (see :data:`NAME_RULE`)."""
    if not isinstance(name, str):
        return f"expected a string, got {type(name).__name__}"
    if not name.strip():
        return "the name is empty"
    if len(name) > MAX_NAME_LENGTH:
        return f"the name has {len(name)} characters, more than {MAX_NAME_LENGTH}"
    for ch in ("/", "\\"):
        if ch in name:
            return f"the name contains {ch!r}"
    bad = next((ch for ch in name if _is_control(ch)), None)
    if bad is not None:
        return f"the name contains the control character U+{ord(bad):04X}"
    return None


def printable(text: str) -> str:
    """``text`` with every control character (see :func:`name_problem`) written as an escape
    (``\\x1b``, ``\\u202e``), safe to print on one terminal line."""
    if not any(_is_control(ch) for ch in text):
        return text
    out = []
    for ch in text:
        if _is_control(ch):
            code = ord(ch)
            out.append(
                f"\\x{code:02x}"
                if code < 0x100
                else f"\\u{code:04x}"
                if code < 0x10000
                else f"\\U{code:08x}"
            )
        else:
            out.append(ch)
    return "".join(out)
