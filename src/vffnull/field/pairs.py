"""The pairs of a field step: their states, and who computes what a step deferred.

A *pair* is one controlled link i and one obstacle o, numbered g = i O + o (L links, O
obstacles, G = L O pairs). A step leaves each pair in one of three states:

- ``ACTIVE``: read at the step: exact distance, witness points, normal and the force magnitude
  it applied (every pair without deferral);
- ``EXACT``: the exact distance is known (beyond eta0, or a disabled field); its witness points
  were not read;
- ``BOUND``: only a lower bound of the distance is known, its mesh's convex-hull distance,
  beyond eta0: the exact mesh distance was deferred.

The pairs a step did not read are computed when its result is read, by a :class:`PairQueries`
(:class:`vffnull.field.deferred.DeferredQueries`, which the field owns). This module sits
below both the field and its result, so that the result needs nothing of the field's module.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple, Protocol

import numpy as np

from vffnull.kernel import FIELD_ACTIVE, FIELD_BOUND, FIELD_EXACT

__all__ = ["ACTIVE", "BOUND", "EXACT", "PairQueries", "PairRecords"]

ACTIVE = FIELD_ACTIVE
EXACT = FIELD_EXACT
BOUND = FIELD_BOUND


class PairRecords(NamedTuple):
    """Exact distances, witness points, normals and force magnitudes of k pairs, in order.

    Plain sequences, each of length k (what a query computed, for the querying result alone).

    Attributes:
        groups: The pairs g = i O + o.
        eta: Their exact distances [m] (negative in penetration).
        witness_link: Witness points on the links [m], world frame, (3,) each.
        witness_obstacle: Witness points on the obstacles [m], world frame, (3,) each.
        normal: Unit normals from the obstacle to the link, (3,) each.
        magnitude: The force magnitude the step applied to the pair [N].
    """

    groups: Sequence[int]
    eta: Sequence[float]
    witness_link: Sequence[np.ndarray]
    witness_obstacle: Sequence[np.ndarray]
    normal: Sequence[Sequence[float]]
    magnitude: Sequence[float]


class PairQueries(Protocol):
    """Computes, after a step, what the step left out for some of its pairs."""

    def query(
        self, q: np.ndarray, positions: np.ndarray, t: float, groups: Sequence[int]
    ) -> PairRecords:
        """The records of pairs ``groups`` at configuration q, (nq,), obstacles at
        ``positions`` [m], (O, 3), for a step at time t [s].

        The same numbers whenever it is called, whatever was computed in between. The
        magnitudes are the forces the step applied: zero, as these pairs had none.
        """
        ...
