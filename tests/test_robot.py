"""Loading robots: the reduced chain, configurations, and every bad input's error message."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from vffnull.dynamics.terms import TermsComputer
from vffnull.errors import ModelError, StateError, VffnullError
from vffnull.model.robot import Robot, load_robot

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
PLANAR_URDF = ROOT / "robots" / "planar_4dof.urdf"
SPATIAL_URDF = DATA / "spatial_chain.urdf"
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")


def hand_to_finger(robot: Robot, finger: str = "panda_leftfinger") -> np.ndarray:
    """Position of a finger frame in the hand frame [m] at the neutral configuration."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.neutral())
    hand = data.oMf[robot.model.getFrameId("panda_hand")]
    return np.asarray((hand.inverse() * data.oMf[robot.model.getFrameId(finger)]).translation)


# --- loading ---------------------------------------------------------------------------------


def test_planar(planar: Robot) -> None:
    assert (planar.nq, planar.nv) == (4, 4)
    assert planar.joint_names == ("joint1", "joint2", "joint3", "joint4")
    assert all(j.kind == "revolute" and j.axis == (0.0, 0.0, 1.0) for j in planar.joints)
    assert planar.task.axes == "xy" and planar.task.dim == 2
    assert planar.redundancy == 2
    assert planar.tip == "ee" and planar.model.frames[planar.tip_id].name == "ee"
    assert dict(planar.locked) == {}
    tip = TermsComputer(planar).compute(planar.neutral(), np.zeros(4)).tip_position
    np.testing.assert_allclose(tip, [4.0, 0.0, 0.0], atol=1e-12)  # four 1 m links along x


def test_panda(panda: Robot) -> None:
    assert (panda.nq, panda.nv) == (7, 7)
    assert panda.joint_names == tuple(f"panda_joint{k}" for k in range(1, 8))
    assert set(FINGERS) <= set(panda.locked)
    assert all(panda.locked[f] == 0.0 for f in FINGERS)
    assert panda.redundancy == 4
    assert all(np.isfinite(j.lower) and np.isfinite(j.upper) for j in panda.joints)


def test_spatial(spatial: Robot) -> None:
    assert (spatial.nq, spatial.nv) == (7, 6)
    kinds = [j.kind for j in spatial.joints]
    assert kinds == ["revolute", "revolute", "prismatic", "revolute", "continuous", "revolute"]
    aligned = {(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)}
    unaligned = [j for j in spatial.joints if j.axis not in aligned]
    assert [j.name for j in unaligned] == ["joint2", "joint4"]
    np.testing.assert_allclose(unaligned[0].axis, (0.0, 0.6, 0.8))
    assert "Unaligned" in unaligned[0].pin_type
    continuous = spatial.joints[4]
    assert continuous.nq == 2 and continuous.lower == -np.inf and continuous.upper == np.inf
    prismatic = spatial.joints[2]
    assert (prismatic.lower, prismatic.upper) == (0.0, 0.4)
    assert [j.idx_v for j in spatial.joints] == list(range(6))
    assert [j.idx_q for j in spatial.joints] == [0, 1, 2, 3, 4, 6]
    # the fixed joint mid-chain merges link3_flange into joint3's body
    names = [f.name for f in spatial.model.frames]
    assert "mid_fixed" in names and "link3_flange" in names
    assert spatial.model.inertias[3].mass == pytest.approx(0.8 + 0.3)


def test_locked_values_are_honoured() -> None:
    opened = load_robot("panda", "panda_hand", "xyz", locked={"panda_finger_joint1": 0.02})
    assert opened.locked["panda_finger_joint1"] == 0.02
    assert opened.locked["panda_finger_joint2"] == 0.0
    closed = load_robot("panda", "panda_hand", "xyz")
    # the left finger slides 0.02 m along the hand's y axis, the right one stays
    np.testing.assert_allclose(
        hand_to_finger(opened) - hand_to_finger(closed), [0, 0.02, 0], atol=1e-12
    )
    np.testing.assert_allclose(
        hand_to_finger(opened, "panda_rightfinger"), hand_to_finger(closed, "panda_rightfinger")
    )
    # and so does its collision geometry (fixed to joint 7 in the reduced model)
    moved = [
        np.linalg.norm(a.placement.translation - b.placement.translation)
        for a, b in zip(
            opened.collision_model.geometryObjects,
            closed.collision_model.geometryObjects,
            strict=True,
        )
    ]
    names = [g.name for g in opened.collision_model.geometryObjects]
    for name, shift in zip(names, moved, strict=True):
        expected = 0.02 if name.startswith("panda_leftfinger") else 0.0
        assert shift == pytest.approx(expected, abs=1e-12), name


