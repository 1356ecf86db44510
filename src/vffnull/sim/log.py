"""The run's log: time series sampled every ``log_every`` control ticks.

The log grows with the run, in chunks of :data:`CHUNK` samples: memory is taken as the run
goes, never sized in advance from the requested duration.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CHUNK", "SERIES", "RunLog"]

#: samples per chunk of the log
CHUNK = 1024

SERIES = {
    # name: (shape after the time axis, as a function of (nq, n, m, L, O))
    "t": lambda nq, n, m, L, O: (),
    "q": lambda nq, n, m, L, O: (nq,),
    "joint_angles": lambda nq, n, m, L, O: (n,),
    "v": lambda nq, n, m, L, O: (n,),
    "tau": lambda nq, n, m, L, O: (n,),
    "tau_e": lambda nq, n, m, L, O: (n,),
    "tau_null": lambda nq, n, m, L, O: (n,),
    "x": lambda nq, n, m, L, O: (m,),
    "x_ref": lambda nq, n, m, L, O: (m,),
    "tip_position": lambda nq, n, m, L, O: (3,),
    "clearance": lambda nq, n, m, L, O: (L,),
    "eta": lambda nq, n, m, L, O: (L, O),
    "obstacle_position": lambda nq, n, m, L, O: (O, 3),
    "witness_link": lambda nq, n, m, L, O: (L, O, 3),
    "witness_obstacle": lambda nq, n, m, L, O: (L, O, 3),
    "force": lambda nq, n, m, L, O: (L, O, 3),
    "leakage": lambda nq, n, m, L, O: (),
    "sigma_min": lambda nq, n, m, L, O: (),
}


class RunLog:
    """Time series of a run, grown in chunks.

    Args:
        nq: Configuration dimension.
        n: Number of joints.
        m: Task dimension.
        n_links: L, number of links with collision geometry.
        n_obstacles: O, number of obstacles.
        chunk: Samples per chunk.
    """

    def __init__(
        self, nq: int, n: int, m: int, n_links: int, n_obstacles: int, chunk: int = CHUNK
    ) -> None:
        dims = (nq, n, m, n_links, n_obstacles)
        self._shapes = {name: shape(*dims) for name, shape in SERIES.items()}
        self._chunk = chunk
        self._full: list[dict[str, np.ndarray]] = []
        self._current = self._new_chunk()
        self._k = 0
        self.rows = 0

    def _new_chunk(self) -> dict[str, np.ndarray]:
        return {name: np.empty((self._chunk, *s)) for name, s in self._shapes.items()}

    def append(self, **values: np.ndarray | float) -> None:
        """Record one sample; every series of the log must be given."""
        if self._k == self._chunk:
            self._full.append(self._current)
            self._current = self._new_chunk()
            self._k = 0
        k = self._k
        for name, array in self._current.items():
            array[k] = values[name]
        self._k += 1
        self.rows += 1

    def series(self) -> dict[str, np.ndarray]:
        """The recorded samples, each array of length ``rows`` along its first axis (new
        arrays)."""
        k = self._k
        return {
            name: np.concatenate([c[name] for c in self._full] + [self._current[name][:k]])
            for name in self._shapes
        }
