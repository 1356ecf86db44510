"""Sweep files: structure, grid and random expansion (seeded, reproducible), the TOML text of a
value, and the validation of every key and value before any run starts."""

from __future__ import annotations

import itertools
import tomllib
import zlib
from pathlib import Path

import numpy as np
import pytest

from vffnull.app.cli import main
from vffnull.app.sweep import (
    Normal,
    SweepError,
    Uniform,
    check_points,
    expand,
    load_sweep,
    run_id,
    toml_value,
)
from vffnull.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def _write(folder: Path, text: str, name: str = "sweep.toml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


GRID = """
scenario = "paper_case1"
duration = 0.2
[grid]
"field.gamma" = [0.02, 0.05, 0.1]
obstacles.0.radius = [0.15, 0.2]
"""

RANDOM = """
scenario = "paper_case1.toml"
[grid]
"field.gamma" = [0.02, 0.05]
[random]
samples = 4
seed = 7
"field.eta0" = { uniform = [0.5, 1.0] }
"robot.q0" = { normal = [[0.785, 0, -1.571, 0], 0.05] }
"""


def test_grid_is_the_cartesian_product_in_file_order(tmp_path: Path) -> None:
    spec = load_sweep(_write(tmp_path, GRID))
    assert spec.scenario_path == (SCENARIOS / "paper_case1.toml").resolve()
    assert spec.duration == 0.2
    # a quoted key and a TOML dotted key are the same kind of key
    assert spec.keys == ("field.gamma", "obstacles.0.radius")
    points = expand(spec)
    assert spec.n_runs == len(points) == 6
    expected = list(itertools.product([0.02, 0.05, 0.1], [0.15, 0.2]))
    assert [tuple(v for _, v in p.values) for p in points] == expected
    assert [p.run_id for p in points] == [f"000{i}" for i in range(6)]
    assert points[3].overrides == ("field.gamma=0.05", "obstacles.0.radius=0.2")


def test_random_samples_are_seeded_per_key_and_shared_by_the_grid_points(tmp_path: Path) -> None:
    spec = load_sweep(_write(tmp_path, RANDOM))
    points = expand(spec)
    assert len(points) == 2 * 4
    again = expand(load_sweep(_write(tmp_path, RANDOM, "again.toml")))
    assert [p.values for p in points] == [p.values for p in again]  # reproducible
    eta0 = [dict(p.values)["field.eta0"] for p in points]
    q0 = [dict(p.values)["robot.q0"] for p in points]
    # the same draws at every grid point (common random numbers)
    assert eta0[:4] == eta0[4:] and q0[:4] == q0[4:]
    assert [dict(p.values)["field.gamma"] for p in points] == [0.02] * 4 + [0.05] * 4
    # each key from numpy.random.default_rng([seed, crc32(key)])
    rng = np.random.default_rng([7, zlib.crc32(b"field.eta0")])
    assert eta0[:4] == [float(x) for x in rng.uniform(0.5, 1.0, size=4)]
    rng = np.random.default_rng([7, zlib.crc32(b"robot.q0")])
    mean = np.array([0.785, 0, -1.571, 0])
    draws = rng.normal(mean, 0.05, size=(4, 4))
    assert q0[:4] == [tuple(float(x) for x in row) for row in draws]
    assert all(0.5 <= e < 1.0 for e in eta0)
    # another seed, other draws; a key's draws do not depend on the other keys
    other = expand(load_sweep(_write(tmp_path, RANDOM.replace("seed = 7", "seed = 8"), "b.toml")))
    assert [dict(p.values)["field.eta0"] for p in other] != eta0
    alone = RANDOM.replace('"robot.q0" = { normal = [[0.785, 0, -1.571, 0], 0.05] }', "")
    single = expand(load_sweep(_write(tmp_path, alone, "c.toml")))
    assert [dict(p.values)["field.eta0"] for p in single] == eta0


def test_random_only_and_vector_uniform(tmp_path: Path) -> None:
    text = """
scenario = "paper_case1"
[random]
samples = 3
"robot.q0" = { uniform = [[0.7, 0, -1.6, 0], [0.9, 0, -1.5, 0]] }
"""
    spec = load_sweep(_write(tmp_path, text))
    assert spec.seed == 0 and spec.samples == 3
    points = expand(spec)
    assert len(points) == 3
    for p in points:
        q0 = dict(p.values)["robot.q0"]
        assert 0.7 <= q0[0] < 0.9 and q0[1] == 0.0 and -1.6 <= q0[2] < -1.5
    assert isinstance(spec.random[0][1], Uniform)
    assert spec.random[0][1].centre == pytest.approx((0.8, 0.0, -1.55, 0.0))


VALUES = [0.1, 1e-05, 1e16, -0.0, 0.7853981633974483, 3, True, "panda_hand", 'a "q" \\ \x7f é']


@pytest.mark.parametrize("value", [*VALUES, [0.1, [2, 3]], {"nope": 0.5, "b c": [1.0]}])
def test_toml_value_reads_back_exactly(value: object) -> None:
    text = toml_value(value)
    assert tomllib.loads(f"v = {text}")["v"] == value


def test_toml_value_of_random_draws_is_the_same_float() -> None:
    rng = np.random.default_rng(3)
    for x in rng.normal(size=1000):
        assert tomllib.loads(f"v = {toml_value(float(x))}")["v"] == float(x)


def test_override_gives_the_same_scenario_as_the_value(tmp_path: Path) -> None:
    spec = load_sweep(_write(tmp_path, RANDOM))
    point = expand(spec)[5]
    scenario = load_scenario(spec.scenario_path, point.overrides)
    assert scenario.field.gamma == 0.05
    assert scenario.field.eta0 == dict(point.values)["field.eta0"]
    assert scenario.robot.q0 == dict(point.values)["robot.q0"]


def test_run_ids_are_zero_padded() -> None:
    assert run_id(0, 5) == "0000"
    assert run_id(12345, 20000) == "12345"
    assert run_id(7, 100000) == "00007"


S = 'scenario = "paper_case1"\n'
R = S + "[random]\nsamples = 2\n"
BIG = "".join(f'"k{i}" = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n' for i in range(5)) + '"k5" = [1, 2]\n'


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ('[grid]\n"field.gamma" = [1]', "scenario: missing"),
        ('scenario = "nope"\n[grid]\n"field.gamma" = [1]', "neither a file"),
        (S + "foo = 1", "foo: unknown key"),
        (S, "nothing to sweep"),
        (S + '[grid]\n"field.gamma" = []', "non-empty array"),
        (S + '[grid]\n"field.gamma" = 0.1', "[grid] field.gamma"),
        (S + 'duration = 0\n[grid]\n"field.gamma" = [1]', "duration"),
        (S + '[random]\n"field.eta0" = { uniform = [0, 1] }', "samples"),
        (S + '[random]\nsamples = 0\n"a.b" = { uniform = [0, 1] }', "samples"),
        (R + 'seed = -1\n"a.b" = { uniform = [0, 1] }', "seed"),
        (R + '"field.eta0" = { uniform = [1, 0.5] }', "field.eta0.uniform"),
        (R + '"field.eta0" = { normal = [1, -0.5] }', "std must be >= 0"),
        (R + '"field.eta0" = { uniform = [-1.7e308, 1.7e308] }', "high - low must be a finite"),
        (R + '"robot.q0" = { uniform = [[-1e308, 0], [1e308, 1]] }', "high - low must be a fin"),
        (R + '"field.eta0" = { normal = [[1, 2], [1, 2, 3]] }', "mean's length"),
        (R + '"field.eta0" = { beta = [1, 2] }', "[random] field.eta0"),
        (R, "no key to draw"),
        (R + '"a.b" = { uniform = [0, 1] }\n[grid]\n"a.b" = [1]', "swept twice"),
        (
            S + '[grid]\n"field.gamma" = [1]\n"field. gamma" = [2]',
            "swept twice (as 'field.gamma' and 'field. gamma')",
        ),
        (S + '[grid]\n"obstacles.0.radius" = [1]\n"obstacles.00.radius" = [2]', "swept twice"),
        (S + '[grid]\n"robot.q0" = [[0, 0, 0, 0]]\n"robot .q0.01" = [0.1]', "inside robot.q0"),
        (S + '[grid]\n"robot.q0" = [[0, 0, 0, 0]]\n"robot.q0.1" = [0.1]', "inside robot.q0"),
        (S + '[grid]\n"field.gamma" = [1979-05-27]', "dates"),
        (S + "[grid]\n" + BIG, "at most 100,000"),
        (S + "[grid\n", "TOML syntax error"),
        (S + 'duration = 0.2\n[grid]\n"duration" = [0.1, 0.3]', "both swept and set"),
    ],
)
def test_structure_errors(tmp_path: Path, text: str, fragment: str) -> None:
    with pytest.raises(SweepError) as info:
        load_sweep(_write(tmp_path, text))
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_normal_mean_may_be_a_list() -> None:
    dist = Normal.parse([[0.785, 0, -1.571, 0], 0.05])
    assert dist.mean == (0.785, 0.0, -1.571, 0.0) and dist.std == 0.05
    assert dist.as_dict() == {"normal": [[0.785, 0.0, -1.571, 0.0], 0.05]}


