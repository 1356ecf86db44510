"""Loading robots: the reduced chain, configurations, and every bad input's error message."""

from __future__ import annotations

import logging
import os
import struct
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest

from vffnull.dynamics.terms import TermsComputer
from vffnull.errors import ModelError, StateError, VffnullError
from vffnull.model.description import resolve_mesh_path
from vffnull.model.example_robots import find_example_robot
from vffnull.model.robot import Robot, load_robot

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
PLANAR_URDF = ROOT / "robots" / "planar_4dof.urdf"
SPATIAL_URDF = DATA / "spatial_chain.urdf"
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")


def load_robot_urdf(name: str) -> Path:
    """The URDF file of a robot of example-robot-data."""
    return find_example_robot(name).urdf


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
    # panda_finger_joint2 mimics panda_finger_joint1: given no value, it follows it
    opened = load_robot("panda", "panda_hand", "xyz", locked={"panda_finger_joint1": 0.02})
    assert opened.locked["panda_finger_joint1"] == 0.02
    assert opened.locked["panda_finger_joint2"] == 0.02
    closed = load_robot("panda", "panda_hand", "xyz")
    assert closed.locked["panda_finger_joint2"] == 0.0
    # each finger slides 0.02 m along the hand's y axis, away from the other
    np.testing.assert_allclose(
        hand_to_finger(opened) - hand_to_finger(closed), [0, 0.02, 0], atol=1e-12
    )
    np.testing.assert_allclose(
        hand_to_finger(opened, "panda_rightfinger") - hand_to_finger(closed, "panda_rightfinger"),
        [0, -0.02, 0],
        atol=1e-12,
    )
    # and so does their collision geometry (fixed to joint 7 in the reduced model)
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
        expected = 0.02 if name.startswith(("panda_leftfinger", "panda_rightfinger")) else 0.0
        assert shift == pytest.approx(expected, abs=1e-12), name
    # a value given for the mimic joint itself is kept
    apart = load_robot(
        "panda",
        "panda_hand",
        "xyz",
        locked={"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.01},
    )
    assert apart.locked["panda_finger_joint2"] == 0.01
    np.testing.assert_allclose(
        hand_to_finger(apart, "panda_rightfinger") - hand_to_finger(closed, "panda_rightfinger"),
        [0, -0.01, 0],
        atol=1e-12,
    )


def test_a_joint_of_the_chain_can_be_locked() -> None:
    """A locked joint of the chain leaves it, fixed at its value: the reduced arm's tip is the
    full arm's with that joint at that value."""
    full = load_robot(PLANAR_URDF, "ee", "xy")
    reduced = load_robot(PLANAR_URDF, "ee", "xy", locked={"joint2": -0.7})
    assert full.joint_names == ("joint1", "joint2", "joint3", "joint4")
    assert reduced.joint_names == ("joint1", "joint3", "joint4")
    assert reduced.locked["joint2"] == -0.7
    q_red = np.array([0.3, 0.9, -0.4])
    q_full = np.array([0.3, -0.7, 0.9, -0.4])
    x_red = TermsComputer(reduced).compute(q_red, np.zeros(3)).tip_position
    x_full = TermsComputer(full).compute(q_full, np.zeros(4)).tip_position
    np.testing.assert_allclose(x_red, x_full, atol=1e-12)
    # locking one more leaves n = m: not redundant, which is said
    with pytest.raises(ModelError, match="not redundant"):
        load_robot(PLANAR_URDF, "ee", "xy", locked={"joint2": 0.0, "joint3": 0.0})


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


def test_unknown_tip_suggests_frames() -> None:
    # no close name: the last links, the count of the others, how to list them all
    with pytest.raises(ModelError) as info:
        load_robot(PLANAR_URDF, "hand", "xy")
    check_message(info, "planar_4dof.urdf", "'hand'", "no close name", "ee, link4, link3")
    check_message(info, "(6 other frames)", f"`vffnull inspect {PLANAR_URDF}` lists them all")
    assert info.value.argument == "tip"
    # close names only, on one short line, among Talos's 120 frames
    with pytest.raises(ModelError) as info:
        load_robot("talos_reduced", "arm_left_7_lnk", "xyz")
    message = str(info.value)
    close = message.split("close names: ")[1].split(" (")[0].split(", ")
    assert close[0] == "arm_left_7_link" and 1 <= len(close) <= 5
    n_frames = len(pin.buildModelFromUrdf(str(load_robot_urdf("talos_reduced"))).frames) - 1
    check_message(
        info, f"({n_frames - len(close)} other frames)", "`vffnull inspect talos_reduced`"
    )
    assert "\n" not in message and len(message) < 400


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
        ("abc", np.zeros(7), ("q:", "expected real numbers, got strings")),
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
    """The Panda with its joint 3 locked: six controlled joints, joint 3 fixed at 0.1 rad."""
    panda = load_robot("panda", "panda_hand", "xyz", locked={"panda_joint3": 0.1})
    assert panda.nv == 6 and "panda_joint3" not in panda.joint_names
    assert panda.locked["panda_joint3"] == 0.1


def test_locking_beyond_the_urdf_limits_is_refused() -> None:
    """A value beyond a joint's limits (degrees for radians, say) is refused, naming them; at
    a limit, or for a joint without limits, it is taken."""
    with pytest.raises(ModelError) as info:
        load_robot("panda", "panda_hand", "xyz", locked={"panda_joint3": 90.0})
    check_message(info, "'panda_joint3' at 90 rad", "[-2.8973, 2.8973] rad", "in rad, not degrees")
    with pytest.raises(ModelError, match=r"at 0.5 m: .*\[0, 0.04\] m"):
        load_robot("panda", "panda_hand", "xyz", locked={"panda_finger_joint1": 0.5})
    at_limit = load_robot("panda", "panda_hand", "xyz", locked={"panda_joint3": 2.8973})
    assert at_limit.locked["panda_joint3"] == 2.8973
    spatial = load_robot(SPATIAL_URDF, "link4", "xyz", locked={"joint5": 7.0})
    assert spatial.locked["joint5"] == 7.0  # (a continuous joint: any angle)


# --- mesh paths ------------------------------------------------------------------------------

MESH_URDF = DATA / "missing_mesh.urdf"  # link2's visual and collision mesh: meshes/...stl


def one_triangle_stl(path: Path) -> Path:
    """A valid binary STL file of one triangle."""
    path.parent.mkdir(parents=True, exist_ok=True)
    triangle = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0)
    path.write_bytes(b"\0" * 80 + struct.pack("<I", 1) + triangle)
    return path


