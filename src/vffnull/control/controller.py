"""The controller step: terms, decomposition, null-space terms, law.

One step, as data::

    (q, v), reference, obstacle positions
      -> Terms             Pinocchio's M, C, g, J, dJ          (vffnull.dynamics.terms)
      -> Decomposition     J_N, Lambda, J#, Xi, J_N#, mu_e      (vffnull.kernel.decompose)
      -> null-space terms  each a joint torque tau_k            (vffnull.control.terms)
      -> law               tau = g + J^T F_x + J_N#^T F_theta   (vffnull.control.laws)
      -> torque limit      optional per-joint saturation        (vffnull.control.limits)
      -> ControllerStep    immutable, read-only arrays

The controller's own state (the transported null-space basis, the Pinocchio data) is private:
nothing in a :class:`ControllerStep` shares memory with it, and every array there is
read-only, so what a caller does with a result cannot change the next step.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any, NamedTuple, cast

import numpy as np

from vffnull.control.context import StepContext
from vffnull.control.controller_checks import (
    check_fits,
    check_kinds,
    check_positions_without_field,
)
from vffnull.control.gains import Gains
from vffnull.control.laws import InverseDynamicsLaw, Law, PaperLaw, make_law
from vffnull.control.limits import Saturation, TorqueLimit
from vffnull.control.terms import (
    FieldTerm,
    ImpedanceTerm,
    JointLimitTerm,
    NullSpaceTerm,
    ReportingTerm,
    is_reporting,
)
from vffnull.control.torque import ControlTorque, not_finite_torque, task_inputs
from vffnull.control.user_terms import read_only_context, user_torque
from vffnull.dynamics import (
    Decomposition,
    NullSpaceBasis,
    SingularityPolicy,
    Terms,
    TermsComputer,
    compute_decomposition,
)
from vffnull.errors import ScenarioError, StateError, TermError, VffnullError
from vffnull.field import FieldResult, ForceField
from vffnull.field.positions import PositionsError
from vffnull.kernel import all_finite
from vffnull.model.robot import Robot
from vffnull.model.state import as_real, check_configuration, check_vector

__all__ = ["Controller", "ControllerStep"]

_F64 = np.dtype(np.float64)
#: vffnull's own terms: their torques are (n,) finite arrays by construction, and they do not
#: write into the step's arrays (a user's term gets a read-only context, and its torque is
#: checked: see vffnull.control.user_terms)
_OWN_TERMS = (ImpedanceTerm, FieldTerm, JointLimitTerm)
#: vffnull's own laws (a non-finite torque of theirs is the inputs' doing, and said so)
_OWN_LAWS = (PaperLaw, InverseDynamicsLaw)


class ControllerStep(NamedTuple):
    """Everything one controller step computed (read-only; shares nothing with the
    controller).

    Attributes:
        torque: The commanded torque and its parts.
        terms: The per-step terms.
        decomposition: The task / null-space decomposition.
        field: The force field's result (None without a field term).
        leakage: |J M^-1 tau_null| [m/s^2]: the task acceleration the null-space torque
            produces (zero up to round-off when the decoupling is right).
        reports: Results of the terms that report one (:class:`ReportingTerm`), by name.
        saturation: With a torque limit, the saturated torque when the law's exceeded it at
            this step (``torque`` keeps the law's unsaturated torque); None otherwise.
    """

    torque: ControlTorque
    terms: Terms
    decomposition: Decomposition
    field: FieldResult | None
    leakage: float
    reports: Mapping[str, Any]
    saturation: Saturation | None = None

    @property
    def tau(self) -> np.ndarray:
        """The commanded joint torque [N m], (n,): the law's, saturated if it exceeded a
        torque limit."""
        sat = self.saturation
        return self.torque.tau if sat is None else sat.tau


def _time(t: object) -> float:
    """``t`` [s] as a finite float.

    Raises:
        StateError: ``t`` is not a real number or not finite.
    """
    x = as_real(t)
    if x is None:
        raise StateError(f"Controller.step: t must be a time in seconds (a number), got {t!r}")
    if not math.isfinite(x):
        raise StateError(f"Controller.step: t must be finite, got {t!r}")
    return x


class Controller:
    """Task tracking with null-space terms (impedance, force field, your own).

    Args:
        robot: The robot model.
        gains: The gains.
        q_rest: Stiffness reference configuration, (nq,).
        field: The force field, or None.
        policy: What to do near singularities of the task Jacobian.
        law: A law name from :data:`vffnull.control.laws.LAWS` (``"paper"``, the default, or
            ``"inverse_dynamics"``), or a law object.
        terms: The null-space terms; None: the impedance toward ``q_rest`` with ``gains.Kv``,
            then the field if there is one.
        extra_terms: Terms appended to those (e.g. your own).
        torque_limit: Saturates the law's torque per joint (None: no limit).

    Raises:
        ScenarioError: Gains that do not fit the robot's task and joints, an unknown law, or
            two terms with one name.
    """

    def __init__(
        self,
        robot: Robot,
        gains: Gains,
        q_rest: np.ndarray,
        field: ForceField | None = None,
        policy: SingularityPolicy | None = None,
        law: str | Law = "paper",
        *,
        terms: Sequence[NullSpaceTerm] | None = None,
        extra_terms: Sequence[NullSpaceTerm] = (),
        torque_limit: TorqueLimit | None = None,
    ) -> None:
        check_kinds(robot, gains, field, policy, torque_limit)
        self.robot = robot
        gains.check_for(robot.task.dim, robot.nv)
        self.gains = gains.copy()  # (read-only copies: the caller's arrays are not shared)
        self.q_rest = np.array(check_configuration(robot.model, q_rest, "q_rest"), dtype=float)
        self.q_rest.flags.writeable = False  # (the impedance term keeps its own copy)
        self.field = field
        self.policy = policy or SingularityPolicy()
        self.law = make_law(law)
        # a law that decomposes and computes its torque in one call (the paper's) does so
        self._fused = getattr(self.law, "decompose_and_torque", None)
        if terms is None:
            terms = [ImpedanceTerm(robot.model, self.q_rest, gains.Kv, gains.Kv_omega)]
            if field is not None:
                terms.append(FieldTerm(field))
        for given, what in ((terms, "terms"), (extra_terms, "extra_terms")):
            if not isinstance(given, list | tuple):
                raise ScenarioError(
                    f"Controller: {what} must be a list of null-space terms, got "
                    f"{type(given).__name__} (pass terms as a list: {what}=[term])"
                )
        self.null_space_terms: tuple[NullSpaceTerm, ...] = (*terms, *extra_terms)
        check_fits(robot, field, torque_limit, self.null_space_terms)
        for term in self.null_space_terms:
            if not callable(getattr(term, "torque", None)) or not isinstance(
                getattr(term, "name", None), str
            ):
                raise ScenarioError(
                    f"a null-space term needs a str 'name' and a 'torque(ctx)' method, got "
                    f"{type(term).__name__} (pass terms as a list: extra_terms=[term])"
                )
        names = tuple(term.name for term in self.null_space_terms)
        if len(set(names)) != len(names):
            raise ScenarioError(f"null-space terms need unique names, got {list(names)}")
        self.term_names = names
        self.torque_limit = torque_limit
        # each term's call, resolved once: (name, evaluate for a reporting term else None,
        # torque, whether it is one of vffnull's own, whose outputs are trusted)
        self._calls = tuple(
            (
                t.name,
                cast(ReportingTerm, t).evaluate if is_reporting(t) else None,
                t.torque,
                type(t) in _OWN_TERMS,  # (a subclass is the user's code)
            )
            for t in self.null_space_terms
        )
        self._user_terms = not all(own for *_, own in self._calls)
        self.dynamics = TermsComputer(robot)
        self._data = self.dynamics.data
        self._tau_in_shape = (len(self.null_space_terms), robot.nv)
        self._basis: NullSpaceBasis | None = None
        m = robot.task.dim
        self._task_shape = (4, m)
        self._zero_m = np.zeros(m)
        self._zero_m.flags.writeable = False
        self._no_obstacles = np.zeros((0, 3))
        self._no_obstacles.flags.writeable = False

    @property
    def basis(self) -> NullSpaceBasis | None:
        """A copy of the transported null-space basis (None before the first step or after
        reset): changing it does not change the controller."""
        return None if self._basis is None else self._basis.copy()

    def reset(self) -> None:
        """Forget the null-space basis (it restarts from the SVD at the next step)."""
        self._basis = None

    def step(
        self,
        q: np.ndarray,
        v: np.ndarray,
        x_r: np.ndarray,
        dx_r: np.ndarray,
        ddx_r: np.ndarray,
        obstacle_positions: np.ndarray | None = None,
        f_hat: np.ndarray | None = None,
        t: float = 0.0,
        *,
        defer: bool = True,
    ) -> ControllerStep:
        """Compute the torque at state (q, v).

        Args:
            q: Configuration, (nq,).
            v: Velocity, (n,).
            x_r: Reference position [m], (m,).
            dx_r: Reference velocity [m/s], (m,).
            ddx_r: Reference acceleration [m/s^2], (m,).
            obstacle_positions: Obstacle centres [m], (O, 3), one row per obstacle of the
                field.
            f_hat: Measured external tip force, task components [N], (m,).
            t: Time [s] (for messages).
            defer: Let the field defer what the force does not need (far distances, witness
                points) until it is read; False computes everything now (cheaper when the
                caller reads the field's arrays anyway, e.g. on logged ticks).

        Raises:
            StateError: An argument of the wrong shape or with non-finite entries (the
                message names it, with the shape found and the one expected).
            SingularityError: Near a singularity with the ``"raise"`` policy.
        """
        if type(t) is not float or not math.isfinite(t):  # (ints and numpy floats: converted)
            t = _time(t)
        terms = self.dynamics.compute(q, v)
        task = self._task_input(x_r, dx_r, ddx_r, f_hat)
        positions = obstacle_positions
        if positions is None:
            if self.field is not None and self.field.obstacles:
                names = tuple(o.name for o in self.field.obstacles)
                raise PositionsError(
                    f"Controller.step: obstacle_positions is None, but the field has "
                    f"{len(names)} obstacle(s): give one row of x, y, z [m] each, in order: "
                    f"{', '.join(names)}, shape ({len(names)}, 3)"
                )
            positions = self._no_obstacles
        elif self.field is None:  # (not used: but what is given must be positions)
            check_positions_without_field(positions)
        # (a first step that fails leaves no basis behind: the next starts afresh)
        basis = self._basis if self._basis is not None else NullSpaceBasis(terms.J)
        ctx = StepContext(t, terms.q, terms.v, terms, positions, self._data, not defer)
        tau_in = np.empty(self._tau_in_shape)
        reports: dict[str, Any] = {}
        user_ctx = read_only_context(ctx) if self._user_terms else ctx
        for k, (name, evaluate, torque_of, own) in enumerate(self._calls):
            if own:
                if evaluate is not None:
                    tau_in[k], reports[name] = evaluate(ctx)
                else:
                    tau_in[k] = torque_of(ctx)
            else:
                tau_in[k] = user_torque(name, evaluate, torque_of, user_ctx, reports, self.robot.nv)
        fused = self._fused
        if fused is not None:
            try:
                dec, torque = fused(
                    terms, basis, self.policy, task, tau_in, self.gains, self.term_names
                )
            except StateError:
                self._checked_task_input(x_r, dx_r, ddx_r, f_hat)  # names the argument
                raise
        else:
            self._checked_task_input(x_r, dx_r, ddx_r, f_hat)
            dec = compute_decomposition(terms, basis, self.policy, advance=False)
            torque = self._law_torque(terms, dec, task, tau_in)
        limit = self.torque_limit
        saturation = None if limit is None else limit.apply(torque, dec)
        basis.commit()
        self._basis = basis
        result = reports.get("field")
        return ControllerStep(
            torque,
            terms,
            dec,
            result if isinstance(result, FieldResult) else None,
            torque.leakage,
            MappingProxyType(reports),
            saturation,
        )

    def _law_torque(
        self, terms: Terms, dec: Decomposition, task: np.ndarray, tau_in: np.ndarray
    ) -> ControlTorque:
        """The torque of a law without the fused path, checked: a ControlTorque of n finite
        joint torques (a law of the user's is named when it gives something else)."""
        law = self.law
        own = isinstance(law, _OWN_LAWS)
        name = getattr(law, "name", type(law).__name__)
        try:
            torque = law.torque(terms, dec, task, tau_in, self.gains, self.term_names)
        except Exception as exc:
            if own or isinstance(exc, VffnullError):
                raise
            raise TermError(f"law {name!r} raised {type(exc).__name__}: {exc}") from exc
        n = self.robot.nv
        if not isinstance(torque, ControlTorque) or np.shape(torque.tau) != (n,):
            got = np.shape(torque.tau) if isinstance(torque, ControlTorque) else None
            what = f"tau of shape {got}" if got is not None else type(torque).__name__
            raise TermError(
                f"law {name!r}: torque() must return a ControlTorque with tau of shape ({n},), "
                f"got {what}"
            )
        if not all_finite(torque.tau, torque.tau):
            if not own:
                bad = [self.robot.joint_names[i] for i in np.flatnonzero(~np.isfinite(torque.tau))]
                raise TermError(
                    f"law {name!r} returned a non-finite torque at {bad} from finite inputs"
                )
            inputs = task_inputs(task, tau_in, self.term_names)
            raise StateError(not_finite_torque(terms, torque.tau, inputs))
        return torque

    def _task_vector(self, value: Any, what: str, unit: str) -> np.ndarray:
        m = self.robot.task.dim
        if (
            type(value) is np.ndarray  # (a masked array is refused by check_vector)
            and value.dtype is _F64
            and value.shape == (m,)
            and all_finite(value, value)
        ):
            return value
        axes = self.robot.task.axes
        try:
            return check_vector(value, m, what, f"one value {unit} per task axis {axes!r}")
        except StateError as exc:
            raise StateError(f"Controller.step: {exc}") from None

    def _task_input(self, x_r: Any, dx_r: Any, ddx_r: Any, f_hat: Any) -> np.ndarray:
        """x_r, dx_r, ddx_r and f_hat (zero if None) as the rows of one (4, m) array, of the
        right shape (their finiteness is checked with the law: see :meth:`step`)."""
        f = self._zero_m if f_hat is None else f_hat
        # the fast path takes plain float64 arrays only: a list, another dtype (booleans,
        # strings, complex numbers) or a masked array is checked argument by argument
        if (
            type(x_r) is np.ndarray
            and type(dx_r) is np.ndarray
            and type(ddx_r) is np.ndarray
            and type(f) is np.ndarray
            and x_r.dtype is _F64
            and dx_r.dtype is _F64
            and ddx_r.dtype is _F64
            and f.dtype is _F64
        ):
            try:
                task = np.array((x_r, dx_r, ddx_r, f))
            except ValueError:  # (ragged)
                task = None
            if task is not None and task.shape == self._task_shape:
                return task
        return np.array(self._checked_task_input(x_r, dx_r, ddx_r, f_hat))

    def _checked_task_input(
        self, x_r: Any, dx_r: Any, ddx_r: Any, f_hat: Any
    ) -> tuple[np.ndarray, ...]:
        """The per-argument checks, which name what is wrong (shape or finiteness)."""
        f = self._zero_m if f_hat is None else f_hat
        return (
            self._task_vector(x_r, "x_r", "[m]"),
            self._task_vector(dx_r, "dx_r", "[m/s]"),
            self._task_vector(ddx_r, "ddx_r", "[m/s^2]"),
            self._task_vector(f, "f_hat", "[N]"),
        )
