"""The survey's scenario for one arm chain (:func:`compute_survey_case`).

Everything is scaled by the arm's length L [m], the length of the polyline through the chain's
joint origins and its tip at q0, and by its moving mass m [kg]:

- q0: of :data:`CANDIDATES` configurations drawn in the middle 60 % of each joint's range
  (within +-pi/2 for a joint without limits; a generator seeded by the chain's label, or a
  URDF's file name and tip, so a survey is reproducible), the one whose tip Jacobian has the
  largest smallest singular value; the null-space impedance rests there, and the tip's
  reference is its position at q0;
- the sphere: radius 0.08 L; it crosses the arm's middle (the point at L/2 along the polyline)
  sideways, along d, horizontal and normal to the arm there, passing 0.5 radius above the
  arm's axis, from eta0 + radius + 0.3 L on one side to as far on the other, at constant
  speed; its centre is at the middle at half the duration;
- the field: eta0 = 0.25 L, eta_min = 0.02 L, gamma = 3e-4 m L^3 [N m^3] (the forces scale
  with the arm's mass, so that with inertia-scaled gains the push moves every arm alike) and
  f_max = 10 m [N], the largest force (the law's own force at eta_min, 34.5 m, about 1e3 N on
  the UR10, flings the arm and costs millimetres of tip error; 20 m costs 1.2e-3 m on the
  UR10);
- the gains, inertia-scaled (the robots issue's forms): Ks = 8 1/s, Kp = { rate = 20 },
  K_theta = { rate = 20 }, Kv = { omega = 2 } (null-space damping ratio 5), at 1 kHz;
- settle_time = 0.2 of the duration.
"""

from __future__ import annotations

import math
import os
import re
import zlib
from pathlib import Path
from typing import Any, NamedTuple

import coal
import numpy as np
import pinocchio as pin

from vffnull.app.survey.chains import ArmChain
from vffnull.model.robot import Robot
from vffnull.scenario import Scenario, scenario_from_dict

__all__ = ["CANDIDATES", "SURVEY_RATE_HZ", "SurveyCase", "compute_survey_case"]

#: configurations tried for q0
CANDIDATES = 48
#: the control rate of the survey's runs [Hz]
SURVEY_RATE_HZ = 1000.0
_CHECKED = 12  # of them, the best conditioned checked for a clear path
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class SurveyCase(NamedTuple):
    """The survey's scenario of one chain, without the field's switch and the duration.

    Attributes:
        chain: The chain.
        q0: The initial (and rest) joint values [rad or m], one per joint.
        tip: The tip's position at q0 [m], (3,): the reference.
        length: The arm's length L [m].
        mass: The chain's moving mass m [kg].
        middle: The arm's middle at q0 [m], (3,).
        side: The sphere's direction of travel, a unit vector (3,).
        up: The offset's direction, a unit vector (3,) normal to ``side`` and the arm.
    """

    chain: ArmChain
    q0: tuple[float, ...]
    tip: np.ndarray
    length: float
    mass: float
    middle: np.ndarray
    side: np.ndarray
    up: np.ndarray

    @property
    def radius(self) -> float:
        """The sphere's radius [m]."""
        return 0.08 * self.length

    @property
    def eta0(self) -> float:
        """The field's range [m]."""
        return 0.25 * self.length

    def scenario(
        self,
        *,
        enabled: bool,
        duration: float,
        meshes: str,
        package_dirs: tuple[str, ...] = (),
        geometry: str = "collision",
    ) -> Scenario:
        """The scenario, with the field on or off, for ``duration`` [s], the field measuring
        the links' ``geometry`` (``field.geometry``)."""
        L, R, T = self.length, self.radius, duration
        reach = self.eta0 + R + 0.3 * L
        start = self.middle + 0.5 * R * self.up
        position = [
            f"{float(start[k])!r} + {float(reach * self.side[k])!r} * (1 - 2 * t / {float(T)!r})"
            for k in range(3)
        ]
        source = self.chain.robot
        is_path = Path(source).suffix.lower() in (".urdf", ".xml") or "/" in source
        robot: dict[str, Any] = {
            ("urdf" if is_path else "example_robot"): str(Path(source).resolve())
            if is_path
            else source,
            "tip": self.chain.tip,
            "task": "xyz",
            "q0": list(self.q0),
            "package_dirs": list(package_dirs),
        }
        data = {
            "name": _name(self.chain.label),
            "description": f"survey: a sphere crosses the middle of {self.chain.label}",
            "duration": T,
            "robot": robot,
            "reference": {"position": [float(x) for x in self.tip]},
            "controller": {
                "rate_hz": SURVEY_RATE_HZ,
                "Ks": 8.0,
                "Kp": {"rate": 20.0},
                "K_theta": {"rate": 20.0},
                "Kv": {"omega": 2.0},
            },
            "field": {
                "enabled": enabled,
                "gamma": 3e-4 * self.mass * L**3,
                "eta0": self.eta0,
                "eta_min": 0.02 * L,
                "f_max": 10.0 * self.mass,
                "meshes": meshes,
                "geometry": geometry,
            },
            "obstacles": [{"name": "ball", "shape": "sphere", "radius": R, "position": position}],
            "metrics": {"settle_time": 0.2 * T},
        }
        return scenario_from_dict(data, base_dir=Path.cwd(), source=f"<survey {self.chain.label}>")