def test_configuration_round_trip(robot_case) -> None:
    robot = robot_case.robot
    rng = np.random.default_rng(7)
    for _ in range(10):
        q = robot.random_configuration(rng)
        values = robot.joint_values(q)
        assert values.shape == (robot.nv,)
        np.testing.assert_allclose(robot.configuration(values), q, atol=1e-14)
        np.testing.assert_allclose(robot.joint_values(robot.configuration(values)), values)


def test_continuous_joint_configuration(spatial: Robot) -> None:
    values = [0.1, -0.2, 0.3, 0.4, 3.0, -0.6]
    q = spatial.configuration(values)
    assert q.shape == (7,)
    np.testing.assert_allclose(q[4:6], [np.cos(3.0), np.sin(3.0)])
    np.testing.assert_allclose(spatial.joint_values(q), values)
    # angles beyond pi come back wrapped into (-pi, pi]
    values[4] = 3.0 + 2 * np.pi
    np.testing.assert_allclose(spatial.joint_values(spatial.configuration(values))[4], 3.0)
    q_step = pin.integrate(spatial.model, q, np.array([0, 0, 0, 0, 0.5, 0]))
    assert spatial.joint_values(q_step)[4] == pytest.approx(3.5 - 2 * np.pi)
    with pytest.raises(StateError, match="expected 6 entries"):
        spatial.configuration(q.tolist())  # nq values, not one per joint


# --- bad inputs ------------------------------------------------------------------------------


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


FLOATING = """<?xml version="1.0"?>
<robot name="flying">
  <link name="world"/>
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="free_base" type="floating">
    <parent link="world"/><child link="base"/>
  </joint>
</robot>
"""


def bad_child_urdf(tmp_path: Path) -> Path:
    text = SPATIAL_URDF.read_text(encoding="utf-8")
    assert text.count('<child link="link3"/>') == 1
    return write(
        tmp_path, "bad_child.urdf", text.replace('<child link="link3"/>', '<child link="nolink"/>')
    )


def check_message(info: pytest.ExceptionInfo[Exception], *fragments: str) -> None:
    """The error is a VffnullError whose message holds every fragment."""
    assert isinstance(info.value, VffnullError)
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nowhere.urdf"
    with pytest.raises(ModelError) as info:
        load_robot(path, "ee", "xy")
    check_message(info, str(path), "no such URDF file")


def test_malformed_xml() -> None:
    with pytest.raises(ModelError) as info:
        load_robot(DATA / "malformed.urdf", "ee", "xy")
    check_message(info, "malformed.urdf", "malformed XML", "line")


def test_joint_with_a_missing_child_link(tmp_path: Path) -> None:
    path = bad_child_urdf(tmp_path)
    with pytest.raises(ModelError) as info:
        load_robot(path, "tool", "xyz")
    check_message(info, str(path), "'joint3'", "child link 'nolink'", "links:", "link3")


def test_urdf_that_pinocchio_rejects(tmp_path: Path) -> None:
    # well-formed XML with existing links, but a revolute joint without <limit>: urdfdom refuses
    text = SPATIAL_URDF.read_text(encoding="utf-8")
    start = text.index("<limit", text.index('<joint name="joint1"'))
    end = text.index("/>", start) + 2
    path = write(tmp_path, "no_limit.urdf", text[:start] + text[end:])
    with pytest.raises(ModelError) as info:
        load_robot(path, "tool", "xyz")
    check_message(info, str(path), "Pinocchio rejected")


def test_missing_mesh() -> None:
    with pytest.raises(ModelError) as info:
        load_robot(DATA / "missing_mesh.urdf", "ee", "xy")
    check_message(info, "missing_mesh.urdf", "'link2'", "meshes/does_not_exist.stl")


def test_unknown_tip_lists_frames() -> None:
    with pytest.raises(ModelError) as info:
        load_robot(PLANAR_URDF, "hand", "xy")
    check_message(info, "planar_4dof.urdf", "'hand'", "frames:", "link4", "ee")


