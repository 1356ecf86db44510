"""Mistakes a user of the Python API makes, and the errors they get.

Each case is one a hostile-input session found: gains built for another task, a null-space
term that writes into the step's arrays, returns something that is not n finite numbers or
raises, a continuous joint's (cos, sin) pair off the unit circle, an overflowing torque from
finite inputs, and ``simulate`` arguments out of range. Each must raise a vffnull error that
names what is wrong (or, inside a run, end it with that message and keep its log).
"""

from __future__ import annotations

import copy
import dataclasses
import logging
from pathlib import Path

import numpy as np
import pytest

import vffnull
from vffnull.app.runner import simulate_run
from vffnull.control.gains import Gains, Rate
from vffnull.errors import ScenarioError, StateError, TermError
from vffnull.model.state import check_vector

ROOT = Path(__file__).resolve().parent.parent
REF = (np.array([3.0, 1.0]), np.zeros(2), np.zeros(2))
DISK = np.array([[1.8, 2.1, 0.0]])
OTHER = vffnull.Obstacle("ball", "sphere", vffnull.Trajectory.constant([1.8, 2.1, 0.0]), radius=0.2)


@pytest.fixture()
def case1():
    return vffnull.build_run(vffnull.load_scenario(ROOT / "scenarios" / "paper_case1.toml"))


def with_term(run, term):
    c = run.controller
    return vffnull.Controller(c.robot, c.gains, c.q_rest, c.field, c.policy, extra_terms=[term])


class Term:
    """A term whose torque is ``fn(ctx)``."""

    name = "mine"

    def __init__(self, fn):
        self.fn = fn

    def torque(self, ctx):
        return self.fn(ctx)


@pytest.mark.parametrize("m", [1, 3, 5])
def test_gains_of_another_task_dimension_are_refused(case1, m) -> None:
    c = case1.controller
    gains = Gains.from_values(m, 4 if m < 4 else 7, Ks=8, Kp=30, K_theta=10, Kv=2)
    with pytest.raises(ScenarioError, match=r"Gains\.\w+: expected shape \(\d, \d\)"):
        vffnull.Controller(c.robot, gains, c.q_rest, c.field)


def test_a_gain_that_is_not_finite_is_refused(case1) -> None:
    c = case1.controller
    bad = Gains(np.full((2, 2), np.nan), c.gains.Kp, c.gains.K_theta, c.gains.Kv)
    with pytest.raises(ScenarioError, match=r"Gains\.Ks: every entry must be a finite number"):
        vffnull.Controller(c.robot, bad, c.q_rest, c.field)


def test_a_term_cannot_write_into_the_step(case1) -> None:
    def damping(ctx):
        tau = ctx.v
        tau *= -20.0  # the usual numpy way: it would scale the step's own v in place
        return tau

    def moves_x(ctx):
        ctx.terms.x[0] = 0.0
        return np.zeros(4)

    for fn in (damping, moves_x):
        c = with_term(case1, Term(fn))
        with pytest.raises(TermError, match=r"null-space term 'mine' raised ValueError.*read-only"):
            c.step(case1.q0, np.ones(4), *REF, DISK)


def test_a_term_reading_the_step_gives_the_same_torque_as_a_built_in_one(case1) -> None:
    # a read-only context changes nothing for a term that only reads: the same torque as the
    # controller without the term, plus the term's own (zero here)
    plain = case1.controller
    mine = with_term(case1, Term(lambda ctx: 0.0 * ctx.v))
    a = plain.step(case1.q0, np.ones(4), *REF, DISK).tau
    b = mine.step(case1.q0, np.ones(4), *REF, DISK).tau
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    ("value", "found"),
    [
        (5.0, r"shape \(\)"),
        ([5.0], r"shape \(1,\)"),
        (np.zeros((1, 4)), r"shape \(1, 4\)"),
        (None, "NoneType"),
        ("1.5", "str"),
        (np.ones(4, dtype=bool), "dtype bool"),
        (np.ones(4, dtype=complex), "dtype complex128"),
        ([0.0, np.nan, 0.0, np.inf], r"non-finite entries at joints \[1, 3\]"),
    ],
)
def test_a_term_must_return_n_finite_numbers(case1, value, found) -> None:
    c = with_term(case1, Term(lambda ctx: value))
    with pytest.raises(TermError, match=rf"null-space term 'mine': .*4 finite numbers.*{found}"):
        c.step(case1.q0, np.zeros(4), *REF, DISK)


