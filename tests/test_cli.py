"""The command line end to end: inspect, run (each shipped scenario, short), errors, demo."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vffnull.app.cli import main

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
