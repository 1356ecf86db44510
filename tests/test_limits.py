"""Joint limits and torque limits: the term, the saturation, the summary figures, the two cases.

- the joint-limit term: zero farther than the margin, smooth there (torque and slope continuous),
  bounded by its gain at and beyond a limit, pushing away from it; continuous joints skipped;
- the joint-limit case: paper case 1 on an arm whose joint 3 is limited to [-1.8, -0.3] rad
  takes joint 3 0.35 rad beyond its upper limit; with ``[joint_limits]`` on it stays within
  0.01 rad of it, the tip still tracks and the clearance cost is a few millimetres;
- the torque-limit case: paper case 1 on an arm whose efforts are 60 N m commands 20 times them
  at t = 0; with ``torque_limit = "urdf"`` the applied torque never exceeds them, the run
  reports the saturated time and the leakage while saturated, and the tip still reaches the
  set point;
- the summary keys exist in every run (null without limited joints / effort limits).

The URDF variants are written from ``robots/planar_4dof.urdf`` into the test's folder.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from vffnull.app.runner import build_run, run_scenario
from vffnull.control import JointLimits, JointLimitTerm, TorqueLimit, urdf_efforts
from vffnull.control.terms.joint_limits import smoothstep
from vffnull.errors import ScenarioError
from vffnull.model.robot import Robot, load_robot
from vffnull.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
PLANAR = ROOT / "robots" / "planar_4dof.urdf"
CASE1 = ROOT / "scenarios" / "paper_case1.toml"
LIMIT_KEYS = (
    "min_joint_limit_margin",
    "joint_limit_violation_s",
    "max_torque_ratio",
    "torque_saturated_s",
    "max_saturated_task_leakage",
)


def variant(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    return path


def joint3_limited(tmp_path: Path) -> Path:
    text = re.sub(
        r'(<joint name="joint3".*?<limit [^>]*?)lower="[^"]*" upper="[^"]*"',
        r'\1lower="-1.8" upper="-0.3"',
        PLANAR.read_text(),
        flags=re.S,
    )
    assert 'lower="-1.8" upper="-0.3"' in text
    return variant(tmp_path, "planar_j3", text)


def efforts(tmp_path: Path, value: str) -> Path:
    return variant(
        tmp_path,
        f"planar_e{value}",
        PLANAR.read_text().replace('effort="1000"', f'effort="{value}"'),
    )


def continuous(tmp_path: Path) -> Path:
    text = PLANAR.read_text().replace('type="revolute"', 'type="continuous"')
    text = re.sub(r' lower="[^"]*" upper="[^"]*"', "", text)
    return variant(tmp_path, "planar_continuous", text)


class _Ctx:
    """The part of a StepContext the joint-limit term reads."""

    def __init__(self, q: np.ndarray) -> None:
        self.q = q


# --- the joint-limit term ---------------------------------------------------------------------


def test_smoothstep_is_c1_and_bounded() -> None:
    u = np.linspace(-0.5, 1.5, 2001)
    s = smoothstep(u)
    assert s.min() == 0.0 and s.max() == 1.0
    np.testing.assert_allclose(smoothstep(np.array([0.0, 0.5, 1.0])), [0.0, 0.5, 1.0])
    slope = np.gradient(s, u)
    assert abs(slope[np.searchsorted(u, 0.0)]) < 1e-2  # zero slope where it starts
    assert abs(slope[np.searchsorted(u, 1.0)]) < 1e-2  # and where it saturates


def test_term_is_zero_far_bounded_near_and_pushes_away(planar: Robot) -> None:
    margin, gain = 0.2, 30.0
    term = JointLimitTerm(planar, margin, gain)
    upper = planar.joints[0].upper
    lower = planar.joints[1].lower

    def tau(values: list[float]) -> np.ndarray:
        return term.torque(_Ctx(planar.configuration(values)))  # type: ignore[arg-type]

    assert np.all(tau([0.0, 0.0, 0.0, 0.0]) == 0.0)
    assert np.all(tau([upper - margin - 1e-9, 0.0, 0.0, 0.0]) == 0.0)
    near = tau([upper - margin / 2, lower + margin / 4, 0.0, 0.0])
    assert near[0] == pytest.approx(-gain * 0.5)  # halfway in: S(0.5) = 0.5, pushed down
    assert near[1] == pytest.approx(gain * smoothstep(np.array(0.75)))  # pushed up
    assert near[2] == near[3] == 0.0
    beyond = tau([upper + 0.3, lower - 1.0, 0.0, 0.0])
    assert beyond[0] == -gain and beyond[1] == gain  # bounded beyond the limit
    # continuous at the margin, in value and slope
    h = 1e-6
    x = upper - margin
    values = [tau([x + d, 0.0, 0.0, 0.0])[0] for d in (-h, 0.0, h, 2 * h)]
    assert max(abs(v) for v in values) < 1e-9 * gain


def test_term_skips_continuous_joints(spatial: Robot) -> None:
    kinds = {j.kind for j in spatial.joints}
    assert "continuous" in kinds and spatial.nq > spatial.nv
    limits = JointLimits.from_robot(spatial)
    cont = [j for j in spatial.joints if j.kind == "continuous"]
    assert all(j.name not in limits.names for j in cont)
    assert limits.n_limited == sum(np.isfinite(j.lower) for j in spatial.joints)
    term = JointLimitTerm(spatial, margin=10.0, gain=1.0)  # every limited joint in its zone
    rng = np.random.default_rng(3)
    q = spatial.random_configuration(rng)
    tau = term.torque(_Ctx(q))  # type: ignore[arg-type]
    for j in cont:
        assert tau[j.idx_v] == 0.0
    margins = limits.margins(q)
    values = spatial.joint_values(q)
    for k, name in enumerate(limits.names):
        joint = spatial.joints[spatial.joint_names.index(name)]
        v = values[spatial.joint_names.index(name)]
        assert margins[k] == pytest.approx(min(v - joint.lower, joint.upper - v))


@pytest.mark.parametrize(("margin", "gain"), [(0.0, 1.0), (-1.0, 1.0), (0.1, -1.0)])
def test_term_refuses_bad_parameters(planar: Robot, margin: float, gain: float) -> None:
    with pytest.raises(ScenarioError, match="joint_limits"):
        JointLimitTerm(planar, margin, gain)


# --- the torque limit -------------------------------------------------------------------------


def test_saturation_clips_and_reports_the_lost_decoupling(planar: Robot) -> None:
    run = build_run(load_scenario(CASE1))
    obstacles = np.array([o.position(0.0) for o in run.obstacles])
    ref = run.scenario.reference.evaluate(0.0)
    step = run.controller.step(run.q0, np.zeros(4), *ref, obstacles)
    tau = step.torque.tau
    assert np.max(np.abs(tau)) > 1000.0  # paper case 1 at t = 0: 1222 N m
    assert TorqueLimit(np.full(4, 2000.0), 4).apply(step.torque, step.decomposition) is None
    limit = TorqueLimit([60.0, 60.0, np.inf, 60.0], 4)
    sat = limit.apply(step.torque, step.decomposition)
    assert sat is not None
    np.testing.assert_array_equal(sat.tau, np.clip(tau, -limit.limits, limit.limits))
    np.testing.assert_array_equal(sat.saturated, np.abs(tau) > limit.limits)
    assert not sat.tau.flags.writeable and not sat.saturated.flags.writeable
    dec = step.decomposition
    assert sat.leakage == pytest.approx(
        np.linalg.norm(dec.JMinv @ (sat.tau - step.torque.tau_task))
    )
    assert sat.leakage > 1.0  # the saturated torque does reach the task


@pytest.mark.parametrize("bad", [[1.0, 2.0, 3.0], [1.0, 0.0, 1.0, 1.0], [1.0, -1, 1, 1]])
def test_torque_limit_refuses_wrong_values(bad: list[float]) -> None:
    with pytest.raises(ScenarioError, match="torque_limit"):
        TorqueLimit(bad, 4)


def test_torque_limit_keys(tmp_path: Path) -> None:
    s = load_scenario(CASE1, ["controller.torque_limit=[100, 100, 100, 100]"])
    assert s.controller.torque_limit == (100.0,) * 4
    assert s.raw["controller"]["torque_limit"] == [100.0] * 4
    assert load_scenario(CASE1).controller.torque_limit == "none"
    with pytest.raises(
        ScenarioError, match=r"controller\.torque_limit: expected one of 'none', 'urdf'"
    ):
        load_scenario(CASE1, ['controller.torque_limit="all"'])
    array = r"or an array of one limit \[N m\] > 0 per joint, found 5"
    with pytest.raises(ScenarioError, match=array):
        load_scenario(CASE1, ["controller.torque_limit=5"])
    with pytest.raises(ScenarioError, match=r"expected 4 values .*joint1, joint2"):
        build_run(load_scenario(CASE1, ["controller.torque_limit=[1, 2]"]))
    no_effort = efforts(tmp_path, "0")
    assert not np.any(np.isfinite(urdf_efforts(load_robot(no_effort, "ee", "xy"))))
    with pytest.raises(ScenarioError, match="gives no effort limit"):
        build_run(
            load_scenario(CASE1, [f"robot.urdf={no_effort}", 'controller.torque_limit="urdf"'])
        )


def test_a_list_limit_bounds_the_torque() -> None:
    s = load_scenario(CASE1, ["controller.torque_limit=[300, 300, 300, 300]", "duration=0.3"])
    summary = run_scenario(s).summary
    assert summary["max_abs_torque_Nm"] <= 300.0
    assert summary["max_torque_ratio"] == pytest.approx(0.3)  # of the URDF's 1000 N m
    assert summary["torque_saturated_s"] > 0.0


# --- the two cases ----------------------------------------------------------------------------


def test_a_margin_wider_than_half_a_range_is_cut_and_said(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """joint 3 limited to [-1.8, -0.3] rad: a margin of 0.9 acts from 0.75 rad (half its
    range), and the scenario's run says so, naming the joint; the others keep 0.9."""
    sets = [f"robot.urdf={joint3_limited(tmp_path)}", "joint_limits.enabled=true",
            "joint_limits.margin=0.9", "joint_limits.gain=50"]  # fmt: skip
    with caplog.at_level("WARNING", logger="vffnull.control"):
        run = build_run(load_scenario(CASE1, sets))
    (term,) = [t for t in run.controller.null_space_terms if isinstance(t, JointLimitTerm)]
    assert term.cut_margins == {"joint3": pytest.approx(0.75)}
    assert "joint_limits.margin = 0.9 is more than half the range" in caplog.text
    assert "joint3 0.75" in caplog.text and "joint1" not in caplog.text
    q = run.robot.configuration([0.0, 0.0, -0.84, 0.0])  # 0.54 rad from -0.3: u = 0.28
    tau = term.torque(_Ctx(q))  # type: ignore[arg-type]
    assert tau[2] == pytest.approx(-50.0 * float(smoothstep(np.array(1.0 - 0.54 / 0.75))))
    caplog.clear()
    with caplog.at_level("WARNING", logger="vffnull.control"):
        build_run(load_scenario(CASE1, [*sets[:2], "joint_limits.margin=0.2"]))
    assert "margin" not in caplog.text