def test_a_term_that_raises_fails_the_run_and_keeps_its_log(case1) -> None:
    def late(ctx):
        if ctx.t >= 0.05:
            raise ZeroDivisionError("division by zero")
        return np.zeros(4)

    run = case1
    c = with_term(run, Term(late))
    sc = run.scenario
    result = vffnull.simulate(c, run.q0, sc.reference, run.obstacles, 0.2, log_every=10)
    assert result.status == "failed"
    assert result.error is not None
    assert "t = 0.0500 s" in result.error
    assert "null-space term 'mine' raised ZeroDivisionError: division by zero" in result.error
    # every 10th tick, and the last one computed
    assert result.series["t"].tolist() == pytest.approx([0.0, 0.01, 0.02, 0.03, 0.04, 0.049])


def test_a_tick_callback_that_raises_fails_the_run_and_keeps_its_log(case1) -> None:
    def callback(info):
        if info.k == 30:
            raise RuntimeError("viewer gone")

    sc = case1.scenario
    c = case1.controller
    result = vffnull.simulate(c, case1.q0, sc.reference, case1.obstacles, 0.2, on_tick=callback)
    assert result.status == "failed"
    assert "tick callback" in result.error and "RuntimeError: viewer gone" in result.error
    assert result.series["t"][-1] == pytest.approx(0.03)


def test_a_continuous_joint_off_the_unit_circle_is_refused(spatial) -> None:
    model = spatial.model
    q = spatial.random_configuration(np.random.default_rng(0))
    j = next(j for j in range(1, model.njoints) if model.joints[j].nq == 2)
    i, name = model.joints[j].idx_q, model.names[j]
    bad = q.copy()
    bad[i : i + 2] *= 2.0
    gains = Gains.from_values(3, spatial.nv, Ks=8, Kp=30, K_theta=10, Kv=2)
    with pytest.raises(StateError, match=rf"q_rest: .*unit circle.*{name} \(norm 2\)"):
        vffnull.Controller(spatial, gains, bad)
    c = vffnull.Controller(spatial, gains, q)
    zero3 = np.zeros(3)
    c.step(q, np.zeros(spatial.nv), zero3, zero3, zero3)  # on the circle: accepted
    with pytest.raises(StateError, match=rf"^q: .*unit circle.*{name} \(norm 2\)"):
        c.step(bad, np.zeros(spatial.nv), zero3, zero3, zero3)
    reference = vffnull.Trajectory.constant([0.0, 0.0, 0.0])
    with pytest.raises(StateError, match=r"simulate: q0: .*unit circle"):
        vffnull.simulate(c, bad, reference, [], 0.01)


def test_an_overflowing_torque_is_an_error(case1) -> None:
    c = case1.controller
    with pytest.raises(StateError, match=r"the torque is not finite at joints \[.*\] \(indices\)"):
        c.step(case1.q0, np.full(4, 1e200), *REF, DISK)


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"duration": float("nan")}, r"duration \[s\] must be a finite number >= 0"),
        ({"duration": -1.0}, r"duration \[s\] must be a finite number >= 0"),
        ({"control_period": 0.0}, r"control_period \[s\] must be a finite number > 0"),
        ({"substeps": 0}, r"substeps must be a whole number in \[1, 1,000\]"),
        ({"substeps": -1}, r"substeps must be a whole number in \[1, 1,000\]"),
        ({"substeps": 1001}, r"substeps must be a whole number in \[1, 1,000\]"),
        ({"log_every": 0}, r"log_every must be a whole number in \[1, 10,000,000\]"),
        # (a run that would never end: refused before the first tick, as a scenario's is)
        ({"duration": 1e12}, r"is 1e\+15 control ticks, more than the limit"),
        ({"duration": 1e6}, r"is 1,000,000,000 control ticks, more than the limit"),
        (
            {"obstacles": [OTHER]},
            r"obstacles\[0\] is 'ball' \(sphere, radius 0.2\), but the controller's field was "
            r"built for 'disk' \(cylinder, radius 0.2, length 0.5\): pass run.obstacles",
        ),
        ({"reference": [3.0, 1.0]}, r"reference must be a Trajectory"),
        ({"force": 3.0}, r"force must be a Trajectory"),
        ({"obstacles": []}, r"0 obstacle\(s\) given, but the controller's field was built for 1"),
        ({"q0": np.zeros(3)}, r"q0: expected 4 entries"),
    ],
)
def test_simulate_names_its_bad_arguments(case1, arguments, message) -> None:
    sc = case1.scenario
    kwargs = {
        "q0": case1.q0,
        "reference": sc.reference,
        "obstacles": case1.obstacles,
        "duration": 0.01,
    }
    kwargs.update(arguments)
    with pytest.raises((ScenarioError, StateError), match=message):
        vffnull.simulate(case1.controller, **kwargs)


