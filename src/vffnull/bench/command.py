"""``vffnull bench``: how long the controller step takes, against what Pinocchio allows.

For each robot (the planar arm in paper case 1's set-up, the Panda in panda_sphere's), in one
process:

- **states**: the scenario is simulated and every control tick of a one-second window in which
  the obstacle is within eta0 of some links is recorded (q, v, reference, obstacle positions);
  the timed calls replay these consecutive states forward then backward, so the transported
  null-space basis moves as it does at 1 kHz;
- **step**: ``Controller.step`` (per-step terms, decomposition, distances, field, control law)
  and reading its torque, median and 99th percentile over ``calls`` timed calls after a
  warm-up of ``calls // 10``;
- **floor**: the Pinocchio and coal calls that the step makes at the same states, and nothing
  else, timed alone (same call count, same warm-up; the figures take turns in blocks of 1,000
  calls, so that a slower phase of a shared machine weighs on all of them): the algorithms
  and queries, and the binding calls that read their results (distances, normals, witness
  points, ``data.J``);
  ``floor_algorithms_us_median`` leaves those reads out;
- **naive**: the same law written the straightforward way (:mod:`vffnull.bench.naive`);
- **sim**: the real-time factor of simulating the whole scenario (RK4 plant, logging, metrics and
  field included; no plots, no replay), the median of three runs after an untimed 0.05 s
  warm-up run that loads (or compiles, on a cold cache) the numba kernels of
  :mod:`vffnull.kernel`; ``sim_tick_us`` is the wall time of one control tick it implies;
- **sim floor**: the library calls of one simulated tick alone, the step's floor and the
  plant's (four ABA, four ``integrate``), timed with the others; ``sim_floor_real_time_factor``
  is the control period over it, the factor that no code around these calls could beat (at
  these states; ticks with fewer pairs inside eta0 read fewer of coal's results);
  ``sim_tick_over_floor`` is the simulated tick over its floor, each run's tick against a block
  of floor calls timed just before and after that run (the median over the runs), so that
  both sides of the ratio see the same minutes of a shared machine.

Timing: ``time.perf_counter_ns`` around each call, Python's garbage collector disabled while
timing (it is re-enabled after each measurement).
"""

from __future__ import annotations

import gc
import json
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from vffnull.app.runner import Run, build_run, simulate_run
from vffnull.app.summary import package_versions
from vffnull.bench.floor import BenchState, floor_calls, plant_floor_calls, read_pairs
from vffnull.bench.naive import NaiveController
from vffnull.bench.report import format_report, machine, targets_met
from vffnull.errors import VffnullError
from vffnull.resources import shipped_scenarios_folder
from vffnull.scenario import load_scenario
from vffnull.sim.plant import Plant
from vffnull.sim.simulator import TickInfo, simulate

__all__ = [
    "BENCH_ROBOTS",
    "BenchState",
    "capture_states",
    "floor_calls",
    "read_pairs",
    "run_bench",
]

# robot -> (scenario file, start of the one-second window of recorded states [s])
BENCH_ROBOTS: dict[str, tuple[str, float]] = {
    "planar_4dof": ("paper_case1.toml", 1.0),
    "panda": ("panda_sphere.toml", 2.0),
}
WINDOW = 1.0  # [s] of consecutive control ticks
SIM_RUNS = 3  # simulations of the scenario; the figure is their median
BLOCK = 1000  # consecutive timed calls of one figure before the next figure's turn


def load_bench_run(robot: str) -> Run:
    """The assembled scenario of a bench robot."""
    return build_run(load_scenario(shipped_scenarios_folder() / BENCH_ROBOTS[robot][0]))