def test_joint_limit_case(tmp_path: Path) -> None:
    sets = [f"robot.urdf={joint3_limited(tmp_path)}", "duration=4.0"]
    off = run_scenario(load_scenario(CASE1, sets)).summary
    on_sets = [
        *sets,
        "joint_limits.enabled=true",
        "joint_limits.gain=50",
        "joint_limits.margin=0.2",
    ]
    on = run_scenario(load_scenario(CASE1, on_sets)).summary
    assert off["status"] == on["status"] == "ok"
    # without the term joint 3 goes 0.35 rad beyond -0.3 (to +0.05 rad)
    assert off["min_joint_limit_margin"] < -0.3
    assert off["joint_limit_violation_s"] > 1.0
    assert on["min_joint_limit_margin"] >= -0.01
    assert on["joint_limit_violation_s"] == 0.0
    # the tip still tracks; the clearance costs a few millimetres
    assert on["max_tracking_error_after_settle_m"] < 1e-4
    assert on["final_tracking_error_m"] < 1e-6
    cost = off["min_clearance_m"] - on["min_clearance_m"]
    assert on["min_clearance_m"] > 0.05
    assert -0.01 < cost < 0.02


def test_torque_limit_case(tmp_path: Path) -> None:
    sets = [f"robot.urdf={efforts(tmp_path, '60')}", "duration=3.0"]
    free = run_scenario(load_scenario(CASE1, sets)).summary
    limited = run_scenario(load_scenario(CASE1, [*sets, 'controller.torque_limit="urdf"'])).summary
    assert free["max_torque_ratio"] > 20.0  # 1222 N m over 60
    assert free["torque_saturated_s"] == 0.0 and free["max_saturated_task_leakage"] is None
    assert limited["status"] == "ok"
    assert limited["max_torque_ratio"] <= 1.0 + 1e-12
    assert limited["max_abs_torque_Nm"] <= 60.0 + 1e-9
    assert limited["torque_saturated_s"] > 0.05
    assert limited["max_saturated_task_leakage"] > 1.0  # decoupling lost while saturated
    assert limited["max_task_leakage"] < 1e-9  # the law's own stays at round-off
    assert limited["final_tracking_error_m"] < 1e-5  # reaches the set point by the end