def test_simulate_takes_the_fields_obstacles_on_another_path(case1) -> None:
    """Same names, shapes and sizes, another path: accepted (the field measures its own)."""
    far = vffnull.Trajectory.constant([9.0, 9.0, 0.0])
    elsewhere = dataclasses.replace(case1.obstacles[0], trajectory=far)
    result = vffnull.simulate(
        case1.controller, case1.q0, case1.scenario.reference, [elsewhere], 0.002
    )
    assert result.status == "ok"
    assert float(np.min(result.metrics.min_clearance_per_link)) > 5.0


@pytest.mark.parametrize(
    ("value", "found"),
    [
        (np.array([1.0, 2.0], dtype=complex), "complex numbers"),
        (np.array([True, False]), "booleans"),
        (["0", "1"], "strings"),
    ],
)
def test_vectors_of_something_else_than_real_numbers_are_refused(value, found) -> None:
    with pytest.raises(StateError, match=rf"q: expected real numbers, got {found}"):
        check_vector(value, 2, "q")


def test_a_masked_array_is_refused() -> None:
    with pytest.raises(StateError, match="masked array"):
        check_vector(np.ma.masked_array([1.0, 2.0], mask=[0, 1]), 2, "q")


def test_joint_values_names_a_vector_of_the_wrong_length(spatial) -> None:
    found = rf"q must have nq = {spatial.nq} entries, got shape \({spatial.nv},\)"
    with pytest.raises(StateError, match=found):
        spatial.joint_values(np.zeros(spatial.nv))


def test_a_diverged_run_logs_its_last_finite_tick(case1) -> None:
    """The series end with the last tick whose torque was finite, as a completed run's end
    with its last tick (here the blow-up comes within a few ticks, before the next logged one)."""
    sc = vffnull.load_scenario(
        ROOT / "scenarios" / "paper_case1.toml",
        ["controller.K_theta=1e6", "controller.check_gains=false"],
    )
    run = vffnull.build_run(sc)
    result = simulate_run(run, duration=1.0)
    assert result.status == "diverged"
    t = result.series["t"]
    assert t[0] == 0.0 and len(t) == 2
    assert 0.0 < t[-1] < result.sim_time  # the tick before the one that blew up
    assert t[-1] == pytest.approx(result.sim_time - 1e-3)
    for name, values in result.series.items():
        assert values.shape[0] == 2, name
    assert np.all(np.isfinite(result.series["tau"]))


def test_the_plant_names_its_bad_inputs(case1) -> None:
    from vffnull.sim.plant import Plant

    plant = Plant(case1.robot)
    q, v, tau = case1.q0, np.zeros(4), np.zeros(4)
    q1, _ = plant.step(0.0, q, v, list(tau), 1e-3)  # a list is numbers: accepted
    assert np.all(np.isfinite(q1))
    for args, message in (
        ((q, v, np.zeros(3), 1e-3), r"plant: tau: expected 4 entries"),
        ((q, v, np.zeros((1, 4)), 1e-3), r"plant: tau: expected 4 entries .* got shape \(1, 4\)"),
        ((q, v, [0.0, np.nan, 0.0, 0.0], 1e-3), r"plant: tau: non-finite entries at indices \[1\]"),
        ((q, np.zeros(5), tau, 1e-3), r"plant: v: expected 4 entries"),
        ((q, v, tau, 0.0), r"plant: h must be a finite number of seconds > 0"),
        ((q, v, tau, float("nan")), r"plant: h must be a finite number of seconds > 0"),
    ):
        with pytest.raises(StateError, match=message):
            plant.step(0.0, *args)


