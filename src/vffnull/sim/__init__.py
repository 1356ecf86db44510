"""The simulation stage: the plant (RK4 on Pinocchio's ABA, or MuJoCo's RK4 on the same URDF),
the closed loop, its log and its running metrics.

    Controller + Plant -> simulate -> SimulationResult (series, metrics, status)
"""

from vffnull.sim.divergence import DivergenceWatch
from vffnull.sim.log import RunLog
from vffnull.sim.metrics import RunMetrics, RunningMetrics
from vffnull.sim.mujoco_plant import MujocoPlant
from vffnull.sim.plant import JOINT_DYNAMICS, Plant, joint_dynamics_stiffness
from vffnull.sim.plants import PLANTS, SimPlant, make_plant
from vffnull.sim.simulator import STATUSES, SimulationResult, TickInfo, simulate

__all__ = [
    "JOINT_DYNAMICS",
    "PLANTS",
    "STATUSES",
    "DivergenceWatch",
    "MujocoPlant",
    "Plant",
    "RunLog",
    "RunMetrics",
    "RunningMetrics",
    "SimPlant",
    "SimulationResult",
    "TickInfo",
    "joint_dynamics_stiffness",
    "make_plant",
    "simulate",
]
