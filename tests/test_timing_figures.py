"""How run timings are reported: the first tick (kernel loading) is left out of the factor."""

from __future__ import annotations

from pathlib import Path

import pytest

from vffnull.kernel.cache import cache_present
from vffnull.sim.metrics import RunningMetrics
from vffnull.sim.simulator import SimulationResult


def _result(wall: float, first: float, timed: float) -> SimulationResult:
    return SimulationResult(
        series={},
        metrics=RunningMetrics(2.0, 0).finish(),
        status="ok",
        error=None,
        ticks=1001,
        wall_time=wall,
        sim_time=1.0,
        first_tick_time=first,
        timed_sim_time=timed,
    )


def test_real_time_factor_leaves_out_the_first_tick() -> None:
    assert _result(10.0, 8.0, 4.0).real_time_factor == pytest.approx(2.0)
    assert _result(1.0, 1.0, 0.999).real_time_factor is None
    assert _result(1.0, 0.0, 0.0).real_time_factor is None


def test_cache_present_looks_in_numba_cache_dir(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert not cache_present()
    folder = tmp_path / "kernel_abc"
    folder.mkdir()
    (folder / "decompose.decompose-17.py311.1.nbc").write_bytes(b"")
    assert cache_present()


def test_the_assembly_time_is_reported() -> None:
    """The summary's assembly_wall_s is the time build_run took (a cold numba cache compiles
    most of the kernels there); a run assembled beforehand keeps its own; the command's line
    names it from a second on."""
    import vffnull
    from vffnull.app.report import format_summary

    scenario = vffnull.load_scenario("paper_case1").with_duration(0.01)
    out = vffnull.run_scenario(scenario, plots=False, replay=False)
    assert out.summary["assembly_wall_s"] == out.run.assembly_time > 0.0
    run = vffnull.build_run(scenario)
    again = vffnull.run_scenario(run, plots=False, replay=False)
    assert again.summary["assembly_wall_s"] == run.assembly_time
    line = format_summary(out.summary | {"assembly_wall_s": 14.2, "out_dir": "o"}).splitlines()[0]
    assert ", after 14.2 s of assembly" in line