Q0 = "[0.785, 0, -1.571, 0]"


@pytest.mark.parametrize(
    ("table", "fragment"),
    [
        ('[grid]\n"field.gama" = [1, 2]', "[grid] field.gama = 1: "),
        ('[grid]\n"field.gamma" = [0.1, -2]', "[grid] field.gamma = -2: "),
        ('[grid]\n"field.gamma" = [0.1]\n"obstacles.3.radius" = [0.1]', "obstacles.3.radius"),
        # a value that only the robot refuses: outside joint2's limits
        (f'[random]\nsamples = 3\n"robot.q0" = {{ normal = [{Q0}, 5.0] }}', "robot.q0"),
        ('[grid]\n"robot.q0" = [[0.785, 0, -1.571]]', "expected 4 values"),
        ('[grid]\n"controller.Kv" = [[1, 2]]', "controller.Kv"),
        ('[grid]\n"obstacles.0.shape" = ["box"]', "obstacles.0.shape"),
    ],
)
def test_every_run_is_checked_before_any_starts(
    tmp_path: Path, table: str, fragment: str, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep = _write(tmp_path, f'scenario = "paper_case1"\nduration = 0.2\n{table}\n')
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("vffnull: error: "), err
    assert fragment in lines[0]
    assert not out.exists()  # nothing was run, nothing written


def test_a_combination_refused_names_the_run(tmp_path: Path) -> None:
    # each value alone is valid; together the run has eta_min > eta0
    text = """
scenario = "paper_case1"
duration = 0.2
[grid]
"field.eta0" = [0.8, 0.05]
"field.eta_min" = [0.1]
"""
    spec = load_sweep(_write(tmp_path, text))
    points = expand(spec)
    for alone in ("field.eta0=0.05", "field.eta_min=0.1"):
        load_scenario(spec.scenario_path, (alone,))  # each alone is valid
    with pytest.raises(SweepError) as info:
        check_points(spec, points)
    message = str(info.value)
    assert "run 0001 (field.eta0=0.05, field.eta_min=0.1)" in message, message