def capture_states(robot: str) -> list[BenchState]:
    """Every control tick of the bench window of ``robot``'s scenario."""
    run = load_bench_run(robot)
    scen = run.scenario
    start = BENCH_ROBOTS[robot][1]
    states: list[BenchState] = []

    def keep(info: TickInfo) -> None:
        if info.t >= start - 1e-9:
            ref = scen.reference.evaluate(info.t)
            states.append(
                BenchState(
                    info.t,
                    info.q.copy(),
                    info.step.terms.v.copy(),
                    ref.position,
                    ref.velocity,
                    ref.acceleration,
                    info.obstacle_positions.copy(),
                )
            )

    simulate_run(run, keep, duration=start + WINDOW - 0.5 * scen.controller.period)
    return states


def _order(n_states: int, calls: int) -> list[int]:
    """State indices for ``calls`` calls: forward, backward, forward... (consecutive ticks)."""
    cycle = list(range(n_states)) + list(range(n_states - 2, 0, -1))
    return [cycle[k % len(cycle)] for k in range(calls)]


def _time_calls(
    fns: Sequence[Callable[[int], object]], order: list[int], warmup: int, block: int = BLOCK
) -> list[np.ndarray]:
    """Time ``fn(i)`` for each fn of ``fns`` and each i of ``order`` [us], interleaved.

    Each function first makes ``warmup`` untimed calls; then the functions take turns, ``block``
    consecutive calls each, until each has made its calls over the whole ``order``, so that a
    slower phase of a shared machine weighs on every figure alike.
    """
    for fn in fns:
        for i in order[:warmup]:
            fn(i)
    out = [np.empty(len(order)) for _ in fns]
    clock = time.perf_counter_ns
    enabled = gc.isenabled()
    gc.disable()
    try:
        for start in range(0, len(order), block):
            for fn, times in zip(fns, out, strict=True):
                for k in range(start, min(start + block, len(order))):
                    i = order[k]
                    t0 = clock()
                    fn(i)
                    times[k] = clock() - t0
    finally:
        if enabled:
            gc.enable()
    return [times * 1e-3 for times in out]


def _naive(run: Run) -> NaiveController:
    c = run.controller
    params = run.field.params
    return NaiveController(c.robot, c.gains, c.q_rest, run.obstacles, params, c.policy)


