"""vffnull's controller driving a MuJoCo simulation of the same URDF, in your own loop.

``build_run`` assembles the scenario's robot, obstacles and controller; the loop below calls
``controller.step`` at each control tick and holds its torque over the plant's steps, as
``vffnull run`` does. The plant is MuJoCo (``vffnull.sim.MujocoPlant``: the scenario's URDF
compiled by MuJoCo, its RK4 integrator at ``sim.dt``, the torque in ``qfrc_applied``; its
``model`` and ``data`` are MuJoCo's own MjModel and MjData), then, for comparison, vffnull's
own Pinocchio plant in the same loop. Two independent implementations of the robot's dynamics
give the same closed loop: the script prints the tip error, the clearance and the torque of
each and how far apart they are (about 1e-15 for paper case 1). In a scenario file the same
choice is one key, ``sim.plant = "mujoco"``.

Needs MuJoCo: ``pip install vffnull[mujoco]``.

    python examples/mujoco_plant.py                       # paper case 1, 3 s
    python examples/mujoco_plant.py --scenario panda_sphere --duration 1
"""

from __future__ import annotations

import argparse
import sys
from typing import NamedTuple

import numpy as np

import vffnull
from vffnull.sim import MujocoPlant, Plant, SimPlant


class LoopResult(NamedTuple):
    """What the loop measured."""

    final_error: float  # [m] |e| at the end
    min_clearance: float  # [m] over the run
    max_tau: float  # [N m] max |tau_i| over the run
    angles: np.ndarray  # [rad or m] the joint values at each tick, (ticks + 1, n)


def own_loop(scenario: vffnull.Scenario, plant_kind: str) -> LoopResult:
    """Simulate ``scenario`` in a hand-written loop on the plant ``plant_kind``."""
    run = vffnull.build_run(scenario)
    robot, controller = run.robot, run.controller
    ext = scenario.external_force
    force = ext.force.position_at if ext is not None else None  # [N] at the tip, world frame
    dynamics = scenario.sim.joint_dynamics
    plant: SimPlant
    if plant_kind == "mujoco":
        plant = MujocoPlant(robot, force, joint_dynamics=dynamics)
    else:
        plant = Plant(robot, force, joint_dynamics=dynamics)
    period = scenario.controller.period  # [s] between control ticks
    substeps = scenario.sim.substeps  # plant steps per tick
    h = period / substeps  # [s] one plant step
    q, v = run.q0.copy(), np.zeros(robot.nv)
    min_clearance, max_tau = np.inf, 0.0
    angles = []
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
        angles.append(robot.joint_values(q))
        if k == ticks:
            break
        for j in range(substeps):  # zero-order hold of the torque over the tick
            q, v = plant.step(t + j * h, q, v, step.tau, h)
    return LoopResult(
        float(np.linalg.norm(step.torque.e)), min_clearance, max_tau, np.array(angles)
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper_case1", help="a file or a shipped name")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    args = parser.parse_args()
    try:
        scenario = vffnull.load_scenario(args.scenario).with_duration(args.duration)
        mujoco = own_loop(scenario, "mujoco")
        pinocchio = own_loop(scenario, "pinocchio")
    except vffnull.VffnullError as exc:  # e.g. MuJoCo not installed: one line, no traceback
        sys.exit(f"mujoco_plant.py: error: {exc}")

    rate = 1.0 / scenario.controller.period
    print(f"{scenario.name}, {args.duration:g} s at {rate:g} Hz: MuJoCo vs vffnull's plant")
    print(f"{'':<22} {'MuJoCo':>22} {'vffnull (Pinocchio)':>22} {'difference':>11}")
    names = ("final tip error [m]", "min clearance [m]", "max |tau| [N m]")
    for name, value, other in zip(names, mujoco[:3], pinocchio[:3], strict=True):
        print(f"{name:<22} {value:>22.15g} {other:>22.15g} {abs(value - other):>11.1e}")
    dq = np.abs(mujoco.angles - pinocchio.angles).max()
    print(f"{'max |q difference|':<22} {dq:>45.1e} rad over {len(mujoco.angles)} ticks")


if __name__ == "__main__":
    main()
