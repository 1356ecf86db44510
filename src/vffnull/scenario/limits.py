"""The bounds of a scenario, checked at load before anything is allocated or simulated.

A scenario outside these bounds is refused with one :class:`~vffnull.errors.ScenarioError` line
that names the file and the key:

- at most :data:`MAX_TICKS` control ticks (``duration * controller.rate_hz``, 10^7);
- ``controller.rate_hz`` in [:data:`MIN_RATE_HZ`, :data:`MAX_RATE_HZ`] (1 Hz to 100 kHz);
- ``sim.dt`` >= :data:`MIN_DT` (1 us), and at most :data:`MAX_SUBSTEPS` plant steps per
  control period (``1 / (controller.rate_hz * sim.dt)``, 1000);
- ``sim.log_every`` at most :data:`MAX_TICKS`;
- obstacle and scenario names of at most :data:`MAX_NAME_LENGTH` characters (64), see
  :data:`~vffnull.obstacles.names.NAME_RULE`;
- arrays and tables nested at most :data:`MAX_NESTING` deep (a scenario needs 3), a file of at
  most :data:`MAX_FILE_BYTES`; numbers finite (no ``nan``, ``inf`` or integers too large for a
  float) wherever a number is read.

The expressions of time (the reference, the obstacles' positions, the external force) are
evaluated before the run at every control tick, or at :data:`MAX_CHECK_SAMPLES` ticks evenly
spread over the run (both ends included) when the run is longer: a formula that fails during the
run (``1/(t - 0.1)``, ``log(t - 5)``, ``sqrt(1 - t)``) is refused with its key path, the time and
what failed. The reference is checked with its first and second derivatives, which the
controller reads. A failure between the sampled times is still reported during the run, by the
same :class:`~vffnull.expressions.EvaluationError`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Mapping
from typing import Any

from vffnull.errors import ScenarioError
from vffnull.obstacles.names import MAX_NAME_LENGTH, printable
from vffnull.obstacles.obstacle import POSITION_MAX
from vffnull.obstacles.trajectory import Trajectory, beyond_bound
from vffnull.scenario.checks import Checker
from vffnull.sim.arguments import MAX_SUBSTEPS, MAX_TICKS, tick_count_text

__all__ = [
    "GRAVITY_MAX",
    "MAX_CHECK_SAMPLES",
    "MAX_FILE_BYTES",
    "MAX_NAME_LENGTH",
    "MAX_NESTING",
    "MAX_RATE_HZ",
    "MAX_SUBSTEPS",
    "MAX_TICKS",
    "MIN_DT",
    "MIN_RATE_HZ",
    "PATH_MAX",
    "check_expressions",
    "check_nesting",
    "check_ticks",
    "sample_times",
]

#: The lowest control rate [Hz].
MIN_RATE_HZ = 1.0

#: The highest control rate [Hz].
MAX_RATE_HZ = 100_000.0

_LOG = logging.getLogger("vffnull.scenario")

#: The shortest plant step ``sim.dt`` [s].
MIN_DT = 1e-6

#: The largest magnitude of the gravity vector [m/s^2] (a hundred times the Earth's: beyond,
#: a mistake of units; at 1e308 every torque overflows).
GRAVITY_MAX = 1000.0

#: The deepest nesting of arrays and inline tables in a scenario (the file needs 3).
MAX_NESTING = 16

#: The largest scenario file [bytes].
MAX_FILE_BYTES = 1_000_000

#: The most times at which each expression is checked before a run.
MAX_CHECK_SAMPLES = 4001

#: The largest coordinate of a path (the reference's, an obstacle's [m]: the field's own bound
#: on positions) and component of an external force [N], checked before a run at the sampled
#: times.
PATH_MAX = POSITION_MAX


def check_ticks(c: Checker, duration: float, rate_hz: float) -> int:
    """The number of control ticks after the first, refused beyond :data:`MAX_TICKS`.

    Args:
        c: The checker, for messages.
        duration: The validated duration [s].
        rate_hz: The validated control rate [Hz].

    Returns:
        ``round(duration * rate_hz)``, as the simulator counts them.

    Raises:
        ScenarioError: On ``duration``, with the count and the limit, or a duration that
            rounds to no tick at all.
    """
    ticks = duration * rate_hz
    if not ticks <= MAX_TICKS:  # also inf
        raise c.fail(
            "duration",
            f"{duration:g} s at controller.rate_hz = {rate_hz:g} Hz is {tick_count_text(ticks)} "
            f"control ticks, more than the limit of {MAX_TICKS:,}; expected a duration <= "
            f"{MAX_TICKS / rate_hz:g} s at this rate",
        )
    count = round(duration / (1.0 / rate_hz))
    if count < 1:
        raise c.fail(
            "duration",
            f"{duration:g} s is less than one control period ({1.0 / rate_hz:g} s at "
            f"controller.rate_hz = {rate_hz:g} Hz): nothing would be simulated; expected a "
            f"duration >= {1.0 / rate_hz:g} s",
        )
    period = 1.0 / rate_hz
    if abs(count * period - duration) > 1e-9 * max(duration, period):
        _LOG.warning(
            "%s: duration = %g s is not a whole number of control periods (%g s at "
            "controller.rate_hz = %g Hz): the run simulates %d of them, to t = %g s",
            printable(c.source),
            duration,
            period,
            rate_hz,
            count,
            count * period,
        )
    return count


def sample_times(duration: float, rate_hz: float) -> list[float]:
    """The times [s] at which the expressions are checked before a run.

    Every control tick ``k * period`` (computed as the simulator does) if the run has fewer
    than :data:`MAX_CHECK_SAMPLES` of them, else every ``stride``-th tick, the stride a 1-2-5
    number (5, 10, 20, 50, ...: round times such as 0.1 s stay on the grid) chosen to keep at
    most :data:`MAX_CHECK_SAMPLES` times; the last tick and ``duration`` are always included.
    """
    period = 1.0 / rate_hz
    last = round(duration / period)
    stride = _nice(math.ceil(last / (MAX_CHECK_SAMPLES - 3)))
    ks = list(range(0, last + 1, stride))
    if ks[-1] != last:
        ks.append(last)
    times = [k * period for k in ks]
    if times[-1] != duration:
        times.append(duration)
    return times


def _nice(n: int) -> int:
    """The smallest of 1, 2, 5, 10, 20, 50, ... that is >= ``n``."""
    scale = 1
    while True:
        for step in (1, 2, 5):
            if step * scale >= n:
                return step * scale
        scale *= 10


def check_expressions(
    trajectories: Iterable[tuple[Trajectory, bool]],
    duration: float,
    rate_hz: float,
    bound: float = PATH_MAX,
) -> None:
    """Evaluate each trajectory over the whole run (see :func:`sample_times`), and refuse a
    coordinate beyond ``bound`` there (a constant one included).

    Args:
        trajectories: Each trajectory with whether its derivatives are read too (the
            reference).
        duration: The duration [s].
        rate_hz: The control rate [Hz].
        bound: The largest magnitude of a coordinate ([m] of a path, [N] of a force).

    Raises:
        EvaluationError: The first failure, naming the file, the key path, the time and what
            failed.
    """
    todo = []
    for traj, jets in trajectories:
        # (every constant coordinate once, a moving path's too; a constant obstacle centre is
        # the obstacle's to check, with its own message)
        whole_obstacle = traj.is_constant and traj.field.startswith("obstacles")
        if type(traj) is Trajectory and not whole_obstacle:
            for expr in traj.expressions:
                if expr.is_constant:
                    x = expr.value(0.0)
                    if not abs(x) <= bound:
                        raise beyond_bound(expr, 0.0, x, bound).with_source(traj.source)
        if not traj.is_constant:
            todo.append((traj, jets))
    if not todo:
        return
    times = sample_times(duration, rate_hz)
    for traj, jets in todo:
        traj.check_times(times, derivatives=jets, bound=bound)


def check_nesting(data: Mapping[str, Any], source: str) -> None:
    """Refuse arrays or tables nested deeper than :data:`MAX_NESTING` (walked without recursion).

    Raises:
        ScenarioError: Naming the key path of the first too deep value.
    """
    stack: list[tuple[object, str, int]] = [(data, "", 0)]
    while stack:
        value, path, depth = stack.pop()
        if depth > MAX_NESTING:
            raise ScenarioError(
                f"{source}: {printable(path)}: arrays or tables nested more than "
                f"{MAX_NESTING} deep; a scenario needs at most 3 levels"
            )
        if isinstance(value, Mapping):
            for key, item in value.items():
                sub = f"{path}.{key}" if path else str(key)
                stack.append((item, sub, depth + 1))
        elif isinstance(value, list | tuple):
            for i, item in enumerate(value):
                stack.append((item, f"{path}[{i}]", depth + 1))
