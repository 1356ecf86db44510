"""The shipped scenarios and robots (vffnull.resources): found by name from any folder, listed
with their descriptions, and a name that matches nothing says what ships."""

from __future__ import annotations

from pathlib import Path

import pytest

import vffnull
from vffnull.app.cli import main
from vffnull.app.sweep import load_sweep
from vffnull.model.robot import resolve_urdf
from vffnull.resources import (
    compute_shipped,
    find_shipped_robot,
    find_shipped_scenario,
    shipped_robots_folder,
    shipped_scenarios_folder,
)

ROOT = Path(__file__).resolve().parents[1]


def test_the_package_sees_the_top_level_folders() -> None:
    # in a checkout the package's _data links lead to the top-level folders
    assert shipped_scenarios_folder() == ROOT / "scenarios"
    assert shipped_robots_folder() == ROOT / "robots"
    assert find_shipped_scenario("paper_case1") == ROOT / "scenarios" / "paper_case1.toml"
    assert find_shipped_scenario("paper_case1.toml") == ROOT / "scenarios" / "paper_case1.toml"
    assert find_shipped_robot("planar_4dof") == ROOT / "robots" / "planar_4dof.urdf"
    for name in ("scenarios/paper_case1", "../scenarios/paper_case1", "", "..", "nope"):
        assert find_shipped_scenario(name) is None


def test_shipped_lists_every_file_with_its_description() -> None:
    shipped = compute_shipped()
    assert [f.name for f in shipped.scenarios] == ["panda_sphere", "paper_case1", "paper_case2"]
    assert [(f.name, f.description) for f in shipped.sweeps] == [
        ("sweep_case1", "sweep of paper_case1.toml")
    ]
    assert [(f.name, f.description) for f in shipped.robots] == [("planar_4dof", "4 moving joints")]
    case1 = vffnull.load_scenario(ROOT / "scenarios" / "paper_case1.toml")
    assert shipped.scenarios[1].description == case1.description


def test_names_resolve_from_another_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    s = vffnull.load_scenario("paper_case1", ["field.gamma=0.1"])
    assert s.source == str(ROOT / "scenarios" / "paper_case1.toml")
    assert s.robot.urdf == ROOT / "robots" / "planar_4dof.urdf"  # relative to the file
    assert s.raw["field"]["gamma"] == 0.1
    assert load_sweep("sweep_case1").scenario_path == ROOT / "scenarios" / "paper_case1.toml"
    path, dirs = resolve_urdf("planar_4dof")
    assert path == ROOT / "robots" / "planar_4dof.urdf" and ROOT / "robots" in dirs


def test_a_copied_shipped_scenario_runs_anywhere(tmp_path: Path) -> None:
    """The paper's scenarios name their URDF by file name: copied into another folder, the
    copy finds the shipped robot; a URDF of that name beside the copy comes first; a name of
    neither is refused, listing the shipped robots."""
    copy = tmp_path / "mine.toml"
    copy.write_text((ROOT / "scenarios" / "paper_case1.toml").read_text())
    assert vffnull.load_scenario(copy).robot.urdf == ROOT / "robots" / "planar_4dof.urdf"
    own = tmp_path / "planar_4dof.urdf"
    own.write_text((ROOT / "robots" / "planar_4dof.urdf").read_text())
    assert vffnull.load_scenario(copy).robot.urdf == own
    copy.write_text(copy.read_text().replace('"planar_4dof.urdf"', '"planar_5dof.urdf"'))
    refused = (
        r"robot\.urdf: URDF file not found: 'planar_5dof\.urdf' .*robot's: planar_4dof\.urdf\)"
    )
    with pytest.raises(vffnull.ScenarioError, match=refused):
        vffnull.load_scenario(copy)


def test_a_local_file_wins_over_a_shipped_name(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    text = (ROOT / "scenarios" / "paper_case1.toml").read_text()
    text = text.replace('name = "paper_case1"', 'name = "mine"')
    Path("paper_case1").write_text(text)
    assert vffnull.load_scenario("paper_case1").name == "mine"


def test_a_name_finds_its_toml_file_here_first(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    """``vffnull run NAME`` with NAME.toml in the current folder runs that file (a copy of a
    shipped scenario, edited, is what the user means), saying so when it shadows a shipped
    file; a name of neither is not found."""
    monkeypatch.chdir(tmp_path)
    text = (ROOT / "scenarios" / "paper_case1.toml").read_text()  # (a copy runs anywhere)
    Path("myscen.toml").write_text(text.replace('name = "paper_case1"', 'name = "mine"'))
    Path("paper_case1.toml").write_text(text.replace('name = "paper_case1"', 'name = "copy"'))
    with caplog.at_level("WARNING", logger="vffnull.scenario"):
        assert vffnull.load_scenario("myscen").name == "mine"
        assert not caplog.records
        assert vffnull.load_scenario("paper_case1").name == "copy"
    (record,) = caplog.records
    assert "running ./paper_case1.toml of the current folder, not the shipped" in record.message
    assert vffnull.load_scenario("paper_case1.toml").name == "copy"  # (a path, as given)
    Path("sweep_mine.toml").write_text('scenario = "myscen.toml"\n[grid]\n"field.gamma" = [1]\n')
    assert load_sweep("sweep_mine").scenario_path == tmp_path / "myscen.toml"


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("paper_cas1", "paper_cas1: scenario file not found; close shipped names: paper_case1"),
        (
            "nothing",
            "nothing: scenario file not found; shipped scenarios: panda_sphere, paper_case1, "
            "paper_case2 (see `vffnull scenarios`)",
        ),
        ("sub/paper_case1", "sub/paper_case1: scenario file not found"),
    ],
)
def test_an_unknown_name_says_what_ships(
    name: str, message: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(vffnull.ScenarioError) as info:
        vffnull.load_scenario(name)
    assert str(info.value).startswith(message)
    if "/" in name:
        assert str(info.value) == message


def test_scenarios_command(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out.splitlines()
    case1 = vffnull.load_scenario(ROOT / "scenarios" / "paper_case1.toml")
    assert out[0] == "scenarios (vffnull run NAME):"
    assert f"  paper_case1   {case1.description}" in out
    assert "  sweep_case1   sweep of paper_case1.toml" in out
    assert "  planar_4dof   4 moving joints" in out
    assert f"  {ROOT / 'scenarios'}" in out and f"  {ROOT / 'robots'}" in out
