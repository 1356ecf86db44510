"""Tell the step's own tail from the machine's: each bench state timed many times.

``vffnull bench`` reports the 99th percentile of 10,000 calls; on a shared machine that tail
mostly measures the other jobs. Here every recorded bench state (the same 1,000 consecutive
ticks) is stepped ``--rounds`` times in turn, and two distributions are printed:

- the **best time of each state**: what that state costs when nothing interrupts it (its
  median and 99th percentile say whether some states are slower by nature, e.g. more pairs
  with a force);
- **all calls**: median, 99th and 99.9th percentile, and the 99th percentile of each round.

Usage::

    .venv/bin/python scripts/step_tail.py [--robot panda|planar_4dof] [--rounds 15]
"""

from __future__ import annotations

import argparse
import gc
import time

import numpy as np

from vffnull.bench.command import BENCH_ROBOTS, capture_states, load_bench_run


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", choices=sorted(BENCH_ROBOTS), default="panda")
    parser.add_argument("--rounds", type=int, default=15, help="calls per state (>= 2)")
    args = parser.parse_args()
    if args.rounds < 2:
        parser.error("--rounds must be at least 2")
    states = capture_states(args.robot)
    controller = load_bench_run(args.robot).controller

    def step(i: int) -> object:
        s = states[i]
        # as in the bench: the step and reading its torque
        return controller.step(s.q, s.v, s.x_r, s.dx_r, s.ddx_r, s.positions, None, s.t).tau

    for i in range(len(states)):  # warm-up, and the basis follows the states
        step(i)
    times = np.empty((args.rounds, len(states)))
    clock = time.perf_counter_ns
    gc.disable()
    try:
        for r in range(args.rounds):
            order = range(len(states)) if r % 2 == 0 else range(len(states) - 1, -1, -1)
            for i in order:
                t0 = clock()
                step(i)
                times[r, i] = (clock() - t0) * 1e-3
    finally:
        gc.enable()
    best = times.min(axis=0)
    flat = times.ravel()
    print(f"{args.robot}: {len(states)} states x {args.rounds} rounds [us]")
    print(
        f"  best of each state: median {np.median(best):.1f}, p99 {np.percentile(best, 99):.1f}, "
        f"max {best.max():.1f}"
    )
    print(
        f"  all calls:          median {np.median(flat):.1f}, p99 {np.percentile(flat, 99):.1f}, "
        f"p99.9 {np.percentile(flat, 99.9):.1f}"
    )
    rounds = " ".join(f"{x:.0f}" for x in np.percentile(times, 99, axis=1))
    print(f"  p99 of each round:  {rounds}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
