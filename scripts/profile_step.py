"""Profile ``Controller.step`` at the bench states (cProfile, sorted by own time).

    .venv/bin/python scripts/profile_step.py [--robot planar_4dof|panda] [--calls N]

The states are those of ``vffnull bench`` (consecutive control ticks of the scenario's bench
window). Profiling inflates Python-level costs; use ``vffnull bench`` for timings.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats

from vffnull.bench.command import BENCH_ROBOTS, _order, capture_states, load_bench_run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", choices=sorted(BENCH_ROBOTS), default="planar_4dof")
    parser.add_argument("--calls", type=int, default=5000, help="steps profiled (default 5000)")
    args = parser.parse_args()
    if args.calls < 1:
        parser.error(f"--calls must be >= 1, got {args.calls}")
    robot, calls = args.robot, args.calls
    states = capture_states(robot)
    controller = load_bench_run(robot).controller
    order = _order(len(states), calls)

    def run() -> None:
        for i in order:
            s = states[i]
            controller.step(s.q, s.v, s.x_r, s.dx_r, s.ddx_r, s.positions, None, s.t)

    run()
    profile = cProfile.Profile()
    profile.runcall(run)
    stats = pstats.Stats(profile)
    stats.sort_stats("tottime").print_stats(25)


if __name__ == "__main__":
    main()
