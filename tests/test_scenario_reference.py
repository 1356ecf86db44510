"""The reference must have finite derivatives at the run's ends, checked at load time."""

from __future__ import annotations

from pathlib import Path

import pytest

from vffnull.errors import ExpressionError
from vffnull.scenario import load_scenario

CASE1 = Path(__file__).resolve().parents[1] / "scenarios" / "paper_case1.toml"


def test_reference_with_unbounded_derivative_is_refused_at_load() -> None:
    with pytest.raises(ExpressionError) as info:
        load_scenario(CASE1, ['reference.position=["sqrt(t)", 1.8]'])
    message = str(info.value)
    assert "reference.position[0]" in message
    assert "sqrt" in message


def test_obstacle_position_only_needs_a_value() -> None:
    # an obstacle's position needs no derivative: sqrt(t) is fine there
    scenario = load_scenario(CASE1, ['obstacles.0.position=[1.8, "2.1 + sqrt(t)", 0]'])
    assert scenario.obstacles[0].position.position_at(4.0)[1] == pytest.approx(4.1)