def test_the_step_time_must_be_a_finite_number(case1) -> None:
    c = case1.controller
    c.step(case1.q0, np.zeros(4), *REF, DISK, None, np.float64(0.5))  # numpy floats: fine
    for t in ("abc", None, float("nan")):
        with pytest.raises(StateError, match=r"Controller.step: t must be"):
            c.step(case1.q0, np.zeros(4), *REF, DISK, None, t)


def test_loading_names_arguments_of_the_wrong_kind() -> None:
    from vffnull.errors import ModelError

    with pytest.raises(ModelError, match=r"load_robot: tip must be a frame name"):
        vffnull.load_robot(ROOT / "robots" / "planar_4dof.urdf", None, "xy")
    with pytest.raises(ModelError, match=r"load_robot: source must be a URDF path"):
        vffnull.load_robot(None, "ee", "xy")
    with pytest.raises(ModelError, match=r"load_robot: locked must map joint names"):
        vffnull.load_robot(ROOT / "robots" / "planar_4dof.urdf", "ee", "xy", locked=["joint1"])
    with pytest.raises(ScenarioError, match=r"load_scenario: path must be a file"):
        vffnull.load_scenario(None)
    with pytest.raises(ScenarioError, match=r"overrides must be a list of 'KEY=VALUE' strings"):
        vffnull.load_scenario("paper_case1", "field.gamma=0.1")


def test_a_null_space_basis_needs_a_finite_wide_jacobian() -> None:
    from vffnull.dynamics import NullSpaceBasis

    with pytest.raises(StateError, match=r"finite \(m, n\) matrix with m < n.*non-finite"):
        NullSpaceBasis(np.array([[1.0, np.nan, 0.0]]))
    with pytest.raises(StateError, match=r"got shape \(3, 3\)"):
        NullSpaceBasis(np.eye(3))


def test_the_field_refuses_data_of_another_model(case1, panda) -> None:
    field = case1.field
    with pytest.raises(StateError, match=r"data is not Pinocchio data of this field's model"):
        field.compute(panda.model.createData(), DISK)


def test_a_task_out_of_xyz_order_is_refused() -> None:
    from vffnull.errors import ModelError
    from vffnull.model.task import Task

    assert Task.parse("xz").rows == (0, 2)
    with pytest.raises(ModelError, match=r"task 'zx': write the components in x, y, z order, 'xz'"):
        Task.parse("zx")


def test_an_obstacle_path_leaving_the_field_range_fails_the_run_naming_it() -> None:
    def path(t: float) -> list[float]:
        return [1.8, 2.1, 0.0] if t < 0.1 else [1.8, 1e8, 0.0]

    scenario = vffnull.load_scenario("paper_case1").with_duration(0.3)
    run = vffnull.build_run(scenario.with_obstacle_path("disk", path))
    result = simulate_run(run)
    assert result.status == "failed"
    assert "t = 0.1000 s" in result.error and "coordinate beyond ±1e+06 m" in result.error
    assert "disk" in result.error
    assert result.series["t"][-1] == pytest.approx(0.099)


def test_a_subclass_of_a_built_in_term_is_checked_as_a_user_term(case1) -> None:
    from vffnull.control.terms import ImpedanceTerm

    class Short(ImpedanceTerm):
        name = "short"

        def torque(self, ctx):
            return super().torque(ctx)[:3]

    c = case1.controller
    term = Short(c.robot.model, c.q_rest, c.gains.Kv)
    with pytest.raises(TermError, match=r"null-space term 'short'.*got shape \(3,\)"):
        with_term(case1, term).step(case1.q0, np.zeros(4), *REF, DISK)


