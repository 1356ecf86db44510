"""Sweeps on Ray: a local Ray instance gives the local pool's rows to the last bit; without Ray,
``--ray`` says how to install it in one line.

The Ray test is skipped, with its reason shown, where Ray is not installed (``make test``
installs it: the ``ray`` extra); under ``CI=true`` a missing Ray fails it.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pytest

from vffnull.app.cli import main
from vffnull.app.sweep import INSTALL_HINT, run_sweep

TIMING = {"wall_time_s", "first_tick_wall_s", "real_time_factor"}
SWEEP = """
scenario = "paper_case1"
duration = 0.2
[grid]
"field.gamma" = [0.02, 0.08]
[random]
samples = 1
seed = 4
"field.eta0" = { uniform = [0.6, 1.0] }
"""
HAVE_RAY = importlib.util.find_spec("ray") is not None


def _rows(outcome: object) -> list[dict]:
    rows = []
    for row in outcome.rows:  # type: ignore[attr-defined]
        summary = {k: v for k, v in row["summary"].items() if k not in TIMING}
        rows.append(row | {"summary": summary})
    return rows


def test_ray_local_instance_gives_the_pool_rows(tmp_path: Path) -> None:
    if not HAVE_RAY:
        if os.environ.get("CI") == "true":
            pytest.fail("Ray is not installed (make test installs the ray extra)")
        pytest.skip("Ray is not installed: pip install -e '.[dev,ray]' (make install) runs this")
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    pool = run_sweep(sweep, tmp_path / "pool", workers=2, stream=None)
    ray = run_sweep(sweep, tmp_path / "ray", workers=2, ray=True, stream=None)
    assert pool.code == ray.code == 0
    assert _rows(ray) == _rows(pool)
    for row in ray.rows:
        assert (tmp_path / "ray" / "runs" / row["run"] / "timeseries.npz").is_file()
    assert (tmp_path / "ray" / "sweep.csv").is_file()
    import ray as ray_module

    assert not ray_module.is_initialized()  # the local instance was stopped


def test_ray_missing_says_how_to_install_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    assert main(["sweep", str(sweep), "--ray", "--out", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == [f"vffnull: error: {INSTALL_HINT}"]
    assert "pip install 'vffnull[ray]'" in lines[0]
    assert not (tmp_path / "out").exists()


def test_ray_option_before_the_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # `vffnull sweep --ray SWEEP.toml`: the file is not taken for a cluster address
    monkeypatch.setitem(sys.modules, "ray", None)
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    assert main(["sweep", "--ray", str(sweep)]) == 2
    assert INSTALL_HINT in capsys.readouterr().err
