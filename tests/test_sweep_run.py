"""Sweeps on the local pool: a row is the single run to the last bit, a failing run in the middle
(exit 4, the others complete), sweep.csv and sweep.json, resume, and the folder's safety."""

from __future__ import annotations

import csv
import hashlib
import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vffnull.app.cli import main
from vffnull.app.sweep import (
    EXIT_NOT_OK,
    RunResult,
    RunTask,
    SweepError,
    SweepFolder,
    SweepOutcome,
    execute,
    expand,
    load_run,
    load_sweep,
    run_sweep,
)

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = (ROOT / "scenarios" / "paper_case1.toml").resolve()
TIMING = {"wall_time_s", "assembly_wall_s", "first_tick_wall_s", "real_time_factor"}
# run 0001 fails: its external force cannot be evaluated at the plant's RK4 stage t = 0.5 ms,
# between two control ticks (the load-time check evaluates it at the ticks only)
SWEEP = """
scenario = "paper_case1"
duration = 0.3
[grid]
"external_force.force" = [[0.0, 0, 0], ["1/(t - 0.0005)", 0, 0], [0.5, 0, 0]]
[random]
samples = 1
seed = 2
"robot.q0" = { normal = [[0.785, 0, -1.571, 0], 0.01] }
"""


class Done:
    """The module's sweep: its file, its folder and what it did."""

    def __init__(self, sweep: Path, out: Path, outcome: SweepOutcome) -> None:
        self.sweep, self.out, self.outcome = sweep, out, outcome


@pytest.fixture(scope="module")
def done(tmp_path_factory: pytest.TempPathFactory) -> Done:
    folder = tmp_path_factory.mktemp("sweep")
    sweep = folder / "sweep.toml"
    sweep.write_text(SWEEP)
    out = folder / "out"
    return Done(sweep, out, run_sweep(sweep, out, workers=2, stream=None))


def _numbers(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in summary.items() if k not in TIMING}


