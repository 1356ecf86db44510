"""What blew up when a run diverges, and what the gain check says at that state.

:class:`DivergenceWatch` keeps, of the last :data:`WINDOW` control ticks, every
:data:`STRIDE`-th and the last two (references to their immutable steps, no copies; keeping
every tick's records alive slowed the simulator's loop, through memory traffic).
When the run stops being finite, :meth:`DivergenceWatch.explain` splits the kinetic energy of
each recorded tick into its task and null-space parts,

    1/2 v^T M v = 1/2 dx^T Lambda dx + 1/2 theta^T Xi theta

(exact: the extended inertia is block diagonal). It evaluates the gain check
(:func:`vffnull.control.stability.estimate_stability`) at the recorded ticks, oldest first,
and keeps the first where a sampled loop is unstable (the inertias change along a run: a
figure below the bound at q0 can cross it later): the loop whose spectral radius exceeds 1
there (the larger one) is the one that blows up first, and its quantity is named: the task
error e (the task loop, gains Ks and Kp) or the null-space velocity theta (the null-space loop,
K_theta and Kv), with its growth over the window, the share of the kinetic energy it ends with
and the fastest joint. When both
sampled loops are stable at every recorded tick the gains are not the cause: the fastest
joint's velocity is named (look at the plant step or the joint dynamics), with the gain check
at the last tick. Without an estimate (the decomposition fails
there), the part with the larger kinetic energy at the end is named.
"""

from __future__ import annotations

import math
from collections import deque
from typing import NamedTuple

import numpy as np

from vffnull.control.controller import Controller, ControllerStep
from vffnull.control.stability import BOUND, StabilityEstimate, estimate_stability
from vffnull.control.terms import JointLimitTerm
from vffnull.control.torque import ControlTorque
from vffnull.dynamics import Decomposition
from vffnull.errors import VffnullError

__all__ = ["STRIDE", "WINDOW", "DivergenceWatch"]

#: the ticks looked back over
WINDOW = 250
#: one tick in this many of the window is kept (with the last two)
STRIDE = 10


class _Tick(NamedTuple):
    """What the watch keeps of a tick: the few records it reads, not the whole step (keeping
    every array of 250 steps alive cost about 8 us a tick in the loop)."""

    t: float
    q: np.ndarray
    v: np.ndarray
    dec: Decomposition
    torque: ControlTorque
    tau: np.ndarray


def _energies(dec: Decomposition) -> tuple[float, float]:
    """(task, null-space) kinetic energy of a step [J]."""
    dx, theta = dec.dx, dec.theta
    return 0.5 * float(dx @ dec.Lambda @ dx), 0.5 * float(theta @ dec.Xi @ theta)


