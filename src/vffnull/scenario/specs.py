"""The validated scenario: frozen dataclasses, one per table of the scenario file.

Units are SI throughout: metres, seconds, radians, newtons, hertz.
"""

from __future__ import annotations

import copy
import dataclasses
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, Literal

from vffnull.control.gains import Omega, Rate
from vffnull.errors import ScenarioError
from vffnull.obstacles.trajectory import Trajectory
from vffnull.scenario import limits, scripted
from vffnull.scenario.checks import Checker, package_folders
from vffnull.scenario.gains import Gain, resolve_gain

__all__ = [
    "ControllerSpec",
    "ExternalForceSpec",
    "FieldSpec",
    "JointLimitsSpec",
    "MetricsSpec",
    "ObstacleSpec",
    "RobotSpec",
    "Scenario",
    "SimSpec",
]


@dataclasses.dataclass(frozen=True)
class RobotSpec:
    """The robot of a scenario, not yet loaded.

    Attributes:
        urdf: The URDF file, resolved against the scenario file's folder (it exists), or None
            when ``example_robot`` is given.
        example_robot: The name of a robot of the ``example-robot-data`` package, or None when
            ``urdf`` is given. Exactly one of ``urdf`` and ``example_robot`` is set.
        tip: The name of the frame whose position is controlled.
        task: The controlled components of the tip position, distinct letters from ``"xyz"`` in
            the order of the reference components (for instance ``"xy"``); ``m = len(task)``.
        q0: The initial configuration [rad or m], one entry per actuated (unlocked) joint; its
            length is checked against the chain by the assembler.
        q_rest: The rest configuration of the null-space impedance [rad or m], or None for
            ``q0`` (see :attr:`rest`); same length as ``q0``.
        locked: Joints removed from the chain, mapped to the value [rad or m] they are locked
            at; the names are checked by the assembler.
        gravity: The gravity vector in the world frame [m/s^2].
        singularity: What to do when the task Jacobian loses rank: ``"damp"`` (damped least
            squares) or ``"raise"`` (a :class:`~vffnull.errors.SingularityError`).
        package_dirs: Folders where the URDF's mesh paths (``package://``, relative) are
            looked up before the default ones, resolved against the scenario file's folder
            (they exist); ``vffnull run --package-dir`` puts its folders first.
    """

    urdf: Path | None
    example_robot: str | None
    tip: str
    task: str
    q0: tuple[float, ...]
    q_rest: tuple[float, ...] | None
    locked: dict[str, float] = dataclasses.field(hash=False)
    gravity: tuple[float, float, float]
    singularity: Literal["damp", "raise"]
    package_dirs: tuple[Path, ...] = ()

    @property
    def rest(self) -> tuple[float, ...]:
        """The rest configuration of the null-space impedance [rad or m]: ``q_rest`` or ``q0``."""
        return self.q0 if self.q_rest is None else self.q_rest

    @property
    def m(self) -> int:
        """The task dimension ``len(task)``."""
        return len(self.task)


@dataclasses.dataclass(frozen=True)
class ControllerSpec:
    """The gains and the control law.

    Attributes:
        rate_hz: The control rate [Hz]; the control period is ``1 / rate_hz`` [s].
        Ks: The task-space sliding gain, one positive entry per task component [1/s].
        Kp: The task-space feedback gain, one positive entry per task component [kg/s], or
            ``Rate(R)`` for Kp = R Lambda(q) (``{ rate = R }``, [1/s]).
        K_theta: The null-space damping gain, a positive scalar (for every null-space
            coordinate), one entry per null-space coordinate, or ``Rate(R)`` for K_theta =
            R Xi(q); the redundancy ``r`` is only known once the robot is loaded, see
            :meth:`K_theta_for`.
        Kv: The joint stiffness toward q_rest [N m/rad], a non-negative scalar, one entry per
            joint (see :meth:`Kv_for`), or ``Omega(W)`` for Kv = W^2 M(q)
            (``{ omega = W }``, [rad/s]).
        law: ``"paper"`` (the control law as published) or ``"inverse_dynamics"``.
        check_gains: Refuse, before the run, gains that the sampled loop cannot hold (see
            :func:`vffnull.control.check_gains`).
        torque_limit: ``"none"``, ``"urdf"`` (the URDF's effort limits) or one limit per
            joint [N m or N]: the commanded torque is saturated per joint.
    """

    rate_hz: float
    Ks: tuple[float, ...]
    Kp: tuple[float, ...] | Rate
    K_theta: Gain
    Kv: Gain
    law: Literal["paper", "inverse_dynamics"]
    check_gains: bool = True
    torque_limit: str | tuple[float, ...] = "none"

    @property
    def period(self) -> float:
        """The control period ``1 / rate_hz`` [s]."""
        return 1.0 / self.rate_hz

    def K_theta_for(self, r: int, source: str = "<scenario>") -> tuple[float, ...] | Rate:
        """``K_theta`` as ``r`` entries (the redundancy of the loaded robot), or its ``Rate``.

        Raises:
            ScenarioError: A list ``K_theta`` whose length is not ``r``, or an ``omega``.
        """
        if isinstance(self.K_theta, Rate):
            return self.K_theta
        if isinstance(self.K_theta, Omega):
            raise ScenarioError(f"{source}: controller.K_theta: {{ omega }} is a Kv form")
        return resolve_gain(self.K_theta, r, "controller.K_theta", source, "redundancy r")

    def Kv_for(self, n: int, source: str = "<scenario>") -> tuple[float, ...] | Omega:
        """``Kv`` as ``n`` entries (the number of joints of the loaded robot), or its
        ``Omega``.

        Raises:
            ScenarioError: A list ``Kv`` whose length is not ``n``, or a ``rate``.
        """
        if isinstance(self.Kv, Omega):
            return self.Kv
        if isinstance(self.Kv, Rate):
            raise ScenarioError(f"{source}: controller.Kv: {{ rate }} is a Kp / K_theta form")
        return resolve_gain(self.Kv, n, "controller.Kv", source, "number of joints n")