def test_a_failing_run_does_not_stop_the_sweep(done: Done) -> None:
    outcome = done.outcome
    assert outcome.code == EXIT_NOT_OK
    assert [r["status"] for r in outcome.rows] == ["ok", "failed", "ok"]
    bad = outcome.rows[1]
    assert "division by zero" in bad["summary"]["error"]
    for run in ("0000", "0001", "0002"):
        files = {p.name for p in (done.out / "runs" / run).iterdir()}
        # no figures, no replay unless asked
        assert files == {"run.json", "summary.json", "timeseries.npz"}
    summary = json.loads((done.out / "runs" / "0001" / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["error"] == bad["summary"]["error"]
    assert not [p for p in (done.out / "runs").iterdir() if p.name.startswith(".")]


def test_a_row_is_the_single_run_to_the_last_bit(done: Done, tmp_path: Path) -> None:
    for row in (done.outcome.rows[2], done.outcome.rows[1]):
        single = tmp_path / row["run"]
        sets = [a for s in row["set"] for a in ("--set", s)]
        args = ["run", str(SCENARIO), *sets, "--duration", "0.3", "--out", str(single)]
        code = main([*args, "--no-plots", "--no-replay", "--quiet"])
        assert code == (0 if row["status"] == "ok" else 3)
        one = json.loads((single / "summary.json").read_text())
        swept = json.loads((done.out / "runs" / row["run"] / "summary.json").read_text())
        assert _numbers(swept) == _numbers(one)
        with (
            np.load(single / "timeseries.npz") as a,
            np.load(done.out / "runs" / row["run"] / "timeseries.npz") as b,
        ):
            assert sorted(a.files) == sorted(b.files)
            for name in a.files:
                np.testing.assert_array_equal(a[name], b[name], err_msg=name)  # NaN == NaN
        # the row holds the summary's numbers
        shared = [k for k in row["summary"] if k in one and k not in TIMING]
        assert {k: row["summary"][k] for k in shared} == {k: one[k] for k in shared}
        assert len(shared) > 20


def test_sweep_csv(done: Done) -> None:
    with (done.out / "sweep.csv").open() as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[:4] == ["run", "status", "external_force.force", "robot.q0"]
    summary = json.loads((done.out / "runs" / "0000" / "summary.json").read_text())
    scalars = [k for k, v in summary.items() if k != "status" and not isinstance(v, list | dict)]
    links = [f"min_clearance_per_link_m.{k}" for k in summary["min_clearance_per_link_m"]]
    assert set(header[4:]) == set(scalars) | set(links)
    assert len(rows) == 4
    table = [dict(zip(header, r, strict=True)) for r in rows[1:]]
    assert [r["run"] for r in table] == ["0000", "0001", "0002"]
    assert [r["status"] for r in table] == ["ok", "failed", "ok"]
    forces = [json.loads(r["external_force.force"]) for r in table]
    assert forces == [[0.0, 0, 0], ["1/(t - 0.0005)", 0, 0], [0.5, 0, 0]]
    q0 = done.outcome.rows[0]["values"]["robot.q0"]
    assert json.loads(table[0]["robot.q0"]) == q0
    for row, out in zip(table, done.outcome.rows, strict=True):
        s = json.loads((done.out / "runs" / row["run"] / "summary.json").read_text())
        for key in ("final_tracking_error_m", "min_clearance_m", "max_abs_field_torque_Nm"):
            assert float(row[key]) == s[key]  # shortest round-trip text: the same float
        assert row["max_tracking_error_after_settle_m"] == ""  # None: 0.3 s < settle time
        assert row["error"] == (s["error"] or "")
        assert out["summary"]["steps"] == s["steps"] == int(row["steps"])


def test_sweep_json(done: Done) -> None:
    data = json.loads((done.out / "sweep.json").read_text())
    spec = load_sweep(done.sweep)
    from vffnull.model.digest import compute_robot_digest

    robot = hashlib.sha256(compute_robot_digest(ROOT / "robots" / "planar_4dof.urdf").encode())
    expected = spec.as_dict() | {"robot_sha256": robot.hexdigest()}
    assert data["spec"] == json.loads(json.dumps(expected))
    assert data["keys"] == ["external_force.force", "robot.q0"]
    assert data["counts"] == {"ok": 2, "failed": 1}
    assert [r[0] for r in data["runs"]] == ["0000", "0001", "0002"]
    assert data["runs"][1][1][0] == 'external_force.force=["1/(t - 0.0005)", 0, 0]'
    assert [r["status"] for r in data["rows"]] == ["ok", "failed", "ok"]
    row = data["rows"][2]
    assert row["values"]["external_force.force"] == [0.5, 0, 0]
    assert row["set"] == data["runs"][2][1]
    summary = json.loads((done.out / "runs" / "0002" / "summary.json").read_text())
    assert row["summary"]["min_clearance_m"] == summary["min_clearance_m"]
    assert data["columns"][:4] == ["run", "status", "external_force.force", "robot.q0"]
    assert (done.out / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_resume_skips_the_runs_done(done: Done, tmp_path: Path) -> None:
    out = tmp_path / "copy"
    shutil.copytree(done.out, out)
    stamps = {p: p.stat().st_mtime_ns for p in out.glob("runs/*/summary.json")}
    shutil.rmtree(out / "runs" / "0002")
    series = out / "runs" / "0000" / "timeseries.npz"
    data = bytearray(series.read_bytes())
    data[len(data) // 2] ^= 0xFF  # same size, another SHA-256: not the file of the manifest
    series.write_bytes(bytes(data))
    again = run_sweep(done.sweep, out, workers=2, stream=None)
    assert again.skipped == 1
    assert again.code == EXIT_NOT_OK
    path = out / "runs" / "0001" / "summary.json"
    assert path.stat().st_mtime_ns == stamps[path]  # not run again
    for new, old in zip(again.rows, done.outcome.rows, strict=True):
        assert new["status"] == old["status"]
        assert _numbers(new["summary"]) == _numbers(old["summary"])
    assert (out / "runs" / "0002" / "summary.json").is_file()
    summary = json.loads((out / "runs" / "0000" / "summary.json").read_text())
    assert (
        hashlib.sha256(series.read_bytes()).hexdigest()
        == (summary["manifest"]["timeseries.npz"]["sha256"])
    )


def test_a_changed_spec_is_refused_unless_force(
    done: Done, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "copy"
    shutil.copytree(done.out, out)
    changed = tmp_path / "sweep.toml"
    changed.write_text(SWEEP.replace("[0.5, 0, 0]]", "[0.25, 0, 0]]"))
    assert main(["sweep", str(changed), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds another sweep (its grid differs)" in err[0]
    assert "--force" in err[0]
    record = json.loads((out / "sweep.json").read_text())
    assert record["spec"]["grid"]["external_force.force"][2] == [0.5, 0, 0]  # untouched
    replaced = run_sweep(changed, out, workers=1, force=True, stream=None)
    # runs 0000 and 0001 are the same runs: kept; 0002 changed: run again
    assert replaced.skipped == 2
    assert replaced.rows[2]["values"]["external_force.force"] == [0.25, 0, 0]
    run = json.loads((out / "runs" / "0002" / "run.json").read_text())
    assert run["set"][0] == "external_force.force=[0.25, 0, 0]"


def test_a_changed_scenario_file_is_a_changed_sweep(tmp_path: Path) -> None:
    scenario = tmp_path / "case.toml"
    text = SCENARIO.read_text()  # (its URDF, a bare name, is the shipped robot's)
    scenario.write_text(text)
    sweep = tmp_path / "s.toml"
    sweep.write_text('scenario = "case.toml"\nduration = 0.05\n[grid]\n"field.gamma" = [0.05]\n')
    out = tmp_path / "out"
    assert run_sweep(sweep, out, workers=1, stream=None).code == 0
    scenario.write_text(text + "\n# edited\n")
    with pytest.raises(SweepError, match="the scenario file has changed since"):
        run_sweep(sweep, out, workers=1, stream=None)


def test_an_edited_urdf_or_mesh_is_a_changed_sweep(tmp_path: Path) -> None:
    """The URDF beside the scenario, then a mesh file it names, edited after a sweep: a
    resume would mix runs of two robots, so it is refused unless ``force``, which reruns
    them all."""
    shutil.copy(ROOT / "robots" / "planar_4dof.urdf", tmp_path / "planar_4dof.urdf")
    (tmp_path / "case.toml").write_text(SCENARIO.read_text())
    sweep = tmp_path / "s.toml"
    sweep.write_text('scenario = "case.toml"\nduration = 0.05\n[grid]\n"field.gamma" = [0.05]\n')
    out = tmp_path / "out"
    assert run_sweep(sweep, out, workers=1, stream=None).code == 0
    assert run_sweep(sweep, out, workers=1, stream=None).skipped == 1  # (unchanged: resumed)
    urdf = tmp_path / "planar_4dof.urdf"
    urdf.write_text(urdf.read_text().replace('<mass value="1"/>', '<mass value="3"/>', 1))
    with pytest.raises(SweepError, match=r"the robot's files \(its URDF or meshes\) have changed"):
        run_sweep(sweep, out, workers=1, stream=None)
    assert run_sweep(sweep, out, workers=1, force=True, stream=None).skipped == 0
    # a mesh the URDF names: its bytes count too
    (tmp_path / "meshes").mkdir()
    mesh = tmp_path / "meshes" / "link1.stl"
    mesh.write_bytes(b"solid a\nendsolid a\n")
    text = urdf.read_text()
    visual = text.index("<geometry>", text.index('<visual name="link1_visual">'))
    end = text.index("</geometry>", visual)
    urdf.write_text(text[:visual] + '<geometry><mesh filename="meshes/link1.stl"/>' + text[end:])
    from vffnull.model.digest import compute_robot_digest

    before = compute_robot_digest(urdf)
    mesh.write_bytes(b"solid b\nendsolid b\n")
    assert compute_robot_digest(urdf) != before


def test_a_folder_that_is_not_a_sweep_is_refused(done: Done, tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(SweepError, match="not empty and holds no sweep"):
        run_sweep(done.sweep, tmp_path, stream=None)
    with pytest.raises(SweepError, match="not a folder"):
        run_sweep(done.sweep, tmp_path / "notes.txt", stream=None)
    assert main(["sweep", str(done.sweep), "--workers", "0", "--out", str(tmp_path / "x")]) == 2
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_a_worker_loads_its_robot_once() -> None:
    a = load_run(SCENARIO, ("field.gamma=0.1",), 0.1)
    b = load_run(SCENARIO, ("controller.Ks=5.0",), 0.1)
    assert a.robot is b.robot
    assert a.controller is not b.controller and b.scenario.controller.Ks == (5.0, 5.0)
    panda = load_run(ROOT / "scenarios" / "panda_sphere.toml", (), 0.1)
    assert panda.robot is not a.robot


def test_an_error_in_a_worker_is_a_failed_result(tmp_path: Path) -> None:
    result = execute(RunTask("0007", str(tmp_path / "gone.toml"), (), None))
    assert result.status == "failed" and result.summary_json is None and result.files == ()
    assert result.message is not None and "scenario file not found" in result.message


def test_one_sweep_at_a_time_in_a_folder(done: Done, tmp_path: Path) -> None:
    spec = load_sweep(done.sweep)
    folder = SweepFolder(tmp_path / "out", spec, expand(spec))
    with folder.locked(), pytest.raises(SweepError, match="another vffnull sweep is writing"):
        run_sweep(done.sweep, tmp_path / "out", workers=1, stream=None)


def test_a_run_folder_is_written_whole_or_not_at_all(done: Done, tmp_path: Path) -> None:
    out = tmp_path / "copy"
    shutil.copytree(done.out, out)
    spec = load_sweep(done.sweep)
    points = expand(spec)
    robot = json.loads((out / "sweep.json").read_text())["spec"]["robot_sha256"]
    folder = SweepFolder(out, spec, points, robot)
    before = sorted(p.name for p in (out / "runs" / "0002").iterdir())
    bad = RunResult("0002", "ok", None, "{}", (("summary.json", b"{}"), ("../escape", b"x")), 0.0)
    with pytest.raises(SweepError, match="a worker returned the path"):
        folder.store(points[2], bad)
    assert sorted(p.name for p in (out / "runs" / "0002").iterdir()) == before
    assert not [p for p in (out / "runs").iterdir() if p.name.startswith(".")]
    assert not (out / "escape").exists() and not (out / "runs" / "escape").exists()
    assert folder.completed(points[2]) is not None


THREE = 'scenario = "paper_case1"\nduration = 0.05\n[grid]\n"field.gamma" = [0.02, 0.05, 0.1]\n'


def test_a_run_that_cannot_be_written_stops_the_sweep_in_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A full disk while run 0001 is written: one error line (exit 2) naming the run and the
    reason, sweep.csv and sweep.json written for the run done before, which a rerun keeps."""
    import errno

    sweep = tmp_path / "s.toml"
    sweep.write_text(THREE)
    out = tmp_path / "out"
    store = SweepFolder._store

    def full(self: SweepFolder, point: Any, *args: Any) -> None:
        if point.run_id == "0001":
            raise OSError(errno.ENOSPC, "No space left on device", str(self.runs / "0001"))
        store(self, point, *args)

    monkeypatch.setattr(SweepFolder, "_store", full)
    assert main(["sweep", str(sweep), "--out", str(out), "--workers", "1", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0], err
    assert "run 0001 could not be written" in err[0] and "no space left on the device" in err[0]
    with (out / "sweep.csv").open() as fh:
        statuses = [row["status"] for row in csv.DictReader(fh)]
    assert statuses[0] == "ok" and statuses[1] == "pending"
    monkeypatch.setattr(SweepFolder, "_store", store)
    again = run_sweep(sweep, out, workers=1, stream=None)
    assert again.code == 0 and again.skipped >= 1


def test_a_runs_entry_that_is_a_file_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep = tmp_path / "s.toml"
    sweep.write_text(THREE)
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "runs").write_text("not a folder")
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "the sweep's files cannot be written there" in err[0], err
    assert (tmp_path / "out" / "runs").read_text() == "not a folder"


def test_a_figure_that_cannot_be_drawn_is_a_warning(tmp_path: Path) -> None:
    """eta0 of 1.7e308, which the scenario accepts: matplotlib cannot place it; the sweep ends
    as its runs did, with its tables, and says so."""
    import io

    sweep = tmp_path / "s.toml"
    sweep.write_text(
        'scenario = "paper_case1"\nduration = 0.01\n[grid]\n"field.eta0" = [0.8, 1.7e308]\n'
    )
    stream = io.StringIO()
    outcome = run_sweep(sweep, tmp_path / "out", workers=1, stream=stream)
    assert outcome.code == 0 and (tmp_path / "out" / "sweep.csv").is_file()
    assert "vffnull: warning: sweep.png could not be drawn" in stream.getvalue()


def test_asking_for_figures_on_a_resumed_sweep_says_what_it_keeps(tmp_path: Path) -> None:
    import io

    sweep = tmp_path / "s.toml"
    sweep.write_text(THREE)
    out = tmp_path / "out"
    assert run_sweep(sweep, out, workers=1, stream=None).code == 0
    stream = io.StringIO()
    again = run_sweep(sweep, out, workers=1, plots=True, stream=stream)
    assert again.skipped == 3
    assert "vffnull: note: 3 run(s) done before have no figures and are kept" in stream.getvalue()
