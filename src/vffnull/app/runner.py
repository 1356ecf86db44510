"""Assemble a run from a scenario: robot, obstacles, field, controller; simulate; write outputs.

This module sits outside the data flow and only assembles it.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from vffnull.app.outputs import OutputFolder
from vffnull.app.run import Run
from vffnull.app.safety import check_run, safety_terms, torque_limit_for, warn_fast_obstacles
from vffnull.app.summary import compute_summary
from vffnull.control.controller import Controller
from vffnull.control.gains import Gains
from vffnull.control.terms import NullSpaceTerm
from vffnull.dynamics.singularity import SingularityPolicy
from vffnull.errors import ModelError, ScenarioError, VffnullError
from vffnull.field import FieldParams, ForceField
from vffnull.model.meshes import visual_collision_model
from vffnull.model.robot import Robot, load_robot
from vffnull.obstacles.obstacle import Obstacle
from vffnull.scenario import Scenario
from vffnull.sim.simulator import SimulationResult, TickInfo, simulate

__all__ = ["Run", "RunOutput", "build_run", "run_scenario", "simulate_run", "write_outputs"]


@dataclass(frozen=True)
class RunOutput:
    """A finished run.

    Attributes:
        run: The assembled run.
        result: The simulation result.
        summary: The summary (as written to summary.json).
        out_dir: Where the outputs were written, or None.
        files: The files written.
    """

    run: Run
    result: SimulationResult
    summary: dict[str, Any]
    out_dir: Path | None
    files: tuple[Path, ...]


def _joint_values(robot: Robot, values: tuple[float, ...], key: str, source: str) -> np.ndarray:
    if len(values) != robot.nv:
        names = ", ".join(robot.joint_names)
        raise ScenarioError(
            f"{source}: {key}: expected {robot.nv} values (one per controlled joint: {names}), "
            f"found {len(values)}"
        )
    for i, (joint, value) in enumerate(zip(robot.joints, values, strict=True)):
        if not joint.lower - 1e-12 <= value <= joint.upper + 1e-12:
            raise ScenarioError(
                f"{source}: {key}[{i}] = {value} is outside the limits of joint {joint.name!r}: "
                f"[{joint.lower}, {joint.upper}]"
            )
    return robot.configuration(values, key)


def build_run(
    scenario: Scenario, *, extra_terms: Sequence[NullSpaceTerm] = (), robot: Robot | None = None
) -> Run:
    """Assemble a scenario.

    Args:
        scenario: The scenario.
        extra_terms: Null-space terms of your own, added to the controller's impedance and
            field (see :class:`vffnull.control.NullSpaceTerm`).
        robot: The robot of an earlier ``build_run`` of a scenario with the same robot source,
            tip, task and locked joints, reused instead of loading it again (a sweep's workers
            do so); its gravity is set from this scenario. None: load it.

    Raises:
        ModelError: The robot cannot be built.
        ScenarioError: q0, q_rest, gains, torque limits or obstacles that do not fit the
            robot; with ``controller.check_gains`` (the default), gains that the sampled loop
            cannot hold at q0 or q_rest (:func:`vffnull.control.check_gains`), or a plant step
            too long for the URDF's joint dynamics.
    """
    start = time.perf_counter()
    _check_scenario(scenario, "build_run", Scenario)
    if not isinstance(extra_terms, list | tuple):
        raise ScenarioError(
            f"build_run: extra_terms must be a list of null-space terms, got "
            f"{type(extra_terms).__name__} (pass terms as a list: extra_terms=[term])"
        )
    if robot is not None and not isinstance(robot, Robot):
        raise ScenarioError(
            f"build_run: robot must be a Robot of an earlier run (run.robot) or None, got "
            f"{type(robot).__name__}"
        )
    spec, src = scenario.robot, scenario.source
    source = str(spec.urdf) if spec.urdf is not None else str(spec.example_robot)
    try:
        if robot is None:
            robot = load_robot(
                source,
                spec.tip,
                spec.task,
                locked=spec.locked,
                package_dirs=spec.package_dirs,
                # (the field measuring the visual meshes, links without collision are measured)
                warn_missing_collision=scenario.field.geometry != "visual",
            )
    except ModelError as exc:
        # name the scenario key at fault: robot.tip, robot.task, robot.locked or the robot itself
        own = "robot.urdf" if spec.urdf is not None else "robot.example_robot"
        key = f"robot.{exc.argument}" if exc.argument else own
        raise ModelError(f"{src}: {key}: {exc}", argument=exc.argument) from exc
    robot.model.gravity = pin.Motion(np.asarray(spec.gravity, dtype=float), np.zeros(3))
    q0 = _joint_values(robot, spec.q0, "robot.q0", src)
    q_rest = _joint_values(robot, spec.rest, "robot.q_rest", src)
    c = scenario.controller
    where = "controller"  # (the part being built, for an error's key path)
    try:
        gains = Gains.from_values(
            robot.task.dim,
            robot.nv,
            Ks=c.Ks,
            Kp=c.Kp,
            K_theta=c.K_theta_for(robot.redundancy, src),
            Kv=c.Kv_for(robot.nv, src),
        )
        obstacles = []
        for i, o in enumerate(scenario.obstacles):
            where = f"obstacles[{i}]"
            obstacles.append(
                Obstacle(
                    name=o.name,
                    shape=o.shape,
                    trajectory=o.position,
                    radius=o.radius,
                    length=o.length,
                    size=o.size,
                    color=o.color if o.color is not None else (0.85, 0.1, 0.1),
                )
            )
        where = "field"
        f = scenario.field
        params = FieldParams(
            gamma=f.gamma,
            eta0=f.eta0,
            eta_min=f.eta_min,
            f_max=f.f_max,
            enabled=f.enabled,
            exact_gradient=f.exact_gradient,
            meshes=f.meshes,
        )
    except ScenarioError as exc:
        text = str(exc)
        if text.startswith(src) or type(exc) is not ScenarioError:
            raise  # (named already, or a subclass, such as an ExpressionError, kept as it is)
        # (the constructors name their own key: "controller.Kp: ...", "field: ...")
        prefix = "" if text.startswith(where.split("[")[0]) else f"{where}: "
        raise ScenarioError(f"{src}: {prefix}{text}") from exc
    field = ForceField(_field_robot(robot, f.geometry, src), obstacles, params)
    policy = SingularityPolicy(mode=spec.singularity)
    check_run(scenario, robot, gains, (q0, q_rest), policy)
    warn_fast_obstacles(scenario, obstacles)
    controller = Controller(
        robot,
        gains,
        q_rest,
        field,
        policy,
        law=c.law,
        extra_terms=(*safety_terms(scenario, robot), *extra_terms),
        torque_limit=torque_limit_for(scenario, robot),
    )
    return Run(
        scenario, robot, tuple(obstacles), field, controller, q0, time.perf_counter() - start
    )


def _check_scenario(scenario: object, caller: str, kinds: type | tuple[type, ...]) -> None:
    """Refuse what is not a scenario (or a run), with what to do for a name or a path."""
    if isinstance(scenario, kinds):
        return
    what = "a Scenario" if kinds is Scenario else "a Scenario or a Run"
    hint = ""
    if isinstance(scenario, str | Path):
        hint = f": load it first, {caller}(vffnull.load_scenario({str(scenario)!r}))"
    raise ScenarioError(f"{caller} takes {what}, got {type(scenario).__name__}{hint}")


def _field_robot(robot: Robot, geometry: str, source: str) -> Robot:
    """The robot whose collision model the field measures (``field.geometry``): ``robot``
    itself, or a copy with its visual meshes (cleaned) as collision geometry."""
    if geometry != "visual":
        return robot
    try:
        visual = visual_collision_model(robot.model, robot.visual_model)
    except ModelError as exc:
        raise ModelError(f"{source}: field.geometry: {exc}") from exc
    return replace(robot, collision_model=visual)


def simulate_run(
    run: Run,
    on_tick: Callable[[TickInfo], None] | None = None,
    *,
    duration: float | None = None,
) -> SimulationResult:
    """Simulate an assembled run with its scenario's settings (period, substeps, logging,
    metrics, external force).

    Args:
        run: The run, from :func:`build_run`.
        on_tick: Called after every control tick.
        duration: Simulated time [s]; None: the scenario's duration.
    """
    scenario = run.scenario
    ext = scenario.external_force
    return simulate(
        run.controller,
        run.q0,
        scenario.reference,
        run.obstacles,
        scenario.duration if duration is None else duration,
        control_period=scenario.controller.period,
        substeps=scenario.sim.substeps,
        log_every=scenario.sim.log_every,
        settle_time=scenario.metrics.settle_time,
        force=ext.force if ext is not None else None,
        force_measured=ext.measured if ext is not None else False,
        on_tick=on_tick,
        joint_dynamics=scenario.sim.joint_dynamics,
        plant=scenario.sim.plant,
    )


def run_scenario(
    scenario: Scenario | Run,
    out_dir: str | Path | OutputFolder | None = None,
    *,
    plots: bool = True,
    replay: bool = True,
    on_tick: Callable[[TickInfo], None] | None = None,
) -> RunOutput:
    """Assemble, simulate and (if ``out_dir``) write the outputs of a scenario.

    The output folder is checked (and created) before anything is assembled or simulated.

    Args:
        scenario: The scenario, or a run already assembled by :func:`build_run`.
        out_dir: Output folder (created), or None to write nothing.
        plots: Write the figures.
        replay: Write replay.html.
        on_tick: Called after every control tick (progress bar, live viewer).

    Raises:
        OutputError: The output folder cannot take the outputs, or a file could not be
            written (nothing of the new set is left then).
    """
    _check_scenario(scenario, "run_scenario", (Scenario, Run))
    if out_dir is None or isinstance(out_dir, OutputFolder):
        return _run_into(scenario, out_dir, plots, replay, on_tick)
    with OutputFolder(out_dir) as folder:
        try:
            return _run_into(scenario, folder, plots, replay, on_tick)
        finally:
            folder.remove_if_unused()


def _run_into(
    scenario: Scenario | Run,
    folder: OutputFolder | None,
    plots: bool,
    replay: bool,
    on_tick: Callable[[TickInfo], None] | None,
) -> RunOutput:
    run = scenario if isinstance(scenario, Run) else build_run(scenario)
    result = simulate_run(run, on_tick=on_tick)
    summary = compute_summary(run, result)
    files: tuple[Path, ...] = ()
    if folder is not None:
        files = write_outputs(run, result, summary, folder, plots=plots, replay=replay)
    return RunOutput(run, result, summary, folder.path if folder else None, files)


def write_outputs(
    run: Run,
    result: SimulationResult,
    summary: dict[str, Any],
    out_dir: str | Path | OutputFolder,
    *,
    plots: bool = True,
    replay: bool = True,
) -> tuple[Path, ...]:
    """Write the output set of a run: timeseries.npz, figures/, replay.html, summary.json last.

    Each file is written atomically; the previous set in the folder is removed first (exactly
    the files its summary lists), and ``summary["files"]`` lists the new set's files with
    their sizes and hashes (see :mod:`vffnull.app.outputs`). Figures or a replay that cannot
    be made from the run's data leave ``summary["figures_error"]`` / ``["replay_error"]``
    (else None) and the rest of the set is written; so does a run that stopped before it
    logged two samples (nothing to draw).

    Returns:
        The files written, summary.json last.

    Raises:
        OutputError: A file could not be written; the files of the new set written until then
            are removed (as they are on any other exception, e.g. an aborting Ctrl-C).
    """
    if not isinstance(out_dir, OutputFolder):
        with OutputFolder(out_dir) as folder:
            return write_outputs(run, result, summary, folder, plots=plots, replay=replay)
    folder = out_dir
    series = dict(result.series)
    series["link_names"] = np.array(run.field.link_names, dtype=str)
    series["joint_names"] = np.array(run.robot.joint_names, dtype=str)
    series["joint_limits"] = np.array([(j.lower, j.upper) for j in run.robot.joints], float)
    series["obstacle_names"] = np.array([o.name for o in run.obstacles], dtype=str)
    drawable = len(series["t"]) > 1
    summary["figures_error"] = None
    summary["replay_error"] = None
    if not drawable:
        why = (
            f"not drawn: the run logged {len(series['t'])} sample(s) (it stopped at "
            f"t = {result.sim_time:.4f} s); a figure or a replay needs two"
        )
        summary["figures_error"] = why if plots else None
        summary["replay_error"] = why if replay else None
    try:
        folder.clear_previous()
        folder.write("timeseries.npz", lambda f: np.savez_compressed(f, **series))  # type: ignore[arg-type]
        if plots and drawable:
            from vffnull.viz.plots import render_figures

            try:
                # (a run that did not end well says so on every figure)
                ended = (
                    f" ({result.status} at t = {result.sim_time:.3f} s)"
                    if result.status != "ok"
                    else ""
                )
                figures = render_figures(
                    series,
                    task_axes=run.robot.task.axes,
                    eta0=run.field.params.eta0,
                    title=run.scenario.name + ended,
                )
            except VffnullError as exc:
                summary["figures_error"] = str(exc)
            else:
                for name, png in figures:
                    folder.write(f"figures/{name}", png)
        if replay and drawable:
            from vffnull.app.replay_bridge import replay_page, run_ending

            try:
                page = replay_page(run, series, run_ending(summary))
            except VffnullError as exc:
                summary["replay_error"] = str(exc)
            else:
                folder.write("replay.html", page)
        folder.finish(summary)
    except BaseException:
        folder.abandon()
        raise
    return tuple(done.path for done in folder.written)