def bench_robot(robot: str, calls: int) -> dict[str, Any]:
    """All the figures of one robot (see the module docstring)."""
    run = load_bench_run(robot)
    scen = run.scenario
    warm = load_bench_run(robot)  # untimed: loads (or compiles) the numba kernels
    simulate(warm.controller, warm.q0, scen.reference, warm.obstacles, 0.05)
    states = capture_states(robot)
    order = _order(len(states), calls)
    warmup = max(calls // 10, 1)

    controller = load_bench_run(robot).controller
    eta0 = run.field.params.eta0

    def step(i: int) -> object:
        s = states[i]
        # the torque is read: the step's product, which the timing includes
        return controller.step(s.q, s.v, s.x_r, s.dx_r, s.ddx_r, s.positions, None, s.t).tau

    active, pairs, read = [], [], []
    field = controller.field
    assert field is not None
    for s in states:
        st = controller.step(s.q, s.v, s.x_r, s.dx_r, s.ddx_r, s.positions, None, s.t)
        assert st.field is not None
        pairs.append(field.last_pairs)
        read.append(read_pairs(field, st.field))
        active.append(int(np.sum(st.field.eta <= eta0)))
    controller.reset()
    floor_controller = load_bench_run(robot).controller  # its own data: both floors share it
    floor = floor_calls(floor_controller)
    algorithms = floor_calls(floor_controller, reads=False)
    plant_floor = plant_floor_calls(Plant(run.robot))
    tau = np.zeros(run.robot.nv)

    def tick_floor(i: int) -> None:
        floor(states[i], pairs[i], read[i])
        plant_floor(states[i], tau)

    # each simulated run between two blocks of its tick's floor: the ratio of the two is taken
    # over the same minutes, whatever else the machine is doing then
    period_us = scen.controller.period * 1e6
    sims, ratios = [], []
    for k in range(SIM_RUNS):
        before = _time_calls([tick_floor], order[:BLOCK], BLOCK // 10)[0]
        sims.append(simulate_run(run if k == 0 else load_bench_run(robot)))
        after = _time_calls([tick_floor], order[:BLOCK], BLOCK // 10)[0]
        tick_us = period_us * sims[-1].wall_time / sims[-1].sim_time
        ratios.append(tick_us / float(np.median(np.concatenate([before, after]))))
    factors = [r.sim_time / r.wall_time for r in sims]
    sim = sims[0]
    rtf = float(np.median(factors))

    naive = _naive(load_bench_run(robot))

    def naive_step(i: int) -> object:
        s = states[i]
        return naive.step(s.q, s.v, s.x_r, s.dx_r, s.ddx_r, s.positions)

    step_us, floor_us, algorithms_us, naive_us, tick_floor_us = _time_calls(
        [
            step,
            lambda i: floor(states[i], pairs[i], read[i]),
            lambda i: algorithms(states[i], pairs[i], ()),
            naive_step,
            tick_floor,
        ],
        order,
        warmup,
    )
    med = float(np.median(step_us))
    fmed = float(np.median(floor_us))
    nmed = float(np.median(naive_us))
    tick_floor_med = float(np.median(tick_floor_us))
    return {
        "scenario": scen.name,
        "n": run.robot.nv,
        "m": run.robot.task.dim,
        "states": len(states),
        "window_s": [states[0].t, states[-1].t],
        "pairs_within_eta0": [min(active), max(active)],
        "coal_queries_per_step": [min(map(len, pairs)), max(map(len, pairs))],
        "calls": calls,
        "step_us_median": med,
        "step_us_p99": float(np.percentile(step_us, 99)),
        "floor_us_median": fmed,
        "floor_algorithms_us_median": float(np.median(algorithms_us)),
        "naive_us_median": nmed,
        "step_over_floor": med / fmed,
        "naive_over_step": nmed / med,
        "sim_real_time_factor": rtf,
        "sim_real_time_factors": factors,
        "sim_tick_us": period_us / rtf,
        "sim_floor_us_median": tick_floor_med,
        "sim_floor_real_time_factor": period_us / tick_floor_med,
        "sim_tick_over_floor": float(np.median(ratios)),
        "sim_tick_over_floor_runs": ratios,
        "sim_status": sim.status,
        "sim_duration_s": sim.sim_time,
        "sim_wall_s": [r.wall_time for r in sims],
    }


#: the most timed calls per measurement (10^6 takes minutes a robot)
MAX_CALLS = 1_000_000


def run_bench(robot: str, as_json: bool = False, calls: int = 10000) -> int:
    """Measure and print the figures; the exit code of ``vffnull bench``.

    Args:
        robot: ``"planar_4dof"``, ``"panda"`` or ``"all"``.
        as_json: Print one JSON object instead of a table.
        calls: Timed calls per measurement (at least 10,000 for reported figures).
    """
    if robot != "all" and robot not in BENCH_ROBOTS:
        raise VffnullError(f"bench: unknown robot {robot!r}; valid: {', '.join(BENCH_ROBOTS)}, all")
    if not 1 <= calls <= MAX_CALLS:
        raise VffnullError(f"bench: --calls must be in [1, {MAX_CALLS:,}], got {calls}")
    names = list(BENCH_ROBOTS) if robot == "all" else [robot]
    robots = {name: bench_robot(name, calls) for name in names}
    report = {
        "command": "vffnull bench " + " ".join(sys.argv[2:]) if len(sys.argv) > 1 else "",
        "calls": calls,
        "timing": (
            "perf_counter_ns per call, GC disabled while timing, warm-up calls // 10 "
            f"(numba compilation / cache load excluded: done before any timing); step, floor, "
            f"naive and sim floor take turns in blocks of {BLOCK} calls"
        ),
        "machine": machine(),
        "versions": package_versions(),
        "robots": robots,
        "targets_met": targets_met(robots),
    }
    if as_json:
        print(json.dumps(report, indent=2))
    else:
        print(format_report(report))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(run_bench("all", "--json" in sys.argv))
