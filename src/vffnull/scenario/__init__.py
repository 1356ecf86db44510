"""Scenario files: parse and validate the TOML description of one simulation run.

A scenario file names the robot, the task-space reference, the controller gains, the virtual
force field, the obstacles, an optional external force and the simulation settings. This package
turns it into frozen dataclasses, refusing unknown keys and invalid values with a message that
names the file, the key path (``obstacles[1].radius``, ``controller.Kp``), what was found and
what is valid.

No robot is loaded here: the checks that need the kinematic chain (the length of ``q0`` and
``Kv``, the redundancy that fixes the length of ``K_theta``, joint limits, locked joint names)
are left to the assembler, which gets everything it needs from :class:`RobotSpec` and
:class:`ControllerSpec` (see :func:`resolve_gain`).

Units are SI throughout: metres, seconds, radians, newtons, hertz.

Example::

    name = "panda_circle"
    duration = 10.0

    [robot]
    example_robot = "panda"
    tip = "panda_hand"
    task = "xyz"
    q0 = [0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8]

    [reference]
    position = ["0.4 + 0.1*cos(t)", "0.1*sin(t)", 0.5]

    [controller]
    Ks = 20.0
    Kp = [100.0, 100.0, 100.0]
    K_theta = 5.0
    Kv = 2.0

    [field]
    gamma = 1.0
    eta0 = 0.3
    eta_min = 0.02

    [[obstacles]]
    name = "ball"
    shape = "sphere"
    radius = 0.05
    position = [0.5, 0.0, "0.4 + 0.05*sin(t)"]

Overrides (``KEY=VALUE`` with a dotted key path, see :func:`apply_overrides`) are applied to
the parsed dictionary before validation, so they are validated like the file itself.

Obstacle shapes (``sphere``, ``cylinder``, ``box``, ``capsule``) and the size keys each takes
come from the shape registry, :data:`vffnull.obstacles.shapes.SHAPES` (:data:`SHAPE_SIZES` is its
view). Obstacle names have 1 to 64 characters, are not only spaces and hold no ``/``, ``\\`` or
control character; the scenario name is a safe folder name (1 to 64 letters, digits, ``.``,
``_``, ``-``, starting with a letter or a digit).

Bounds, checked at load before anything is allocated (constants of :mod:`.limits`, re-exported
here):

- at most :data:`MAX_TICKS` = 10^7 control ticks (``duration * controller.rate_hz``);
- ``controller.rate_hz`` from :data:`MIN_RATE_HZ` = 1 Hz to :data:`MAX_RATE_HZ` = 100 kHz;
- ``sim.dt`` >= :data:`MIN_DT` = 1e-6 s, and at most :data:`MAX_SUBSTEPS` = 1000 plant steps
  per control period;
- no ``nan``, ``inf`` or integers too large for a float in number fields, arrays and tables
  nested at most :data:`MAX_NESTING` deep, files of at most :data:`MAX_FILE_BYTES` bytes;
- the expressions of time are evaluated over the whole run (every control tick, or
  :data:`MAX_CHECK_SAMPLES` ticks spread over a longer run, both ends included): one that
  fails during the run is refused with its key path, the time and what failed.

Each refusal is one :class:`~vffnull.errors.ScenarioError` line naming the file and the key.
An expression that still fails during the run (between the sampled ticks, or in the plant's
substeps) raises :class:`~vffnull.expressions.EvaluationError` from the trajectory, naming the
file, the key path and the time.

The modules, one concept each: :mod:`.specs` (the dataclasses), :mod:`.gains` (scalar or
per-entry gains), :mod:`.schema` (the valid keys), :mod:`.checks` (value checks and their
messages), :mod:`.limits` (the bounds and the whole-run checks), :mod:`.sections` (one validator
per table), :mod:`.obstacle_table` (the ``[[obstacles]]`` validator), :mod:`.overrides`
(``KEY=VALUE``), :mod:`.loader` (dictionary or file to :class:`Scenario`) and :mod:`.scripted`
(a reference or an obstacle path replaced from Python: :meth:`Scenario.with_reference`,
:meth:`Scenario.with_obstacle_path`, which also take Python functions of time).
"""

from __future__ import annotations

from vffnull.scenario.gains import resolve_gain
from vffnull.scenario.limits import (
    MAX_CHECK_SAMPLES,
    MAX_FILE_BYTES,
    MAX_NAME_LENGTH,
    MAX_NESTING,
    MAX_RATE_HZ,
    MAX_SUBSTEPS,
    MAX_TICKS,
    MIN_DT,
    MIN_RATE_HZ,
)
from vffnull.scenario.loader import load_scenario, scenario_from_dict
from vffnull.scenario.overrides import apply_overrides
from vffnull.scenario.schema import SHAPE_SIZES
from vffnull.scenario.specs import (
    ControllerSpec,
    ExternalForceSpec,
    FieldSpec,
    JointLimitsSpec,
    MetricsSpec,
    ObstacleSpec,
    RobotSpec,
    Scenario,
    SimSpec,
)

__all__ = [
    "MAX_CHECK_SAMPLES",
    "MAX_FILE_BYTES",
    "MAX_NAME_LENGTH",
    "MAX_NESTING",
    "MAX_RATE_HZ",
    "MAX_SUBSTEPS",
    "MAX_TICKS",
    "MIN_DT",
    "MIN_RATE_HZ",
    "SHAPE_SIZES",
    "ControllerSpec",
    "ExternalForceSpec",
    "FieldSpec",
    "JointLimitsSpec",
    "MetricsSpec",
    "ObstacleSpec",
    "RobotSpec",
    "Scenario",
    "SimSpec",
    "apply_overrides",
    "load_scenario",
    "resolve_gain",
    "scenario_from_dict",
]
