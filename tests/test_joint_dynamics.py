"""The URDF's joint dynamics in the plant (``sim.joint_dynamics = "urdf"``).

- the damped plant's RK4 trajectory equals a direct integration (scipy's DOP853 at tight
  tolerances) of M(q) dv/dt + C(q, v) v + g(q) + D v + F tanh(v / v_s) = tau, on a planar arm
  whose URDF gives damping and friction;
- ``"none"`` ignores them (the trajectory differs), and a URDF without them gives the same
  trajectory either way;
- the Panda's damping (0.003 N m s/rad) roughly doubles panda_sphere's tip error, which the
  controller does not model;
- a plant step too long for the joint dynamics (the xArm7's light last link) is refused
  before the run, naming a sim.dt that works; the scenario key is validated.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

from vffnull.app.runner import build_run, run_scenario
from vffnull.errors import ScenarioError
from vffnull.model.robot import Robot, load_robot
from vffnull.scenario import load_scenario
from vffnull.sim.plant import FRICTION_VELOCITY, Plant, joint_dynamics_stiffness

ROOT = Path(__file__).resolve().parent.parent
PLANAR = ROOT / "robots" / "planar_4dof.urdf"
DAMPING = np.array([0.5, 0.4, 0.3, 0.2])
FRICTION = np.array([0.2, 0.1, 0.1, 0.05])
TAU = np.array([2.0, -1.0, 0.5, 0.3])


@pytest.fixture(scope="module")
def damped(tmp_path_factory: pytest.TempPathFactory) -> Robot:
    text = PLANAR.read_text()
    for k in range(4):
        text = re.sub(
            rf'(<joint name="joint{k + 1}".*?<limit [^>]*/>)',
            rf'\1\n    <dynamics damping="{DAMPING[k]}" friction="{FRICTION[k]}"/>',
            text,
            count=1,
            flags=re.S,
        )
    path = tmp_path_factory.mktemp("urdf") / "planar_damped.urdf"
    path.write_text(text)
    robot = load_robot(path, "ee", "xy")
    np.testing.assert_array_equal(robot.model.damping, DAMPING)
    np.testing.assert_array_equal(robot.model.friction, FRICTION)
    return robot


def plant_trajectory(plant: Plant, q0: np.ndarray, steps: int, h: float) -> np.ndarray:
    q, v = q0.copy(), np.zeros(len(TAU))
    out = [np.concatenate([q, v])]
    for k in range(steps):
        q, v = plant.step(k * h, q, v, TAU, h)
        out.append(np.concatenate([q, v]))
    return np.array(out)


def direct(robot: Robot, q0: np.ndarray, times: np.ndarray) -> np.ndarray:
    """M dv + C v + g + D v + F tanh(v / v_s) = tau, q' = v (revolute joints: nq = nv)."""
    model, data = robot.model, robot.model.createData()
    n = robot.nv

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        q, v = y[:n], y[n:]
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        nle = pin.nonLinearEffects(model, data, q, v)  # C v + g
        joint = DAMPING * v + FRICTION * np.tanh(v / FRICTION_VELOCITY)
        return np.concatenate([v, np.linalg.solve(M, TAU - nle - joint)])

    y0 = np.concatenate([q0, np.zeros(n)])
    sol = solve_ivp(
        rhs, (0.0, times[-1]), y0, method="DOP853", t_eval=times, rtol=1e-12, atol=1e-12
    )
    assert sol.success
    return np.asarray(sol.y.T)


def test_damped_plant_matches_a_direct_integration(damped: Robot) -> None:
    q0 = damped.configuration([0.3, -0.5, 0.8, 0.2])
    h, steps = 1e-3, 500
    times = h * np.arange(steps + 1)
    rk4 = plant_trajectory(Plant(damped, joint_dynamics="urdf"), q0, steps, h)
    ref = direct(damped, q0, times)
    assert np.max(np.abs(rk4 - ref)) < 1e-8
    # the damping and friction matter: the undamped plant is far from it
    plain = plant_trajectory(Plant(damped), q0, steps, h)
    assert np.max(np.abs(plain - ref)) > 1e-2

    # and they take energy out: less kinetic energy gained under the same torque
    def kinetic(y: np.ndarray) -> float:
        M = pin.crba(damped.model, damped.model.createData(), y[:4])
        M = np.triu(M) + np.triu(M, 1).T
        return 0.5 * float(y[4:] @ M @ y[4:])

    assert kinetic(ref[-1]) < 0.9 * kinetic(plain[-1])


def test_no_joint_dynamics_in_the_urdf_changes_nothing(planar: Robot) -> None:
    q0 = planar.configuration([0.3, -0.5, 0.8, 0.2])
    a = plant_trajectory(Plant(planar, joint_dynamics="urdf"), q0, 50, 1e-3)
    b = plant_trajectory(Plant(planar), q0, 50, 1e-3)
    np.testing.assert_array_equal(a, b)
    assert joint_dynamics_stiffness(planar, q0) == 0.0


def test_unknown_joint_dynamics_is_refused(planar: Robot) -> None:
    with pytest.raises(ScenarioError, match="joint_dynamics"):
        Plant(planar, joint_dynamics="mujoco")
    with pytest.raises(ScenarioError, match=r"sim\.joint_dynamics: expected one of 'none', 'urdf'"):
        load_scenario(ROOT / "scenarios" / "paper_case1.toml", ['sim.joint_dynamics="yes"'])
    s = load_scenario(ROOT / "scenarios" / "paper_case1.toml", ['sim.joint_dynamics="urdf"'])
    assert s.sim.joint_dynamics == "urdf" and s.raw["sim"]["joint_dynamics"] == "urdf"


def test_panda_damping_costs_tip_error() -> None:
    """The Panda's URDF damping, not modelled by the controller, about doubles the error."""
    path = ROOT / "scenarios" / "panda_sphere.toml"
    errors = {}
    for mode in ("none", "urdf"):
        s = load_scenario(path, [f'sim.joint_dynamics="{mode}"', "duration=3.5"])
        out = run_scenario(s).summary
        assert out["status"] == "ok"
        errors[mode] = out["max_tracking_error_after_settle_m"]
    assert 1.3 < errors["urdf"] / errors["none"] < 3.0
    assert errors["urdf"] < 1e-4


def test_a_plant_step_too_long_for_the_joint_dynamics_is_refused() -> None:
    path = ROOT / "tests" / "data" / "xarm7_sphere.toml"
    with pytest.raises(ScenarioError) as info:
        build_run(load_scenario(path, ['sim.joint_dynamics="urdf"']))
    message = str(info.value)
    match = re.search(r"use sim\.dt = ([0-9.e-]+) \(1/(\d+) of the control period\)", message)
    assert match is not None, message
    dt, parts = float(match.group(1)), int(match.group(2))
    assert dt == pytest.approx(1e-3 / parts)
    robot = load_robot("xarm7", "link_eef", "xyz")
    q0 = robot.configuration([0.0, -0.3, 0.0, 1.2, 0.0, 1.5, 0.0])
    assert dt * joint_dynamics_stiffness(robot, q0) <= 2.5
    build_run(load_scenario(path, ['sim.joint_dynamics="urdf"', f"sim.dt={dt!r}"]))