def test_a_ragged_input_is_a_state_error(case1) -> None:
    with pytest.raises(StateError, match=r"q: not a vector of numbers"):
        case1.controller.step([0.1, [0.2, 0.3], 0.1, 0.1], np.zeros(4), *REF, DISK)
    c = with_term(case1, Term(lambda ctx: [0.0, [1.0, 2.0], 0.0, 0.0]))
    with pytest.raises(TermError, match=r"null-space term 'mine'"):
        c.step(case1.q0, np.zeros(4), *REF, DISK)


class _Term:
    name = "t"

    def torque(self, ctx):  # type: ignore[no-untyped-def]
        return np.zeros(4)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda r: vffnull.build_run("paper_case1"), r"load it first, build_run\(vffnull\.load"),
        (lambda r: vffnull.run_scenario("paper_case1"), r"run_scenario takes a Scenario or a Run"),
        (lambda r: vffnull.build_run(None), r"build_run takes a Scenario, got NoneType"),
        (lambda r: vffnull.build_run(r.scenario, robot="x"), r"robot must be a Robot"),
        (lambda r: vffnull.build_run(r.scenario, extra_terms=_Term()), r"extra_terms must be a"),
        (lambda r: vffnull.Controller(r.robot, None, r.q0), r"gains must be vffnull\.Gains"),
        (
            lambda r: vffnull.Controller(r.robot, r.controller.gains, r.q0, field="x"),
            r"field must be vffnull\.ForceField",
        ),
        (
            lambda r: vffnull.Controller(r.robot, r.controller.gains, r.q0, policy="damp"),
            r"policy must be vffnull\.SingularityPolicy",
        ),
        (
            lambda r: vffnull.Controller(r.robot, r.controller.gains, r.q0, extra_terms=_Term()),
            r"extra_terms must be a list",
        ),
        (
            lambda r: vffnull.Obstacle("o", "sphere", [0.0, 0.0, 0.0], radius=0.1),
            r"obstacle 'o': trajectory must be a Trajectory",
        ),
        (
            lambda r: vffnull.simulate(None, r.q0, r.scenario.reference, [], 0.01),
            r"simulate: controller must be a Controller",
        ),
        (
            lambda r: vffnull.scenario_from_dict(r.scenario.raw, base_dir=None),
            r"base_dir must be a folder",
        ),
        (lambda r: r.scenario.with_package_dirs(None), r"takes a list of folders"),
        (lambda r: r.scenario.with_package_dirs("meshes"), r"with_package_dirs\(\[folder\]\)"),
        (
            lambda r: vffnull.Gains.from_values(2, 4, Ks=8.0, Kp="1", K_theta=1.0, Kv=1.0),
            r"controller\.Kp: expected a number, a list of numbers or Rate\(R\), got '1'",
        ),
        (
            lambda r: vffnull.Gains.from_values(2, 4, Ks=8.0, Kp=1.0, K_theta=True, Kv=1.0),
            r"controller\.K_theta: expected a number",
        ),
        (
            lambda r: vffnull.Gains.from_values(2, 4, Ks=8.0, Kp=1.0, K_theta=1.0, Kv=["2"] * 4),
            r"controller\.Kv: expected a number",
        ),
        (
            lambda r: vffnull.Gains.from_values(2, 4, Ks=8.0, Kp=1.0, K_theta=1.0, Kv=Rate(2.0)),
            r"controller\.Kv: expected a number, a list of numbers or Omega\(W\), got Rate",
        ),
        (lambda r: Rate(True), r"a gain's rate must be a number"),
    ],
)
def test_arguments_of_the_wrong_kind_are_named(case1, call, message) -> None:
    """A wrong kind of argument to the public API is a vffnull error that names it (not an
    AttributeError or TypeError from inside, nor a failure at the first step)."""
    with pytest.raises(ScenarioError, match=message):
        call(case1)


