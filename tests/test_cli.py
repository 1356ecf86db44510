"""The command line end to end: inspect, run (each shipped scenario, short), errors, demo."""

from __future__ import annotations

import json
import re
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vffnull.app.cli import main
from vffnull.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
SUMMARY_KEYS = {
    "scenario",
    "robot",
    "nq",
    "nv",
    "task_dim",
    "duration_s",
    "steps",
    "status",
    "final_tracking_error_m",
    "max_tracking_error_after_settle_m",
    "rms_tracking_error_m",
    "min_clearance_m",
    "min_clearance_per_link_m",
    "max_abs_torque_Nm",
    "max_abs_field_torque_Nm",
    "max_task_leakage",
    "wall_time_s",
    "real_time_factor",
}
SERIES_KEYS = {
    "t",
    "q",
    "v",
    "tau",
    "tau_e",
    "x",
    "x_ref",
    "clearance",
    "link_names",
    "obstacle_position",
}


def _vffnull(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "vffnull.app.cli", *args],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )


def test_python_m_vffnull_is_the_command(tmp_path: Path) -> None:
    """``python -m vffnull`` is ``vffnull``: its usage, and a user mistake's one line, exit 2."""
    ok = subprocess.run(
        [sys.executable, "-m", "vffnull", "--help"], capture_output=True, text=True, check=False
    )
    assert ok.returncode == 0 and ok.stdout.startswith("usage: vffnull ")
    bad = subprocess.run(
        [sys.executable, "-m", "vffnull", "run", "no_such_scenario"],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
    )
    assert bad.returncode == 2
    assert "vffnull: error: no_such_scenario: scenario file not found" in bad.stderr
    assert "Traceback" not in bad.stderr


@pytest.mark.parametrize(
    ("source", "tip", "task", "expected"),
    [
        (str(ROOT / "robots" / "planar_4dof.urdf"), "ee", "xy", ["joint4", "r = n - m = 2"]),
        ("panda", "panda_hand", "xyz", ["panda_joint7", "panda_finger_joint1", "r = n - m = 4"]),
        (str(ROOT / "tests" / "data" / "spatial_chain.urdf"), "tool", "xyz", ["continuous"]),
    ],
)
def test_inspect(
    source: str, tip: str, task: str, expected: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["inspect", source, "--tip", tip, "--task", task]) == 0
    out = capsys.readouterr().out
    for text in expected:
        assert text in out, f"{text!r} missing from the inspection:\n{out}"


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["inspect", "no_such_file.urdf", "--tip", "ee"], "no such URDF file"),
        (["inspect", "pand", "--tip", "x"], "panda"),
        (["inspect", str(ROOT / "robots" / "planar_4dof.urdf"), "--tip", "nope"], "frames"),
        (
            ["inspect", str(ROOT / "robots" / "planar_4dof.urdf"), "--tip", "ee", "--task", "xw"],
            "unknown component",
        ),
        (["run", "missing.toml"], "missing.toml"),
        (["run", str(SCENARIOS / "paper_case1.toml"), "--set", "field.nope=1"], "field.nope"),
        (["run", str(SCENARIOS / "paper_case1.toml"), "--set", "robot.q0=[0, 0, 0]"], "robot.q0"),
        (["run", str(SCENARIOS / "paper_case1.toml"), "--set", "robot.q0=[0, 0, 4, 0]"], "limits"),
        (
            ["run", str(SCENARIOS / "paper_case1.toml"), "--set", "controller.Kv=[1, 2]"],
            "controller.Kv",
        ),
        (
            ["run", str(SCENARIOS / "paper_case1.toml"), "--set", 'robot.tip="nope"'],
            "robot.tip: ",
        ),
        (
            ["run", str(SCENARIOS / "panda_sphere.toml"), "--set", "robot.locked={nope = 0.0}"],
            "robot.locked: ",
        ),
        (
            ["run", str(SCENARIOS / "panda_sphere.toml"), "--set", 'field.meshes="hull"'],
            "field.meshes",
        ),
    ],
)
def test_user_errors_exit_2_without_traceback(args: list[str], fragment: str) -> None:
    proc = _vffnull(*args)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert lines[-1].startswith("vffnull: error:"), proc.stderr
    assert fragment in proc.stderr


@pytest.mark.parametrize(
    ("name", "duration", "checks"),
    [
        ("paper_case1", "2.0", {"nq": 4, "nv": 4, "task_dim": 2}),
        ("paper_case2", "1.0", {"nq": 4, "nv": 4, "task_dim": 2}),
        ("panda_sphere", "0.5", {"nq": 7, "nv": 7, "task_dim": 3}),
    ],
)
def test_run_shipped_scenarios(name: str, duration: str, checks: dict, tmp_path: Path) -> None:
    out = tmp_path / name
    proc = _vffnull(
        "run",
        str(SCENARIOS / f"{name}.toml"),
        "--out",
        str(out),
        "--duration",
        duration,
        "--no-replay",
        "--quiet",
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) >= SUMMARY_KEYS
    assert summary["status"] == "ok"
    for key, value in checks.items():
        assert summary[key] == value
    assert summary["steps"] == round(float(duration) * 1000) + 1
    assert summary["max_task_leakage"] < 1e-9
    assert summary["min_clearance_m"] > 0
    series = np.load(out / "timeseries.npz")
    assert set(series.files) >= SERIES_KEYS
    assert series["clearance"].shape == (len(series["t"]), len(series["link_names"]))
    assert series["obstacle_position"].shape[1:] == (1, 3)
    figures = {p.name for p in (out / "figures").glob("*.png")}
    assert {
        "tracking_error.png",
        "joint_angles.png",
        "field_torque.png",
        "clearance.png",
    } <= figures


