"""docs/maths.md's check 7 on the Panda (panda_sphere, until just after the closest approach).

With the field on and off the hand's error trajectories differ by less than 1e-4 m at 1 kHz,
while the minimum clearance improves from a collision to a positive margin.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vffnull.app.runner import RunOutput, run_scenario
from vffnull.scenario import load_scenario

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "panda_sphere.toml"
# the sphere passes the elbow at about t = 3.4 s (y = 0.7 - 0.25 t crosses the links)
DURATION = 4.0


@pytest.fixture(scope="module")
def runs() -> dict[bool, RunOutput]:
    out = {}
    for enabled in (True, False):
        scenario = load_scenario(SCENARIO, [f"field.enabled={str(enabled).lower()}"])
        out[enabled] = run_scenario(scenario.with_duration(DURATION))
    return out


def test_field_changes_the_body_not_the_hand(runs: dict[bool, RunOutput]) -> None:
    on, off = runs[True], runs[False]
    s_on, s_off = on.result.series, off.result.series
    e_on = s_on["x"] - s_on["x_ref"]
    e_off = s_off["x"] - s_off["x_ref"]
    assert np.max(np.linalg.norm(e_on - e_off, axis=1)) < 1e-4
    assert on.summary["min_clearance_m"] > 0.0
    assert off.summary["min_clearance_m"] < 0.0
    assert on.summary["max_abs_field_torque_Nm"] > 1.0


def test_sphere_comes_within_eta0_of_at_least_two_links(runs: dict[bool, RunOutput]) -> None:
    on = runs[True]
    eta0 = on.run.field.params.eta0
    per_link = on.summary["min_clearance_per_link_m"]
    close = [v for v in per_link.values() if v < eta0]
    assert len(close) >= 2


def test_leakage_and_tracking(runs: dict[bool, RunOutput]) -> None:
    for run in runs.values():
        s = run.summary
        assert s["status"] == "ok"
        assert s["max_task_leakage"] < 1e-9
        assert s["max_tracking_error_after_settle_m"] < 1e-3
