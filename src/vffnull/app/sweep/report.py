"""A sweep's rows, ``sweep.csv`` and ``sweep.json``.

A row is one run: ``run``, ``status``, the value of each swept key, then every scalar of its
summary.json (numbers, strings, booleans; the per-link clearances flattened as
``min_clearance_per_link_m.<link>``; the package versions, which every run shares, are kept
once in sweep.json). A run that failed before it had a summary has only its ``error``; a run
not done yet (an interrupted sweep) has the status ``"pending"``.

In sweep.csv numbers are written with their shortest round-trip text (the summary's numbers to
the last bit), None as an empty cell, booleans, arrays and tables as TOML text.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping, Sequence
from typing import Any

from vffnull.app.summary import package_versions
from vffnull.app.sweep.expand import SweepPoint
from vffnull.app.sweep.values import cell, thaw

__all__ = ["PENDING", "columns", "csv_text", "json_text", "make_row", "summary_scalars"]

#: the status of a run that has not been done yet
PENDING = "pending"
_NESTED = ("min_clearance_per_link_m",)


def _scalar(value: Any) -> bool:
    return value is None or isinstance(value, bool | int | float | str)


def summary_scalars(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The scalars of a summary, in its order (``status`` left out: the row has it first)."""
    out: dict[str, Any] = {}
    for key, value in summary.items():
        if key == "status":
            continue
        if _scalar(value):
            out[key] = value
        elif key in _NESTED and isinstance(value, Mapping):
            out.update({f"{key}.{k}": v for k, v in value.items() if _scalar(v)})
    return out


def make_row(
    point: SweepPoint,
    status: str,
    summary: Mapping[str, Any] | None = None,
    message: str | None = None,
) -> dict[str, Any]:
    """The row of one run.

    Args:
        point: The run.
        status: Its status (:data:`vffnull.sim.STATUSES`, or :data:`PENDING`).
        summary: Its summary, or None (it failed before it had one, or is pending).
        message: The error of a run without a summary.
    """
    scalars = summary_scalars(summary) if summary is not None else {}
    if summary is None and status != PENDING:
        scalars["error"] = message
    return {
        "run": point.run_id,
        "status": status,
        "values": {key: thaw(value) for key, value in point.values},
        "set": list(point.overrides),
        "summary": scalars,
    }


def columns(keys: Sequence[str], rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The CSV columns: run, status, the swept keys, then every summary scalar seen."""
    seen: dict[str, None] = {}
    for row in rows:
        seen.update(dict.fromkeys(row["summary"]))
    return ["run", "status", *keys, *seen]


def csv_text(keys: Sequence[str], rows: Sequence[Mapping[str, Any]]) -> str:
    """sweep.csv: one line per run."""
    names = columns(keys, rows)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names)
    for row in rows:
        fields = {"run": row["run"], "status": row["status"]} | row["values"] | row["summary"]
        writer.writerow([cell(fields.get(name)) for name in names])
    return buffer.getvalue()


def json_text(
    record: Mapping[str, Any], keys: Sequence[str], rows: Sequence[Mapping[str, Any]]
) -> str:
    """sweep.json: the spec, the runs, the columns, the versions and the rows."""
    counts: dict[str, int] = {}
    for row in rows:
        counts[row["status"]] = counts.get(row["status"], 0) + 1
    data = dict(record) | {
        "keys": list(keys),
        "counts": counts,
        "versions": package_versions(),
        "columns": columns(keys, rows),
        "rows": list(rows),
    }
    return json.dumps(data, indent=1, allow_nan=True) + "\n"