def test_limit_keys_in_every_run(tmp_path: Path) -> None:
    case1 = run_scenario(load_scenario(CASE1, ["duration=0.05"])).summary
    for key in LIMIT_KEYS:
        assert key in case1
    # joint 3 starts at -pi/2, pi/2 from its limit -pi, and moves toward it
    assert 1.4 < case1["min_joint_limit_margin"] <= np.pi / 2 + 1e-12
    assert case1["max_torque_ratio"] == pytest.approx(1.2218805, rel=1e-6)
    assert case1["joint_limit_violation_s"] == 0.0 and case1["torque_saturated_s"] == 0.0
    urdf = continuous(tmp_path)
    robot = load_robot(urdf, "ee", "xy")
    assert robot.nq == 8 and JointLimits.from_robot(robot).n_limited == 0
    free = run_scenario(
        load_scenario(CASE1, [f"robot.urdf={urdf}", "duration=0.05", "joint_limits.enabled=true"])
    ).summary
    assert free["status"] == "ok"
    assert free["min_joint_limit_margin"] is None and free["joint_limit_violation_s"] == 0.0


def test_joint_limit_keys() -> None:
    s = load_scenario(CASE1)
    assert s.joint_limits.enabled is False
    assert s.raw["joint_limits"] == {"enabled": False, "margin": 0.2, "gain": 20.0}
    assert build_run(s).controller.term_names == ("impedance", "field")
    on = load_scenario(CASE1, ["joint_limits.enabled=true", "joint_limits.margin=0.1"])
    assert on.joint_limits.margin == 0.1
    assert build_run(on).controller.term_names == ("impedance", "field", "joint_limits")
    with pytest.raises(ScenarioError, match=r"joint_limits\.margin: expected a finite number > 0"):
        load_scenario(CASE1, ["joint_limits.margin=0"])
    with pytest.raises(ScenarioError, match=r"joint_limits\.gains"):
        load_scenario(CASE1, ["joint_limits.gains=3"])


