"""The simulation stage: the plant (RK4 on Pinocchio's ABA), the closed loop, its log and its
running metrics.

    Controller + Plant -> simulate -> SimulationResult (series, metrics, status)
"""

from vffnull.sim.log import RunLog
from vffnull.sim.metrics import RunMetrics, RunningMetrics
from vffnull.sim.plant import Plant
from vffnull.sim.simulator import STATUSES, SimulationResult, TickInfo, simulate

__all__ = [
    "STATUSES",
    "Plant",
    "RunLog",
    "RunMetrics",
    "RunningMetrics",
    "SimulationResult",
    "TickInfo",
    "simulate",
]