def test_absurd_gains_diverge_with_partial_series(tmp_path: Path) -> None:
    out = tmp_path / "blowup"
    proc = _vffnull(
        "run",
        str(SCENARIOS / "paper_case1.toml"),
        "--out",
        str(out),
        "--duration",
        "1.0",
        "--set",
        "controller.Kp=1e12",
        "--set",
        "controller.Ks=1e9",
        "--set",
        "controller.check_gains=false",
        "--no-replay",
        "--quiet",
        "--no-plots",
    )
    assert proc.returncode == 3, proc.stderr
    assert "diverged" in proc.stderr and "t = " in proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged"
    assert "t = " in summary["error"]
    series = np.load(out / "timeseries.npz")
    assert 0 < len(series["t"]) < 101


def test_set_overrides_reach_the_run(tmp_path: Path) -> None:
    out = tmp_path / "nofield"
    proc = _vffnull(
        "run",
        str(SCENARIOS / "paper_case1.toml"),
        "--out",
        str(out),
        "--duration",
        "0.2",
        "--set",
        "field.enabled=false",
        "--no-replay",
        "--no-plots",
        "--quiet",
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["field_enabled"] is False
    assert summary["max_abs_field_torque_Nm"] == 0.0


def _not_json(value: str) -> None:
    raise AssertionError(f"summary.json holds {value}: not strict JSON")


def _readme_summary_keys() -> dict[str, str]:
    """The README's table of summary keys: key -> its "null when" column."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("The keys of `summary.json`", 1)[1].split("\n\n", 2)[1]
    keys = {}
    for row in section.splitlines()[2:]:
        cells = [c.strip() for c in row.strip("|").split("|")]
        for key in re.findall(r"`([a-zA-Z_]+)`", cells[0]):
            keys[key] = cells[3]
    return keys


def test_readme_lists_every_summary_key_and_when_it_is_null(tmp_path: Path) -> None:
    documented = _readme_summary_keys()
    for extra in ([], ["--set", "obstacles=[]"]):
        out = tmp_path / f"run{len(extra)}"
        proc = _vffnull(
            "run", str(SCENARIOS / "paper_case1.toml"), "--out", str(out), "--duration", "0.5",
            "--no-replay", "--no-plots", "--quiet", *extra,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stderr
        summary = json.loads((out / "summary.json").read_text(), parse_constant=_not_json)
        assert set(summary) == set(documented), set(summary) ^ set(documented)
        for key, value in summary.items():
            if documented[key].startswith("never"):
                assert value is not None, key
        assert summary["max_tracking_error_after_settle_m"] is None  # 0.5 s < settle_time
    assert summary["min_clearance_m"] is None  # no obstacle in the last run


# --- package folders: --package-dir and robot.package_dirs -----------------------------------


def _mesh_case(tmp_path: Path, package_dirs: str | None = None) -> Path:
    """paper_case1 on a copy of the planar arm whose link1 is drawn by the mesh
    package://pkg/meshes/link1.stl, which lives in tmp_path/share/; returns the scenario."""
    mesh = tmp_path / "share" / "pkg" / "meshes" / "link1.stl"
    mesh.parent.mkdir(parents=True)
    triangle = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0)
    mesh.write_bytes(b"\0" * 80 + struct.pack("<I", 1) + triangle)
    urdf = (ROOT / "robots" / "planar_4dof.urdf").read_text(encoding="utf-8")
    visual = urdf.index("<geometry>", urdf.index('<visual name="link1_visual">'))
    end = urdf.index("</geometry>", visual)
    urdf = (
        urdf[:visual] + '<geometry><mesh filename="package://pkg/meshes/link1.stl"/>' + urdf[end:]
    )
    (tmp_path / "robot").mkdir()
    (tmp_path / "robot" / "arm.urdf").write_text(urdf, encoding="utf-8")
    text = (SCENARIOS / "paper_case1.toml").read_text(encoding="utf-8")
    assert text.count('urdf = "planar_4dof.urdf"') == 1
    own = 'urdf = "../robot/arm.urdf"'
    if package_dirs is not None:
        own += f"\npackage_dirs = {package_dirs}"
    (tmp_path / "scenario").mkdir()
    scenario = tmp_path / "scenario" / "case.toml"
    scenario.write_text(text.replace('urdf = "planar_4dof.urdf"', own), encoding="utf-8")
    return scenario


