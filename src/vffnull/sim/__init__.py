"""The simulation stage: the plant (RK4 on Pinocchio's ABA), the closed loop, its log and its
running metrics.

    Controller + Plant -> simulate -> SimulationResult (series, metrics, status)
"""

from vffnull.sim.divergence import DivergenceWatch
from vffnull.sim.log import RunLog
from vffnull.sim.metrics import RunMetrics, RunningMetrics
from vffnull.sim.plant import JOINT_DYNAMICS, Plant, joint_dynamics_stiffness
from vffnull.sim.simulator import STATUSES, SimulationResult, TickInfo, simulate

__all__ = [
    "JOINT_DYNAMICS",
    "STATUSES",
    "DivergenceWatch",
    "Plant",
    "RunLog",
    "RunMetrics",
    "RunningMetrics",
    "SimulationResult",
    "TickInfo",
    "joint_dynamics_stiffness",
    "simulate",
]
