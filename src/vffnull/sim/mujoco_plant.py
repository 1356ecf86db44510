"""The MuJoCo plant (``sim.plant = "mujoco"``): the same robot simulated by MuJoCo, a second and
independent implementation of its dynamics, with the interface of
:class:`~vffnull.sim.plant.Plant`.

The model is the robot's URDF as :mod:`vffnull.sim.mujoco_model` prepares it (no geometry,
locked joints fixed at their values, fixed links kept). On it:

- the gravity is the robot's (the scenario's ``robot.gravity``);
- MuJoCo's RK4 integrator, with the time step h of each :meth:`MujocoPlant.step` (``sim.dt``);
- the torque tau in ``qfrc_applied``, constant over the step: the simulator holds it over the
  control period's substeps (the zero-order hold of the control rate);
- no constraint (no joint limit, contact or dry friction constraint: Pinocchio's plant has none)
  and no automatic reset: a diverging state stays non-finite and the simulator reports it
  (MuJoCo's warning is kept in :attr:`MujocoPlant.last_warning`, not printed);
- the armature of Pinocchio's model (which its ABA adds; a URDF leaves it at 0) and no spring;
- ``joint_dynamics = "none"``: no damping or friction; ``"urdf"``: the same damping D
  (MuJoCo's ``dof_damping``) and the same smoothed Coulomb friction F tanh(v / v_s) as
  Pinocchio's plant (see :mod:`vffnull.sim.plant`);
- the external tip force f(t) [N] applied at the tip point at each RK4 stage's state and time
  (t, t + h/2, t + h), as Pinocchio's plant does.

The friction and the force depend on the stage's state, so they are added to MuJoCo's passive
force by its ``mjcb_passive`` callback. That callback (like the warning handler) is global to
the process and MuJoCo's compiler fails while a Python one is set, so the plant sets its own
only around its own MuJoCo calls and puts the previous one back after each (a plant is stepped
by one thread at a time; the sweeps run in processes). The tip forces of a step are evaluated
before it, so the callback runs no user code. ``import mujoco`` happens in the constructor,
never at import time.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from vffnull.errors import ModelError, ScenarioError
from vffnull.model.robot import Robot
from vffnull.sim.mujoco_model import JointMap, compute_mujoco_urdf
from vffnull.sim.plant import FRICTION_VELOCITY, check_joint_dynamics, check_plant_inputs

__all__ = ["MujocoPlant", "import_mujoco"]


def import_mujoco() -> Any:
    """The ``mujoco`` module.

    Raises:
        ScenarioError: MuJoCo is not installed (the message says how to install it).
    """
    try:
        import mujoco
    except ImportError as exc:
        raise ScenarioError(
            "sim.plant = 'mujoco' needs MuJoCo, which is not installed: "
            "pip install 'vffnull[mujoco]'"
        ) from exc
    return mujoco


class MujocoPlant:
    """The simulated robot in MuJoCo (module docstring).

    Args:
        robot: The robot model (its URDF, locked joints, gravity and joint dynamics).
        force: External tip force [N] in the world frame as a function of time [s], or None.
        joint_dynamics: ``"none"`` or ``"urdf"``, as for :class:`~vffnull.sim.plant.Plant`.
        friction_velocity: v_s of the smoothed friction [rad/s or m/s], > 0.

    Raises:
        ScenarioError: MuJoCo is not installed, an unknown ``joint_dynamics`` or a
            ``friction_velocity`` not > 0.
        ModelError: MuJoCo cannot compile the URDF, or its joints are not the controlled
            joints (the message lists both).
    """

    def __init__(
        self,
        robot: Robot,
        force: Callable[[float], np.ndarray] | None = None,
        *,
        joint_dynamics: str = "none",
        friction_velocity: float = FRICTION_VELOCITY,
    ) -> None:
        check_joint_dynamics(joint_dynamics, friction_velocity, force)
        mujoco = import_mujoco()
        self._mujoco = mujoco
        try:
            model = mujoco.MjModel.from_xml_string(compute_mujoco_urdf(robot))
        except ValueError as exc:
            why = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
            if "inertia" in why:  # (of a moving link: a static link's inertia is dropped)
                why += (
                    "; MuJoCo refuses that link's inertia in the URDF (zero, a point mass, or "
                    "one no rigid body has), which Pinocchio takes as it is: use sim.plant = "
                    '"pinocchio"'
                )
            raise ModelError(f"{robot.urdf}: MuJoCo cannot compile the URDF: {why}") from exc
        self.robot = robot
        self.map = JointMap.build(robot, model, mujoco)
        dof = self.map.dof
        opt = model.opt
        opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        opt.gravity[:] = np.asarray(robot.model.gravity.linear, dtype=float)
        opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT) | int(
            mujoco.mjtDisableBit.mjDSBL_AUTORESET
        )
        model.jnt_stiffness[:] = 0.0
        model.dof_frictionloss[:] = 0.0
        model.dof_damping[:] = 0.0
        # (Pinocchio's ABA always adds the model's armature, which a URDF leaves at 0)
        model.dof_armature[dof] = np.asarray(robot.model.armature, dtype=float)
        friction = np.zeros(robot.nv)
        if joint_dynamics == "urdf":
            model.dof_damping[dof] = np.maximum(np.asarray(robot.model.damping, float), 0.0)
            friction = np.maximum(np.asarray(robot.model.friction, dtype=float), 0.0)
        self.model = model
        self.data = mujoco.MjData(model)
        self.force = force
        self.joint_dynamics = joint_dynamics
        #: (F, 1 / v_s) when a friction acts, else None
        self._friction = (friction, 1.0 / friction_velocity) if np.any(friction) else None
        # the tip point: the frame's placement in its parent joint's frame, which is the frame
        # of that joint's MuJoCo body (the URDF child link's frame)
        frame = robot.model.frames[robot.tip_id]
        joint = robot.model.names[frame.parentJoint]
        self._tip_body = int(model.jnt_bodyid[model.joint(joint).id])
        self._tip_offset = np.array(frame.placement.translation, dtype=float)
        self._zero3 = np.zeros(3)
        #: the step's start time, length and tip forces at t, t + h/2, t + h
        self._stage: tuple[float, float, np.ndarray] | None = None
        #: MuJoCo's last warning (a non-finite acceleration, say), or None
        self.last_warning: str | None = None
        #: whether the passive-force callback is needed
        self._callback = force is not None or self._friction is not None

    def _run(self, function: Callable[[Any, Any], None]) -> None:
        """``function(model, data)`` (mj_step, mj_forward) with this plant's passive-force
        callback and warning handler set, the previous ones put back after."""
        mujoco = self._mujoco
        warning = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(self._warn)
        passive = mujoco.get_mjcb_passive() if self._callback else None
        if self._callback:
            mujoco.set_mjcb_passive(self._passive)
        try:
            function(self.model, self.data)
        finally:
            if self._callback:
                mujoco.set_mjcb_passive(passive)
            mujoco.set_mju_user_warning(warning)

    def _warn(self, message: str) -> None:
        """MuJoCo's warning handler of this plant: keep the text (MuJoCo's own would print it
        and append it to a log file in the working folder)."""
        self.last_warning = message

    def _passive(self, model: Any, data: Any) -> None:
        """MuJoCo's passive-force callback of this plant: friction and tip force."""
        qfrc = data.qfrc_passive
        if self._friction is not None:
            friction, inv_vs = self._friction
            dof = self.map.dof
            qfrc[dof] -= friction * np.tanh(data.qvel[dof] * inv_vs)
        if self._stage is not None:
            t, h, forces = self._stage
            f = forces[min(max(round(2.0 * (data.time - t) / h), 0), 2)] if h > 0 else forces[0]
            if np.any(f):
                b = self._tip_body
                point = data.xpos[b] + data.xmat[b].reshape(3, 3) @ self._tip_offset
                self._mujoco.mj_applyFT(model, data, f, self._zero3, point, b, qfrc)

    def _load(self, t: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float) -> None:
        """Set MuJoCo's time, state, applied torque and the step's tip forces."""
        d = self.data
        d.time = t
        self.map.to_qpos(q, d.qpos)
        d.qvel[self.map.dof] = v
        d.qfrc_applied[self.map.dof] = tau
        if self.force is not None:
            times = (t, t + 0.5 * h, t + h) if h > 0 else (t,) * 3
            forces = np.array([np.asarray(self.force(s), dtype=float) for s in times])
            self._stage = (t, h, forces)

    def acceleration(self, t: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """dv/dt [rad/s^2 or m/s^2], (nv,), under torque tau [N m] and the external force at
        time t [s].

        Raises:
            StateError: An input as :func:`vffnull.sim.plant.check_plant_inputs` refuses it.
        """
        q, v, tau = check_plant_inputs(self.robot.model, q, v, tau, t=t)
        self._load(t, q, v, tau, 0.0)
        self._run(self._mujoco.mj_forward)
        return np.array(self.data.qacc[self.map.dof])

    def step(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        tau: np.ndarray,
        h: float,
        *,
        check: bool = True,
    ) -> tuple[np.ndarray, np.ndarray]:
        """One MuJoCo RK4 step of length h [s]; returns (q, v) at t + h (new arrays).

        Raises:
            StateError: With ``check``, an input as :func:`vffnull.sim.plant.check_plant_inputs`
                refuses it.
        """
        if check:
            q, v, tau = check_plant_inputs(self.robot.model, q, v, tau, h, t)
        if self.model.opt.timestep != h:
            self.model.opt.timestep = h
        self._load(t, q, v, tau, h)
        self._run(self._mujoco.mj_step)
        d = self.data
        return self.map.from_qpos(d.qpos, self.robot.nq), np.array(d.qvel[self.map.dof])

    def compute_mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """MuJoCo's joint-space inertia M(q), (nv, nv), in Pinocchio's joint order."""
        self._load(0.0, q, np.zeros(self.robot.nv), np.zeros(self.robot.nv), 0.0)
        self._run(self._mujoco.mj_forward)
        full = np.empty((self.model.nv, self.model.nv))
        self._mujoco.mj_fullM(self.model, self.data, full)
        dof = self.map.dof
        return full[np.ix_(dof, dof)]

    def compute_bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """MuJoCo's bias force C(q, v) v + g(q) [N m], (nv,) (``qfrc_bias``), Pinocchio's order."""
        self._load(0.0, q, v, np.zeros(self.robot.nv), 0.0)
        self._run(self._mujoco.mj_forward)
        return np.array(self.data.qfrc_bias[self.map.dof])