def with_mesh(tmp_path: Path, filename: str) -> Path:
    """missing_mesh.urdf with link2's mesh filename replaced, written to tmp_path/sub/."""
    text = MESH_URDF.read_text(encoding="utf-8")
    assert text.count("meshes/does_not_exist.stl") == 2
    (tmp_path / "sub").mkdir(exist_ok=True)
    return write(tmp_path / "sub", "mesh.urdf", text.replace("meshes/does_not_exist.stl", filename))


@pytest.mark.parametrize(
    "filename",
    ["package:///pkg/meshes/ok.stl", "package://pkg/meshes/ok.stl", "model://pkg/meshes/ok.stl"],
)
def test_package_paths_resolve_as_pinocchio_resolves_them(tmp_path: Path, filename: str) -> None:
    mesh = one_triangle_stl(tmp_path / "share" / "pkg" / "meshes" / "ok.stl")
    urdf = with_mesh(tmp_path, filename)
    assert resolve_mesh_path(filename, [tmp_path / "share"]) == mesh
    robot = load_robot(urdf, "ee", "xy", package_dirs=[tmp_path / "share"])
    paths = {
        o.meshPath for o in robot.collision_model.geometryObjects if o.meshPath.endswith("stl")
    }
    assert {os.path.normpath(p) for p in paths} == {str(mesh)}  # the file Pinocchio loaded
    # without the folder: refused by vffnull's check, as Pinocchio would refuse it
    with pytest.raises(ModelError) as info:
        load_robot(urdf, "ee", "xy")
    check_message(info, "'link2'", f"collision mesh {filename!r} not found")


def test_mesh_path_rules(tmp_path: Path) -> None:
    mesh = one_triangle_stl(tmp_path / "a" / "meshes" / "ok.stl")
    folders = [tmp_path / "b", tmp_path / "a"]
    assert resolve_mesh_path("meshes/ok.stl", folders) == mesh  # relative: below a folder
    assert resolve_mesh_path("meshes/ok.stl", [tmp_path]) is None  # not below tmp_path itself
    assert resolve_mesh_path(str(mesh), []) == mesh
    assert resolve_mesh_path(f"file://{mesh}", []) == mesh
    assert resolve_mesh_path("package:///meshes/ok.stl", folders) == mesh
    assert resolve_mesh_path("https://meshes/ok.stl", folders) is None  # a scheme Pinocchio refuses


