"""How fast paper case 1 could run in Python at all: the leanest tick, against ``simulate``.

The lean tick makes, in one function, exactly the library calls and compiled kernels of a
simulated tick of paper case 1 (the step's Pinocchio and coal calls, the field's and the law's
kernels, the plant's four ABA and four ``integrate`` with its RK4 stages), and nothing else:
no result objects, no metrics, no logging, no checks beyond finiteness. It relies on the
case's shape (one obstacle, a constant reference, primitive geometry, the undamped path), reads
private attributes of the controller and the field, and is a measurement, not an API.

It checks that its final state equals ``simulate``'s bit for bit (same work), then prints both
wall times per tick, alternating, and the bound this puts on restructuring vffnull's loop.

Usage::

    .venv/bin/python scripts/lean_tick.py [--duration 10] [--rounds 3]

Exits with status 1 if the final states differ.
"""

from __future__ import annotations

import argparse
import gc
import time

import numpy as np
import pinocchio as pin

from vffnull.app.runner import simulate_run
from vffnull.bench.command import load_bench_run
from vffnull.dynamics.nullspace import NullSpaceBasis
from vffnull.kernel import (
    STATUS_OK,
    all_finite,
    field_forces,
    rk4_combine,
    rk4_stage,
    select_pairs,
    step_kernel,
)

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def lean_run(duration: float) -> np.ndarray:
    """Paper case 1 for ``duration`` [s] with the lean tick; the final configuration."""
    run = load_bench_run("planar_4dof")
    c, f = run.controller, run.field
    if len(run.obstacles) != 1 or not run.scenario.reference.is_constant or f._bounded:
        raise SystemExit("lean_tick: the scenario no longer has the shape this script assumes")
    model = run.robot.model
    data, tip_id, pdata = c.terms.data, c.terms._tip, model.createData()
    gm, gd, results = f.geometry_model, f.geometry_data, f._results
    placement = gd.oMg[f._obstacle_objects[0]]
    obstacle = run.obstacles[0]
    ref = run.scenario.reference.evaluate(0.0)
    Ks, Kp, K_theta, Kv = c._gains()
    rows, threshold, q_rest, f_hat = c._rows, c.policy.threshold, c.q_rest, np.zeros(2)
    groups = f.n_links
    best_k, active, points, mags = f._scratch
    j0, j1, j_shape = c._views["J_N"]
    t0, t1, _ = c._views["tau"]
    q, v = run.q0.copy(), np.zeros(model.nv)
    h = run.scenario.controller.period
    dq, v2, v3, v4 = (np.empty(model.nv) for _ in range(4))
    J_N = None
    for k in range(round(duration / h)):
        t = k * h
        position = obstacle.position(t)
        # the step's terms
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        tip = pin.updateFramePlacement(model, data, tip_id).translation
        M = pin.crba(model, data, q)
        Minv = pin.computeMinverse(model, data, q)
        C = pin.computeCoriolisMatrix(model, data, q, v)
        g = pin.computeGeneralizedGravity(model, data, q)
        J6 = pin.getFrameJacobian(model, data, tip_id, _LWA)
        dJ6 = pin.getFrameJacobianTimeVariation(model, data, tip_id, _LWA)
        if J_N is None:
            J_N = NullSpaceBasis(J6[list(run.robot.task.rows)]).J_N
        # the field
        pin.updateGeometryPlacements(model, data, gm, gd)
        placement.translation = position
        pin.computeDistances(gm, gd)
        ds = np.array([r.min_distance for r in results])
        best, state = np.empty(groups), np.empty(groups, dtype=np.int8)
        n_active = select_pairs(
            ds, f._ptr, f._simple, f._consts, 1, best, best_k, state, active, mags
        )
        tau_e = np.zeros(model.nv)
        if n_active:
            normals = np.empty((n_active, 3))
            nearest = best_k.tolist()
            for j, group in enumerate(active[:n_active].tolist()):
                res = results[nearest[group]]
                normals[j] = res.normal
                points[j] = res.getNearestPoint1()
            field_forces(
                data.J,
                f._support_t,
                1,
                active[:n_active],
                best,
                normals,
                points[:n_active],
                mags[:n_active],
                tau_e,
            )
        # the law
        q_err = pin.difference(model, q_rest, q)
        buf = np.empty(c._size)
        status = step_kernel(
            M, Minv, C, g, J6, dJ6, tip, rows, v, J_N, ref.position, ref.velocity,
            ref.acceleration, q_err, tau_e, f_hat, Ks, Kp, K_theta, Kv, threshold, buf,
        )  # fmt: skip
        if status != STATUS_OK:
            raise SystemExit(f"lean_tick: t = {t:.3f} s left the undamped path")
        J_N = buf[j0:j1].reshape(j_shape)
        tau = buf[t0:t1]
        # the plant
        a1 = pin.aba(model, pdata, q, v, tau)
        rk4_stage(v, v, a1, 0.5 * h, dq, v2)
        a2 = pin.aba(model, pdata, pin.integrate(model, q, dq), v2, tau)
        rk4_stage(v, v2, a2, 0.5 * h, dq, v3)
        a3 = pin.aba(model, pdata, pin.integrate(model, q, dq), v3, tau)
        rk4_stage(v, v3, a3, h, dq, v4)
        a4 = pin.aba(model, pdata, pin.integrate(model, q, dq), v4, tau)
        v_next = np.empty_like(v)
        rk4_combine(v, v2, v3, v4, a1, a2, a3, a4, h, dq, v_next)
        q, v = pin.integrate(model, q, dq), v_next
        if not all_finite(q, v):
            raise SystemExit(f"lean_tick: the state is not finite at t = {t + h:.3f} s")
    return np.asarray(q)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time [s]")
    parser.add_argument("--rounds", type=int, default=3, help="timed runs of each")
    args = parser.parse_args()
    if args.duration <= 0.0 or args.rounds < 1:
        parser.error("--duration must be > 0 and --rounds >= 1")
    lean_run(0.05)  # loads the kernels
    simulate_run(load_bench_run("planar_4dof"), duration=0.05)
    q_lean = lean_run(args.duration)
    result = simulate_run(load_bench_run("planar_4dof"), duration=args.duration)
    q_sim = result.series["q"][-1]
    same = bool(np.array_equal(q_lean, q_sim))
    print(f"final configuration: lean == simulate bit for bit: {same}")
    if not same:
        print(f"  max difference {np.max(np.abs(q_lean - q_sim)):.3e} rad")
        return 1
    period = load_bench_run("planar_4dof").scenario.controller.period
    ticks = round(args.duration / period)
    for _ in range(args.rounds):
        gc.disable()
        start = time.perf_counter()
        lean_run(args.duration)
        lean = (time.perf_counter() - start) / ticks
        gc.enable()
        sim = simulate_run(load_bench_run("planar_4dof"), duration=args.duration)
        full = sim.wall_time / sim.ticks
        print(
            f"lean tick {lean * 1e6:6.1f} us ({period / lean:5.1f}x real time)   "
            f"simulate {full * 1e6:6.1f} us ({period / full:5.1f}x)   ratio {full / lean:.2f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