@pytest.mark.parametrize("value", ["r/planar.urdf", "planar.urdf", "robots\\planar.xml"])
def test_example_robot_takes_a_name_not_a_path(case1, value: str) -> None:
    """A path in robot.example_robot would be looked up from the current folder, not the
    scenario's: refused, pointing to robot.urdf."""
    raw = copy.deepcopy(case1.scenario.raw)
    raw["robot"].pop("urdf", None)
    raw["robot"]["example_robot"] = value
    with pytest.raises(
        ScenarioError, match=r"is a path; example_robot takes a robot name.*robot\.urdf"
    ):
        vffnull.scenario_from_dict(raw, base_dir=Path("."))


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("controller.Kp=1e13", "controller.Kp: every gain must be <= 1e+12"),
        ("obstacles.0.position=[1e7, 2.1, 0]", "obstacles[0]: obstacle 'disk': position"),
        ("field.eta_min=1e-300", "field: the saturated force at eta_min is not finite"),
    ],
)
def test_values_refused_when_the_run_is_built_name_the_file_and_key(
    override: str, key: str
) -> None:
    """Refused by the gains, an obstacle or the field's parameters as the run is assembled:
    the message starts with the scenario file and the key, as a refusal at load does."""
    path = Path(__file__).resolve().parent.parent / "scenarios" / "paper_case1.toml"
    with pytest.raises(ScenarioError) as info:
        vffnull.build_run(vffnull.load_scenario(path, [override]))
    assert str(info.value).startswith(f"{path}: {key}"), str(info.value)


def test_an_obstacle_faster_than_its_size_per_tick_is_warned_of(
    caplog: pytest.LogCaptureFixture,
) -> None:
    """Moving 0.5 m a tick with a half-size of 0.2 m (the disk's radius), it could cross a
    link between two ticks unseen: warned of before the run; paper case 1's disk is not."""
    path = ROOT / "scenarios" / "paper_case1.toml"
    with caplog.at_level(logging.WARNING, logger="vffnull.obstacles"):
        vffnull.build_run(vffnull.load_scenario(path, ["duration=0.1"]))
        assert not caplog.records
        fast = 'obstacles.0.position=[1.8, "2.1 - 500 * t", 0.0]'
        vffnull.build_run(vffnull.load_scenario(path, ["duration=0.1", fast]))
    (record,) = caplog.records
    assert "obstacle 'disk' moves up to 0.5 m in one control period (500 m/s at 1000 Hz)" in (
        record.getMessage()
    )
    assert "half-size 0.2 m" in record.getMessage()


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (
            lambda p, r, q: p.acceleration(0.0, q[:3], np.zeros(4), np.zeros(4)),
            StateError,
            "q: expected 4",
        ),
        (
            lambda p, r, q: p.acceleration(0.0, q, np.zeros(4), np.full(4, np.nan)),
            StateError,
            "tau: non-finite",
        ),
        (
            lambda p, r, q: p.step(0.0, q, np.zeros(4), np.full(4, 1e300), 1e-3),
            StateError,
            "gave a non-finite state",
        ),
        (
            lambda p, r, q: p.step(None, q, np.zeros(4), np.zeros(4), 1e-3),
            StateError,
            "t must be a finite number",
        ),
        (lambda p, r, q: vffnull.Plant(r, force=3.0), ScenarioError, "force must be a function"),
        (
            lambda p, r, q: vffnull.Plant(r, force=lambda t: [1.0, 2.0]).step(
                0.0, q, np.zeros(4), np.zeros(4), 1e-3
            ),
            StateError,
            "external force at t = 0.0000 s must be 3 finite numbers",
        ),
        (
            lambda p, r, q: vffnull.Plant(r, friction_velocity=None),
            ScenarioError,
            "friction_velocity",
        ),
    ],
)
def test_the_plant_checks_its_inputs(case1, call, error, message) -> None:
    """The plant's public calls refuse what they cannot integrate, naming it (a short q gave
    Pinocchio's C++ message, an overflow a NaN state, a bad force function a numpy error)."""
    with pytest.raises(error, match=message):
        call(vffnull.Plant(case1.robot), case1.robot, case1.q0)


# --- the controller's parts fit each other; a law of the user's is named ------------------


def test_a_first_step_that_fails_leaves_no_basis(case1) -> None:
    """The null-space basis starts from the first step that succeeds, not from a failed one
    (whose q the next step need not share): the next torques are an untouched controller's."""
    c, clean = case1.controller, vffnull.build_run(case1.scenario).controller
    q, v = case1.q0, np.zeros(4)
    with pytest.raises(StateError, match="x_r"):
        c.step(q + 0.3, v, np.array([np.nan, 1.0]), *REF[1:], DISK)
    assert c.basis is None
    assert np.array_equal(c.step(q, v, *REF, DISK).tau, clean.step(q, v, *REF, DISK).tau)