def test_package_paths_are_found_up_to_the_urdfs_third_parent(tmp_path: Path) -> None:
    """package://pkg/... resolves in the URDF's folder and each of its three parents."""
    mesh = one_triangle_stl(tmp_path / "pkg" / "meshes" / "ok.stl")
    text = MESH_URDF.read_text(encoding="utf-8").replace(
        "meshes/does_not_exist.stl", "package://pkg/meshes/ok.stl"
    )
    for depth in range(4):  # the URDF in tmp_path/d1/.../d{depth}, tmp_path its depth-th parent
        folder = tmp_path.joinpath(*[f"d{k}" for k in range(depth)])
        folder.mkdir(parents=True, exist_ok=True)
        robot = load_robot(write(folder, "mesh.urdf", text), "ee", "xy")
        paths = {o.meshPath for o in robot.collision_model.geometryObjects}
        assert str(mesh) in {os.path.normpath(p) for p in paths}, depth
    deeper = tmp_path / "d0" / "d1" / "d2" / "d3"
    deeper.mkdir()
    with pytest.raises(ModelError) as info:
        load_robot(write(deeper, "mesh.urdf", text), "ee", "xy")
    check_message(info, "'link2'", "not found")


def test_talos_full_v2_meshes_are_found() -> None:
    """example-robot-data's talos_full_v2 and _box write package:/// (three slashes)."""
    for name in ("talos_full_v2", "talos_full_v2_box"):
        assert "package:///example-robot-data/" in load_robot_urdf(name).read_text()
        robot = load_robot(name, "arm_left_7_link", "xyz")
        assert robot.nv == 9 and robot.joint_names[-1] == "arm_left_7_joint"
        meshes = [o.meshPath for o in robot.visual_model.geometryObjects if "." in o.meshPath]
        assert meshes and all(Path(p).is_file() for p in meshes)


def test_mesh_not_found_lists_each_folder_once(tmp_path: Path) -> None:
    with pytest.raises(ModelError) as info:
        load_robot(MESH_URDF, "ee", "xy", package_dirs=[DATA, tmp_path, DATA])
    message = str(info.value)
    folders = message.split("searched in: ")[1].split(")")[0].split(", ")
    assert folders[:2] == [str(DATA), str(tmp_path)]  # the given ones first
    assert len(folders) == len(set(folders)) and str(DATA.parent) in folders
    check_message(info, "--package-dir", "robot.package_dirs")


@pytest.mark.parametrize(
    ("content", "cause"),
    [
        (bytes(range(256)) * 3, "Failed to determine STL storage representation"),
        (b"", "File is empty"),
    ],
)
def test_a_broken_mesh_names_its_link(tmp_path: Path, content: bytes, cause: str) -> None:
    bad = tmp_path / "sub" / "meshes" / "bad.stl"
    bad.parent.mkdir(parents=True)
    bad.write_bytes(content)
    urdf = with_mesh(tmp_path, "meshes/bad.stl")
    with pytest.raises(ModelError) as info:
        load_robot(urdf, "ee", "xy")
    message = str(info.value)
    assert message == (
        f"{urdf}: link 'link2': collision mesh 'meshes/bad.stl' ({bad}) cannot be read: {cause}"
        + (f" for {bad}" if "STL storage" in cause else "")
    )


