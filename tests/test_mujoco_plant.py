"""MuJoCo as a second, independent plant (``sim.plant = "mujoco"``).

- Case 1 (3 s, the disk's closest approach) on both plants: the minimum clearance, the tracking
  errors and max |tau| agree to 1e-6 (they agree to about 1e-15); with an external force
  varying in time and two plant steps per tick, the joint angles agree to 1e-12.
- The Panda's mass matrix and bias forces (MuJoCo's ``mj_fullM`` and ``qfrc_bias`` against
  Pinocchio's CRBA and RNEA(q, v, 0)) agree to 1e-12 at random states; so do those of the
  spatial chain (a continuous joint, nq = 7 != nv = 6, a prismatic joint, a fixed joint) and of
  the planar arm cut at link3 with joint4 locked at 0.7 rad (the locked link's inertia where
  Pinocchio fused it, and nowhere else).
- Open-loop trajectories agree with the URDF's damping and friction, an external tip force
  varying in time, a non-default gravity and an armature: the per-stage terms are right.
- The joints are mapped by name (an error lists both sets); the continuous joint's (cos, sin)
  stays on the circle; MuJoCo's global passive callback is put back after every call; a
  diverging state stays non-finite (no automatic reset); the URDF loses its geometry.
- A bad ``sim.plant`` and a missing MuJoCo give one clear line each.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from conftest import random_states

from vffnull.app.runner import build_run, simulate_run
from vffnull.errors import ModelError, ScenarioError, StateError
from vffnull.model.robot import Robot, load_robot
from vffnull.scenario import load_scenario
from vffnull.sim.mujoco_model import JointMap, compute_mujoco_urdf
from vffnull.sim.mujoco_plant import MujocoPlant
from vffnull.sim.plant import Plant
from vffnull.sim.plants import make_plant

ROOT = Path(__file__).resolve().parent.parent
CASE1 = ROOT / "scenarios" / "paper_case1.toml"
PLANAR = ROOT / "robots" / "planar_4dof.urdf"
SPATIAL = ROOT / "tests" / "data" / "spatial_chain.urdf"
DAMPING = np.array([0.5, 0.4, 0.3, 0.2])
FRICTION = np.array([0.2, 0.1, 0.1, 0.05])


def mass_and_bias(robot: Robot, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    data = robot.model.createData()
    M = pin.crba(robot.model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    return M, pin.rnea(robot.model, data, q, v, np.zeros(robot.nv))


def trajectories(
    robot: Robot, q0: np.ndarray, steps: int, h: float, **plant_args: object
) -> tuple[np.ndarray, np.ndarray]:
    """(steps + 1, nq + nv) states of Pinocchio's plant and MuJoCo's from rest at q0."""
    tau = np.linspace(1.0, -0.5, robot.nv)
    out = []
    for plant in (Plant(robot, **plant_args), MujocoPlant(robot, **plant_args)):  # type: ignore[arg-type]
        q, v = q0.copy(), np.zeros(robot.nv)
        rows = [np.concatenate([q, v])]
        for k in range(steps):
            q, v = plant.step(k * h, q, v, tau, h)
            rows.append(np.concatenate([q, v]))
        out.append(np.array(rows))
    return out[0], out[1]


def test_case1_agrees_on_both_plants() -> None:
    results = {}
    for plant in ("pinocchio", "mujoco"):
        scenario = load_scenario(CASE1, [f'sim.plant="{plant}"'])
        assert scenario.sim.plant == plant and scenario.raw["sim"]["plant"] == plant
        result = simulate_run(build_run(scenario), duration=3.0)
        assert result.status == "ok"
        results[plant] = result
    a, b = results["pinocchio"].metrics, results["mujoco"].metrics
    figures = {
        "min clearance [m]": (min(a.min_clearance_per_link), min(b.min_clearance_per_link)),
        "rms tip error [m]": (a.rms_error, b.rms_error),
        "max tip error after settling [m]": (a.max_error_after_settle, b.max_error_after_settle),
        "final tip error [m]": (a.final_error, b.final_error),
        "max |tau| [N m]": (a.max_abs_torque, b.max_abs_torque),
    }
    for what, (x, y) in figures.items():
        print(f"case 1, 3 s: {what}: {x:.6e} vs {y:.6e}, difference {abs(x - y):.1e}")
        assert abs(x - y) <= 1e-6, what
    # the run was not trivial: the disk came close, the torque was large
    assert 0.0 < a.min_clearance_per_link.min() < 0.3 and a.max_abs_torque > 1.0
    q_diff = np.abs(results["pinocchio"].series["q"] - results["mujoco"].series["q"]).max()
    print(f"case 1, 3 s: max |q difference| [rad]: {q_diff:.1e}")
    assert q_diff < 1e-9


def test_scenario_force_and_substeps_reach_the_mujoco_plant() -> None:
    """An [external_force] varying in time and two plant steps per tick, through the key."""
    series = {}
    for plant in ("pinocchio", "mujoco"):
        overrides = [
            f"sim.plant={plant}",
            "sim.dt=0.0005",
            'external_force.force=[0, "3*sin(2*t)", 0]',
        ]
        scenario = load_scenario(CASE1, overrides)
        assert scenario.sim.substeps == 2
        result = simulate_run(build_run(scenario), duration=1.0)
        assert result.status == "ok"
        series[plant] = result.series
    without = simulate_run(build_run(load_scenario(CASE1, ["sim.dt=0.0005"])), duration=1.0)
    q_diff = np.abs(series["pinocchio"]["q"] - series["mujoco"]["q"]).max()
    print(f"case 1 with a force, 2 substeps, 1 s: max |q difference| [rad]: {q_diff:.1e}")
    assert q_diff < 1e-12
    assert np.abs(series["mujoco"]["q"] - without.series["q"]).max() > 1e-4  # the force acted


@pytest.mark.parametrize("name", ["panda", "spatial", "planar_locked"])
def test_mass_matrix_and_bias_agree(name: str, panda: Robot, spatial: Robot) -> None:
    if name == "planar_locked":
        robot = load_robot(PLANAR, "link3", "xy", locked={"joint4": 0.7})
        # the locked value matters: at 0 rad the mass matrix is another
        other = MujocoPlant(load_robot(PLANAR, "link3", "xy"))
        q = robot.configuration([0.3, -0.4, 0.5])
        assert np.abs(other.compute_mass_matrix(q) - mass_and_bias(robot, q, q[:3])[0]).max() > 1e-3
    else:
        robot = panda if name == "panda" else spatial
    plant = MujocoPlant(robot)
    worst_m = worst_b = 0.0
    for state in random_states(robot, 20, f"mujoco {name}", v_scale=2.0):
        M, b = mass_and_bias(robot, state.q, state.v)
        worst_m = max(worst_m, np.abs(plant.compute_mass_matrix(state.q) - M).max())
        worst_b = max(worst_b, np.abs(plant.compute_bias(state.q, state.v) - b).max())
    print(f"{name}: max |M difference| {worst_m:.1e}, max |bias difference| {worst_b:.1e}")
    assert worst_m <= 1e-12 and worst_b <= 1e-12


def test_static_links_lose_their_inertia_and_bad_moving_ones_are_named() -> None:
    """tiago's antennas, fixed to its base, have inertias MuJoCo refuses: a static link's
    inertia is dropped (it adds nothing to the controlled joints' dynamics) and the plants agree;
    pr2's sensor mount rides on the torso's prismatic joint of the chain: refused, naming it."""
    tiago = load_robot("tiago", "arm_7_link", "xyz")
    text = compute_mujoco_urdf(tiago)
    links = {link.get("name"): link for link in ET.fromstring(text).iter("link")}
    assert links["base_antenna_left_link"].find("inertial") is None
    assert links["arm_7_link"].find("inertial") is not None
    plant = MujocoPlant(tiago)
    for state in random_states(tiago, 5, "mujoco tiago", v_scale=2.0):
        M, b = mass_and_bias(tiago, state.q, state.v)
        assert np.abs(plant.compute_mass_matrix(state.q) - M).max() <= 1e-12
        assert np.abs(plant.compute_bias(state.q, state.v) - b).max() <= 1e-12
    with pytest.raises(ModelError) as info:
        MujocoPlant(load_robot("pr2", "r_gripper_tool_frame", "xyz"))
    message = str(info.value)
    assert "'sensor_mount_link'" in message and 'sim.plant = "pinocchio"' in message
    assert "\n" not in message


def test_continuous_joint_maps_and_stays_on_the_circle(spatial: Robot) -> None:
    plant = MujocoPlant(spatial)
    assert spatial.nq == spatial.nv + 1 and len(plant.map.c_pin) == 1
    q0 = spatial.configuration([0.2, -0.3, 0.1, 0.4, 3.0, -0.2])  # joint5 near pi
    a, b = trajectories(spatial, q0, 500, 1e-3)
    c = int(plant.map.c_pin[0])
    np.testing.assert_allclose(np.hypot(b[:, c], b[:, c + 1]), 1.0, atol=1e-15)
    # joint5 crossed pi (its angle wraps): the maps are exact through it
    angle = np.arctan2(b[:, c + 1], b[:, c])
    assert np.abs(np.diff(angle)).max() > np.pi
    dq = max(np.abs(pin.difference(spatial.model, x[: spatial.nq], y[: spatial.nq])).max()
             for x, y in zip(a, b, strict=True))  # fmt: skip
    dv = np.abs(a[:, spatial.nq :] - b[:, spatial.nq :]).max()
    print(f"spatial chain, 0.5 s open loop: max |q difference| {dq:.1e}, |v| {dv:.1e}")
    assert dq < 1e-10 and dv < 1e-9


def test_joint_dynamics_force_gravity_and_armature_agree(tmp_path: Path) -> None:
    text = PLANAR.read_text()
    for k in range(4):
        name = f'<joint name="joint{k + 1}" type="revolute">'
        text = text.replace(
            name, f'{name}\n    <dynamics damping="{DAMPING[k]}" friction="{FRICTION[k]}"/>'
        )
    path = tmp_path / "planar_damped.urdf"
    path.write_text(text)
    robot = load_robot(path, "ee", "xy")
    np.testing.assert_array_equal(robot.model.friction, FRICTION)
    robot.model.gravity = pin.Motion(np.array([0.5, -9.0, -1.0]), np.zeros(3))
    robot.model.armature[:] = [0.1, 0.05, 0.02, 0.01]
    q0 = robot.configuration([0.3, -0.5, 0.8, 0.2])

    def force(t: float) -> np.ndarray:
        return np.array([3.0 * np.sin(5.0 * t), 1.0, -2.0 * t])

    for dynamics in ("none", "urdf"):
        a, b = trajectories(robot, q0, 500, 1e-3, force=force, joint_dynamics=dynamics)
        diff = np.abs(a - b).max()
        print(f"damped planar arm, joint_dynamics {dynamics}, with a force: {diff:.1e}")
        assert diff < 1e-12
    # each term matters (the trajectories differ by far more than the plants do)
    c, _ = trajectories(robot, q0, 500, 1e-3, joint_dynamics="urdf")
    assert np.abs(a - c).max() > 1e-3


def test_joint_names_must_match(planar: Robot) -> None:
    other = mujoco.MjModel.from_xml_string(compute_mujoco_urdf(load_robot(SPATIAL, "tool", "xyz")))
    with pytest.raises(ModelError) as info:
        JointMap.build(planar, other, mujoco)
    assert str(info.value) == (
        f"{planar.urdf}: MuJoCo's joints (joint1, joint2, joint3, joint4, joint5, joint6) are "
        "not the controlled joints (joint1, joint2, joint3, joint4)"
    )


def test_urdf_loses_geometry_and_locked_joints(panda: Robot) -> None:
    text = compute_mujoco_urdf(panda)
    assert "<visual" not in text and "<collision" not in text and ".dae" not in text
    model = mujoco.MjModel.from_xml_string(text)
    assert model.ngeom == 0 and model.njnt == panda.nv == 7
    assert "panda_link8" in [model.body(i).name for i in range(model.nbody)]  # not fused


def test_callback_is_put_back_and_divergence_stays(
    planar: Robot, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    plant = MujocoPlant(planar, lambda t: np.array([0.0, 1.0, 0.0]))
    q, v = plant.step(0.0, planar.neutral(), np.zeros(4), np.zeros(4), 1e-3)
    assert mujoco.get_mjcb_passive() is None and np.all(np.isfinite(q)) and np.any(v)
    mujoco.MjModel.from_xml_string(compute_mujoco_urdf(planar))  # the compiler still works
    with pytest.raises(StateError, match=r"plant: tau: non-finite entries"):
        plant.step(0.0, planar.neutral(), np.zeros(4), np.full(4, np.inf), 1e-3)
    # unchecked (as the simulator, which checks the torque itself, calls it)
    q, v = plant.step(0.0, planar.neutral(), np.zeros(4), np.full(4, np.inf), 1e-3, check=False)
    assert not np.all(np.isfinite(v))
    # MuJoCo's warning is kept, not printed nor logged to a file
    assert plant.last_warning is not None and "QACC" in plant.last_warning
    assert mujoco.get_mju_user_warning() is None and not Path("MUJOCO_LOG.TXT").exists()


def test_bad_plant_and_missing_mujoco(planar: Robot, monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(CASE1, ['sim.plant="bullet"'])
    assert str(info.value) == (
        f"{CASE1}: override 'sim.plant=\"bullet\"': sim.plant: expected one of 'pinocchio', "
        "'mujoco', found 'bullet' (string)"
    )
    with pytest.raises(
        ScenarioError, match=r"^sim\.plant = 'bullet'; valid: 'pinocchio', 'mujoco'$"
    ):
        make_plant("bullet", planar)
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(ScenarioError) as info:
        make_plant("mujoco", planar)
    assert str(info.value) == (
        "sim.plant = 'mujoco' needs MuJoCo, which is not installed: pip install 'vffnull[mujoco]'"
    )
