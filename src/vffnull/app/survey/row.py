"""One row of the survey: a chain's scenario run with the field on and off
(:func:`survey_chain`), and why it did not avoid contact (:func:`explain`)."""

from __future__ import annotations

import copy
import logging
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, NamedTuple

from vffnull.app.report import limit_warnings
from vffnull.app.runner import build_run, simulate_run
from vffnull.app.summary import compute_summary
from vffnull.app.survey.case import compute_survey_case
from vffnull.app.survey.chains import ArmChain
from vffnull.app.terminal import printable
from vffnull.errors import VffnullError
from vffnull.model.meshes import links_without_collision
from vffnull.model.robot import load_robot

__all__ = ["TIP_ERROR_TARGET", "SurveyOptions", "SurveyRow", "explain", "survey_chain"]

#: the largest tip error after settling [m] a chain may show with the field on
TIP_ERROR_TARGET = 1e-3
#: below this share of the field's force the null space is said not to realise it
_LOW_SHARE = 0.3


class SurveyOptions(NamedTuple):
    """How the chains are run.

    Attributes:
        duration: Simulated time of each run [s].
        meshes: ``field.meshes``: ``"convex_hull"`` or ``"exact"``.
        package_dirs: Extra folders for mesh paths.
    """

    duration: float = 6.0
    meshes: str = "convex_hull"
    package_dirs: tuple[str, ...] = ()


class SurveyRow(NamedTuple):
    """What the survey found for one chain (figures None where they do not exist).

    Attributes:
        robot: The chain's label.
        n: The chain's joints.
        r: Its redundancy n - 3.
        status: ``ok`` (both runs reached their end), ``diverged``, ``failed``, ``error`` (the
            chain could not be built), or ``interrupted``.
        tip_error_m: The largest tip error after settling with the field on [m].
        clearance_on_m: The smallest clearance with the field on [m].
        clearance_off_m: The same with the field off [m].
        wall_s: Wall-clock time of both runs and their assembly [s].
        length_m: The arm's length L [m].
        link: The link of the smallest clearance with the field on.
        share: The null-space share of the field's force on that link (see
            :func:`vffnull.app.summary.compute_null_space_share`).
        warning: The warnings of the runs, one line (empty: none).
        reason: Why the chain missed a target (empty: it met them all).
        scenario: The chain's scenario as data (the field-on run's; ``field.enabled = false``
            is the other), which :func:`vffnull.scenario.scenario_from_dict` reads back: the
            row can be rerun; None if the chain could not be built.
    """

    robot: str
    n: int | None
    r: int | None
    status: str
    tip_error_m: float | None = None
    clearance_on_m: float | None = None
    clearance_off_m: float | None = None
    wall_s: float = 0.0
    length_m: float | None = None
    link: str = ""
    share: float | None = None
    warning: str = ""
    reason: str = ""
    scenario: dict[str, Any] | None = None

    def as_dict(self) -> dict[str, Any]:
        """The row as a JSON object."""
        return self._asdict()


