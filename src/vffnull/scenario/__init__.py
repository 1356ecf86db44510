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

Why not pydantic: pydantic v2 models (``extra="forbid"``) were tried on ``[field]``, ``[sim]``,
``[[obstacles]]`` (one model per shape, built from the shape registry, as a union chosen by
``shape``) and the top-level keys, on 29 bad inputs, and on ``[controller]``. pydantic reports
none of them as one line with the file. Its key paths need rewriting
(``('obstacles', 1, 'box', 'size', 1)`` becomes ``obstacles[1].size[1]``). Its unknown-key
error does not list the valid keys, and a wrong type does not say the bound
(``Input should be a valid number``). So messages in today's form need a translation layer
keyed on pydantic's error types, which took 83 lines. Even with it, only 9 of the 29 inputs
gave today's message, and 3 more differed only in wording. The other 17 lost the bound, the
length's meaning (``x, y, z``) or the shape (``a sphere takes 'radius'``), or named the table
instead of the key (``eta_min < eta0``, ``sim.dt`` against the control period, duplicate
names). A key that takes a word or an array (``controller.torque_limit``) got one error per
union member, the wrong one first. Some checks stay custom validators that call this
package's checks: those that need other tables (lengths from ``robot.task``, ``sim.dt`` from
the rate, the URDF file against the scenario's folder), the gains and the expressions. The
expressions need their key path with its index, which a validator inside a list does not
know. The override and documentation checks would need a walker over the models' annotations
in place of :mod:`.schema`. Counted in code lines (blank lines, comments and docstrings left
out), the port of those four parts replaced 294 lines of today's checks with 188 (105 of
models, 83 of translation). Carried to the whole package, with the missing translation and a
second pass that builds the trajectories, the estimate is about 90 of the package's 1,270
code lines removed (7 %). That is not worth a compiled dependency (pydantic and
pydantic-core, 10 MB installed), 40 to 65 ms to import it and 30 to 45 ms to build the ported
models at import time, next to the 1.3 to 1.7 s of ``import vffnull.scenario``. Speed does not
tip the balance either way: ``[field]`` and ``[sim]`` validate in 3 us with pydantic against
11 us today, and loading ``paper_case1`` takes 1.6 to 3 ms, mostly compiling and checking the
expressions.
"""

from __future__ import annotations

from vffnull.scenario.gains import resolve_gain
from vffnull.scenario.limits import (
    GRAVITY_MAX,
    MAX_CHECK_SAMPLES,
    MAX_FILE_BYTES,
    MAX_NAME_LENGTH,
    MAX_NESTING,
    MAX_RATE_HZ,
    MAX_SUBSTEPS,
    MAX_TICKS,
    MIN_DT,
    MIN_RATE_HZ,
    PATH_MAX,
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