@pytest.mark.parametrize(
    ("task", "fragments"),
    [
        ("xw", ("'xw'", "'w'", "x, y, z")),
        ("", ("non-empty",)),
        ("xx", ("repeated",)),
    ],
)
def test_bad_task(task: str, fragments: tuple[str, ...]) -> None:
    with pytest.raises(ModelError) as info:
        load_robot(PLANAR_URDF, "ee", task)
    check_message(info, *fragments)


def test_floating_base(tmp_path: Path) -> None:
    path = write(tmp_path, "flying.urdf", FLOATING)
    with pytest.raises(ModelError) as info:
        load_robot(path, "base", "xy")
    check_message(info, str(path), "'free_base'", "floating", "fixed-base")


def test_not_redundant() -> None:
    with pytest.raises(ModelError) as info:
        load_robot(DATA / "not_redundant.urdf", "ee", "xy")
    check_message(info, "not_redundant.urdf", "n = 2", "m = 2", "not redundant")
    # the planar arm is not redundant for a tip three joints from the base with task xyz
    with pytest.raises(ModelError) as info:
        load_robot(PLANAR_URDF, "link3", "xyz")
    check_message(info, "n = 3", "m = 3")


def test_singular_mass_matrix() -> None:
    with pytest.raises(ModelError) as info:
        load_robot(DATA / "massless.urdf", "ee", "xy")
    check_message(info, "massless.urdf", "mass matrix", "singular", "joint3", "joint4")


@pytest.mark.parametrize(
    ("q", "v", "fragments"),
    [
        (np.zeros(6), np.zeros(7), ("q:", "expected 7 entries", "(6,)")),
        (np.zeros(7), np.zeros(8), ("v:", "expected 7 entries", "(8,)")),
        (np.full(7, np.nan), np.zeros(7), ("q:", "non-finite", "indices [0, 1")),
        (np.zeros(7), np.array([0, 0, np.inf, 0, 0, 0, 0.0]), ("v:", "indices [2]", "inf")),
        (np.zeros((7, 1)), np.zeros(7), ("q:", "(7, 1)")),
        ("abc", np.zeros(7), ("q:", "not a vector of numbers")),
    ],
)
def test_bad_state(panda: Robot, q: object, v: object, fragments: tuple[str, ...]) -> None:
    with pytest.raises(StateError) as info:
        TermsComputer(panda).compute(q, v)  # type: ignore[arg-type]
    check_message(info, *fragments)


def test_state_of_any_valid_form_gives_the_same_terms(panda: Robot) -> None:
    """Lists, float32, big-endian and strided vectors take the checked path: same terms."""
    tc = TermsComputer(panda)
    rng = np.random.default_rng(4)
    q = panda.random_configuration(rng).astype(np.float32).astype(float)
    v = rng.normal(size=7).astype(np.float32).astype(float)
    ref = tc.compute(q, v)
    forms = [
        (q.tolist(), v.tolist()),
        (q.astype(np.float32), v.astype(np.float32)),
        (q.astype(">f8"), v.astype(">f8")),
        (np.repeat(q, 2)[::2], np.repeat(v, 2)[::2]),
    ]
    for qf, vf in forms:
        got = tc.compute(qf, vf)  # type: ignore[arg-type]
        assert np.array_equal(got.M, ref.M) and np.array_equal(got.C, ref.C)
        assert np.array_equal(got.q, ref.q) and got.q.dtype == np.float64


def test_spatial_state_uses_nq(spatial: Robot) -> None:
    tc = TermsComputer(spatial)
    tc.compute(spatial.neutral(), np.zeros(6))
    with pytest.raises(StateError) as info:
        tc.compute(np.zeros(6), np.zeros(6))  # one value per joint is not a configuration
    check_message(info, "q:", "expected 7 entries")


def test_unknown_example_robot_suggests() -> None:
    with pytest.raises(ModelError) as info:
        load_robot("pand", "panda_hand", "xyz")
    check_message(info, "'pand'", "panda")


def test_locking_unknown_joint_lists_joints() -> None:
    with pytest.raises(ModelError) as info:
        load_robot("panda", "panda_hand", "xyz", locked={"gripper": 0.01})
    check_message(info, "'gripper'", "joints:", "panda_joint1", "panda_finger_joint1")


def test_locking_a_chain_joint() -> None:
    with pytest.raises(ModelError) as info:
        load_robot("panda", "panda_hand", "xyz", locked={"panda_joint3": 0.1})
    check_message(info, "'panda_joint3'", "on the chain")
