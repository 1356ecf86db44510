"""The field at one step (:class:`FieldResult`) and its full arrays (:class:`FieldArrays`).

A step computes the torque tau_e and what the force law needs; the full arrays (every
distance, witness point, normal and force) are assembled when first asked for, by
:meth:`FieldResult.arrays`, computing then the distances the step deferred (see
:mod:`vffnull.field`). That is explicit and cached: the first call computes, later calls return
the same record. What the step found is kept by a :class:`StepPairs`, the result's own
(mutable only in its cache); nothing of it is the field's scratch.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import NamedTuple

import numpy as np

from vffnull.field.pairs import ACTIVE, BOUND, PairQueries, PairRecords
from vffnull.kernel import fold_clearance

__all__ = ["NO_PAIRS_READ", "FieldArrays", "FieldResult", "ReadPairs", "StepPairs"]


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


#: the pairs a step read, in pair order: (groups, magnitudes [N] (k,), witnesses (3, k, 3): the
#: witness points on the links [m], on the obstacles [m] and the unit normals from the obstacle
#: to the link), the arrays the result's own
ReadPairs = tuple[Sequence[int], np.ndarray, np.ndarray]
#: a step that read no pair
NO_PAIRS_READ: ReadPairs = ((), _frozen(np.zeros(0)), _frozen(np.zeros((3, 0, 3))))


class FieldArrays(NamedTuple):
    """Every pair's distance, witness points, normal and force at one step; L links, O
    obstacles; every array is read-only (a NamedTuple: built in a fraction of a frozen
    dataclass' time; compare its fields, not the records).

    Attributes:
        eta: Distances [m], (L, O) (negative in penetration).
        witness_link: Witness points on the links [m], world frame, (L, O, 3).
        witness_obstacle: Witness points on the obstacles [m], world frame, (L, O, 3).
        normal: Unit normals from the obstacle to the link, (L, O, 3).
        force: The forces the step applied to the links [N], (L, O, 3).
        clearance: Distance of each link to its nearest obstacle [m], (L,) (inf if O = 0).
    """

    eta: np.ndarray
    witness_link: np.ndarray
    witness_obstacle: np.ndarray
    normal: np.ndarray
    force: np.ndarray
    clearance: np.ndarray


def _clearance(eta: np.ndarray, eta2: np.ndarray, L: int, O: int) -> np.ndarray:
    """Each link's smallest distance [m], (L,), from eta (G,) and its (L, O) view eta2 (with
    one obstacle, the distances themselves: numpy's reduction of a small axis is slow)."""
    if not O:
        return np.full(L, math.inf)
    return eta.copy() if O == 1 else eta2.min(axis=1)


class StepPairs:
    """What one field step found, pair by pair, and the pairs computed since (its cache).

    Built by :meth:`vffnull.field.ForceField.compute` for one :class:`FieldResult`, which
    asks it everything; pairs are g = i O + o, their states those of
    :mod:`vffnull.field.pairs`. The arrays given to it become its own (none is the field's
    scratch) and it hands none out: its methods return new or read-only arrays. Its only
    mutation is its cache: the pairs computed after the step (by ``queries``) and the
    assembled :class:`FieldArrays`.

    Args:
        n_links: L.
        n_obstacles: O.
        eta: Each pair's distance [m], (G,): exact, or a lower bound where BOUND.
        state: Each pair's state, (G,) int8.
        read: The ACTIVE pairs (:data:`ReadPairs`).
        q: The step's configuration, (nq,); None if every pair is ACTIVE.
        positions: The obstacles' centres [m], (O, 3).
        t: The step's time [s].
        queries: Computes the other pairs; None if every pair is ACTIVE.
    """

    __slots__ = (
        "_arrays",
        "_batches",
        "_done",
        "_eta",
        "_positions",
        "_q",
        "_queries",
        "_read",
        "_state",
        "_t",
        "n_links",
        "n_obstacles",
    )

    def __init__(
        self,
        n_links: int,
        n_obstacles: int,
        eta: np.ndarray,
        state: np.ndarray,
        read: ReadPairs,
        q: np.ndarray | None,
        positions: np.ndarray,
        t: float,
        queries: PairQueries | None,
    ) -> None:
        if (q is None) != (queries is None):
            raise ValueError("StepPairs: a step with deferred pairs needs both q and queries")
        self.n_links = n_links
        self.n_obstacles = n_obstacles
        self._eta = eta
        self._state = state
        self._read = read
        self._q = q
        self._positions = positions
        self._t = t
        self._queries = queries
        self._batches: list[PairRecords] = []
        self._done: set[int] = set()
        self._arrays: FieldArrays | None = None

    def states(self) -> np.ndarray:
        """Each pair's state at the step, (G,) int8 (a copy)."""
        return self._state.copy()

    @property
    def n_bounded(self) -> int:
        """Pairs the step only bounded from below."""
        return int(np.count_nonzero(self._state == BOUND))

    @property
    def n_resolved(self) -> int:
        """Pairs computed after the step so far."""
        return len(self._done)

    def _resolve(self, groups: Iterable[int]) -> None:
        """Compute (once) what the step left out for pairs ``groups``."""
        state, done = self._state, self._done
        todo = [g for g in groups if state[g] != ACTIVE and g not in done]
        if not todo:
            return
        if self._queries is None or self._q is None:
            raise ValueError("these pairs were deferred but the step has no queries for them")
        self._batches.append(self._queries.query(self._q, self._positions, self._t, todo))
        done.update(todo)

    def arrays(self) -> FieldArrays:
        """The full arrays, computing every deferred pair (once)."""
        if self._arrays is not None:
            return self._arrays
        L, O = self.n_links, self.n_obstacles
        G = L * O
        groups, magnitudes, witnesses = self._read
        read_link, read_obstacle, read_normal = witnesses[0], witnesses[1], witnesses[2]
        if len(groups) != G:
            self._resolve(range(G))
        mags = magnitudes.reshape(-1, 1)
        if len(groups) == G:  # every pair read at the step (in pair order): its own arrays
            eta = self._eta
            p_link, p_obs, normal = read_link, read_obstacle, read_normal
            force = mags * normal
        else:
            eta = self._eta.copy()
            p_link, p_obs, normal, force = (np.zeros((G, 3)) for _ in range(4))
            if groups:
                p_link[groups] = read_link
                p_obs[groups] = read_obstacle
                normal[groups] = read_normal
                force[groups] = mags * read_normal
            for batch in self._batches:
                g = np.array(batch.groups, dtype=np.int64)
                # a pair known exactly at the step keeps the step's distance (the same number)
                bound = self._state[g] == BOUND
                eta[g[bound]] = np.array(batch.eta, dtype=float)[bound]
                p_link[g] = np.array(batch.witness_link, dtype=float)
                p_obs[g] = np.array(batch.witness_obstacle, dtype=float)
                normal[g] = np.array(batch.normal, dtype=float)
                force[g] = np.array(batch.magnitude, dtype=float)[:, None] * normal[g]
        eta2 = _frozen(eta).reshape(L, O)  # (views of read-only arrays are read-only)
        clearance = _clearance(eta, eta2, L, O)
        self._arrays = FieldArrays(
            eta=eta2,
            witness_link=_frozen(p_link).reshape(L, O, 3),
            witness_obstacle=_frozen(p_obs).reshape(L, O, 3),
            normal=_frozen(normal).reshape(L, O, 3),
            force=_frozen(force).reshape(L, O, 3),
            clearance=_frozen(clearance),
        )
        return self._arrays

    def clearance_lower_bound(self) -> np.ndarray:
        """A lower bound of each link's clearance [m], (L,) (a new array); computes nothing."""
        L, O = self.n_links, self.n_obstacles
        if self._arrays is not None:
            return self._arrays.clearance.copy()
        if not O:
            return np.full(L, math.inf)
        return self._eta.reshape(L, O).min(axis=1)

    def link_clearance(self, link: int) -> float:
        """The exact clearance [m] of one link, computing only its BOUND pairs."""
        O = self.n_obstacles
        if not O:
            return math.inf
        if self._arrays is not None:
            return float(self._arrays.clearance[link])
        lo, hi = link * O, (link + 1) * O
        state = self._state
        # a pair whose exact distance the step knew needs no new query
        self._resolve(g for g in range(lo, hi) if state[g] == BOUND)
        eta = self._eta[lo:hi].copy()
        for batch in self._batches:
            for g, e in zip(batch.groups, batch.eta, strict=True):
                if lo <= g < hi and state[g] == BOUND:
                    eta[g - lo] = e
        return float(eta.min())

    def fold_clearance(self, mins: np.ndarray) -> None:
        """mins = min(mins, clearance), exactly, in place, (L,) [m] (see
        :meth:`FieldResult.fold_clearance`)."""
        O = self.n_obstacles
        if self._arrays is not None:
            np.minimum(mins, self._arrays.clearance, out=mins)
            return
        eta, state = self._eta, self._state
        if not O or not fold_clearance(eta, state, O, mins):
            return
        for i in range(mins.shape[0]):
            if any(state[g] == BOUND and eta[g] < mins[i] for g in range(i * O, (i + 1) * O)):
                mins[i] = min(mins[i], self.link_clearance(i))


class FieldResult(NamedTuple):
    """The field at one step; L links, O obstacles, n joints.

    The step itself computes ``tau_e``; the full arrays come from :meth:`arrays` (computed
    once, on the first call, with the distances the step deferred), and the properties
    ``eta``, ``witness_link``, ``witness_obstacle``, ``normal``, ``force``, ``clearance`` and
    ``active`` read them. :meth:`fold_clearance`, :meth:`link_clearance` and
    :meth:`clearance_lower_bound` answer the clearance questions with as few deferred
    distances as possible. Later steps of the field do not change what a result returns: the
    deferred distances are computed at this step's configuration and obstacle positions, on
    data of their own.

    Attributes:
        tau_e: The field's joint torque [N m], (n,), read-only. It sums the forces of the
            pairs the step read (see :meth:`vffnull.field.ForceField.compute`).
        pairs: What the step found, pair by pair, and the pairs computed since.
    """

    tau_e: np.ndarray
    pairs: StepPairs

    def arrays(self) -> FieldArrays:
        """Every pair's distance, witness points, normal and force (computed on first call).

        The distances the step deferred are computed then, exactly, at the step's
        configuration; the pairs the step read keep its values. Later calls return the same
        record.
        """
        return self.pairs.arrays()

    @property
    def eta(self) -> np.ndarray:
        """Distances [m], (L, O), read-only (``arrays().eta``)."""
        return self.pairs.arrays().eta

    @property
    def witness_link(self) -> np.ndarray:
        """Witness points on the links [m], (L, O, 3), read-only."""
        return self.pairs.arrays().witness_link

    @property
    def witness_obstacle(self) -> np.ndarray:
        """Witness points on the obstacles [m], (L, O, 3), read-only."""
        return self.pairs.arrays().witness_obstacle

    @property
    def normal(self) -> np.ndarray:
        """Unit normals from the obstacle to the link, (L, O, 3), read-only."""
        return self.pairs.arrays().normal

    @property
    def force(self) -> np.ndarray:
        """The forces the step applied to the links [N], (L, O, 3), read-only."""
        return self.pairs.arrays().force

    @property
    def clearance(self) -> np.ndarray:
        """Distance of each link to its nearest obstacle [m], (L,), read-only (inf if O = 0)."""
        return self.pairs.arrays().clearance

    @property
    def active(self) -> np.ndarray:
        """Pairs with a non-zero force, (L, O) bool (a new array)."""
        return np.any(self.force != 0.0, axis=2)

    @property
    def n_bounded(self) -> int:
        """Pairs whose distance the step only bounded from below (deferred mesh distances)."""
        return self.pairs.n_bounded

    @property
    def n_resolved(self) -> int:
        """Pairs whose exact distance and witness points were computed after the step so far."""
        return self.pairs.n_resolved

    def pair_states(self) -> np.ndarray:
        """Each pair's state at the step (ACTIVE, EXACT or BOUND), (L O,) int8 (a copy)."""
        return self.pairs.states()

    def clearance_lower_bound(self) -> np.ndarray:
        """A lower bound of ``clearance`` [m], (L,) (a new array), exact for links with no
        deferred mesh distance; computes nothing."""
        return self.pairs.clearance_lower_bound()

    def link_clearance(self, link: int) -> float:
        """The exact clearance [m] of one link (computing only its deferred mesh distances)."""
        return self.pairs.link_clearance(link)

    def fold_clearance(self, mins: np.ndarray) -> None:
        """Lower running minima by this step's clearance, exactly: mins (L,) [m], in place.

        Equivalent to ``np.minimum(mins, self.clearance, out=mins)`` but computes a deferred
        distance only where its lower bound is below the link's minimum (one compiled call
        otherwise).
        """
        self.pairs.fold_clearance(mins)
