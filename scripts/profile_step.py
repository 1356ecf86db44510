"""Profile ``Controller.step`` at the bench states (cProfile, sorted by own time).

    .venv/bin/python scripts/profile_step.py [planar_4dof|panda] [calls]

The states are those of ``vffnull bench`` (consecutive control ticks of the scenario's bench
window). Profiling inflates Python-level costs; use ``vffnull bench`` for timings.
"""

from __future__ import annotations

import cProfile
import pstats
import sys

from vffnull.bench.command import _order, capture_states, load_bench_run


def main() -> None:
    robot = sys.argv[1] if len(sys.argv) > 1 else "planar_4dof"
    calls = int(sys.argv[2]) if len(sys.argv) > 2 else 5000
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