@dataclasses.dataclass(frozen=True)
class FieldSpec:
    """The virtual repulsive force field.

    Attributes:
        enabled: Whether the field acts at all.
        gamma: The field gain (>= 0).
        eta0: The distance of influence [m]: no force beyond it (> 0).
        eta_min: The smallest distance the field formula is evaluated at [m]
            (``0 < eta_min < eta0``).
        f_max: The force saturation [N], or None for the value of the field at ``eta_min``
            (continuous saturation).
        exact_gradient: True for the exact gradient of the potential; False for the formula
            as printed in the paper (eq. 28), which drops a ``1/eta^2`` factor.
        meshes: ``"exact"`` (distances to the link meshes) or ``"convex_hull"`` (to their
            convex hulls); see :class:`vffnull.field.FieldParams`.
        geometry: ``"collision"`` (the URDF's collision geometry) or ``"visual"`` (its
            visual meshes, cleaned as collision meshes are, for links that have no collision
            geometry); see :mod:`vffnull.model.meshes`.
    """

    enabled: bool
    gamma: float
    eta0: float
    eta_min: float
    f_max: float | None
    exact_gradient: bool
    meshes: str = "exact"
    geometry: str = "collision"


@dataclasses.dataclass(frozen=True)
class JointLimitsSpec:
    """The null-space repulsion from the joint limits (``[joint_limits]``).

    Attributes:
        enabled: Whether the term acts (default False).
        margin: Distance from a limit where it starts acting [rad or m] (> 0).
        gain: Its torque at and beyond a limit [N m or N] (>= 0).
    """

    enabled: bool = False
    margin: float = 0.2
    gain: float = 20.0


@dataclasses.dataclass(frozen=True)
class ObstacleSpec:
    """One obstacle.

    The shape is a name of the shape registry (:data:`vffnull.obstacles.shapes.SHAPES`), which
    says which sizes it takes. Cylinders and capsules have their axis along the world z axis;
    every shape is centred at ``position``.

    Attributes:
        name: A name unique among the scenario's obstacles, of 1 to 64 characters without
            ``/``, ``\\`` or control characters.
        shape: ``"sphere"``, ``"cylinder"``, ``"box"`` or ``"capsule"``.
        radius: The radius [m] of a sphere, cylinder or capsule; None for a box.
        length: The length along z [m] of a cylinder, or of the cylindrical part of a capsule
            (the distance between the centres of its end spheres); None otherwise.
        size: The edge lengths (x, y, z) [m] of a box; None otherwise.
        position: The centre [m] as a 3-dimensional trajectory of time.
        color: An RGB colour with entries in [0, 1] for the viewer, or None for the default.
    """

    name: str
    shape: str
    radius: float | None
    length: float | None
    size: tuple[float, float, float] | None
    position: Trajectory
    color: tuple[float, float, float] | None


@dataclasses.dataclass(frozen=True)
class ExternalForceSpec:
    """A force applied at the tip.

    Attributes:
        force: The force [N] in the world frame as a 3-dimensional trajectory of time.
        measured: Whether the controller is given the force (True) or it is an unmodelled
            disturbance (False).
    """

    force: Trajectory
    measured: bool


@dataclasses.dataclass(frozen=True)
class SimSpec:
    """The integration settings.

    Attributes:
        dt: The integration step [s]; the control period is ``substeps * dt``.
        log_every: Log one sample every ``log_every`` control ticks (>= 1).
        substeps: The number of integration steps per control period (>= 1).
        joint_dynamics: ``"none"`` or ``"urdf"``: the plant applies the URDF's joint damping
            and (smoothed) Coulomb friction, which the controller does not model.
        plant: ``"pinocchio"`` or ``"mujoco"``: which implementation of the robot's dynamics
            simulates it (see :mod:`vffnull.sim.plants`).
    """

    dt: float
    log_every: int
    substeps: int
    joint_dynamics: str = "none"
    plant: str = "pinocchio"


