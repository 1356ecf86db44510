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
    # (a reference far away and gains no check allows: the torque overflows at the second
    # tick, which is the first the run cannot keep)
    case = write_case1(tmp_path)
    text = case.read_text().replace("position = [3.2, 1.8]", "position = [9e5, 1.8]")
    case.write_text(text)
    unchecked = ["controller.check_gains=false", "controller.Ks=1e12", "controller.Kp=1e12"]
    sets = [a for x in unchecked for a in ("--set", x)]
    proc = run("run", str(case), "--out", "o", "--duration", "0.05", "--quiet", *sets, cwd=tmp_path)
    assert proc.returncode == 3, proc.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["status"] == "diverged"
    for key in ("figures_error", "replay_error"):
        assert "not drawn: the run logged 1 sample(s) (it stopped at t = 0.0010 s)" in summary[key]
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
        (
            ["survey", "--robots", "panda", "--duration", "-1"],
            "argument --duration: expected a number of seconds > 0",
        ),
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


@pytest.mark.parametrize(
    "text", ["1_0", "٠.٢", "inf", "0x10", "1e", "", "1e400", "1e-400", "-1", "0"]
)
def test_duration_takes_plain_decimal_numbers_only(text: str) -> None:
    """Python's float() reads '1_0' as 10 and other scripts' digits as numbers: a mistyped
    --duration is refused instead, naming the option; plain numbers pass."""
    import argparse

    from vffnull.app.parser import seconds

    with pytest.raises(argparse.ArgumentTypeError, match="expected a number of seconds"):
        seconds(text)
    assert [seconds(x) for x in ("2", "0.5", ".5", "1e-1", "+3", "2.")] == [2, 0.5, 0.5, 0.1, 3, 2]


def test_more_command_line_mistakes_are_one_line_errors(tmp_path: Path) -> None:
    """An empty scenario name, a key given twice in the file and the root as --out are each
    one line naming what is wrong; --duration 1_0 names the option."""
    assert_user_error(run("run", "", cwd=tmp_path), "the scenario's name is empty")
    twice = tmp_path / "twice.toml"
    twice.write_text('name = "a"\nname = "b"\n', encoding="utf-8")
    assert_user_error(run("run", str(twice), cwd=tmp_path), "line 2", "a key given twice")
    assert_user_error(
        run("run", "paper_case1", "--out", "/", cwd=tmp_path), "--out /: is the file system's root"
    )
    assert_user_error(
        run("run", "paper_case1", "--duration", "1_0", cwd=tmp_path),
        "argument --duration: expected a number of seconds",
    )
    assert not (tmp_path / "out").exists()


def test_a_duration_off_the_control_period_is_said(caplog: pytest.LogCaptureFixture) -> None:
    """A duration that is not a whole number of control periods runs to the nearest tick; a
    warning says so (a duration of 0.0015 s at 1 kHz simulates to 0.002 s)."""
    from vffnull.scenario import load_scenario

    with caplog.at_level("WARNING", logger="vffnull.scenario"):
        s = load_scenario(ROOT / "scenarios" / "paper_case1.toml", ["duration=0.0015"])
    assert s.duration == 0.0015
    assert any(
        "duration = 0.0015 s is not a whole number of control periods (0.001 s" in r.message
        and "simulates 2 of them, to t = 0.002 s" in r.message
        for r in caplog.records
    ), caplog.text
    caplog.clear()
    with caplog.at_level("WARNING", logger="vffnull.scenario"):
        load_scenario(ROOT / "scenarios" / "paper_case1.toml", ["duration=0.3"])
    assert "whole number" not in caplog.text


def test_package_dirs_are_checked_and_kept_absolute(tmp_path: Path) -> None:
    """inspect and survey refuse a --package-dir that is no folder, as run does, and keep the
    folders absolute (a survey row's scenario then reruns from any folder)."""
    from vffnull.errors import VffnullError
    from vffnull.scenario.checks import package_folders

    (tmp_path / "ws").mkdir()
    (tmp_path / "file.txt").write_text("x")
    assert package_folders([str(tmp_path / "ws")]) == ((tmp_path / "ws").resolve(),)
    with pytest.raises(VffnullError, match=r"--package-dir '.*nope': no such folder"):
        package_folders([str(tmp_path / "nope")])
    with pytest.raises(VffnullError, match=r"--package-dir '.*file.txt': is not a folder"):
        package_folders([str(tmp_path / "file.txt")])
    assert_user_error(
        run("inspect", "panda", "--package-dir", "nope", cwd=tmp_path), "--package-dir 'nope'"
    )
    assert_user_error(
        run("survey", "--robots", "panda", "--package-dir", "nope", cwd=tmp_path),
        "--package-dir 'nope': no such folder",
    )