def _name(label: str) -> str:
    name = re.sub(r"[^A-Za-z0-9._-]", "-", label).lstrip("._-")[:64]
    return name or "survey"


def _points(robot: Robot, data: pin.Data) -> np.ndarray:
    """The chain's joint origins and its tip [m], (n + 1, 3)."""
    model = robot.model
    joints = [data.oMi[j].translation for j in range(1, model.njoints)]
    return np.array([*joints, data.oMf[robot.tip_id].translation])


def _middle(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """The point at half the polyline's length, the direction of its segment there, the
    length."""
    seg = np.diff(points, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    total = float(lengths.sum())
    run = 0.5 * total
    for s, ell, p in zip(seg, lengths, points, strict=False):
        if ell > 1e-9 and run <= ell:
            return p + s * (run / ell), s / ell, total
        run -= ell
    return points[-1], seg[-1] / max(lengths[-1], 1e-9), total


class _Geometry(NamedTuple):
    middle: np.ndarray
    side: np.ndarray
    up: np.ndarray
    length: float


def _geometry(points: np.ndarray) -> _Geometry:
    """The arm's middle, the sphere's direction of travel and of its offset, and L."""
    middle, along, length = _middle(points)
    side = np.cross(along, [0.0, 0.0, 1.0])
    if np.linalg.norm(side) < 0.3:
        side = np.cross(along, [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    up = np.cross(side, along)
    up /= np.linalg.norm(up)
    return _Geometry(middle, side, up if up[2] >= 0 else -up, length)


def _ends_clearance(robot: Robot, data: pin.Data, g: _Geometry) -> float:
    """The smallest distance [m] from a sphere at either end of its path to the moving links'
    collision geometry at the configuration of ``data``."""
    gm = robot.collision_model
    gd = pin.GeometryData(gm)
    pin.updateGeometryPlacements(robot.model, data, gm, gd)
    radius, reach = 0.08 * g.length, (0.25 + 0.08 + 0.3) * g.length
    request, worst = coal.DistanceRequest(), math.inf
    for end in (g.middle + reach * g.side, g.middle - reach * g.side):
        sphere = coal.Sphere(radius)
        at = coal.Transform3s(np.eye(3), end)
        for k, obj in enumerate(gm.geometryObjects):
            if obj.parentJoint == 0:
                continue
            placement = gd.oMg[k]
            result = coal.DistanceResult()
            tf = coal.Transform3s(placement.rotation, placement.translation)
            d = coal.distance(sphere, at, obj.geometry, tf, request, result)
            worst = min(worst, float(d))
    return worst


def _sigma(robot: Robot, data: pin.Data, q: np.ndarray) -> float:
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    J = pin.getFrameJacobian(robot.model, data, robot.tip_id, _LWA)[:3]
    return float(np.linalg.svd(J, compute_uv=False)[-1])


def _candidate(robot: Robot, rng: np.random.Generator) -> np.ndarray:
    values = []
    for joint in robot.joints:
        lo, hi = joint.lower, joint.upper
        if not (math.isfinite(lo) and math.isfinite(hi)):
            lo, hi = -0.5 * math.pi, 0.5 * math.pi
        mid, half = 0.5 * (lo + hi), 0.3 * (hi - lo)
        values.append(rng.uniform(mid - half, mid + half))
    return robot.configuration(values)


def _seed_key(chain: ArmChain) -> str:
    """What seeds a chain's q0 draws: its label, or for a URDF path, the file's name and the
    tip (the same file typed as another path draws the same configurations)."""
    source = chain.robot
    if Path(source).suffix.lower() in (".urdf", ".xml") or "/" in source or os.sep in source:
        return f"{Path(source).name}:{chain.tip}"
    return chain.label


def compute_survey_case(chain: ArmChain, robot: Robot) -> SurveyCase:
    """The survey's scenario of ``chain`` (loaded as ``robot``; see the module docstring)."""
    data = robot.model.createData()
    rng = np.random.default_rng(zlib.crc32(_seed_key(chain).encode()))
    candidates = [_candidate(robot, rng) for _ in range(CANDIDATES)]
    candidates.sort(key=lambda q: -_sigma(robot, data, q))
    best, best_clear = candidates[0], -math.inf
    # the best conditioned whose sphere path starts and ends beyond eta0 of the links, else
    # the one of the first few whose path ends farthest from them
    for q in candidates[:_CHECKED]:
        pin.framesForwardKinematics(robot.model, data, q)
        g = _geometry(_points(robot, data))
        clear = _ends_clearance(robot, data, g)
        if clear > best_clear:
            best, best_clear = q, clear
        if clear > 0.25 * g.length:
            break
    pin.framesForwardKinematics(robot.model, data, best)
    points = _points(robot, data)
    g = _geometry(points)
    mass = float(sum(robot.model.inertias[j].mass for j in range(1, robot.model.njoints)))
    return SurveyCase(
        chain,
        tuple(float(x) for x in robot.joint_values(best)),
        points[-1].copy(),
        g.length,
        mass,
        g.middle,
        g.side,
        g.up,
    )