class _Collect(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(record.getMessage())


@contextmanager
def _warnings_of(lines: list[str]) -> Iterator[None]:
    """Collect vffnull's log warnings and Python warnings into ``lines`` (not printed)."""
    handler = _Collect()
    logger = logging.getLogger("vffnull")
    logger.addHandler(handler)
    propagate, logger.propagate = logger.propagate, False
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            yield
        lines.extend(handler.lines + [str(w.message) for w in caught])
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


def _one_line(lines: Sequence[str], limit: int = 160) -> str:
    seen = list(dict.fromkeys(" ".join(str(x).split()) for x in lines))
    text = "; ".join(seen)
    return printable(text if len(text) <= limit else text[: limit - 3] + "...")


def explain(row: SurveyRow, summary_on: dict[str, Any] | None = None) -> str:
    """Why a row missed a target, in a few words (empty when it met them all)."""
    why = []
    if row.status != "ok":
        return row.reason
    on, off = row.clearance_on_m, row.clearance_off_m
    if on is None:
        return "no collision or visual geometry on the chain: nothing to measure"
    if on is not None and on <= 0.0:
        if row.share is not None and row.share < _LOW_SHARE:
            why.append(
                f"{row.link}: the null space realises {row.share:.2f} of the field's push "
                "(the task holds the link)"
            )
        else:
            why.append(f"{row.link}: in contact (null-space share {row.share or 0:.2f})")
    if on is not None and off is not None and on < off:
        why.append("the field made the clearance smaller")
    if row.tip_error_m is not None and row.tip_error_m >= TIP_ERROR_TARGET:
        torque = (summary_on or {}).get("max_abs_field_torque_Nm")
        extra = f" (field torque up to {torque:.3g} N m)" if torque else ""
        why.append(f"tip error {row.tip_error_m:.2g} m{extra}")
    return "; ".join(why)


def survey_chain(
    chain: ArmChain,
    options: SurveyOptions,
    on_tick: Callable[[Any], None] | None = None,
) -> SurveyRow:
    """Build the chain's scenario, run it with the field on and off, and make its row.

    A chain that cannot be built, or a run that does not end ``ok``, gives a row with that
    status and the reason; no exception but KeyboardInterrupt leaves.
    """
    start = time.perf_counter()
    lines: list[str] = []
    n = r = None
    length = None
    summaries: dict[bool, dict[str, Any]] = {}
    data: dict[str, Any] | None = None
    try:
        with _warnings_of(lines):
            robot = load_robot(chain.robot, chain.tip, "xyz", package_dirs=options.package_dirs)
            n, r = robot.nv, robot.redundancy
            case = compute_survey_case(chain, robot)
            length = case.length
            # a chain drawn without collision geometry is measured on its visual meshes
            geometry = "collision"
            if not robot.link_geometries() and links_without_collision(
                robot.model, robot.collision_model, robot.visual_model
            ):
                geometry = "visual"
                lines.append("no collision geometry on the chain: field.geometry = visual")
            for enabled in (True, False):
                scenario = case.scenario(
                    enabled=enabled,
                    duration=options.duration,
                    meshes=options.meshes,
                    package_dirs=options.package_dirs,
                    geometry=geometry,
                )
                if enabled:
                    data = copy.deepcopy(dict(scenario.raw))
                run = build_run(scenario, robot=robot)
                result = simulate_run(run, on_tick=on_tick)
                summaries[enabled] = compute_summary(run, result)
                if result.status != "ok":
                    break
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # a failing robot must not stop the survey
        kind = "" if isinstance(exc, VffnullError) else f"{type(exc).__name__}: "
        # (whole in survey.json: the table shortens it, survey.json keeps every folder)
        reason = _one_line([f"{kind}{exc}"], 2000)
        wall = time.perf_counter() - start
        return SurveyRow(chain.label, n, r, "error", wall_s=wall, length_m=length, reason=reason)
    wall = time.perf_counter() - start
    on, off = summaries.get(True), summaries.get(False)
    status = next((s["status"] for s in summaries.values() if s["status"] != "ok"), "ok")
    reason = next((s["error"] or "" for s in summaries.values() if s["status"] != "ok"), "")
    link, share = "", None
    if on is not None:
        per_link = {k: v for k, v in on["min_clearance_per_link_m"].items() if v is not None}
        if per_link:
            link = min(per_link, key=lambda k: per_link[k])
            share = on["field_null_space_share_per_link"].get(link)
    row = SurveyRow(
        chain.label,
        n,
        r,
        status,
        tip_error_m=on["max_tracking_error_after_settle_m"] if on else None,
        clearance_on_m=on["min_clearance_m"] if on else None,
        clearance_off_m=off["min_clearance_m"] if off else None,
        wall_s=wall,
        length_m=length,
        link=link,
        share=share,
        # (the limits first: the table shows the start of the warnings; survey.json all)
        warning=_one_line((limit_warnings(on) if on is not None else []) + lines, 2000),
        reason=_one_line([reason], 2000),
        scenario=data,
    )
    return row._replace(reason=explain(row, on))
