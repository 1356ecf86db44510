"""The safety parts of a run that :func:`vffnull.app.runner.build_run` assembles from the
scenario: the gain check before the run, the torque limit and the joint-limit term.

- ``controller.check_gains`` (default true): :func:`vffnull.control.check_gains` at q0 and
  q_rest refuses gains that the sampled loop cannot hold (and warns when it could check
  neither, :func:`vffnull.control.stability.gain_warnings`), and, with
  ``sim.joint_dynamics = "urdf"``, a plant step too long for the URDF's joint damping and
  friction (RK4 is stable while h lambda_max(M^-1 (D + F / v_s)) < 2.78; the check keeps
  :data:`PLANT_BOUND`).
- ``controller.torque_limit``: ``"none"``, ``"urdf"`` (the URDF's effort limits) or one limit
  per joint, as a :class:`vffnull.control.TorqueLimit`.
- ``[joint_limits] enabled = true``: a :class:`vffnull.control.JointLimitTerm`.
- :func:`warn_fast_obstacles`: a warning for an obstacle that moves farther than its own
  half-size in one control period (the field and the clearance see it only at the ticks).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence

import numpy as np

from vffnull.control.gains import Gains
from vffnull.control.limits import TorqueLimit, urdf_efforts
from vffnull.control.stability import check_gains, gain_warnings
from vffnull.control.terms import JointLimitTerm, NullSpaceTerm
from vffnull.dynamics.singularity import SingularityPolicy
from vffnull.errors import ScenarioError, VffnullError
from vffnull.model.robot import Robot
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.shapes import SHAPES
from vffnull.scenario import MAX_RATE_HZ, Scenario
from vffnull.scenario.gains import gain_text
from vffnull.sim.plant import joint_dynamics_stiffness

__all__ = ["PLANT_BOUND", "check_run", "safety_terms", "torque_limit_for", "warn_fast_obstacles"]

_LOG = logging.getLogger("vffnull.obstacles")
_GAINS_LOG = logging.getLogger("vffnull.control")
#: the times sampled for an obstacle's speed, at most
_SPEED_SAMPLES = 400

#: RK4's stability bound on the real axis is 2.785: the plant step's check keeps some room
PLANT_BOUND = 2.5


def check_run(
    scenario: Scenario,
    robot: Robot,
    gains: Gains,
    configurations: Sequence[np.ndarray],
    policy: SingularityPolicy,
) -> None:
    """The checks of ``controller.check_gains`` (nothing when it is false).

    Raises:
        ScenarioError: Gains the sampled loop cannot hold at one of ``configurations``, or a
            plant step too long for the URDF's joint dynamics; one line naming the key.
    """
    c = scenario.controller
    if not c.check_gains:
        return
    written = {k: gain_text(v) for k, v in (("Ks", c.Ks), ("Kp", c.Kp), ("K_theta", c.K_theta),
                                             ("Kv", c.Kv))}  # fmt: skip
    estimates = check_gains(
        robot,
        gains,
        configurations,
        c.rate_hz,
        written=written,
        policy=policy,
        source=scenario.source,
        max_rate_hz=MAX_RATE_HZ,
    )
    for warning in gain_warnings(estimates):
        _GAINS_LOG.warning("%s: %s", scenario.source, warning)
    if scenario.sim.joint_dynamics == "urdf":
        rate = joint_dynamics_stiffness(robot, configurations[0])
        h = scenario.sim.dt
        if h * rate > PLANT_BOUND:
            period = c.period
            parts = math.ceil(period * rate / PLANT_BOUND)
            raise ScenarioError(
                f"{scenario.source}: sim.joint_dynamics = 'urdf': the URDF's joint damping "
                f"and friction are too stiff for sim.dt = {h:g} s on this robot "
                f"(dt·λmax(M⁻¹(D + F/v_s)) = {h * rate:.3g} > {PLANT_BOUND:g}); use sim.dt "
                f"= {period / parts!r} (1/{parts} of the control period) or less, or "
                "controller.check_gains = false"
            )


def torque_limit_for(scenario: Scenario, robot: Robot) -> TorqueLimit | None:
    """``controller.torque_limit`` for this robot (None for ``"none"``).

    Raises:
        ScenarioError: ``"urdf"`` for a chain without any effort limit, or a list of the
            wrong length or with a limit that is not > 0.
    """
    limit, src = scenario.controller.torque_limit, scenario.source
    if limit == "none":
        return None
    if isinstance(limit, str):  # "urdf"
        efforts = urdf_efforts(robot)
        if not np.any(np.isfinite(efforts)):
            raise ScenarioError(
                f"{src}: controller.torque_limit = 'urdf': the URDF gives no effort limit for "
                f"any joint of the chain ({', '.join(robot.joint_names)})"
            )
        return TorqueLimit(efforts, robot.nv)
    try:
        torque_limit = TorqueLimit(limit, robot.nv)
    except ScenarioError as exc:
        raise ScenarioError(f"{src}: {exc} ({', '.join(robot.joint_names)})") from None
    efforts = urdf_efforts(robot)
    above = [
        f"{name} {given:g} > {effort:g}"
        for name, given, effort in zip(robot.joint_names, limit, efforts, strict=True)
        if np.isfinite(effort) and given > effort
    ]
    if above:
        _GAINS_LOG.warning(
            "%s: controller.torque_limit lets joints exceed the URDF's effort limits [N m or "
            'N]: %s ("urdf" saturates at the URDF\'s)',
            src,
            ", ".join(above),
        )
    return torque_limit


def safety_terms(scenario: Scenario, robot: Robot) -> tuple[NullSpaceTerm, ...]:
    """The null-space terms of ``[joint_limits]`` (none unless enabled; a warning names the
    joints whose margin is cut to half their range)."""
    jl = scenario.joint_limits
    if not jl.enabled:
        return ()
    term = JointLimitTerm(robot, jl.margin, jl.gain)
    if term.cut_margins:
        cut = ", ".join(f"{name} {m:.4g}" for name, m in term.cut_margins.items())
        _GAINS_LOG.warning(
            "%s: joint_limits.margin = %g is more than half the range of some joints; "
            "there it acts from half the range (so that the two limits' zones do not "
            "overlap): %s",
            scenario.source,
            jl.margin,
            cut,
        )
    return (term,)


def warn_fast_obstacles(scenario: Scenario, obstacles: Sequence[Obstacle]) -> list[str]:
    """Warn of each moving obstacle that travels farther than its smallest half-size [m] in
    one control period somewhere in the run: between two ticks it could cross a link that
    neither the field nor the clearance sees (they are computed at the ticks only).

    The speed is the trajectory's own derivative at up to :data:`_SPEED_SAMPLES` times
    spread over the run. Returns the warnings (also logged on ``vffnull.obstacles``).
    """
    c = scenario.controller
    period, duration = c.period, scenario.duration
    count = min(_SPEED_SAMPLES, max(round(duration / period), 1) + 1)
    times = np.linspace(0.0, duration, count)
    out = []
    for o in obstacles:
        if o.trajectory.is_constant:
            continue
        try:
            speed = max(float(np.linalg.norm(o.trajectory.evaluate(t).velocity)) for t in times)
        except VffnullError:  # (a path failing somewhere: the run says so itself)
            continue
        half = min(SHAPES[o.shape].half_extent(o.sizes()))
        step = speed * period
        if step > half:
            message = (
                f"{scenario.source}: obstacle {o.name!r} moves up to {step:.3g} m in one "
                f"control period ({speed:.3g} m/s at {c.rate_hz:g} Hz), more than its "
                f"half-size {half:.3g} m: between two ticks it can cross a link unseen by the "
                "field and the clearance; raise controller.rate_hz or slow it down"
            )
            _LOG.warning("%s", message)
            out.append(message)
    return out
