"""The survey's table (markdown) and its counts against the targets."""

from __future__ import annotations

import re
from collections.abc import Sequence

from vffnull.app.survey.row import TIP_ERROR_TARGET, SurveyOptions, SurveyRow
from vffnull.app.terminal import printable

__all__ = ["format_table"]

_HEADER = (
    "| robot | n | r | status | tip error [m] | clearance on [m] | clearance off [m] "
    "| wall [s] | warning | why |"
)


def _f(x: float | None, spec: str) -> str:
    return "-" if x is None else format(x, spec)


#: an absolute path of two or more parts: the table keeps its last (a URDF's or a mesh's file
#: name); a relative path, as the user typed it, is kept whole
_PATH = re.compile(r"(?<![^\s(=:'\"])(?:file://)?(?:/[^\s/:'\"|]+)+/([^\s/:'\"|]+)")


def _cell(text: str, limit: int = 200) -> str:
    short = _PATH.sub(r"\1", printable(text)).replace("|", "/")
    return short if len(short) <= limit else short[: limit - 3] + "..."


def format_table(
    rows: Sequence[SurveyRow],
    options: SurveyOptions,
    wall: float,
    *,
    interrupted: bool = False,
    planned: int | None = None,
) -> str:
    """The rows as a markdown table, with the run's settings and the counts of the targets:
    rows that ran to the end, tip errors below :data:`TIP_ERROR_TARGET` with the field on,
    clearances the field improved, and chains without contact with the field on."""
    lines = [_HEADER, "|" + " --- |" * 10]
    for r in rows:
        lines.append(
            f"| {_cell(r.robot)} | {_f(r.n, 'd')} | {_f(r.r, 'd')} | {r.status} "
            f"| {_f(r.tip_error_m, '.1e')} | {_f(r.clearance_on_m, '.3f')} "
            f"| {_f(r.clearance_off_m, '.3f')} | {r.wall_s:.1f} | {_cell(r.warning, 90)} "
            f"| {_cell(r.reason)} |"
        )
    ran = [r for r in rows if r.status == "ok"]
    tip = sum(1 for r in ran if r.tip_error_m is not None and r.tip_error_m < TIP_ERROR_TARGET)
    better = sum(
        1
        for r in ran
        if r.clearance_on_m is not None
        and r.clearance_off_m is not None
        and r.clearance_on_m > r.clearance_off_m
    )
    free = sum(1 for r in ran if r.clearance_on_m is not None and r.clearance_on_m > 0)
    what = f"{len(rows)} rows"
    if interrupted:
        what += f" (interrupted: {len(rows)} of {planned} planned chains done)"
    lines += [
        "",
        f"{what}; field.meshes = {options.meshes}, {options.duration:g} s each run, "
        f"{wall:.0f} s wall time in all.",
        f"ran to the end: {len(ran)}; tip error after settle < {TIP_ERROR_TARGET:g} m: {tip}; "
        f"clearance improved by the field: {better}; no contact with the field: {free}.",
    ]
    return "\n".join(lines)