def test_the_parsers_output_is_kept_off_the_terminal(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    # urdfdom writes "Error: ..." lines on descriptor 2 before Pinocchio raises
    text = SPATIAL_URDF.read_text(encoding="utf-8")
    start = text.index("<limit", text.index('<joint name="joint1"'))
    path = write(tmp_path, "no_limit.urdf", text[:start] + text[text.index("/>", start) + 2 :])
    capfd.readouterr()
    with pytest.raises(ModelError) as info:
        load_robot(path, "tool", "xyz")
    assert str(info.value) == (
        f"{path}: Pinocchio rejected this URDF: Joint [joint1] is of type REVOLUTE but it "
        "does not specify limits"
    )
    os.write(2, b"after\n")  # descriptor 2 is back
    assert capfd.readouterr().err == "after\n"


# --- mimic joints ----------------------------------------------------------------------------


def mimic_urdf(tmp_path: Path, joint: str, master: str, multiplier: float, offset: float) -> Path:
    """spatial_chain.urdf where ``joint`` mimics ``master``."""
    text = SPATIAL_URDF.read_text(encoding="utf-8")
    head = f'<joint name="{joint}" '
    end = text.index("</joint>", text.index(head))
    mimic = f'<mimic joint="{master}" multiplier="{multiplier}" offset="{offset}"/>\n  '
    return write(tmp_path, "mimic.urdf", text[:end] + mimic + text[end:])


def test_a_controlled_mimic_joint_is_refused() -> None:
    # panda_finger_joint2 mimics panda_finger_joint1, locked when the tip is the right finger
    with pytest.raises(ModelError) as info:
        load_robot("panda", "panda_rightfinger", "xyz")
    check_message(
        info,
        "joint 'panda_finger_joint2' on the chain to 'panda_rightfinger' mimics joint "
        "'panda_finger_joint1', which is locked",
        "choose a tip before it (such as 'panda_hand')",
        "--lock panda_finger_joint2=VALUE",
    )
    assert info.value.argument == "tip"
    # locked by the user, it leaves the chain
    robot = load_robot("panda", "panda_rightfinger", "xyz", locked={"panda_finger_joint2": 0.01})
    assert robot.joint_names == tuple(f"panda_joint{k}" for k in range(1, 8))
    assert robot.locked["panda_finger_joint2"] == 0.01


def test_a_mimic_joint_whose_master_is_on_the_chain_is_refused(tmp_path: Path) -> None:
    path = mimic_urdf(tmp_path, "joint4", "joint2", 0.5, 0.0)
    with pytest.raises(ModelError) as info:
        load_robot(path, "tool", "xyz")
    check_message(info, "'joint4'", "mimics joint 'joint2', which is also on the chain")
    check_message(info, "(such as 'link3_flange')")


def test_a_locked_mimic_joint_follows_its_master(tmp_path: Path) -> None:
    # the fingers' chain: the master is controlled, the mimic joint off the chain keeps working
    robot = load_robot("panda", "panda_leftfinger", "xyz")
    assert robot.joint_names[-1] == "panda_finger_joint1" and robot.nv == 8
    assert robot.locked == {"panda_finger_joint2": 0.0}
    # joint6 mimics joint5 (continuous): locked at multiplier * q5 + offset
    path = mimic_urdf(tmp_path, "joint6", "joint5", -0.5, 0.1)
    robot = load_robot(path, "link4", "xyz", locked={"joint5": 0.4})
    assert robot.locked == {"joint5": 0.4, "joint6": pytest.approx(-0.5 * 0.4 + 0.1)}


def test_a_locked_joint_named_as_a_link_is_renamed_apart() -> None:
    """so100's joint "gripper" and link "gripper" share a name: Pinocchio's reduction refuses
    two frames of one name, so the locked joint is renamed apart in a copy; the tip is the
    link, and the joint keeps its name in what is reported."""
    robot = load_robot("so100", "gripper", "xyz")
    assert robot.nv == 5
    assert robot.model.frames[robot.tip_id].type == pin.FrameType.BODY
    assert robot.model.frames[robot.tip_id].name == "gripper"
    assert "gripper" in robot.locked and "gripper#joint" not in robot.locked
    assert "gripper" not in robot.joint_names


def test_a_fixed_joint_named_as_its_link_does_not_stop_the_reduction(tmp_path: Path) -> None:
    """b1-z1's fixed joint "gripperStator" has its child link's name: a fixed-joint frame and
    a link frame of one name, which Pinocchio's reduction refuses ("Several frames match")
    unless the joint's frame is renamed apart; the link keeps its name, and a tip beyond it
    loads."""
    text = SPATIAL_URDF.read_text(encoding="utf-8")
    assert text.count('<joint name="mid_fixed" type="fixed">') == 1
    path = write(
        tmp_path,
        "clash.urdf",
        text.replace('name="mid_fixed"', 'name="link3_flange"'),
    )
    robot = load_robot(path, "link5", "xyz")  # (joint6 locked: the reduction runs)
    assert robot.joint_names == ("joint1", "joint2", "joint3", "joint4", "joint5")
    assert "joint6" in robot.locked
    frames = {f.name: f.type for f in robot.model.frames}
    assert frames["link3_flange"] == pin.FrameType.BODY
    assert frames["link3_flange#joint"] == pin.FrameType.FIXED_JOINT
    # the same robot as with the joint's own name
    plain = load_robot(SPATIAL_URDF, "link5", "xyz")
    q = pin.integrate(plain.model, plain.neutral(), np.full(plain.nv, 0.1))
    da, db = plain.model.createData(), robot.model.createData()
    pin.framesForwardKinematics(plain.model, da, q)
    pin.framesForwardKinematics(robot.model, db, q)
    assert np.allclose(da.oMf[plain.tip_id].translation, db.oMf[robot.tip_id].translation, atol=0)


def test_missing_visual_meshes_only_draw_less(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """A visual mesh that cannot be found is left out with one warning (the robot loads: control
    and the field use the collision geometry); the other visuals keep their meshes, found as
    before; a missing collision mesh is still refused."""
    mesh = one_triangle_stl(tmp_path / "sub" / "meshes" / "ok.stl")
    text = (ROOT / "robots" / "planar_4dof.urdf").read_text(encoding="utf-8")
    link2 = '<cylinder radius="0.05" length="1"/>'
    visuals = text.split('<visual name="link2_visual">')
    assert len(visuals) == 2
    head, tail = visuals
    tail = tail.replace(link2, '<mesh filename="meshes/gone.stl"/>', 1)
    text = head + '<visual name="link2_visual">' + tail
    visuals = text.split('<visual name="link3_visual">')
    text = (
        visuals[0]
        + '<visual name="link3_visual">'
        + visuals[1].replace(link2, '<mesh filename="meshes/ok.stl"/>', 1)
    )
    urdf = write(tmp_path / "sub", "partial.urdf", text)
    with caplog.at_level(logging.WARNING, logger="vffnull"):
        robot = load_robot(urdf, "ee", "xy", package_dirs=[tmp_path / "sub"])
    warnings = [r.getMessage() for r in caplog.records if r.name.startswith("vffnull")]
    assert len(warnings) == 1
    assert "1 visual mesh(es) not found (link 'link2': 'meshes/gone.stl'" in warnings[0]
    assert (
        "drawn without them, its links that have no visual left by their collision" in warnings[0]
    )
    drawn = {o.name: o for o in robot.visual_model.geometryObjects}  # (link_k names)
    assert set(drawn) == {"base_0", "link1_0", "link2_0", "link3_0", "link4_0"}
    # link2, left with no visual, is drawn by its collision cylinder; link3 by its mesh
    assert isinstance(drawn["link2_0"].geometry, coal.Cylinder)
    assert os.path.normpath(drawn["link3_0"].meshPath) == str(mesh)
    assert len(robot.collision_model.geometryObjects) == 4  # the field's links are all there
    # the same mesh missing as a collision mesh: refused, naming it
    head, tail = text.split('<collision name="link2_collision">')
    tail = tail.replace(link2, '<mesh filename="meshes/gone.stl"/>', 1)
    broken = write(
        tmp_path / "sub", "broken.urdf", head + '<collision name="link2_collision">' + tail
    )
    with pytest.raises(ModelError) as info:
        load_robot(broken, "ee", "xy", package_dirs=[tmp_path / "sub"])
    check_message(info, "'link2'", "collision mesh 'meshes/gone.stl' not found")


@pytest.mark.parametrize(("task", "missing"), [("xyz", "z"), ("xz", "z"), ("z", "z")])
def test_a_task_direction_the_chain_cannot_move_is_refused(task: str, missing: str) -> None:
    """The planar arm never moves its tip along z: refused at load (the run would stop at
    its first step with a rank-deficient Jacobian), naming z and the directions it moves."""
    with pytest.raises(ModelError) as info:
        load_robot(PLANAR_URDF, "ee", task)
    check_message(info, f"no joint of the chain moves the tip along {missing}", "('xy')")
    assert info.value.argument == "task"
    load_robot(PLANAR_URDF, "ee", "xy")  # (and the directions it moves are fine)


def test_a_folder_named_like_a_robot_does_not_shadow_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A folder "panda" in the current folder (a run's --out panda, say) is not a URDF: the
    name still loads example-robot-data's Panda (it gave "no such URDF file")."""
    (tmp_path / "panda").mkdir()
    monkeypatch.chdir(tmp_path)
    robot = load_robot("panda", "panda_hand", "xyz")
    assert robot.nv == 7 and robot.urdf.name == "panda.urdf"
    assert robot.urdf.parent != tmp_path / "panda"


def test_a_negative_link_mass_is_refused_naming_the_link(tmp_path: Path) -> None:
    """A negative <mass> made the mass matrix 'singular (smallest eigenvalue -4e91)' with the
    body called massless; it is refused as what it is, naming the joint and its links."""
    text = (ROOT / "robots" / "planar_4dof.urdf").read_text(encoding="utf-8")
    masses = [i for i in range(len(text)) if text.startswith('<mass value="1"/>', i)]
    assert len(masses) == 4
    k = masses[2]
    text = text[:k] + '<mass value="-0.8"/>' + text[k + len('<mass value="1"/>') :]
    path = write(tmp_path, "negative.urdf", text)
    with pytest.raises(
        ModelError, match=r"body after joint 'joint3' \(links link3\) has a negative mass, -0.8 kg"
    ):
        load_robot(path, "ee", "xy")
