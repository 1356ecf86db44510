"""Every run of a sweep checked before any run starts.

Each run's scenario is loaded with its overrides and assembled (robot, gains, obstacles, field,
controller) exactly as its worker will, so a key that ``--set`` does not know, a value that
the scenario refuses and a value that does not fit the robot (a ``robot.q0`` outside the
joint limits) are all caught here, in about 2-15 ms a run (the robot is loaded once). The error
names the key: when a whole run is refused, its overrides are tried one at a time, and the
first one refused alone is named; a refusal that only a combination makes names the run and
all its overrides.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from vffnull.app.sweep.expand import SweepPoint
from vffnull.app.sweep.spec import SweepError, SweepSpec
from vffnull.app.sweep.task import load_run
from vffnull.app.sweep.values import toml_value
from vffnull.errors import VffnullError
from vffnull.obstacles.names import printable

__all__ = ["check_points"]


def _short(text: str, limit: int = 120) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _blame(
    spec: SweepSpec, point: SweepPoint, error: VffnullError, package_dirs: Sequence[str]
) -> SweepError:
    grid = {key for key, _ in spec.grid}
    for (key, value), override in zip(point.values, point.overrides, strict=True):
        try:
            load_run(spec.scenario_path, (override,), spec.duration, package_dirs)
        except VffnullError as alone:
            table = "grid" if key in grid else "random"
            return SweepError(
                printable(f"{spec.source}: [{table}] {key} = {_short(toml_value(value))}: {alone}")
            )
    sets = _short(", ".join(point.overrides), 300)
    return SweepError(printable(f"{spec.source}: run {point.run_id} ({sets}): {error}"))


def check_points(
    spec: SweepSpec,
    points: Sequence[SweepPoint],
    on_point: Callable[[int], None] | None = None,
    package_dirs: Sequence[str] = (),
) -> None:
    """Check that every run of a sweep loads and assembles (see the module docstring).

    Args:
        spec: The sweep.
        points: Its runs.
        on_point: Called with the count of runs checked so far (a progress line).
        package_dirs: The ``--package-dir`` folders (absolute).

    Raises:
        SweepError: One line that names the sweep file and the key (or the run) at fault.
    """
    try:
        load_run(spec.scenario_path, (), spec.duration, package_dirs)
    except VffnullError as exc:
        raise SweepError(printable(f"{spec.source}: scenario: {exc}")) from None
    for k, point in enumerate(points):
        try:
            load_run(spec.scenario_path, point.overrides, spec.duration, package_dirs)
        except VffnullError as exc:
            raise _blame(spec, point, exc, package_dirs) from None
        if on_point is not None:
            on_point(k + 1)