# --- the figure -------------------------------------------------------------------------------


def test_joint_angle_figure_fills_where_a_joint_is_beyond_its_limits(tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vffnull.errors import VffnullError
    from vffnull.viz.plots import save_figures
    from vffnull.viz.plots.panels import _plot_joint_angles
    from vffnull.viz.plots.series import _Series

    t = np.linspace(0.0, 1.0, 11)
    angles = np.column_stack([0.1 * t, -0.2 - 0.3 * t, 0.5 + 0 * t])
    series = {
        "t": t,
        "x": np.zeros((11, 2)),
        "x_ref": np.zeros((11, 2)),
        "joint_angles": angles,
        "tau_e": np.zeros((11, 3)),
        "joint_names": np.array(["a", "b", "c"]),
        "clearance": np.zeros((11, 0)),
        "link_names": np.array([], dtype=str),
        # a: far limits (out of view), b: its upper limit crossed, c: continuous
        "joint_limits": np.array([[-3.0, 3.0], [-1.0, -0.3], [-np.inf, np.inf]]),
    }
    fig, ax = plt.subplots()
    _plot_joint_angles(ax, _Series(series, "xy"))
    low, high = ax.get_ylim()
    assert -1.2 < low < -1.0 and 0.5 < high < 1.0  # b's limits in view, a's out of it
    # filled: only where a joint is beyond a limit, b above its upper one for t < 1/3 s
    (fill,) = ax.collections
    x0, y0, x1, y1 = fill.get_paths()[0].get_extents().extents
    assert x0 == pytest.approx(0.0) and x1 == pytest.approx(1.0 / 3.0, abs=1e-9)
    assert y0 == pytest.approx(-0.3) and y1 == pytest.approx(-0.2)
    b_color = ax.get_lines()[1].get_color()
    dashed = [ln for ln in ax.get_lines()[3:] if ln.get_linestyle() == "--"]
    assert {tuple(ln.get_ydata()) for ln in dashed if ln.get_color() == b_color} == {
        (-1.0, -1.0),
        (-0.3, -0.3),
    }
    plt.close(fig)
    # a continuous joint crossing pi is drawn unwrapped: no jump of 2 pi
    wrapping = np.angle(np.exp(1j * (3.0 + 0.5 * t)))
    assert np.max(np.abs(np.diff(wrapping))) > 6.0
    fig, ax = plt.subplots()
    _plot_joint_angles(
        ax, _Series({**series, "joint_angles": angles * 0 + wrapping[:, None]}, "xy")
    )
    drawn = ax.get_lines()[2].get_ydata()
    np.testing.assert_allclose(drawn, 3.0 + 0.5 * t, atol=1e-12)
    plt.close(fig)
    assert (tmp_path / "f" / "joint_angles.png") in save_figures(
        series, tmp_path / "f", task_axes="xy", eta0=None
    )
    series["joint_limits"] = np.zeros((2, 2))
    with pytest.raises(VffnullError, match=r"joint_limits.*expected shape \(n, 2\)"):
        _Series(series, "xy")


def test_the_command_line_warns_of_what_went_beyond_the_urdfs_limits() -> None:
    """Beyond an effort limit or a joint's range (the plant clamps neither), the run's report
    says so in one line each; at the limit (saturated) or without limits, nothing."""
    from vffnull.app.report import limit_warnings

    lines = limit_warnings(
        {"max_torque_ratio": 1.22, "joint_limit_violation_s": 0.35, "min_joint_limit_margin": -0.4}
    )
    assert lines == [
        "the torque exceeded the URDF's effort limits, up to 1.22 times; controller.torque_limit "
        '= "urdf" saturates it at those limits',
        "a joint was beyond its URDF limits for 0.35 s, by up to 0.4 rad or m ([joint_limits] "
        "enabled = true keeps the joints away from them)",
    ]
    # with the joints named (as a run's summary names them)
    named = limit_warnings(
        {"max_torque_ratio": 1.22, "max_torque_ratio_joint": "joint2",
         "joint_limit_violation_s": 0.35, "min_joint_limit_margin": -0.4,
         "min_joint_limit_margin_joint": "joint4", "min_joint_limit_margin_unit": "rad"}
    )  # fmt: skip
    assert "up to 1.22 times (at joint 'joint2');" in named[0]
    assert "for 0.35 s, the farthest 'joint4', by 0.4 rad ([joint_limits]" in named[1]
    assert limit_warnings({"max_torque_ratio": 1.0, "joint_limit_violation_s": 0.0}) == []
    (near,) = limit_warnings({"min_jacobian_singular_value": 1.7e-7})
    assert near.startswith("the task Jacobian came near a singularity (smallest singular value")
    assert limit_warnings({"min_jacobian_singular_value": 0.47}) == []  # (case 1)
    assert limit_warnings({"max_torque_ratio": None, "min_joint_limit_margin": None}) == []


def test_a_diverged_run_prints_no_limit_warnings(capsys: pytest.CaptureFixture[str]) -> None:
    """After a divergence the limits' figures are the blow-up's (2.7e+63 times the effort):
    the divergence line alone is printed; a failed run keeps its warnings."""
    from vffnull.app.interrupts import Interrupts
    from vffnull.app.report import report_status

    blown = {"max_torque_ratio": 2.7e63, "joint_limit_violation_s": 0.002,
             "min_joint_limit_margin": -1.8e15, "out_dir": "o"}  # fmt: skip
    report_status({**blown, "status": "diverged", "error": "t = 0.0030 s: ..."}, Interrupts())
    err = capsys.readouterr().err
    assert err == "vffnull: run diverged: t = 0.0030 s: ...\n"
    report_status({**blown, "status": "failed", "error": "t = 1 s: ..."}, Interrupts())
    assert capsys.readouterr().err.count("vffnull: warning: ") == 2


def test_the_warnings_fit_what_the_run_had_on() -> None:
    from vffnull.app.report import limit_warnings

    beyond = {"joint_limit_violation_s": 0.35, "min_joint_limit_margin": -0.4}
    (off,) = limit_warnings(beyond)
    assert "[joint_limits] enabled = true keeps the joints away" in off
    (on,) = limit_warnings(beyond | {"joint_limits_enabled": True})
    assert "the joint-limit term did not hold them: raise [joint_limits] gain or margin" in on
    (sat,) = limit_warnings(
        {"torque_saturated_s": 2.857, "simulated_s": 3.0, "max_saturated_task_leakage": 1e3}
    )
    assert sat == (
        "the torque was saturated at controller.torque_limit for 2.86 s of 3 s: the tip does "
        "not follow the law meanwhile, task leakage up to 1e+03 m/s^2"
    )
    assert limit_warnings({"torque_saturated_s": 0.0}) == []


def test_saturated_time_is_that_of_the_applied_torques_and_the_joints_are_named() -> None:
    """A run saturated at every tick counts the simulated time, not one period more (the last
    tick's torque is never applied); the summary names the joint of each limit figure."""
    s = load_scenario(CASE1, ["controller.torque_limit=[1, 1, 1, 1]", "duration=0.05"])
    summary = run_scenario(s).summary
    assert summary["steps"] == 51
    assert summary["torque_saturated_s"] == pytest.approx(0.05, abs=1e-12)
    assert summary["torque_saturated_s"] <= summary["simulated_s"] + 1e-12
    # case 1's URDF gives 1000 N m to each joint: the largest ratio is joint1's, 1 N m
    assert summary["max_torque_ratio"] == pytest.approx(1e-3)
    assert summary["max_torque_ratio_joint"] in ("joint1", "joint2", "joint3", "joint4")
    assert summary["min_joint_limit_margin_joint"] in ("joint1", "joint2", "joint3", "joint4")
    assert summary["min_joint_limit_margin_unit"] == "rad"
    free = run_scenario(load_scenario(CASE1, ["duration=0.05"])).summary
    assert free["torque_saturated_s"] == 0.0
    # a run stopped early: its last folded tick's torque was applied (the next tick failed)
    stopped = load_scenario(
        CASE1,
        ["controller.torque_limit=[1, 1e300, 1e300, 1e300]", "controller.check_gains=false",
         "controller.Ks=1e12", "controller.Kp=1e12", "reference.position=[9e5, 1.8]",
         "duration=0.05"],
    )  # fmt: skip
    early = run_scenario(stopped).summary
    assert early["status"] == "diverged" and early["steps"] == 1
    assert early["torque_saturated_s"] == pytest.approx(1e-3, abs=1e-15)
    assert early["max_saturated_task_leakage"] is not None


def test_the_joint_named_is_the_one_of_the_figure() -> None:
    """Unequal torque limits: the largest ratio to case 1's 1000 N m efforts is the joint with
    the largest limit that saturates; the worst margin's joint is the one nearest a limit."""
    s = load_scenario(CASE1, ["controller.torque_limit=[1, 1, 7, 1]", "duration=0.02"])
    summary = run_scenario(s).summary
    assert summary["max_torque_ratio"] == pytest.approx(7e-3)
    assert summary["max_torque_ratio_joint"] == "joint3"
    q = np.array(summary_q0(s))
    lim = JointLimits.from_robot(build_run(s).robot)
    nearest = lim.names[int(np.argmin(lim.margins(q)))]
    assert summary["min_joint_limit_margin_joint"] == nearest


def summary_q0(s: object) -> list[float]:
    """A scenario's q0 as the run takes it (robot.q0 of its raw dictionary)."""
    return list(s.raw["robot"]["q0"])  # type: ignore[attr-defined]


def test_a_joint_beyond_its_limit_only_at_the_last_tick_is_still_said() -> None:
    from vffnull.app.report import limit_warnings

    (line,) = limit_warnings(
        {"joint_limit_violation_s": 0.0, "min_joint_limit_margin": -7.4e-4,
         "min_joint_limit_margin_joint": "joint4", "min_joint_limit_margin_unit": "rad"}
    )  # fmt: skip
    assert line.startswith(
        "a joint was beyond its URDF limits at the run's last tick, the farthest 'joint4', by "
        "0.00074 rad"
    )


def test_a_divergence_at_a_limit_names_the_joint_limit_term() -> None:
    """A joint-limit term far too stiff for the control rate (gain 1e5 N m over a 0.01 rad
    margin: 1.5e7 N m/rad near the limit) makes the z1's joint4 blow up once it reaches its
    limit; the divergence message says it was within the term's zone, and gives the
    stiffness and what to change. With the default gain and margin the run holds the limit."""
    z1 = ROOT / "tests" / "data" / "z1_sphere.toml"
    stiff = ["joint_limits.enabled=true", "joint_limits.gain=1e5", "joint_limits.margin=0.01"]
    summary = run_scenario(load_scenario(z1, [*stiff, "duration=2"])).summary
    assert summary["status"] == "diverged"
    assert "the velocity of joint 'joint4' blew up first" in summary["error"]
    assert "within the joint-limit term's zone (0.01 rad or m from its limit)" in summary["error"]
    assert "1.5 gain / margin = 1.5e+07 N m/rad or N/m: lower joint_limits.gain" in summary["error"]
    held = run_scenario(load_scenario(z1, ["joint_limits.enabled=true"])).summary
    assert held["status"] == "ok" and held["min_joint_limit_margin"] > 0.0
    free = run_scenario(load_scenario(z1)).summary
    assert (
        free["min_joint_limit_margin"] < -0.5 and free["min_joint_limit_margin_joint"] == "joint4"
    )


def test_a_torque_limit_above_the_urdfs_efforts_is_warned_of(
    caplog: pytest.LogCaptureFixture,
) -> None:
    """Per-joint torque limits above the URDF's effort limits let the torque exceed them: a
    warning at assembly names those joints (case 1's URDF gives 1000 N m to each)."""
    with caplog.at_level("WARNING", logger="vffnull.control"):
        build_run(load_scenario(CASE1, ["controller.torque_limit=[1500, 500, 2000, 10]"]))
    assert "controller.torque_limit lets joints exceed the URDF's effort limits" in caplog.text
    assert "joint1 1500 > 1000, joint3 2000 > 1000" in caplog.text
    caplog.clear()
    with caplog.at_level("WARNING", logger="vffnull.control"):
        build_run(load_scenario(CASE1, ["controller.torque_limit=[500, 500, 500, 500]"]))
    assert "effort limits" not in caplog.text


def test_a_large_error_with_the_urdfs_joint_dynamics_is_warned_of() -> None:
    from vffnull.app.report import limit_warnings

    base = {"joint_dynamics": "urdf", "max_tracking_error_after_settle_m": 0.0417}
    (line,) = limit_warnings(base)
    assert line.startswith("the tip error after settling reached 0.0417 m with sim.joint_dynamics")
    assert limit_warnings(base | {"joint_dynamics": "none"}) == []
    assert limit_warnings(base | {"max_tracking_error_after_settle_m": 2e-5}) == []
    assert limit_warnings(base | {"max_tracking_error_after_settle_m": None}) == []
