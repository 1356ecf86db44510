"""Fuzz: broken, huge and hostile URDFs, through ``vffnull inspect`` and ``vffnull run``.

Each must end in one ``vffnull: error:`` line and exit 2: no urdfdom ``Error:`` lines, no
multi-line mesh errors, no crash of the C++ libraries and no runaway memory (see fuzz.py).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from fuzz import assert_user_error, check_outputs, ids, run, scenario_text, write_case1

INERTIAL = (
    '<inertial><mass value="1"/>'
    '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
)


def _chain(n: int, *, link: str = "", joint_limit: str = 'lower="-3" upper="3"') -> str:
    """A planar chain of ``n`` revolute joints, links ``l1`` .. ``ln`` 0.5 m apart."""
    links = ['<link name="base"/>']
    joints = []
    for i in range(1, n + 1):
        links.append(f'<link name="l{i}">{INERTIAL}{link}</link>')
        parent = "base" if i == 1 else f"l{i - 1}"
        joints.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/>'
            f'<child link="l{i}"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>'
            f'<limit {joint_limit} effort="10" velocity="5"/></joint>'
        )
    return f'<?xml version="1.0"?>\n<robot name="chain">{"".join(links)}{"".join(joints)}</robot>\n'


GOOD = _chain(4)
MISSING_MESH = _chain(
    4, link='<collision><geometry><mesh filename="no.stl"/></geometry></collision>'
)
GARBAGE_MESH = _chain(4, link='<visual><geometry><mesh filename="bad.stl"/></geometry></visual>')
DEEP = (
    '<?xml version="1.0"?><robot name="d"><link name="l"/>'
    + "<a>" * 50_000
    + "</a>" * 50_000
    + "</robot>"
)
ZERO_INERTIA = (
    '<inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>'
    "</inertial>"
)
BILLION_LAUGHS = (
    '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
    + "".join(
        f'<!ENTITY {c} "{("&" + p + ";") * 10}">'
        for p, c in zip("abcdefgh", "bcdefghi", strict=True)
    )
    + ']><robot name="&i;"><link name="base"/></robot>'
)
FLOATING = GOOD.replace('name="j1" type="revolute"', 'name="j1" type="floating"')

URDF_CASES = [
    ("empty-file", "", "malformed XML"),
    ("binary", "\x00\x01\x02garbage\xff", "malformed XML"),
    ("not-a-robot", '<?xml version="1.0"?><sdf/>', "<robot>"),
    ("no-links", '<?xml version="1.0"?><robot name="r"><joint name="j"/></robot>', "no link"),
    ("unclosed-tag", GOOD[:-20], "malformed XML"),
    ("missing-parent-link", GOOD.replace('<parent link="l2"/>', '<parent link="nope"/>'), "nope"),
    ("floating-joint", FLOATING, "j1"),
    ("unknown-joint-type", GOOD.replace('type="revolute"', 'type="ball"', 1), "ball"),
    ("bad-limit-number", _chain(4, joint_limit='lower="abc" upper="3"'), "abc"),
    ("inverted-limits", _chain(4, joint_limit='lower="3" upper="-3"'), "lower=3.0 is above"),
    ("infinite-limit", _chain(4, joint_limit='lower="-inf" upper="3"'), "not a finite number"),
    ("negative-effort", GOOD.replace('effort="10"', 'effort="-10"', 1), "effort=-10.0 is negative"),
    ("bad-mass", GOOD.replace('<mass value="1"/>', '<mass value="heavy"/>', 1), "heavy"),
    ("huge-origin", GOOD.replace('xyz="0.5 0 0"', 'xyz="1e999 0 0"', 1), "URDF"),
    ("nan-axis", GOOD.replace('<axis xyz="0 0 1"/>', '<axis xyz="nan 0 1"/>', 1), "URDF"),
    ("missing-mesh", MISSING_MESH, "no.stl"),
    ("garbage-mesh", GARBAGE_MESH, "bad.stl"),
    ("thousands-of-links", _chain(5000), "at most 1000"),
    ("long-chain", _chain(400), "at most 200 moving joints"),
    ("deep-nesting", DEEP, "URDF"),
    ("entity-expansion", BILLION_LAUGHS, "malformed XML"),
    ("bidi-in-link-name", GOOD.replace('"l4"', '"l4&#x202e;gnp"'), "\\u202e"),
    ("massless-chain", GOOD.replace(INERTIAL, ZERO_INERTIA), "mass"),
]


def _write(folder: Path, text: str) -> Path:
    (folder / "bad.stl").write_text("solid x\nfacet garbage\n")
    path = folder / "robot.urdf"
    path.write_text(text, encoding="utf-8", errors="surrogateescape")
    return path


@pytest.mark.parametrize(("name", "text", "fragment"), URDF_CASES, ids=ids(URDF_CASES))
def test_fuzz_urdf_inspect(tmp_path: Path, name: str, text: str, fragment: str) -> None:
    urdf = _write(tmp_path, text)
    proc = run("inspect", str(urdf), "--tip", "l4", "--task", "xy", cwd=tmp_path, timeout=120)
    assert_user_error(proc, fragment)
    assert "\u202e" not in proc.stderr


@pytest.mark.parametrize(
    ("name", "text", "fragment"),
    [c for c in URDF_CASES if c[0] in ("bad-mass", "garbage-mesh", "thousands-of-links")],
    ids=["bad-mass", "garbage-mesh", "thousands-of-links"],
)
def test_fuzz_urdf_run(tmp_path: Path, name: str, text: str, fragment: str) -> None:
    urdf = _write(tmp_path, text)
    scenario = write_case1(tmp_path, scenario_text(urdf=f'"{urdf.as_posix()}"', tip='"l4"'))
    proc = run("run", str(scenario), "--out", "out", "--quiet", cwd=tmp_path)
    assert_user_error(proc, fragment)
    assert check_outputs(tmp_path / "out") is None
    assert not (tmp_path / "out").exists()


def test_fuzz_urdf_without_tip_guesses_one_in_one_line(tmp_path: Path) -> None:
    urdf = _write(tmp_path, _chain(4, joint_limit='lower="abc" upper="3"'))
    proc = run("inspect", str(urdf), cwd=tmp_path, timeout=60)
    assert_user_error(proc, "abc")


def test_fuzz_urdf_that_is_a_folder(tmp_path: Path) -> None:
    folder = tmp_path / "robot.urdf"
    folder.mkdir()
    proc = run("inspect", str(folder), "--tip", "l4", cwd=tmp_path, timeout=60)
    assert_user_error(proc, "robot.urdf")