def _run(scenario: Path, out: Path, *extra: str) -> int:
    args = ["run", str(scenario), "--out", str(out), "--duration", "0.05", "--no-plots"]
    return main([*args, "--no-replay", "--quiet", *extra])


def test_run_takes_package_folders(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    caplog: pytest.LogCaptureFixture,
) -> None:
    scenario = _mesh_case(tmp_path)
    # a visual mesh not found: the run goes on, drawn without it, and one warning says so
    assert _run(scenario, tmp_path / "out0") == 0
    err = caplog.text  # (the command's warning; in this process pytest's log capture takes it)
    caplog.clear()
    assert "1 visual mesh(es) not found (link 'link1': 'package://pkg/meshes/link1.stl'" in err
    assert "pass --package-dir (robot.package_dirs in a scenario)" in err
    folders = err.split("searched in: ")[1].split(")")[0].split(", ")
    assert len(folders) == len(set(folders)) and str(tmp_path / "robot") in folders
    # a folder one level too high: searched first, once, and not enough
    assert _run(scenario, tmp_path / "out1", "--package-dir", str(tmp_path)) == 0
    folders = caplog.text.split("searched in: ")[1].split(")")[0].split(", ")
    caplog.clear()
    assert folders[0] == str(tmp_path) and len(folders) == len(set(folders))
    # --package-dir is repeatable and relative to the current folder: the mesh is found
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out2"
    assert _run(scenario, out, "--package-dir", "robot", "--package-dir", "share") == 0
    assert "not found" not in caplog.text
    assert json.loads((out / "summary.json").read_text())["status"] == "ok"
    assert _run(scenario, tmp_path / "out3", "--package-dir", "nope") == 2
    assert f"--package-dir 'nope': no such folder (resolved to '{tmp_path / 'nope'}')" in (
        capsys.readouterr().err
    )


def test_scenario_package_dirs_are_relative_to_the_scenario(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = _mesh_case(tmp_path, '["../share"]')
    assert _run(scenario, tmp_path / "out") == 0
    loaded = load_scenario(scenario)
    assert loaded.robot.package_dirs == (tmp_path / "share",)
    assert loaded.raw["robot"]["package_dirs"] == ["../share"]
    # --package-dir folders come first, absolute
    first = loaded.with_package_dirs([tmp_path / "robot"])
    assert first.robot.package_dirs == (tmp_path / "robot", tmp_path / "share")
    assert first.raw["robot"]["package_dirs"] == [str(tmp_path / "robot"), str(tmp_path / "share")]
    assert loaded.raw["robot"]["package_dirs"] == ["../share"]
    for value, message in [
        ('["../nope"]', "robot.package_dirs[0]: folder not found: '../nope' (resolved against"),
        ('"../share"', "robot.package_dirs: expected an array of folder names"),
    ]:
        sub = tmp_path / f"case{len(value)}"
        sub.mkdir()
        assert _run(_mesh_case(sub, value), sub / "out") == 2
        assert message in capsys.readouterr().err


def test_sweep_takes_package_folders(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], caplog: pytest.LogCaptureFixture
) -> None:
    _mesh_case(tmp_path)
    sweep = tmp_path / "scenario" / "sweep.toml"
    sweep.write_text('scenario = "case.toml"\nduration = 0.05\n[grid]\n"field.gamma" = [0.05]\n')
    out = tmp_path / "sweep"
    args = ["sweep", str(sweep), "--out", str(out), "--workers", "1", "--quiet"]
    assert main(args) == 0
    assert "visual mesh(es) not found (link 'link1'" in caplog.text
    caplog.clear()
    assert (
        main([*args, "--out", str(tmp_path / "sweep2"), "--package-dir", str(tmp_path / "share")])
        == 0
    )
    assert "1 ok" in capsys.readouterr().out and "not found" not in caplog.text


def test_inspect_without_tip_takes_the_longest_moving_chain(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # baxter's last link is a sonar ring fixed to the base
    assert main(["inspect", "baxter"]) == 0
    assert "tip frame 'r_gripper_l_finger_tip', task 'xyz': m = 3, n = 8 joints" in (
        capsys.readouterr().out
    )


def test_duration_is_the_key_it_overrides(tmp_path: Path) -> None:
    """``--duration 0.5`` is ``--set duration=0.5``: an expression that fails after 1 s is
    checked over the shortened run only (the file's 10 s were checked before)."""
    text = (SCENARIOS / "paper_case1.toml").read_text(encoding="utf-8")
    text = text.replace('"2.1 - sin(t - 1)"', '"2.1 - sqrt(1 - t)"')
    assert "sqrt(1 - t)" in text
    scenario = tmp_path / "case.toml"
    scenario.write_text(text, encoding="utf-8")
    args = ["run", str(scenario), "--out", str(tmp_path / "o"), "--no-plots", "--no-replay"]
    refused = _vffnull(*args, "--quiet")
    assert refused.returncode == 2 and "cannot be evaluated at t = 1.0" in refused.stderr
    ok = _vffnull(*args, "--quiet", "--duration", "0.5")
    assert ok.returncode == 0, ok.stderr
