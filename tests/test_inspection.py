"""compute_inspection / format_inspection on the three test robots."""

from __future__ import annotations

import dataclasses
import math
import re

import pinocchio as pin
import pytest

from vffnull.errors import ModelError
from vffnull.model.chains import compute_chain
from vffnull.model.inspection import (
    Inspection,
    compute_default_tip,
    compute_inspection,
    format_inspection,
)
from vffnull.model.robot import Robot, load_robot


def section(text: str, title: str) -> str:
    """The lines of the report section whose heading starts with ``title``."""
    blocks = text.split("\n\n")
    found = [b for b in blocks if b.startswith(title)]
    assert len(found) == 1, f"no single section {title!r} in:\n{text}"
    return found[0]


def row(block: str, first: str) -> list[str]:
    """The cells of the table row of ``block`` whose first cell is ``first``."""
    for line in block.splitlines():
        cells = re.split(r"\s{2,}", line.strip())
        if cells and cells[0] == first:
            return cells
    raise AssertionError(f"no row {first!r} in:\n{block}")


def test_planar(planar: Robot) -> None:
    ins = compute_inspection(planar)
    assert isinstance(ins, Inspection)
    with pytest.raises(dataclasses.FrozenInstanceError):
        ins.nq = 5  # type: ignore[misc]
    assert (ins.nq, ins.nv, ins.m, ins.redundancy) == (4, 4, 2, 2)
    assert [j.name for j in ins.joints] == ["joint1", "joint2", "joint3", "joint4"]
    assert [b.mass for b in ins.bodies] == pytest.approx([1.0] * 4)
    assert ins.moving_mass == pytest.approx(4.0)
    assert ins.locked == ()
    assert [(c.name, c.objects, c.moving) for c in ins.collision] == [
        (f"link{k}", 1, True) for k in range(1, 5)
    ]
    text = format_inspection(ins)
    assert text.startswith("robot planar_4dof")
    assert "task 'xy': m = 2, n = 4 joints, redundancy r = n - m = 2" in text
    assert "nq = 4, nv = 4" in text
    chain = section(text, "controlled chain (4 joints)")
    # (limits rounded inward: -pi and pi shown as -3.141 and 3.141, values q0 may take)
    expected = ["joint4", "revolute", "(0, 0, 1)", "-3.141", "3.141", "rad", "3", "3"]
    assert row(chain, "4")[1:] == expected
    from vffnull.model.inspection import _limit

    # (a value 4 digits hold is shown as it is, not one step inward: 0.3, not 0.2999)
    assert [_limit(0.3, math.floor), _limit(-0.7, math.ceil), _limit(0.04, math.floor)] == [
        "0.3",
        "-0.7",
        "0.04",
    ]
    assert [_limit(0.820304748437, math.ceil), _limit(5.46288055874, math.floor)] == [
        "0.8204",
        "5.462",
    ]
    from vffnull.model.inspection import _links

    # (a body of many links names as many as fit in about 60 characters: pr2's torso has 45)
    many = [f"link_{k:02d}" for k in range(45)]
    assert _links(many) == ", ".join(many[:6]) + ", ... (39 more)"
    assert _links(["a", "b"]) == "a, b" and _links([]) == "-"
    dynamics = section(text, "URDF joint limits and dynamics")
    assert row(dynamics, "joint4") == ["joint4", "1000", "0", "0"]
    assert ins.efforts == (1000.0,) * 4
    masses = section(text, "link masses [kg]")
    assert row(masses, "joint4") == ["joint4", "link4, ee", "1"]
    assert "moving mass 4 kg" in masses
    frames = section(text, "frames (12)")
    assert row(frames, "ee") == ["ee", "BODY", "joint4", "tip"]
    assert row(frames, "ee_joint") == ["ee_joint", "FIXED_JOINT", "joint4"]
    assert "none" in section(text, "locked joints (0)")
    collision = section(text, "collision links (4 links, 4 geometry objects)")
    assert row(collision, "link3") == ["link3", "1"]


def test_panda(panda: Robot) -> None:
    ins = compute_inspection(panda)
    assert (ins.nq, ins.nv, ins.m, ins.redundancy) == (7, 7, 3, 4)
    assert {lj.name: (lj.value, lj.unit) for lj in ins.locked} == {
        "panda_finger_joint1": (0.0, "m"),
        "panda_finger_joint2": (0.0, "m"),
    }
    # the locked fingers are part of the last body
    last = ins.bodies[-1]
    assert last.joint == "panda_joint7"
    assert {"panda_hand", "panda_leftfinger", "panda_rightfinger"} <= set(last.links)
    assert 10.0 < ins.moving_mass < 25.0
    text = format_inspection(ins)
    assert "task 'xyz': m = 3, n = 7 joints, redundancy r = n - m = 4" in text
    chain = section(text, "controlled chain (7 joints)")
    expected = ["panda_joint4", "revolute", "(0, 0, 1)", "-3.071", "-0.0698", "rad"]
    assert row(chain, "4")[1:7] == expected
    locked = section(text, "locked joints (2)")
    assert row(locked, "panda_finger_joint1") == ["panda_finger_joint1", "0 m"]
    collision = section(text, "collision links")
    assert row(collision, "panda_link0")[2].startswith("fixed to the base")
    assert row(collision, "panda_leftfinger")[:2] == ["panda_leftfinger", "4"]
    assert row(section(text, "frames"), "panda_hand")[-1] == "tip"


