"""Command-line mistakes a hostile-input session found, each refused in one line (exit 2), and
the outputs of a run that stops before it could draw anything.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fuzz import assert_user_error, run, write_case1

from vffnull.errors import ModelError

ROOT = Path(__file__).resolve().parent.parent


def test_inspect_list_takes_no_robot(tmp_path: Path) -> None:
    proc = run("inspect", "--list", "extra", cwd=tmp_path)
    assert_user_error(proc, "--list lists every robot and takes no robot ('extra')")


def test_a_urdf_with_two_links_of_one_name_is_refused_naming_it(tmp_path: Path) -> None:
    from vffnull.model.robot import load_robot

    text = (ROOT / "robots" / "planar_4dof.urdf").read_text()
    twice = text.replace('<link name="link2">', '<link name="link1">', 1)
    assert twice != text
    urdf = tmp_path / "twice.urdf"
    urdf.write_text(twice)
    with pytest.raises(ModelError, match=r"two <link> elements are named 'link1'"):
        load_robot(urdf, "ee", "xy")


def test_a_run_stopped_at_its_first_tick_says_why_it_has_no_figures(tmp_path: Path) -> None:
    case = write_case1(tmp_path)
    text = case.read_text().replace("position = [3.2, 1.8]", "position = [1e308, 1.8]")
    case.write_text(text)
    proc = run("run", str(case), "--out", "o", "--duration", "0.05", "--quiet", cwd=tmp_path)
    assert proc.returncode == 3, proc.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["status"] == "diverged"
    for key in ("figures_error", "replay_error"):
        assert "not drawn: the run logged 0 sample(s) (it stopped at t = 0.0000 s)" in summary[key]
    assert sorted(summary["files"]) == ["summary.json", "timeseries.npz"]
    # beside the run's own failure, the figures' absence is a warning, not an error
    assert "vffnull: warning: figures: not drawn" in proc.stderr
    assert "vffnull: error:" not in proc.stderr


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["run", "sweep_case1"], "this is a sweep file"),
        (["demo", "--out", ""], "--out '': the folder name is empty"),
        (["bench", "--calls", "99999999999999"], "--calls must be in [1, 1,000,000]"),
        (["survey", "--robots", "panda", "--duration", "inf"], "--duration must be a finite"),
        (["survey", "--robots", ",,"], "--robots ',,': no robot given"),
        (["inspect", "planar_4dof", "--tip", "ee", "--lock", "joint3=nan"], "a locked value is"),
    ],
)
def test_more_command_line_mistakes_are_one_line(
    tmp_path: Path, args: list[str], fragment: str
) -> None:
    """Found by a hostile-input session: each refused in one line, exit 2, before any work."""
    assert_user_error(run(*args, cwd=tmp_path, timeout=120), fragment)
    assert not list(tmp_path.iterdir())  # (nothing written: demo --out '' wrote into cwd)


def test_inspect_refuses_lock_and_task_mistakes(capsys) -> None:  # type: ignore[no-untyped-def]
    from vffnull.app.cli import main

    cases = [
        (["--task", ""], "--task '' is empty"),
        (["--lock", "panda_finger_joint1=0.01", "--lock", "panda_finger_joint1=0.02"],
         "--lock panda_finger_joint1: given twice (0.01 and 0.02)"),
        (["--lock", "panda_joint8=0"], "'panda_joint8': it is a fixed joint in the URDF"),
    ]  # fmt: skip
    for extra, fragment in cases:
        assert main(["inspect", "panda", "--tip", "panda_hand", *extra]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and fragment in err[0], err
