"""Sweep throughput: runs per second of one sweep with 1 worker and with N, in one process tree.

The sweep: paper case 1 (its full 10 s) at ``--runs`` values of ``field.gamma`` (8 by
default). Each measurement is a whole ``run_sweep`` into a fresh folder: checking every run,
starting the pool (spawned workers import vffnull, load the robot and the numba kernels from
the cache), the runs, writing their folders, sweep.csv, sweep.json and sweep.png. The numba
cache is filled first (untimed). With ``--rounds R`` the two measurements take turns R times
(so that a slower phase of a shared machine weighs on both) and the medians are reported.

Before each round, the machine's own ratio is measured: N plain simulations (3 s of paper
case 1) on N processes at once, over the same N one after another on one process; on a shared
machine it tells how much of the sweep's ratio is the machine's (1 / N on idle cores).

Also printed, for the estimate of a large sweep: the time to check one run, the result bytes of
one run (what a worker sends back), and the simulated seconds per wall second of one run.

Usage::

    .venv/bin/python scripts/bench_sweep.py [--workers N] [--runs 8] [--rounds 1] [--json]

Target (issue 14): on a 2-core machine, 2 workers finish the 8-run sweep in <= 0.7 of the
time of 1 worker.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import statistics
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from vffnull.app.runner import simulate_run
from vffnull.app.summary import package_versions
from vffnull.app.sweep import (
    check_points,
    default_workers,
    expand,
    load_run,
    load_sweep,
    run_sweep,
)
from vffnull.bench.report import machine

TARGET_RATIO = 0.7
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def _sweep_file(folder: Path, runs: int) -> Path:
    gammas = ", ".join(repr(0.02 + 0.01 * k) for k in range(runs))
    path = folder / "bench_sweep.toml"
    path.write_text(f'scenario = "paper_case1"\n[grid]\n"field.gamma" = [{gammas}]\n')
    return path


def _simulate(seconds: float) -> float:
    """Wall time [s] of one plain simulation of paper case 1 (in a pool's worker)."""
    run = load_run(SCENARIOS / "paper_case1.toml", (), None)
    start = time.perf_counter()
    simulate_run(run, duration=seconds)
    return time.perf_counter() - start


def _capacity(workers: int, seconds: float = 3.0) -> float:
    """What this machine allows at the moment: the wall time of ``workers`` plain simulations on
    ``workers`` processes over that of the same simulations one after another on one process
    (1 / workers on idle cores, 1 when only one core is free)."""
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=context) as pool:
        list(pool.map(_simulate, [0.01] * workers))  # start the workers, load the kernels
        start = time.perf_counter()
        list(pool.map(_simulate, [seconds] * workers))
        parallel = time.perf_counter() - start
    with ProcessPoolExecutor(1, mp_context=context) as pool:
        pool.submit(_simulate, 0.01).result()
        start = time.perf_counter()
        for _ in range(workers):
            pool.submit(_simulate, seconds).result()
        serial = time.perf_counter() - start
    return parallel / serial


def _timed(sweep: Path, out: Path, workers: int) -> tuple[float, dict]:
    start = time.perf_counter()
    outcome = run_sweep(sweep, out, workers=workers, stream=None)
    wall = time.perf_counter() - start
    if outcome.code != 0:
        raise SystemExit(f"bench_sweep: the sweep did not end ok (exit {outcome.code})")
    return wall, outcome.rows[0]["summary"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=default_workers(), help="N (cores)")
    parser.add_argument("--runs", type=int, default=8, help="runs of the sweep (8)")
    parser.add_argument("--rounds", type=int, default=1, help="turns of the two measurements")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="vffnull-bench-sweep-") as tmp:
        folder = Path(tmp)
        sweep = _sweep_file(folder, args.runs)
        warm = folder / "warm.toml"  # fills the numba cache; untimed
        warm.write_text(
            'scenario = "paper_case1"\nduration = 0.05\n[grid]\n"field.gamma" = [0.05]\n'
        )
        run_sweep(warm, folder / "warm", workers=1, stream=None)
        spec = load_sweep(sweep)
        points = expand(spec)
        start = time.perf_counter()
        check_points(spec, points)
        check_s = (time.perf_counter() - start) / len(points)
        load_before = os.getloadavg()
        one, many, capacity = [], [], []
        summary: dict = {}
        for r in range(args.rounds):
            capacity.append(_capacity(args.workers))
            one.append(_timed(sweep, folder / f"one{r}", 1)[0])
            wall, summary = _timed(sweep, folder / f"many{r}", args.workers)
            many.append(wall)
        run_dir = folder / "one0" / "runs" / points[0].run_id
        result_bytes = sum(p.stat().st_size for p in run_dir.iterdir() if p.name != "run.json")
    t1, tn = statistics.median(one), statistics.median(many)
    report = {
        "sweep": f"paper_case1, {args.runs} runs of {summary['duration_s']} s (field.gamma)",
        "workers": args.workers,
        "rounds": args.rounds,
        "wall_s_1_worker": one,
        "wall_s_n_workers": many,
        "runs_per_s_1_worker": args.runs / t1,
        "runs_per_s_n_workers": args.runs / tn,
        "ratio_n_over_1": tn / t1,
        "target_ratio_max": TARGET_RATIO,
        "target_met": tn / t1 <= TARGET_RATIO,
        "machine_ratio": capacity,
        "check_ms_per_run": 1e3 * check_s,
        "result_bytes_per_run": result_bytes,
        "real_time_factor_of_a_run": summary["real_time_factor"],
        "load_average_1min_before_after": [load_before[0], os.getloadavg()[0]],
        "machine": machine(),
        "versions": package_versions(),
    }
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"sweep: {report['sweep']}, {args.rounds} round(s); machine: {report['machine']}")
    print(f"  load average (1 min) before / after: {load_before[0]:.2f} / {os.getloadavg()[0]:.2f}")
    print(f"  1 worker : {t1:6.1f} s  {report['runs_per_s_1_worker']:.3f} runs/s")
    print(f"  {args.workers} workers: {tn:6.1f} s  {report['runs_per_s_n_workers']:.3f} runs/s")
    met = "met" if report["target_met"] else "not met"
    print(f"  ratio {tn / t1:.2f} (target <= {TARGET_RATIO} on 2 cores: {met})")
    shown = ", ".join(f"{c:.2f}" for c in capacity)
    print(
        f"  machine's own ratio ({args.workers} plain simulations in parallel / in turn): {shown}"
    )
    print(
        f"  check {report['check_ms_per_run']:.1f} ms/run, result {result_bytes / 1e3:.0f} kB/run, "
        f"a run at x{summary['real_time_factor']:.1f} real time"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