def test_the_controllers_parts_must_fit_it(case1) -> None:
    from vffnull.control import ImpedanceTerm, TorqueLimit

    c = case1.controller
    impedance = ImpedanceTerm(c.robot.model, c.q_rest, c.gains.Kv)
    with pytest.raises(ScenarioError, match="no null-space term applies it: add FieldTerm"):
        vffnull.Controller(c.robot, c.gains, c.q_rest, c.field, terms=[impedance])
    with pytest.raises(ScenarioError, match="torque limit has 3 entries, the robot 4 joints"):
        vffnull.Controller(c.robot, c.gains, c.q_rest, torque_limit=TorqueLimit([1, 2, 3], 3))
    panda = vffnull.build_run(vffnull.load_scenario(ROOT / "scenarios" / "panda_sphere.toml"))
    with pytest.raises(ScenarioError, match="the field was built for another robot"):
        vffnull.Controller(c.robot, c.gains, c.q_rest, panda.field)
    assert not c.q_rest.flags.writeable
    assert not c.null_space_terms[0].q_rest.flags.writeable  # (the copy the term uses)


class _Law:
    name = "mine"

    def __init__(self, tau):
        self.tau = tau

    def torque(self, terms, dec, task, tau_in, gains, term_names):
        from vffnull.control import ControlTorque, PaperLaw

        out = PaperLaw().torque(terms, dec, task, tau_in, gains, term_names)
        return ControlTorque(np.concatenate([self.tau, out.packed[4:]]), 4, 2, term_names)


def test_a_law_of_the_users_is_checked_and_named(case1) -> None:
    c = case1.controller
    with pytest.raises(ScenarioError, match=r"law must be a law name .* got int"):
        vffnull.Controller(c.robot, c.gains, c.q_rest, law=42)  # type: ignore[arg-type]
    bad = vffnull.Controller(c.robot, c.gains, c.q_rest, law=_Law(np.array([1.0, np.nan, 0, 0])))
    with pytest.raises(
        StateError, match=r"law 'mine' returned a non-finite torque at \['joint2'\]"
    ):
        bad.step(case1.q0, np.zeros(4), *REF)
    good = vffnull.Controller(c.robot, c.gains, c.q_rest, law=_Law(np.array([1.0, 2.0, 3, 4])))
    assert np.array_equal(good.step(case1.q0, np.zeros(4), *REF).tau, [1.0, 2.0, 3.0, 4.0])


def test_a_law_giving_another_number_of_joints_is_refused(case1) -> None:
    from vffnull.control import ControlTorque, PaperLaw

    class Short:
        name = "short"

        def torque(self, terms, dec, task, tau_in, gains, term_names):
            out = PaperLaw().torque(terms, dec, task, tau_in, gains, term_names)
            return ControlTorque(out.packed, 3, 2, term_names)  # (3 joints of 4)

    c = case1.controller
    short = vffnull.Controller(c.robot, c.gains, c.q_rest, law=Short())
    with pytest.raises(StateError, match=r"law 'short': .*tau of shape \(4,\), got tau of shape"):
        short.step(case1.q0, np.zeros(4), *REF)


def test_a_term_reports_only_when_it_says_so(case1) -> None:
    """A term with an unrelated ``evaluate`` method is a plain term (its torque() is called);
    one with ``reports = True`` has its evaluate() called, its result in step.reports."""

    calls: list[str] = []

    class Plain:
        name = "plain"

        def evaluate(self, x):  # (not the reporting protocol's)
            raise AssertionError("not called")

        def torque(self, ctx):
            calls.append(self.name)
            return np.full(4, 0.5)

    class Reporting(Plain):
        name = "reporting"
        reports = True

        def evaluate(self, ctx):
            from vffnull.control import TermOutput

            return TermOutput(np.zeros(4), {"seen": float(ctx.t)})

    c = case1.controller
    both = vffnull.Controller(c.robot, c.gains, c.q_rest, extra_terms=[Plain(), Reporting()])
    step = both.step(case1.q0, np.zeros(4), *REF, None, None, 0.25)
    assert list(step.reports) == ["reporting"] and step.reports["reporting"] == {"seen": 0.25}
    assert calls == ["plain"]  # (the reporting one's evaluate() was called instead)


