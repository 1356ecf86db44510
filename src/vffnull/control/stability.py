"""Discrete-time stability of the gains at the control period, estimated before a run.

The controller computes its torque at t_k and holds it for one period dt (zero-order hold). Over
that period the joint acceleration is then constant (the inertias change little in a period),
so each closed loop of the design note is integrated like a forward Euler step. For the
first-order loops alone:

- task:  Lambda ds/dt + Kp s = 0      ->  s_{k+1} = (I - dt Lambda^-1 Kp) s_k,
- null:  Xi dtheta/dt + K_theta theta = 0  ->  theta_{k+1} = (I - dt Xi^-1 K_theta) theta_k,
- error: de/dt = -Ks e (s = 0)         ->  e_{k+1} = (I - dt Ks) e_k,

each stable exactly when every eigenvalue lambda of the gain matrix satisfies dt lambda < 2
(|1 - dt lambda| < 1): :data:`BOUND` = 2. Above it the mode flips sign and grows every tick;
below about 1 it decays without overshoot. A refusal suggests values that give :data:`SAFE`
= 1, half the bound: the check looks at two configurations, and the inertias along a run
differ. ``tests/test_gains_check.py`` runs the Kinova just
above and just below the K_theta bound: the first diverges within a few hundred ticks, the
second settles.

The loops also act together: the task loop in (e, de/dt) with the acceleration
-(Ks + A) de/dt - A Ks e (A = Lambda^-1 Kp), and the null-space loop in (z, dz/dt), theta =
dz/dt, with -A_t dz/dt - B z (A_t = Xi^-1 K_theta, B = Xi^-1 J_N^T Kv J_N, the joint
stiffness seen in the null space). Held for one period, the acceleration a_k maps
(x, dx) -> (x + dt dx + dt^2/2 a_k, dx + dt a_k); :class:`StabilityEstimate` also gives the
spectral radius of that map for each loop, which must not exceed 1 (Ks and Kp each below their
bound can still be unstable together, e.g. dt Ks = dt A = 1).

The estimate freezes the inertias at one configuration (v = 0) and leaves out the coupling
mu_e; :func:`check_gains` evaluates it at q0 and q_rest, and the simulator evaluates it again
at the state where a run diverged.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np
import scipy.linalg as sla

from vffnull.control.gains import Gains
from vffnull.dynamics import (
    NullSpaceBasis,
    SingularityPolicy,
    TermsComputer,
    compute_decomposition,
)
from vffnull.errors import ScenarioError, SingularityError
from vffnull.model.robot import Robot

__all__ = [
    "BOUND",
    "LABELS",
    "SAFE",
    "StabilityEstimate",
    "check_gains",
    "estimate_stability",
    "format_figure",
    "gain_warnings",
]

#: dt * lambda_max of a first-order loop under a zero-order hold must stay below this
BOUND = 2.0
#: the figure that a refusal's suggestions aim at: half the bound, a margin for the inertias
#: along the run, which differ from those at q0 and q_rest where the check looks (on the
#: Kinova a K_theta at the bound at q0 diverged after 1 s; at half of it the run settles)
SAFE = 1.0
#: the spectral radius of a sampled loop may exceed 1 by this much (a neutral mode: Kv = 0)
_RADIUS_TOLERANCE = 1e-9

#: how each figure of :class:`StabilityEstimate` is written in messages
LABELS = {
    "Ks": "dt·λmax(Ks)",
    "Kp": "dt·λmax(Λ⁻¹Kp)",
    "K_theta": "dt·λmax(Ξ⁻¹K_theta)",
}


class StabilityEstimate(NamedTuple):
    """The discrete-time figures of the gains at one configuration.

    Attributes:
        period: The control period dt [s].
        Ks: dt lambda_max(Ks).
        Kp: dt lambda_max(Lambda^-1 Kp).
        K_theta: dt lambda_max(Xi^-1 K_theta).
        task_radius: Spectral radius of the sampled task loop (Ks and Kp together).
        null_radius: Spectral radius of the sampled null-space loop (K_theta and Kv).
        slowest_theta_rate: lambda_min(Xi^-1 K_theta) [1/s], the decay rate of the heaviest
            null-space mode.
        slowest_s_rate: lambda_min(Lambda^-1 Kp) [1/s].
    """

    period: float
    Ks: float
    Kp: float
    K_theta: float
    task_radius: float
    null_radius: float
    slowest_theta_rate: float
    slowest_s_rate: float

    def figure(self, key: str) -> float:
        """The figure of gain ``key`` (``"Ks"``, ``"Kp"`` or ``"K_theta"``)."""
        return float(getattr(self, key))

    def describe(self) -> str:
        """The figures in one line, for messages."""
        parts = [f"{LABELS[k]} = {format_figure(self.figure(k))}" for k in LABELS]
        parts.append(f"task loop radius {self.task_radius:.3g}")
        parts.append(f"null-space loop radius {self.null_radius:.3g}")
        return ", ".join(parts)


def format_figure(x: float) -> str:
    """A figure to two significant digits, or to six where two would round it onto or across
    :data:`BOUND` or :data:`SAFE` (1.96 is not written "2")."""
    shown = f"{x:.2g}"
    for mark in (BOUND, SAFE):
        if (float(shown) >= mark) != (x >= mark) or float(shown) == mark != x:
            return f"{x:.6g}"
    return shown


def _gen_eig(K: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """The eigenvalues of inertia^-1 K (real: K symmetric, inertia SPD), ascending."""
    K = 0.5 * (K + K.T)
    return np.asarray(sla.eigh(K, 0.5 * (inertia + inertia.T), eigvals_only=True))


def _sampled_radius(A: np.ndarray, B: np.ndarray, h: float) -> float:
    """Spectral radius of (x, dx) -> (x + h dx + h^2/2 a, dx + h a), a = -A dx - B x."""
    k = A.shape[0]
    eye = np.eye(k)
    T = np.block([[eye - 0.5 * h * h * B, h * eye - 0.5 * h * h * A], [-h * B, eye - h * A]])
    return float(np.max(np.abs(np.linalg.eigvals(T)))) if k else 0.0


def estimate_stability(
    robot: Robot,
    gains: Gains,
    q: np.ndarray,
    period: float,
    policy: SingularityPolicy | None = None,
) -> StabilityEstimate:
    """The discrete-time figures of ``gains`` at configuration ``q`` (module docstring).

    Args:
        robot: The robot.
        gains: The gains (constant or inertia-scaled).
        q: Configuration, (nq,).
        period: Control period dt [s].
        policy: Singularity damping of the decomposition (the controller's).

    Raises:
        SingularityError: The decomposition fails at ``q``.
    """
    terms = TermsComputer(robot).compute(q, np.zeros(robot.nv))
    dec = compute_decomposition(terms, NullSpaceBasis(terms.J), policy, advance=False)
    h = float(period)
    Ks = np.asarray(gains.Ks, dtype=float)
    ks_eig = np.linalg.eigvals(Ks).real if Ks.size else np.zeros(0)
    kp_eig = _gen_eig(gains.Kp_at(dec), dec.Lambda)
    kt_eig = _gen_eig(gains.K_theta_at(dec), dec.Xi) if dec.r else np.zeros(1)
    A_task = np.linalg.solve(dec.Lambda, gains.Kp_at(dec))
    # task loop: e'' = -(Ks + A) e' - A Ks e
    task_radius = _sampled_radius(Ks + A_task, A_task @ Ks, h)
    J_N = dec.J_N
    A_null = np.linalg.solve(dec.Xi, gains.K_theta_at(dec))
    B_null = np.linalg.solve(dec.Xi, J_N.T @ gains.Kv_at(terms.M) @ J_N)
    null_radius = _sampled_radius(A_null, B_null, h)
    return StabilityEstimate(
        period=h,
        Ks=h * float(np.max(ks_eig)),
        Kp=h * float(kp_eig[-1]),
        K_theta=h * float(kt_eig[-1]),
        task_radius=task_radius,
        null_radius=null_radius,
        slowest_theta_rate=float(kt_eig[0]),
        slowest_s_rate=float(kp_eig[0]),
    )


def _floor2(x: float) -> float:
    """x rounded down to two significant digits (a value that stays on the stable side)."""
    if not math.isfinite(x) or x <= 0:
        return x
    scale = 10.0 ** (math.floor(math.log10(x)) - 1)
    return math.floor(x / scale + 1e-9) * scale


def _ceil2(x: float) -> float:
    """x rounded up to two significant digits."""
    if not math.isfinite(x) or x <= 0:
        return x
    scale = 10.0 ** (math.floor(math.log10(x)) - 1)
    return math.ceil(x / scale - 1e-9) * scale


def _num(x: float) -> str:
    """A short number: whole numbers in full (18000), others to 4 significant digits."""
    if math.isfinite(x) and abs(x) >= 1 and x == round(x):
        return str(round(x))
    return f"{x:.4g}"


class _Problem(NamedTuple):
    key: str
    figure: float
    estimate: StabilityEstimate


def _worst(estimates: Sequence[StabilityEstimate]) -> _Problem | None:
    """The first gain over its bound (the largest figure among the configurations), else None."""
    for key in LABELS:
        est = max(estimates, key=lambda e: e.figure(key))
        if est.figure(key) >= BOUND:
            return _Problem(key, est.figure(key), est)
    return None


def _suggestion(
    problem: _Problem, gains: Gains, rate_hz: float, max_rate_hz: float = math.inf
) -> str:
    """Values that bring ``problem``'s figure to :data:`SAFE`: the gain (or its rate) scaled,
    for a plain Kp or K_theta a rate, and a control rate."""
    key, figure, est = problem
    shrink = SAFE / figure  # the factor that brings the figure to SAFE
    rate = {"Kp": gains.Kp_rate, "K_theta": gains.K_theta_rate}.get(key, 0.0)
    matrix = {"Ks": gains.Ks, "Kp": gains.Kp, "K_theta": gains.K_theta}[key]
    diag = np.diag(matrix) if matrix.size else np.zeros(0)
    margin = f" (a figure of {SAFE:g}, for a margin)"
    if rate:
        use = f"use {{ rate = {_num(_floor2(rate * shrink))} }} or less{margin}"
    elif diag.size and np.all(diag == diag[0]) and np.count_nonzero(matrix - np.diag(diag)) == 0:
        use = f"use {key} <= {_num(_floor2(float(diag[0]) * shrink))}{margin}"
    else:
        use = f"scale {key} by {_num(_floor2(shrink))} or less{margin}"
    if key in ("Kp", "K_theta") and not rate:
        # the rate that keeps the refused gain's slowest decay (its heaviest mode), with a
        # figure dt R of at most a quarter of the bound
        slowest = est.slowest_s_rate if key == "Kp" else est.slowest_theta_rate
        suggested = min(_floor2(slowest), _floor2(0.25 * BOUND / est.period))
        use += f", or {{ rate = {_num(max(suggested, 1.0))} }}"
    needed = _ceil2(rate_hz * figure / SAFE)
    faster = (
        f"or a higher rate_hz (>= {_num(needed)} Hz)"
        if needed <= max_rate_hz
        else f"no allowed rate_hz (at most {max_rate_hz:g} Hz) holds it"
    )
    return f"{use}, {faster}"


def _gain_message(
    problem: _Problem,
    gains: Gains,
    written: Mapping[str, str],
    rate_hz: float,
    max_rate_hz: float = math.inf,
) -> str:
    key, figure, _ = problem
    shown = format_figure(figure)
    versus = f"> {BOUND:g}" if float(shown) > BOUND else f"at the bound {BOUND:g}"
    return (
        f"controller.{key} = {written.get(key, '?')}: unstable at {rate_hz:g} Hz on this robot "
        f"({LABELS[key]} = {shown} {versus}); "
        f"{_suggestion(problem, gains, rate_hz, max_rate_hz)}"
    )


def gain_warnings(estimates: Sequence[StabilityEstimate]) -> list[str]:
    """What :func:`check_gains` could not check, one line each: no configuration (the
    decomposition fails at each, ``estimates`` empty).

    A figure accepted between :data:`SAFE` and :data:`BOUND` gets no warning: how far it moves
    along a run depends on the robot and the motion (about x1.03 on panda_sphere, whose K_theta
    gives 1.5 and settles; x2 on paper_case1), and a run that diverges says where its figures
    crossed the bound (:mod:`vffnull.sim.divergence`).
    """
    if estimates:
        return []
    return [
        "controller.check_gains: the decomposition fails at q0 and at q_rest (the task "
        "Jacobian is singular there): the gains were not checked"
    ]


def check_gains(
    robot: Robot,
    gains: Gains,
    configurations: Sequence[np.ndarray],
    rate_hz: float,
    *,
    written: Mapping[str, str] | None = None,
    policy: SingularityPolicy | None = None,
    source: str = "",
    max_rate_hz: float = math.inf,
) -> list[StabilityEstimate]:
    """Refuse gains that the sampled loop cannot hold (module docstring), before a run.

    Args:
        robot: The robot.
        gains: The gains.
        configurations: Where to estimate (q0 and q_rest), each (nq,); configurations where
            the decomposition fails are skipped.
        rate_hz: The control rate [Hz].
        written: Each gain as the scenario writes it (``{"K_theta": "5"}``), for messages.
        policy: The controller's singularity policy.
        source: The scenario file, prefixed to messages.
        max_rate_hz: The highest rate a message may suggest [Hz] (the scenario's bound).

    Returns:
        The estimates at the configurations (empty if the decomposition fails at each: see
        :func:`gain_warnings`).

    Raises:
        ScenarioError: A figure at or above :data:`BOUND`, or a sampled loop whose spectral
            radius exceeds 1; the message names the gain, its value, the figure, the bound
            and values with a margin (:data:`SAFE`): the gain, a rate, a control rate.
    """
    period = 1.0 / rate_hz
    estimates = []
    for q in configurations:
        try:
            estimates.append(estimate_stability(robot, gains, q, period, policy))
        except SingularityError:
            continue
    if not estimates:
        return estimates
    shown = dict(written or {})
    prefix = f"{source}: " if source else ""
    problem = _worst(estimates)
    if problem is not None:
        raise ScenarioError(prefix + _gain_message(problem, gains, shown, rate_hz, max_rate_hz))
    task = max(e.task_radius for e in estimates)
    if task > 1.0 + _RADIUS_TOLERANCE:
        raise ScenarioError(
            f"{prefix}controller.Ks = {shown.get('Ks', '?')} with controller.Kp = "
            f"{shown.get('Kp', '?')}: unstable together at {rate_hz:g} Hz on this robot "
            f"(spectral radius of the sampled task loop = {task:.4g} > 1, although each is "
            f"below its bound); lower Ks or Kp, or a higher rate_hz"
        )
    null = max(e.null_radius for e in estimates)
    if null > 1.0 + _RADIUS_TOLERANCE:
        raise ScenarioError(
            f"{prefix}controller.Kv = {shown.get('Kv', '?')} with controller.K_theta = "
            f"{shown.get('K_theta', '?')}: unstable together at {rate_hz:g} Hz on this robot "
            f"(spectral radius of the sampled null-space loop = {null:.4g} > 1: the joint "
            f"stiffness Kv is too large for the damping K_theta); lower Kv, raise K_theta "
            f"(within its bound), or a higher rate_hz"
        )
    return estimates