@dataclasses.dataclass(frozen=True)
class MetricsSpec:
    """The settings of the run metrics.

    Attributes:
        settle_time: The initial transient [s] left out of the steady-state metrics (>= 0).
    """

    settle_time: float


@dataclasses.dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    Attributes:
        name: A safe directory name (1 to 64 letters, digits, ``.``, ``_``, ``-``; starts with
            a letter or digit), used for the output folder.
        description: Free text.
        duration: The simulated time [s] (> 0).
        robot: The robot, see :class:`RobotSpec`.
        reference: The task-space reference position [m], a trajectory of dimension
            ``len(robot.task)``.
        controller: The gains and law, see :class:`ControllerSpec`.
        field: The virtual force field, see :class:`FieldSpec`.
        obstacles: The obstacles, possibly none.
        external_force: A force at the tip, or None.
        sim: The integration settings, see :class:`SimSpec`.
        metrics: The metrics settings, see :class:`MetricsSpec`.
        raw: The validated dictionary after overrides, with the defaults filled in (keys whose
            value is None are left out); JSON-serialisable, to be written into the outputs.
            ``scenario_from_dict(raw, base_dir=base_dir)`` gives back an equivalent scenario.
        source: Where the scenario came from (the file path, or ``"<dict>"``).
        base_dir: The folder relative paths (``robot.urdf``) are resolved against.
        joint_limits: The joint-limit term, see :class:`JointLimitsSpec`.
    """

    name: str
    description: str
    duration: float
    robot: RobotSpec
    reference: Trajectory
    controller: ControllerSpec
    field: FieldSpec
    obstacles: tuple[ObstacleSpec, ...]
    external_force: ExternalForceSpec | None
    sim: SimSpec
    metrics: MetricsSpec
    raw: dict[str, Any] = dataclasses.field(hash=False, repr=False)
    source: str
    base_dir: Path
    joint_limits: JointLimitsSpec = JointLimitsSpec()

    def with_duration(self, duration: float) -> Scenario:
        """A copy with another duration [s] (the ``--duration`` option).

        The duration is validated like the file's: a finite number > 0, within the tick limit
        (:data:`~vffnull.scenario.limits.MAX_TICKS`) at the scenario's rate, and every
        expression of time is checked over the new run.

        Raises:
            ScenarioError: A duration that is not a finite number > 0, or too many ticks.
            EvaluationError: An expression that fails during the new run (an
                :class:`~vffnull.errors.ExpressionError`).
        """
        c = Checker(self.source)
        duration = c.number(duration, "duration", minimum=0.0, strict=True)
        rate = self.controller.rate_hz
        limits.check_ticks(c, duration, rate)
        limits.check_expressions(self.trajectories(), duration, rate)
        raw = copy.deepcopy(self.raw)
        raw["duration"] = duration
        return dataclasses.replace(self, duration=duration, raw=raw)

    def with_package_dirs(self, folders: Sequence[str | os.PathLike[str]]) -> Scenario:
        """A copy whose robot's mesh paths are looked up in ``folders`` first (the
        ``--package-dir`` option); relative folders are resolved against the current folder.

        Raises:
            ScenarioError: A folder that does not exist.
        """
        if isinstance(folders, str | bytes | os.PathLike) or not isinstance(folders, Iterable):
            raise ScenarioError(
                f"with_package_dirs takes a list of folders, got {type(folders).__name__}: "
                f"{folders!r} (one folder: with_package_dirs([folder]))"
            )
        added = package_folders(folders)
        if not added:
            return self
        dirs = added + self.robot.package_dirs
        raw = copy.deepcopy(self.raw)
        raw["robot"]["package_dirs"] = [str(d) for d in dirs]
        robot = dataclasses.replace(self.robot, package_dirs=dirs)
        return dataclasses.replace(self, robot=robot, raw=raw)

    def with_reference(self, reference: scripted.PathLike) -> Scenario:
        """A copy whose tip reference [m] is ``reference``: a :class:`Trajectory` (e.g.
        :meth:`Trajectory.from_callable`) or a Python function ``f(t)`` of the task's
        dimension, whose derivatives are then central differences (see :mod:`.scripted`).

        Raises:
            ScenarioError: Not a trajectory nor a function, or not of the task's dimension.
            ExpressionError: It fails at the run's start (or an expression during the run).
        """
        return scripted.replace_reference(self, reference)

    def with_obstacle_path(self, name: str, path: scripted.PathLike) -> Scenario:
        """A copy whose obstacle ``name`` has its centre [m] on ``path`` (as
        :meth:`with_reference`, 3-dimensional).

        Raises:
            ScenarioError: No obstacle of that name, or ``path`` not 3-dimensional.
            ExpressionError: It fails at the run's start (or an expression during the run).
        """
        return scripted.replace_obstacle_path(self, name, path)

    def trajectories(self) -> tuple[tuple[Trajectory, bool], ...]:
        """Every trajectory of time, each with whether its derivatives are read (the reference)."""
        out = [(self.reference, True)]
        out += [(o.position, False) for o in self.obstacles]
        if self.external_force is not None:
            out.append((self.external_force.force, False))
        return tuple(out)