def test_none_is_named_as_none(case1) -> None:
    c, q, v = case1.controller, case1.q0, np.zeros(4)
    with pytest.raises(StateError, match=r"obstacle_positions is None, but the field has 1 "
                       r"obstacle\(s\): .*in order: disk, shape \(1, 3\)"):  # fmt: skip
        c.step(q, v, *REF)
    with pytest.raises(StateError, match=r"q: expected 4 entries .*got None"):
        c.step(None, v, *REF, DISK)
    with pytest.raises(StateError, match=r"v: an entry is None, not a number"):
        c.step(q, [0.0, None, 0.0, 0.0], *REF, DISK)


def test_the_controller_keeps_its_own_gains(case1) -> None:
    """Gains(...) built from the caller's arrays: writing into them afterwards changes
    nothing (the controller keeps read-only copies); a rate that is a bool is refused."""
    c = case1.controller
    g = c.gains
    for law in ("paper", "inverse_dynamics"):
        Ks = np.array(g.Ks)
        mine = vffnull.Controller(c.robot, Gains(Ks, g.Kp, g.K_theta, g.Kv), c.q_rest, law=law)
        other = vffnull.Controller(c.robot, Gains(g.Ks, g.Kp, g.K_theta, g.Kv), c.q_rest, law=law)
        for ctrl in (mine, other):
            ctrl.step(case1.q0, np.zeros(4), *REF)
        Ks[...] = 99.0
        assert not mine.gains.Ks.flags.writeable
        a, b = (ctrl.step(case1.q0 + 0.01, np.zeros(4), *REF).tau for ctrl in (mine, other))
        assert np.array_equal(a, b), law
    with pytest.raises(
        ScenarioError, match=r"Gains.Kp_rate must be a finite number >= 0, got True"
    ):
        Gains(g.Ks, g.Kp, g.K_theta, g.Kv, Kp_rate=True)  # type: ignore[arg-type]


def test_more_parts_that_are_refused_by_name(case1) -> None:
    """Obstacle positions given to a controller without a field must still be positions;
    two obstacles of one name, a field switch that is not a boolean and task sizes that are
    not sizes are refused naming them."""
    from vffnull.field import FieldParams, ForceField

    c = case1.controller
    bare = vffnull.Controller(c.robot, c.gains, c.q_rest)
    bare.step(case1.q0, np.zeros(4), *REF, DISK)  # (not used, but positions)
    for bad in (np.full((1, 3), np.nan), np.zeros((5, 7)), "here"):
        with pytest.raises(StateError, match=r"obstacle_positions must be finite numbers of shape"):
            bare.step(case1.q0, np.zeros(4), *REF, bad)
    with pytest.raises(ScenarioError, match=r"obstacle names must be unique .*\['ball'\]"):
        ForceField(c.robot, [OTHER, OTHER], c.field.params)
    with pytest.raises(ScenarioError, match=r"field.enabled must be true or false, got 'no'"):
        FieldParams(gamma=0.1, eta0=0.8, eta_min=0.1, enabled="no")  # type: ignore[arg-type]
    with pytest.raises(ScenarioError, match=r"m must be a whole number >= 1, got -1"):
        Gains.from_values(-1, 4, Ks=1.0, Kp=1.0, K_theta=1.0, Kv=1.0)


def test_a_law_of_the_users_that_raises_fails_the_run_naming_it(case1) -> None:
    class Broken:
        name = "broken"

        def torque(self, terms, dec, task, tau_in, gains, term_names):
            raise KeyError("gain")

    c = case1.controller
    ctrl = vffnull.Controller(c.robot, c.gains, c.q_rest, c.field, law=Broken())
    with pytest.raises(TermError, match=r"law 'broken' raised KeyError: 'gain'"):
        ctrl.step(case1.q0, np.zeros(4), *REF, DISK)
    run = dataclasses.replace(case1, controller=ctrl)
    result = simulate_run(run, duration=0.01)
    assert result.status == "failed" and "law 'broken' raised KeyError" in str(result.error)
