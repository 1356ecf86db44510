"""Shared fixtures: the three test robots and seeded random states.

The robots are loaded once per session:

- ``planar``: the paper's planar 4-link arm, tip ``ee``, task ``"xy"`` (n = 4, m = 2);
- ``panda``: example-robot-data's Panda, tip ``panda_hand``, task ``"xyz"`` (fingers locked);
- ``spatial``: ``tests/data/spatial_chain.urdf``, tip ``tool``, task ``"xyz"`` (a continuous
  joint, so nq = 7 != nv = 6, a prismatic joint and a fixed joint mid-chain).

``robot_case`` runs a test once per robot. :func:`random_states` is a plain function as well,
so that ``scripts/residuals.py`` draws exactly the states the tests use.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pytest

from vffnull.dynamics.terms import TermsComputer
from vffnull.model.robot import Robot, load_robot

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
PLANAR_URDF = ROOT / "robots" / "planar_4dof.urdf"
SPATIAL_URDF = DATA / "spatial_chain.urdf"

ROBOT_NAMES = ("planar", "panda", "spatial")


class RobotCase(NamedTuple):
    """A named test robot."""

    name: str
    robot: Robot


class State(NamedTuple):
    """A random state: configuration (nq,), velocity (n,) and a joint torque (n,) [N m]."""

    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray


def load_case(name: str) -> Robot:
    """Load one of the test robots by its short name (see the module docstring)."""
    if name == "planar":
        return load_robot(PLANAR_URDF, "ee", "xy")
    if name == "panda":
        return load_robot("panda", "panda_hand", "xyz")
    if name == "spatial":
        return load_robot(SPATIAL_URDF, "tool", "xyz")
    raise KeyError(f"unknown test robot {name!r}; known: {', '.join(ROBOT_NAMES)}")


def random_states(
    robot: Robot,
    count: int,
    seed: int | str,
    *,
    v_scale: float = 1.0,
    tau_scale: float = 10.0,
    min_sigma: float = 0.05,
) -> list[State]:
    """Draw ``count`` seeded random states away from singularities.

    q comes from ``robot.random_configuration`` (inside the joint limits), v and tau are
    normal with standard deviations ``v_scale`` [rad/s] and ``tau_scale`` [N m]. Draws whose
    task Jacobian has a smallest singular value below ``min_sigma`` [m/rad] are redrawn, so
    that the decomposition is undamped at every state.

    Args:
        robot: The robot.
        count: Number of states.
        seed: An integer, or a string hashed to one (e.g. the robot's name).
        v_scale: Standard deviation of each velocity entry.
        tau_scale: Standard deviation of each torque entry.
        min_sigma: Smallest accepted singular value of J.
    """
    if isinstance(seed, str):
        seed = zlib.crc32(seed.encode())
    rng = np.random.default_rng(seed)
    terms = TermsComputer(robot)
    states: list[State] = []
    while len(states) < count:
        q = robot.random_configuration(rng)
        v = v_scale * rng.standard_normal(robot.nv)
        tau = tau_scale * rng.standard_normal(robot.nv)
        J = terms.compute(q, v).J
        if np.linalg.svd(J, compute_uv=False)[-1] < min_sigma:
            continue
        states.append(State(q, v, tau))
    return states


@pytest.fixture(scope="session")
def planar() -> Robot:
    """The paper's planar 4-link arm (task xy)."""
    return load_case("planar")


@pytest.fixture(scope="session")
def panda() -> Robot:
    """The Panda of example-robot-data (task xyz, fingers locked)."""
    return load_case("panda")


@pytest.fixture(scope="session")
def spatial() -> Robot:
    """The spatial test chain (continuous, prismatic and fixed joints; task xyz)."""
    return load_case("spatial")


@pytest.fixture(scope="session", params=ROBOT_NAMES)
def robot_case(request: pytest.FixtureRequest) -> RobotCase:
    """Each of the three test robots in turn."""
    name = str(request.param)
    return RobotCase(name, request.getfixturevalue(name))


@pytest.fixture(scope="session")
def draw_states() -> Callable[..., list[State]]:
    """The :func:`random_states` helper, for tests that prefer a fixture to an import."""
    return random_states


def pytest_terminal_summary(terminalreporter: Any) -> None:
    """Report the residuals and values the checks measured (each test asserts its own bound)."""
    import sys

    lines: list[str] = []
    decomposition = sys.modules.get("test_decomposition")
    if decomposition is not None and decomposition.RESIDUALS:
        checks = [
            c for c in (*decomposition.CHECKS, *decomposition.PATH_CHECKS)
            if c in decomposition.RESIDUALS
        ]  # fmt: skip
        robots = [
            r for r in ROBOT_NAMES if any(r in row for row in decomposition.RESIDUALS.values())
        ]
        lines += ["checks 1-4 (largest residual per robot):"]
        lines += decomposition.residual_table(decomposition.RESIDUALS, robots, checks).splitlines()
    for module, label in (("test_control", "check 5"), ("test_field", "check 6")):
        mod = sys.modules.get(module)
        for check, row in getattr(mod, "RESIDUALS", {}).items():
            cells = ", ".join(f"{robot} {value:.2e}" for robot, value in row.items())
            lines.append(f"{label}: {check}: {cells}")
    simulation = sys.modules.get("test_simulation")
    for check, value in getattr(simulation, "RESULTS", {}).items():
        lines.append(f"simulation: {check}: {value:.3e}")
    if lines:
        terminalreporter.section("measured by the checks")
        for line in lines:
            terminalreporter.write_line(line)


def law_torque(
    law: str,
    terms: Any,
    dec: Any,
    gains: Any,
    x_r: np.ndarray,
    dx_r: np.ndarray,
    ddx_r: np.ndarray,
    q_err: np.ndarray,
    tau_e: np.ndarray,
    f_hat: np.ndarray | None = None,
) -> Any:
    """A law's torque with the default null-space terms' torques: -Kv q_err, then tau_e."""
    from vffnull.control import make_law

    tau_in = np.array([-gains.Kv @ q_err, tau_e], dtype=float)
    f = np.zeros(len(x_r)) if f_hat is None else np.asarray(f_hat, dtype=float)
    task = np.array((x_r, dx_r, ddx_r, f), dtype=float)
    return make_law(law).torque(terms, dec, task, tau_in, gains, ("impedance", "field"))
