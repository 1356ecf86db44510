"""The discrete-time gain check before a run, and what a diverging run says.

- the Kinova and xArm7 scenarios with the Panda's K_theta = 5 are refused before the run, as one
  ``vffnull: error:`` line (exit 2) naming the gain, its value, the figure, the bound, the
  values with a margin (a figure of 1: the gain, a rate and a control rate), each of which runs;
  ``controller.check_gains = false`` skips it;
- the bound of 2 is the real one: on the Kinova the run with dt lambda_max(Xi^-1 K_theta) just
  above 2 diverges, the one just below settles (and the check refuses the first, accepts the
  second);
- inertia-scaled gains have the figure dt R exactly;
- the sampled loops' spectral radius: its closed form on scalar loops, and Ks and Kp each below
  the bound but unstable together are refused (and diverge with the check off);
- a run that diverges anyway names the loop that blew up first and the gain figures there.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vffnull.app.runner import build_run, run_scenario
from vffnull.control import Gains, Rate, estimate_stability
from vffnull.control.stability import BOUND, _sampled_radius
from vffnull.errors import ScenarioError
from vffnull.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
CASE1 = ROOT / "scenarios" / "paper_case1.toml"
KINOVA = DATA / "kinova_sphere.toml"
XARM = DATA / "xarm7_sphere.toml"


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "vffnull.app.cli", *args],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


@pytest.mark.parametrize(
    ("path", "figure", "largest", "rate"),
    [(KINOVA, "6.5", "0.77", "37"), (XARM, "36", "0.13", "130")],
)
def test_panda_gains_are_refused_on_light_wrists(
    path: Path, figure: str, largest: str, rate: str, tmp_path: Path
) -> None:
    proc = _cli(
        "run", str(path), "--set", "controller.K_theta=5", "--out", str(tmp_path / "o"),
        "--quiet", "--no-plots", "--no-replay",
    )  # fmt: skip
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    expected = (
        f"vffnull: error: {path}: controller.K_theta = 5: unstable at 1000 Hz on this robot "
        f"(dt·λmax(Ξ⁻¹K_theta) = {figure} > 2); use K_theta <= {largest} (a figure of 1, "
        f"for a margin), or {{ rate = {rate} }}, or a higher rate_hz (>= "
    )
    assert lines[0].startswith(expected), lines[0]
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "o" / "summary.json").exists()


def _suggestions(message: str) -> list[str]:
    """The --set overrides a refusal suggests: the plain value, the rate and the control rate
    (with sim.dt at its period)."""
    plain = re.search(r"use K_theta <= ([0-9.]+)", message)
    rate = re.search(r"or \{ rate = ([0-9.]+) \}", message)
    hz = re.search(r"rate_hz \(>= ([0-9.]+) Hz\)", message)
    assert plain and rate and hz, message
    return [
        f"controller.K_theta={plain.group(1)}",
        f"controller.K_theta={{ rate = {rate.group(1)} }}",
        f"controller.rate_hz={hz.group(1)}; sim.dt={1.0 / float(hz.group(1))!r}",
    ]


def test_what_a_refusal_suggests_runs_and_the_check_can_be_skipped() -> None:
    """Each suggestion of the Kinova's refusal is accepted, and its run (field on, the
    scenario's 2 s) settles; the plain value at the bound itself (1.5) is accepted by the check
    but is no margin."""
    with pytest.raises(ScenarioError) as info:
        build_run(load_scenario(KINOVA, ["controller.K_theta=5"]))
    for sets in _suggestions(str(info.value)):
        summary = run_scenario(load_scenario(KINOVA, sets.split("; "))).summary
        assert summary["status"] == "ok", (sets, summary["error"])
        assert summary["max_tracking_error_after_settle_m"] < 1e-3, sets
    build_run(load_scenario(KINOVA, ["controller.K_theta=1.5"]))  # (below the bound at q0)
    with pytest.raises(ScenarioError, match=r"controller\.K_theta = 1\.6: unstable"):
        build_run(load_scenario(KINOVA, ["controller.K_theta=1.6"]))
    build_run(load_scenario(KINOVA, ["controller.K_theta=5", "controller.check_gains=false"]))


def test_a_rate_at_the_bound_is_refused_and_said_so() -> None:
    """dt R = 2 is the bound itself: refused, and the message does not read "2 > 2"."""
    with pytest.raises(ScenarioError) as info:
        build_run(load_scenario(KINOVA, ["controller.K_theta={ rate = 2000 }"]))
    message = str(info.value)
    assert "(dt·λmax(Ξ⁻¹K_theta) = 2 at the bound 2); use { rate = 1000 } or less" in message
    with pytest.raises(ScenarioError, match=r"= 2\.001 > 2\); use \{ rate = 1000 \} or less"):
        build_run(load_scenario(KINOVA, ["controller.K_theta={ rate = 2001 }"]))


def test_the_bound_is_sharp_on_the_kinova() -> None:
    """dt lambda_max(Xi^-1 K_theta) = 2.07 diverges, 1.88 settles (field off, 0.5 s)."""
    base = load_scenario(KINOVA, ["field.enabled=false", "controller.check_gains=false"])
    run = build_run(base)
    # the figure of K_theta = 1: dt / lambda_min(Xi) = 1e-3 / 7.7e-4
    per_unit = estimate_stability(
        run.robot, Gains.from_values(3, 6, Ks=5, Kp=30, K_theta=1.0, Kv=5), run.q0, 1e-3
    ).K_theta
    assert per_unit == pytest.approx(6.48 / 5.0, rel=1e-2)
    results = {}
    for figure in (1.88, 2.07):
        k = figure / per_unit
        s = load_scenario(
            KINOVA, [f"controller.K_theta={k!r}", "field.enabled=false", "duration=0.5"]
        )
        if figure > BOUND:
            with pytest.raises(ScenarioError, match="unstable"):
                build_run(s)
            s = load_scenario(
                KINOVA,
                [f"controller.K_theta={k!r}", "field.enabled=false", "duration=0.5",
                 "controller.check_gains=false"],
            )  # fmt: skip
        results[figure] = run_scenario(s).summary
    assert results[1.88]["status"] == "ok"
    assert results[1.88]["final_tracking_error_m"] < 1e-4
    assert results[2.07]["status"] == "diverged"
    assert results[2.07]["simulated_s"] < 0.5


def test_rate_gains_have_the_figure_dt_r() -> None:
    run = build_run(load_scenario(XARM))
    gains = Gains.from_values(3, 7, Ks=5.0, Kp=Rate(300.0), K_theta=Rate(20.0), Kv=5.0)
    est = estimate_stability(run.robot, gains, run.q0, 1e-3)
    assert est.Kp == pytest.approx(0.3, rel=1e-9)
    assert est.K_theta == pytest.approx(0.02, rel=1e-9)
    assert est.Ks == pytest.approx(0.005)
    assert est.slowest_theta_rate == pytest.approx(20.0, rel=1e-9)


@pytest.mark.parametrize("a", [0.5, 1.0, 1.9, 2.1, 3.0])
def test_sampled_radius_of_a_first_order_loop(a: float) -> None:
    """Without stiffness, x'' = -(a / h) x' sampled at h has the eigenvalues 1 (x is free) and
    1 - a: stable up to a = 2, the bound of the figures."""
    h = 1e-3
    radius = _sampled_radius(np.array([[a / h]]), np.zeros((1, 1)), h)
    assert radius == pytest.approx(max(1.0, abs(1.0 - a)), rel=1e-12)


def test_sampled_radius_matches_a_direct_iteration() -> None:
    """The map (x, dx) -> (x + h dx + h^2/2 a, dx + h a), a = -A dx - B x, iterated: its
    growth per step is the radius (two real eigenvalues, the larger one -1.2...)."""
    h = 1e-3
    A, B = np.array([[2200.0]]), np.array([[1.0e4]])
    state = np.array([1.0, 0.0])
    norms = []
    for _ in range(400):
        acc = -A[0, 0] * state[1] - B[0, 0] * state[0]
        state = np.array([state[0] + h * state[1] + 0.5 * h * h * acc, state[1] + h * acc])
        norms.append(np.linalg.norm(state * [1.0, h]))
    growth = (norms[-1] / norms[-101]) ** (1 / 100)
    assert growth == pytest.approx(_sampled_radius(A, B, h), rel=1e-6)
    assert growth > 1.0


def test_task_gains_unstable_together_are_refused_and_diverge() -> None:
    sets = ["controller.Ks=1100", "controller.Kp={ rate = 1100 }", "duration=0.2"]
    with pytest.raises(ScenarioError) as info:
        build_run(load_scenario(CASE1, sets))
    message = str(info.value)
    assert "controller.Ks = 1100 with controller.Kp = { rate = 1100 }: unstable together" in message
    assert re.search(r"spectral radius of the sampled task loop = 1\.2\d* > 1", message)
    out = run_scenario(load_scenario(CASE1, [*sets, "controller.check_gains=false"]))
    assert out.summary["status"] == "diverged"
    # each below the bound on its own: both accepted alone
    build_run(load_scenario(CASE1, ["controller.Ks=1100"]))
    build_run(load_scenario(CASE1, ["controller.Kp={ rate = 1100 }"]))


def test_too_stiff_a_null_space_impedance_is_refused() -> None:
    sets = ["controller.K_theta={ rate = 1 }", "controller.Kv={ omega = 100 }"]
    with pytest.raises(ScenarioError, match=r"controller\.Kv = \{ omega = 100 \} with "):
        build_run(load_scenario(CASE1, sets))
    build_run(load_scenario(CASE1, ["controller.K_theta={ rate = 200 }", sets[1]]))


def test_a_null_space_divergence_names_theta_and_the_figure() -> None:
    s = load_scenario(KINOVA, ["controller.K_theta=5", "controller.check_gains=false"])
    summary = run_scenario(s.with_duration(0.2)).summary
    assert summary["status"] == "diverged"
    error = summary["error"]
    assert error.startswith("t = ")
    assert "the null-space velocity theta blew up first" in error
    assert "dt·λmax(Ξ⁻¹K_theta) = 6.5" in error and "over the bound 2: K_theta" in error
    assert "fastest joint then 'j2s6s200_joint_" in error


def test_a_task_divergence_names_the_task_error() -> None:
    s = load_scenario(CASE1, ["controller.Ks=2500", "controller.check_gains=false"])
    error = run_scenario(s.with_duration(0.1)).summary["error"]
    assert "the task error e blew up first" in error
    assert "dt·λmax(Ks) = 2.5" in error and "over the bound 2: Ks" in error


def test_a_figure_that_crosses_the_bound_along_the_run_is_named_where() -> None:
    """Case 1 with a K_theta giving 1.5 at q0 passes the check, but the planar arm's inertia
    changes along the run (the figure doubles over case 1's motion): the error names the
    null-space loop and the gain check where its figure crossed the bound, not at q0."""
    run = build_run(load_scenario(CASE1))
    per_unit = estimate_stability(run.robot, run.controller.gains, run.q0, 1e-3).K_theta / 10.0
    sets = [f"controller.K_theta={1.5 / per_unit!r}"]
    build_run(load_scenario(CASE1, sets))  # accepted: 1.5 < 2 at q0 and q_rest
    error = run_scenario(load_scenario(CASE1, sets).with_duration(1.0)).summary["error"]
    assert "the null-space velocity theta blew up first" in error
    found = re.search(
        r"the gain check at t = ([\d.]+) s: .*dt·λmax\(Ξ⁻¹K_theta\) = ([\d.]+)", error
    )
    assert found is not None, error
    assert float(found[1]) > 0.1 and float(found[2]) > BOUND
    assert "over the bound 2: K_theta" in error and "the inertias changed since" in error


def test_figures_are_never_rounded_onto_a_bound() -> None:
    from vffnull.control.stability import format_figure

    assert [format_figure(x) for x in (6.5, 0.0864, 1.96, 2.04, 2.0, 0.996, 1.0)] == [
        "6.5", "0.086", "1.96", "2.04", "2", "0.996", "1",
    ]  # fmt: skip


def test_a_check_that_could_not_run_is_said() -> None:
    from vffnull.control.stability import gain_warnings

    assert gain_warnings([]) == [
        "controller.check_gains: the decomposition fails at q0 and at q_rest (the task "
        "Jacobian is singular there): the gains were not checked"
    ]
    run = build_run(load_scenario(CASE1))
    c = run.controller
    assert gain_warnings([estimate_stability(run.robot, c.gains, run.q0, 1e-3)]) == []
