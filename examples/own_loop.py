"""Your own control loop: vffnull's controller stepped by hand on vffnull's RK4 plant.

``build_run`` assembles what a scenario describes (robot, obstacles, field, controller);
this script then does what ``vffnull run`` does, in a loop you can change: at each control
tick it evaluates the reference and the obstacles at t, calls ``controller.step`` and holds
the torque over the plant's steps until the next tick. At the end it prints the tip error, the
clearance and the largest torque, next to what vffnull's own simulator gives for the same
scenario: the two agree to rounding, since both loops compute the same thing.

    python examples/own_loop.py                       # paper case 1, 3 s
    python examples/own_loop.py --scenario panda_sphere --duration 1
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import vffnull


def own_loop(scenario: vffnull.Scenario) -> dict[str, float]:
    """Simulate ``scenario`` in a hand-written loop; returns its figures."""
    run = vffnull.build_run(scenario)
    robot, controller = run.robot, run.controller
    ext = scenario.external_force
    plant = vffnull.Plant(
        robot,
        ext.force.position_at if ext is not None else None,
        joint_dynamics=scenario.sim.joint_dynamics,
    )
    period = scenario.controller.period  # [s] between control ticks
    substeps = scenario.sim.substeps  # plant steps per tick
    h = period / substeps  # [s] one plant step
    q, v = run.q0.copy(), np.zeros(robot.nv)
    min_clearance, max_tau = np.inf, 0.0
    ticks = round(scenario.duration / period)
    for k in range(ticks + 1):
        t = k * period
        x_r, dx_r, ddx_r = scenario.reference.evaluate(t)  # [m], [m/s], [m/s^2]
        obstacles = np.array([o.position(t) for o in run.obstacles]).reshape(-1, 3)  # [m]
        f_hat = None
        if ext is not None and ext.measured:  # the controller measures the tip force
            f_hat = ext.force.position_at(t)[list(robot.task.rows)]
        step = controller.step(q, v, x_r, dx_r, ddx_r, obstacles, f_hat, t)
        max_tau = max(max_tau, float(np.abs(step.tau).max()))  # [N m]
        if step.field is not None:
            min_clearance = min(min_clearance, float(step.field.clearance.min()))  # [m]
        if k == ticks:
            break
        for j in range(substeps):  # zero-order hold of the torque over the tick
            q, v = plant.step(t + j * h, q, v, step.tau, h)
    return {
        "final tip error [m]": float(np.linalg.norm(step.torque.e)),
        "min clearance [m]": min_clearance,
        "max |tau| [N m]": max_tau,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper_case1", help="a file or a shipped name")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    args = parser.parse_args()

    try:
        scenario = vffnull.load_scenario(args.scenario).with_duration(args.duration)
        mine = own_loop(scenario)
        summary = vffnull.run_scenario(scenario).summary  # vffnull's simulator, nothing written
    except vffnull.VffnullError as exc:  # e.g. a scenario name that is not one: one line
        sys.exit(f"own_loop.py: error: {exc}")
    theirs = {
        "final tip error [m]": summary["final_tracking_error_m"],
        "min clearance [m]": summary["min_clearance_m"],
        "max |tau| [N m]": summary["max_abs_torque_Nm"],
    }
    rate = 1.0 / scenario.controller.period
    print(f"{scenario.name}, {args.duration:g} s at {rate:g} Hz: own loop vs vffnull's simulator")
    print(f"{'':<22} {'own loop':>22} {'vffnull simulate':>22}")
    for name, value in mine.items():
        print(f"{name:<22} {value:>22.15g} {theirs[name]:>22.15g}")
    worst = max(abs(value - theirs[name]) / max(abs(value), 1e-300) for name, value in mine.items())
    print(f"largest relative difference {worst:.1e}")


if __name__ == "__main__":
    main()
