"""vffnull survey: the arm chains, one robot's row, failing robots, Ctrl-C; and the summary's
null-space share of the field's force on a case whose answer is known."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from vffnull.app.cli import main
from vffnull.app.interrupts import Interrupts
from vffnull.app.summary import compute_null_space_share
from vffnull.app.survey import SurveyOptions, compute_arm_chains, run_survey
from vffnull.app.survey.command import compute_chains
from vffnull.dynamics.terms import TermsComputer
from vffnull.model.robot import load_robot

ROOT = Path(__file__).resolve().parent.parent

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _planar() -> tuple:
    robot = load_robot("planar_4dof", "ee", "xy")
    computer = TermsComputer(robot)
    terms = computer.compute(robot.configuration([0.785, 0.0, -1.571, 0.0]), np.zeros(4))
    return robot, computer.data, terms


def test_share_zero_along_the_task_at_the_tip() -> None:
    _, _, t = _planar()
    # the task holds the tip in x and y: the null space cannot move it along either
    for f in ([1.0, 0.0, 0.0], [0.3, -2.0, 0.0]):
        share = compute_null_space_share(t.Minv, t.J, t.J_tip, np.array(f))
        assert share is not None and share < 1e-12
    # a force the joints cannot feel (normal to the plane) has no share
    assert compute_null_space_share(t.Minv, t.J, t.J_tip, np.array([0.0, 0.0, 1.0])) is None


def test_share_high_sideways_at_a_middle_link() -> None:
    robot, data, t = _planar()
    a, b = data.oMi[2].translation, data.oMi[3].translation
    along = (b - a) / np.linalg.norm(b - a)
    local = data.oMi[2].actInv((a + b) / 2)
    Jp = pin.getFrameJacobian(robot.model, data, 2, pin.SE3(np.eye(3), local), _LWA)[:3]
    side = compute_null_space_share(t.Minv, t.J, Jp, np.cross([0.0, 0.0, 1.0], along))
    assert side is not None and 0.8 < side <= 1.0
    # and it is the ratio of the accelerations along f, in [0, 1], scale-free in f
    f = 7.0 * np.cross([0.0, 0.0, 1.0], along)
    tau = Jp.T @ f
    null = t.Minv - t.Minv @ t.J.T @ np.linalg.inv(t.J @ t.Minv @ t.J.T) @ t.J @ t.Minv
    assert compute_null_space_share(t.Minv, t.J, Jp, f) == pytest.approx(
        (tau @ null @ tau) / (tau @ t.Minv @ tau), rel=1e-12
    )


def test_arm_chains_of_robots() -> None:
    (panda,) = compute_arm_chains("panda")
    assert panda.tip == "panda_hand_tcp" and panda.n == 7 and panda.label == "panda"
    left, right = compute_arm_chains("talos_reduced")
    assert left.joints[:2] == ("torso_1_joint", "torso_2_joint") and left.n == 9
    assert right.label == f"talos_reduced:{right.tip}"
    assert compute_arm_chains("allegro_left_hand") == []  # fingers only
    assert compute_arm_chains("solo12") == []  # legs only


def test_a_failing_robot_gets_a_row() -> None:
    chains, rows = compute_chains(["panda", "no_such_robot", "panda:no_such_frame"])
    assert [c.label for c in chains] == ["panda", "panda:no_such_frame"]
    (row,) = rows
    assert row.robot == "no_such_robot" and row.status == "error"
    assert "example-robot-data ships no robot named 'no_such_robot'" in row.reason
    (bad,), interrupted = run_survey(chains[1:], SurveyOptions(duration=0.1), Interrupts())
    assert not interrupted and bad.status == "error" and bad.n is None
    assert "no frame named 'no_such_frame'" in bad.reason


def test_survey_panda(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["survey", "--robots", "panda", "--duration", "2", "--out", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    assert out.startswith("| robot | n | r | status | tip error [m] | clearance on [m] |")
    data = json.loads((tmp_path / "survey.json").read_text())
    assert data["meshes"] == "convex_hull" and data["duration_s"] == 2.0
    (row,) = data["rows"]
    assert (row["robot"], row["n"], row["r"], row["status"]) == ("panda", 7, 4, "ok")
    assert row["tip_error_m"] < 1e-3
    assert row["clearance_off_m"] < -0.05  # the sphere cuts the arm without the field
    assert row["clearance_on_m"] > 0.0 > row["clearance_off_m"]  # and misses it with it
    assert row["reason"] == "" and 0.0 < row["share"] <= 1.0
    assert (tmp_path / "survey.md").read_text() == out.rstrip("\n")
    # the row's scenario, read back, is the row's run
    import vffnull
    from vffnull.scenario import scenario_from_dict

    again = scenario_from_dict(row["scenario"], base_dir=tmp_path, source="<row>")
    summary = vffnull.run_scenario(again, plots=False, replay=False).summary
    assert summary["min_clearance_m"] == row["clearance_on_m"]
    assert summary["max_tracking_error_after_settle_m"] == row["tip_error_m"]


class _StopAt(Interrupts):
    """A SIGINT that arrives after ``ticks`` control ticks."""

    def __init__(self, ticks: int) -> None:
        super().__init__()
        self.left = ticks

    def check(self, info: object = None) -> None:
        self.left -= 1
        if self.left == 0:
            self.received.append(2)
            raise KeyboardInterrupt


def test_ctrl_c_keeps_the_rows_done() -> None:
    chains, _ = compute_chains(["panda", "panda:panda_link8"])
    # 2 runs of 300 ticks for the first chain; the signal comes in the second's first run
    rows, interrupted = run_survey(chains, SurveyOptions(duration=0.3), _StopAt(700))
    assert interrupted and [r.robot for r in rows] == ["panda"]


def test_a_named_robot_without_an_arm_chain_gets_a_row() -> None:
    """One of several named robots with no arm chain (legs only) is a row saying so, not left
    out; the survey of every robot of example-robot-data leaves such robots out."""
    chains, rows = compute_chains(["panda", "solo12"])
    assert [c.label for c in chains] == ["panda"]
    (row,) = rows
    assert row.robot == "solo12" and row.status == "error" and "no arm chain" in row.reason
    assert compute_chains(["panda", "solo12"], named=False)[1] == []


def test_relative_urdf_paths_are_shown_and_seeded_alike(tmp_path: Path, monkeypatch) -> None:
    """A URDF named by a relative path keeps its path in the table (it lost its folders), and
    the same file typed as two paths draws the same q0 (the seed was the text typed)."""
    import shutil

    from vffnull.app.survey.case import compute_survey_case
    from vffnull.app.survey.table import _cell

    (tmp_path / "a" / "urdf").mkdir(parents=True)
    shutil.copy(
        ROOT / "tests" / "data" / "spatial_chain.urdf", tmp_path / "a" / "urdf" / "arm.urdf"
    )
    monkeypatch.chdir(tmp_path)
    (near,) = compute_arm_chains("a/urdf/arm.urdf")
    (far,) = compute_arm_chains(str(tmp_path / "a" / "urdf" / "arm.urdf"))
    assert _cell(near.label) == "a/urdf/arm.urdf" and _cell(far.label) == "arm.urdf"
    robot = load_robot(near.robot, near.tip, "xyz")
    assert compute_survey_case(near, robot).q0 == compute_survey_case(far, robot).q0


def test_survey_mistakes_are_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["survey", "--robots", "panda", "--duration", "1e9"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "more than the limit of 10,000,000" in err[0]


def test_a_rows_warnings_include_the_runs_limits(monkeypatch) -> None:
    """What a run did beyond the URDF's limits (vffnull run's warning lines) is in its row."""
    from vffnull.app.survey import row as survey_row

    calls = []

    def limits(summary):
        calls.append(summary["status"])
        return ["a joint was beyond its URDF limits for 1.11 s"]

    monkeypatch.setattr(survey_row, "limit_warnings", limits)
    chains, _ = compute_chains(["panda"])
    (done,), _ = run_survey(chains, SurveyOptions(duration=0.2), Interrupts())
    assert calls == ["ok"] and "a joint was beyond its URDF limits for 1.11 s" in done.warning
