"""The closed-loop simulation: the controller at its own rate, the torque held between its ticks,
the plant integrated with RK4 (see :mod:`vffnull.sim.plant`).

A run ends with one of :data:`STATUSES`, and whatever stops it, its log up to then is kept,
ending with the last tick whose torque was finite:

- ``"ok"``: it reached its duration;
- ``"diverged"``: a non-finite state or torque, or a singularity with the ``"raise"`` policy
  (the message says which quantity, where and when, which quantity blew up first and the gain
  check's figures at that state, see :mod:`vffnull.sim.divergence`);
- ``"failed"``: an expression, or a Python function, of the reference or of an obstacle's
  path could not be evaluated or left the field's range, or a null-space term or the tick
  callback of the user's raised (the message names it and the time);
- ``"interrupted"``: KeyboardInterrupt (Ctrl-C, or a SIGTERM handler that raises it).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from vffnull.control.controller import Controller, ControllerStep
from vffnull.control.limits import JointLimits, urdf_efforts
from vffnull.errors import (
    DivergenceError,
    ExpressionError,
    SingularityError,
    StateError,
    TermError,
    VffnullError,
)
from vffnull.field.positions import PositionsError
from vffnull.kernel import all_finite
from vffnull.model.robot import Robot
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.trajectory import Trajectory
from vffnull.sim.arguments import check_simulation
from vffnull.sim.divergence import DivergenceWatch
from vffnull.sim.log import RunLog
from vffnull.sim.metrics import RunMetrics, RunningMetrics
from vffnull.sim.plants import make_plant

__all__ = ["STATUSES", "SimulationResult", "TickInfo", "simulate"]

#: how a run can end (see the module docstring)
STATUSES = ("ok", "diverged", "failed", "interrupted")


@dataclass(frozen=True)
class TickInfo:
    """What a tick callback (progress bar, live viewer) receives (its arrays are copies).

    Attributes:
        t: Time [s].
        k: Tick index.
        n_ticks: Number of ticks of the run.
        q: Configuration, (nq,).
        x_ref: Reference position [m], (m,).
        obstacle_positions: (O, 3) [m].
        step: The controller step at this tick.
    """

    t: float
    k: int
    n_ticks: int
    q: np.ndarray
    x_ref: np.ndarray
    obstacle_positions: np.ndarray
    step: ControllerStep


@dataclass(frozen=True)
class SimulationResult:
    """The outcome of a run.

    Attributes:
        series: Logged time series (see :class:`~vffnull.sim.log.RunLog`).
        metrics: Metrics over every control tick.
        status: One of :data:`STATUSES`.
        error: What stopped a run that is not ``"ok"``, else None.
        ticks: Control ticks computed.
        wall_time: Wall-clock time of the loop [s].
        sim_time: Simulated time reached [s].
        first_tick_time: Wall-clock time of the first control tick and plant step [s]: it
            includes loading or compiling the numba kernels, so timing figures leave it out.
        timed_sim_time: Simulated time after the first tick [s].
    """

    series: dict[str, np.ndarray]
    metrics: RunMetrics
    status: str
    error: str | None
    ticks: int
    wall_time: float
    sim_time: float
    first_tick_time: float = 0.0
    timed_sim_time: float = 0.0

    @property
    def real_time_factor(self) -> float | None:
        """Simulated per wall-clock time after the first tick (None if there is no such time)."""
        timed = self.wall_time - self.first_tick_time
        if self.timed_sim_time <= 0.0 or timed <= 0.0:
            return None
        return self.timed_sim_time / timed


# (numpy's overflow and invalid-value warnings are left out: a non-finite state or torque ends
# the run with a message that says where; the warnings would only repeat it in numpy's words)
@np.errstate(over="ignore", invalid="ignore", divide="ignore")
def simulate(
    controller: Controller,
    q0: np.ndarray,
    reference: Trajectory,
    obstacles: Sequence[Obstacle],
    duration: float,
    *,
    control_period: float = 1e-3,
    substeps: int = 1,
    log_every: int = 10,
    settle_time: float = 2.0,
    force: Trajectory | None = None,
    force_measured: bool = False,
    on_tick: Callable[[TickInfo], None] | None = None,
    joint_dynamics: str = "none",
    plant: str = "pinocchio",
) -> SimulationResult:
    """Simulate the closed loop from rest at q0.

    Args:
        controller: The controller (its robot is also the plant).
        q0: Initial configuration, (nq,); the initial velocity is zero.
        reference: Tip reference x_r(t) [m], dim m.
        obstacles: The obstacles.
        duration: Simulated time [s].
        control_period: Controller period [s] (1 ms = 1 kHz).
        substeps: Plant steps per control period.
        log_every: Log every this many control ticks (and the last one).
        settle_time: Start [s] of the "after settling" window of the error metrics.
        force: External tip force [N] (world frame), or None.
        force_measured: Whether the controller measures that force (f_hat = f).
        on_tick: Called after every control tick.
        joint_dynamics: ``"none"`` or ``"urdf"``: the plant applies the URDF's joint damping
            and friction (see :class:`~vffnull.sim.plant.Plant`).
        plant: Which plant integrates the robot between ticks, one of
            :data:`vffnull.sim.plants.PLANTS` (see :func:`~vffnull.sim.plants.make_plant`).

    Returns:
        The result, with what was logged until the run ended (see :data:`STATUSES`).

    Raises:
        StateError: q0 is not a configuration of the robot.
        ScenarioError: Another argument out of its range or of the wrong kind (see
            :func:`vffnull.sim.arguments.check_simulation`).
    """
    q = check_simulation(
        controller, q0, reference, obstacles, duration, control_period, substeps, log_every,
        settle_time, force,
    )  # fmt: skip
    robot = controller.robot
    rows = robot.task.rows
    sim_plant = make_plant(
        plant,
        robot,
        force.position_at if force is not None else None,
        joint_dynamics=joint_dynamics,
    )
    n_ticks = round(duration / control_period)
    h = control_period / substeps
    n_links = controller.field.n_links if controller.field is not None else 0
    log = RunLog(robot.nq, robot.nv, robot.task.dim, n_links, len(obstacles))
    metrics = RunningMetrics(
        settle_time,
        n_links,
        joint_limits=JointLimits.from_robot(robot),
        efforts=urdf_efforts(robot),
        period=control_period,
        joint_names=robot.joint_names,
    )
    watch = DivergenceWatch(controller, control_period)
    v = np.zeros(robot.nv)
    status, error, k = "ok", None, 0
    start = time.perf_counter()
    no_pairs = np.zeros((n_links, len(obstacles)))
    zero_n = np.zeros(robot.nv)
    # constant references and obstacles are evaluated once
    fixed_ref = reference.evaluate(0.0) if reference.is_constant else None
    moving = any(not o.trajectory.is_constant for o in obstacles)
    fixed_positions = np.array([o.position(0.0) for o in obstacles]).reshape(len(obstacles), 3)
    moving_positions = fixed_positions.copy()
    t = 0.0
    first_tick_end = None
    kept: tuple[float, np.ndarray, np.ndarray, ControllerStep, bool] | None = None
    applied = True  # whether the plant ran with the last folded tick's torque
    try:
        for k in range(n_ticks + 1):
            t = k * control_period
            ref = fixed_ref if fixed_ref is not None else reference.evaluate(t)
            if moving:
                # (written in place: the controller's field copies them, and so do the log
                # and the tick callback)
                for i, o in enumerate(obstacles):
                    moving_positions[i] = o.position(t)
                positions = moving_positions
            else:
                positions = fixed_positions
            f_hat = None
            if force is not None and force_measured:
                f_hat = force.position_at(t)[list(rows)]
            logged = k % log_every == 0 or k == n_ticks
            try:
                # a logged tick reads every distance and witness point: no deferral then
                step = controller.step(q, v, *ref, positions, f_hat, t, defer=not logged)
            except (TermError, PositionsError):
                raise  # a term's error or an obstacle path out of range: the run fails
            except StateError as exc:
                if not all_finite(q, v):  # (the plant's state is checked here, once a tick)
                    what = "q" if not np.all(np.isfinite(q)) else "v"
                    message = f"t = {t:.4f} s: the plant state {what} is not finite"
                else:
                    message = f"t = {t:.4f} s: {exc}"
                raise DivergenceError(_diverged(message, watch)) from exc
            torque = step.torque
            tau = step.tau
            fr = step.field
            tau_e = fr.tau_e if fr is not None else zero_n
            sigma = step.decomposition.sigma_min
            watch.record(t, q, step)
            max_tau = metrics.fold_step(
                t, torque.e, tau, tau_e, step.leakage, sigma, q, step.saturation
            )
            applied = False  # (until the plant has run with this tick's torque)
            if not math.isfinite(max_tau):
                bad = [robot.joint_names[i] for i in np.flatnonzero(~np.isfinite(tau))]
                raise DivergenceError(
                    _diverged(f"t = {t:.4f} s: torque tau is not finite at {bad}", watch)
                )
            if fr is not None:
                # exact running minimum without computing the distances the law did not need
                fr.fold_clearance(metrics.min_clearance_per_link)
            kept = (t, q, ref.position, step, logged)  # the last finite tick
            if logged:
                _append(log, robot, t, q, ref.position, positions, step, no_pairs)
            if on_tick is not None:
                # copies: what the callback does with them cannot reach the loop's state
                info = TickInfo(
                    t, k, n_ticks, q.copy(), ref.position.copy(), positions.copy(), step
                )
                try:
                    on_tick(info)
                except Exception as exc:
                    name = getattr(on_tick, "__qualname__", type(on_tick).__name__)
                    raise _CallbackError(
                        f"the tick callback {name!r} raised {type(exc).__name__}: {exc}"
                    ) from exc
            if k == n_ticks:
                break
            for j in range(substeps):
                q, v = sim_plant.step(t + j * h, q, v, tau, h, check=False)
            applied = True
            if first_tick_end is None:
                first_tick_end = time.perf_counter()
            # (a non-finite plant state stops the next controller step, which checks q and v)
    except (DivergenceError, SingularityError) as exc:
        status, error = "diverged", str(exc)
    except (ExpressionError, TermError, PositionsError, _CallbackError) as exc:
        status, error = "failed", f"t = {t:.4f} s: {exc}"
    except KeyboardInterrupt:
        status, error = "interrupted", f"interrupted at t = {t:.4f} s"
    if status != "ok" and kept is not None and not kept[4]:
        # the log ends with the last tick computed, as a completed run's ends with its last
        # (best effort: nothing here may replace the run's own ending)
        t_kept, q_kept, x_ref, step, _ = kept
        try:
            positions = np.array([o.position(t_kept) for o in obstacles]).reshape(-1, 3)
            _append(log, robot, t_kept, q_kept, x_ref, positions, step, no_pairs)
        except (VffnullError, KeyboardInterrupt):
            pass
    end = time.perf_counter()
    first = (first_tick_end if first_tick_end is not None else end) - start
    return SimulationResult(
        series=log.series(),
        metrics=metrics.finish(last_applied=applied),
        status=status,
        error=error,
        ticks=metrics.ticks,
        wall_time=end - start,
        sim_time=t,
        first_tick_time=first,
        timed_sim_time=max(t - control_period, 0.0) if first_tick_end is not None else 0.0,
    )


def _append(
    log: RunLog,
    robot: Robot,
    t: float,
    q: np.ndarray,
    x_ref: np.ndarray,
    positions: np.ndarray,
    step: ControllerStep,
    no_pairs: np.ndarray,
) -> None:
    """Log one tick: time t [s], configuration q (nq,), reference x_ref [m] (m,), obstacle
    positions [m] (O, 3), its step (``no_pairs``: (L, O) zeros for a run without a field)."""
    fr = step.field
    log.append(
        t=t,
        q=q,
        joint_angles=robot.joint_values(q),
        v=step.terms.v,
        tau=step.tau,
        tau_e=fr.tau_e if fr is not None else np.zeros(robot.nv),
        tau_null=step.torque.tau_null,
        x=step.terms.x,
        x_ref=x_ref,
        tip_position=step.terms.tip_position,
        clearance=fr.clearance if fr is not None else np.zeros(0),
        eta=fr.eta if fr is not None else no_pairs,
        obstacle_position=positions,
        witness_link=fr.witness_link if fr is not None else no_pairs[..., None],
        witness_obstacle=fr.witness_obstacle if fr is not None else no_pairs[..., None],
        force=fr.force if fr is not None else no_pairs[..., None],
        leakage=step.leakage,
        sigma_min=step.decomposition.sigma_min,
    )


class _CallbackError(VffnullError):
    """The tick callback raised (the run ends ``"failed"``)."""


def _diverged(message: str, watch: DivergenceWatch) -> str:
    """``message`` with the watch's explanation of what blew up first, if it has one."""
    try:
        why = watch.explain()
    except Exception as exc:  # the explanation must never hide the divergence itself
        why = f"(no explanation: {type(exc).__name__}: {exc})"
    return f"{message}: {why}" if why else message