def test_locked_value_is_reported() -> None:
    robot = load_robot("panda", "panda_hand", "xyz", locked={"panda_finger_joint1": 0.02})
    text = format_inspection(compute_inspection(robot))
    assert row(section(text, "locked joints (2)"), "panda_finger_joint1")[1] == "0.02 m"


def test_spatial(spatial: Robot) -> None:
    ins = compute_inspection(spatial)
    assert (ins.nq, ins.nv, ins.m, ins.redundancy) == (7, 6, 3, 3)
    text = format_inspection(ins)
    assert "nq = 7, nv = 6  (continuous joints take 2 configuration entries)" in text
    chain = section(text, "controlled chain (6 joints)")
    assert row(chain, "2")[1:4] == ["joint2", "revolute", "(0, 0.6, 0.8)"]
    assert row(chain, "3")[1:] == ["joint3", "prismatic", "(1, 0, 0)", "0", "0.4", "m", "2", "2"]
    assert row(chain, "4")[3] == "(0.707, 0.707, 0)"
    expected = ["joint5", "continuous", "(0, 1, 0)", "none", "none", "rad", "4-5", "4"]
    assert row(chain, "5")[1:] == expected
    assert row(chain, "6")[-2:] == ["6", "5"]
    masses = section(text, "link masses [kg]")
    assert row(masses, "joint3") == ["joint3", "link3, link3_flange", "1.1"]
    assert "moving mass 4.8 kg" in masses
    frames = section(text, "frames (18)")
    assert row(frames, "mid_fixed") == ["mid_fixed", "FIXED_JOINT", "joint3"]
    assert row(frames, "tool")[-1] == "tip"
    collision = section(text, "collision links (9 links, 9 geometry objects)")
    assert row(collision, "base")[2].startswith("fixed to the base")
    assert row(collision, "link3_flange") == ["link3_flange", "1"]


def test_locked_mimic_joints_are_named(panda: Robot) -> None:
    ins = compute_inspection(panda)
    mimics = {lj.name: lj.mimics for lj in ins.locked}
    assert mimics == {"panda_finger_joint1": "", "panda_finger_joint2": "panda_finger_joint1"}
    locked = section(format_inspection(ins), "locked joints (2)")
    assert row(locked, "panda_finger_joint2") == [
        "panda_finger_joint2",
        "0 m",
        "panda_finger_joint1",
    ]
    assert row(locked, "joint") == ["joint", "value", "mimics"]


@pytest.mark.parametrize(
    ("name", "tip", "n"),
    [
        # the last link of each URDF is fixed to the base (a sonar ring, a laser)
        ("baxter", "r_gripper_l_finger_tip", 8),
        ("tiago", "hand_ring_flex_3_link", 15),
        # the right finger's chain holds a mimic joint: the left one is as long
        ("panda", "panda_leftfinger", 8),
        ("planar_4dof", "ee", 4),
    ],
)
def test_default_tip_ends_the_longest_moving_chain(name: str, tip: str, n: int) -> None:
    assert compute_default_tip(name) == tip
    robot = load_robot(name, tip, "xy" if name == "planar_4dof" else "xyz")  # (planar: no z)
    assert robot.nv == n
    full = pin.buildModelFromUrdf(str(robot.urdf))
    longest = max(
        sum(1 for j in compute_chain(full, k) if full.joints[j].nv > 0)
        for k, f in enumerate(full.frames)
        if f.type == pin.FrameType.BODY
    )
    assert n == longest


def test_default_tip_of_a_robot_that_does_not_move(tmp_path) -> None:
    urdf = tmp_path / "still.urdf"
    urdf.write_text(
        '<robot name="still"><link name="a"/><link name="b"/>'
        '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
        "</robot>"
    )
    with pytest.raises(ModelError, match="no link of this URDF moves"):
        compute_default_tip(urdf)


def test_default_tip_leaves_out_chains_that_end_in_no_mass() -> None:
    """romeo_laas_small's longest chains end at massless grippers (a singular mass matrix):
    the default tip ends the longest chain whose last joint moves some mass, and loads."""
    with pytest.raises(ModelError, match="mass matrix of the chain to 'r_gripper' is singular"):
        load_robot("romeo_laas_small", "r_gripper", "xyz")
    tip = compute_default_tip("romeo_laas_small")
    assert tip != "r_gripper"
    robot = load_robot("romeo_laas_small", tip, "xyz")  # (refused if M were singular)
    M = pin.crba(robot.model, robot.model.createData(), robot.neutral())
    assert robot.nv >= 7 and min(abs(M[i, i]) for i in range(robot.nv)) > 0.0


def test_inspect_without_task_takes_the_directions_the_chain_moves(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """No --task: x, y, z, or, for the planar arm, x and y, said in a note; a --task the chain
    cannot follow is refused."""
    from vffnull.app.cli import main

    assert main(["inspect", "planar_4dof"]) == 0
    out, err = capsys.readouterr()
    assert "task 'xy': m = 2, n = 4 joints" in out
    assert "note: task 'xy', the directions the chain moves the tip along" in err
    assert main(["inspect", "planar_4dof", "--task", "xyz"]) == 2
    assert "no joint of the chain moves the tip along z" in capsys.readouterr().err
    assert main(["inspect", "panda", "--tip", "panda_hand"]) == 0
    out, err = capsys.readouterr()
    assert "task 'xyz'" in out and not err