class DivergenceWatch:
    """The recent ticks of a run, to explain a divergence.

    Args:
        controller: The run's controller (its robot, gains and singularity policy).
        period: The control period [s].
    """

    def __init__(self, controller: Controller, period: float) -> None:
        self.controller = controller
        self.period = float(period)
        # (t, q, step) of every STRIDE-th tick, and of the last two ticks
        self._sampled: deque[tuple[float, np.ndarray, ControllerStep]] = deque(
            maxlen=WINDOW // STRIDE
        )
        self._previous: tuple[float, np.ndarray, ControllerStep] | None = None
        self._last: tuple[float, np.ndarray, ControllerStep] | None = None
        self._count = STRIDE - 1  # (the first tick is kept)

    def record(self, t: float, q: np.ndarray, step: ControllerStep) -> None:
        """Keep tick (t [s], q (nq,), its step) if it is one the watch keeps (see the module
        docstring): a tuple and a count, every tick."""
        tick = (t, q, step)
        self._previous, self._last = self._last, tick
        self._count += 1
        if self._count == STRIDE:
            self._count = 0
            self._sampled.append(tick)

    def _ticks(self) -> list[_Tick]:
        """The kept ticks, oldest first, each once."""
        kept = list(self._sampled)
        for tick in (self._previous, self._last):
            if tick is not None and all(tick is not k for k in kept):
                kept.append(tick)
        kept.sort(key=lambda tick: tick[0])  # (the last tick may be a sampled one)
        return [
            _Tick(t, q, step.terms.v, step.decomposition, step.torque, step.tau)
            for t, q, step in kept
        ]

    def explain(self) -> str:
        """What blew up, its growth, the fastest joint and the gain figures; after one finite
        tick, what its torque was made of ('' without any)."""
        ticks = [
            k
            for k in self._ticks()
            if np.all(np.isfinite(k.dec.packed)) and np.all(np.isfinite(k.tau))
        ]
        if len(ticks) == 1:
            return self._one_tick(ticks[0])
        if not ticks:
            return ""
        first, last = ticks[0], ticks[-1]
        names = self.controller.robot.joint_names
        v_last = np.abs(last.v)
        fastest = int(np.argmax(v_last))
        task_energy, null_energy = _energies(last.dec)
        total = max(task_energy + null_energy, 1e-300)
        at, estimate = self._first_unstable(ticks)
        if estimate is None:
            loop = "null" if null_energy >= task_energy else "task"
        elif max(estimate.task_radius, estimate.null_radius) > 1.0 + 1e-9:
            loop = "null" if estimate.null_radius >= estimate.task_radius else "task"
        else:
            loop = "plant"
        if loop == "plant":
            v = [float(np.abs(k.v)[fastest]) for k in (first, last)]
            text = (
                f"the velocity of joint {names[fastest]!r} blew up first ({v[0]:.3g} at "
                f"t = {first.t:.4f} s, {v[1]:.3g} at t = {last.t:.4f} s) while the sampled "
                "loops are stable: look at what changes fast then (the plant step sim.dt, the "
                "joint dynamics, a step in the reference or an obstacle's path, a term's torque)"
            )
        elif loop == "null":
            th = [float(np.linalg.norm(k.dec.theta)) for k in (first, last)]
            text = (
                f"the null-space velocity theta blew up first (|theta| {th[0]:.3g} at "
                f"t = {first.t:.4f} s, {th[1]:.3g} at t = {last.t:.4f} s, then "
                f"{_percent(null_energy / total)} of the kinetic energy)"
            )
        else:
            e = [float(np.linalg.norm(k.torque.e)) for k in (first, last)]
            dx = [float(np.linalg.norm(k.dec.dx)) for k in (first, last)]
            text = (
                f"the task error e blew up first (|e| {e[0]:.3g} m, |dx| {dx[0]:.3g} m/s at "
                f"t = {first.t:.4f} s; {e[1]:.3g} m, {dx[1]:.3g} m/s at t = {last.t:.4f} s, "
                f"then {_percent(task_energy / total)} of the kinetic energy)"
            )
        text += f"; fastest joint then {names[fastest]!r} at {v_last[fastest]:.3g}"
        text += self._near_a_limit(ticks, fastest)
        if estimate is not None:
            over = [k for k in ("Ks", "Kp", "K_theta") if estimate.figure(k) >= BOUND]
            radii = [
                name
                for name, radius in (
                    ("task", estimate.task_radius),
                    ("null-space", estimate.null_radius),
                )
                if radius > 1.0 + 1e-9
            ]
            if over:
                verdict = f"over the bound {BOUND:g}: {', '.join(over)}"
            else:
                verdict = f"each dt·λ figure below the bound {BOUND:g}"
            if radii:
                verdict += f"; the sampled {' and '.join(radii)} loop's radius is over 1"
            if radii and at > first.t:
                verdict += f"; stable at t = {first.t:.4f} s: the inertias changed since"
            text += f"; the gain check at t = {at:.4f} s: {estimate.describe()} ({verdict})"
        return text

    def _one_tick(self, tick: _Tick) -> str:
        """After one tick: the law's largest torque (before any torque limit), and its largest
        part at that joint (the task's, or a null-space term's share)."""
        names = self.controller.robot.joint_names
        torque = tick.torque
        law_tau = torque.tau
        j = int(np.argmax(np.abs(law_tau)))
        parts = {"the task part (tau_task)": float(abs(torque.tau_task[j]))}
        for name, share in zip(torque.term_names, torque.tau_terms, strict=True):
            parts[f"the null-space term {name!r}"] = float(abs(share[j]))
        biggest = max(parts, key=lambda k: parts[k])
        limited = (
            ""
            if tick.tau is law_tau or np.array_equal(tick.tau, law_tau)
            else (f", {abs(tick.tau[j]):.3g} N m once saturated")
        )
        return (
            f"after one tick (t = {tick.t:.4f} s), whose law's torque reached "
            f"{abs(law_tau[j]):.3g} N m at joint {names[j]!r}{limited}; the largest part there: "
            f"{parts[biggest]:.3g} N m from {biggest}"
        )

    def _near_a_limit(self, ticks: list[_Tick], joint: int) -> str:
        """What to say when velocity index ``joint`` entered the joint-limit term's zone at a
        kept tick: when, and the term's stiffness there ('' otherwise)."""
        for term in self.controller.null_space_terms:
            if not isinstance(term, JointLimitTerm):
                continue
            lim = term.limits
            where = np.flatnonzero(lim.idx_v == joint)
            if not where.size:
                return ""
            k = int(where[0])
            zone = float(term.margins[k])
            inside = [t for t in ticks if lim.margins(t.q)[k] < zone]
            if not inside:
                return ""
            stiffness = float(term.max_stiffness()[k])
            return (
                f"; it was within the joint-limit term's zone ({zone:.3g} rad or m from its "
                f"limit) from t = {inside[0].t:.4f} s, where the term's stiffness reaches 1.5 "
                f"gain / margin = {stiffness:.3g} N m/rad or N/m: lower joint_limits.gain or "
                "widen joint_limits.margin"
            )
        return ""

    def _first_unstable(self, ticks: list[_Tick]) -> tuple[float, StabilityEstimate | None]:
        """The gain check at the first kept tick where a sampled loop is unstable (its time
        [s] and estimate); if there is none, at the last tick where it could be evaluated."""
        found: tuple[float, StabilityEstimate | None] = (ticks[0].t, None)
        for tick in ticks:
            estimate = self._estimate(tick)
            if estimate is None:
                continue
            found = (tick.t, estimate)
            if max(estimate.task_radius, estimate.null_radius) > 1.0 + 1e-9:
                break
        return found

    def _estimate(self, tick: _Tick) -> StabilityEstimate | None:
        c = self.controller
        try:
            return estimate_stability(c.robot, c.gains, tick.q, self.period, c.policy)
        except (VffnullError, np.linalg.LinAlgError, ValueError):
            return None


def _percent(x: float) -> str:
    """A share as a percentage that never rounds 99.996 % up to 100 %."""
    p = 100.0 * x
    return f"{math.floor(p * 10) / 10:g} %" if p < 100.0 else "100 %"
