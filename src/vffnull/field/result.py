"""The field at one step (:class:`FieldResult`), its arrays built when first read.

A result holds ``tau_e`` at once; the distances, witness points, normals and forces are filled
on first access, computing then the distances that the step deferred (see :mod:`vffnull.field`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from vffnull.kernel import FIELD_ACTIVE, FIELD_BOUND, FIELD_EXACT, fold_clearance

if TYPE_CHECKING:
    from vffnull.field.force_field import ForceField

__all__ = ["FieldResult"]

_RESULT_FIELDS = ("eta", "witness_link", "witness_obstacle", "normal", "force", "clearance")


@dataclass(frozen=True)
class FieldResult:
    """The field at one step; L links, O obstacles, n joints.

    Only ``tau_e`` is computed by the step itself; the other arrays are filled on first access
    (exactly: deferred distances are computed then, see :mod:`vffnull.field`).

    Attributes:
        eta: Distances [m], (L, O) (negative in penetration).
        witness_link: Witness points on the links [m], (L, O, 3).
        witness_obstacle: Witness points on the obstacles [m], (L, O, 3).
        normal: Unit normals from the obstacle to the link, (L, O, 3).
        force: Forces on the links [N], (L, O, 3).
        tau_e: The field's joint torque [N m], (n,).
        clearance: Distance of each link to its nearest obstacle [m], (L,) (inf if O = 0).
    """

    eta: np.ndarray
    witness_link: np.ndarray
    witness_obstacle: np.ndarray
    normal: np.ndarray
    force: np.ndarray
    tau_e: np.ndarray
    clearance: np.ndarray

    #: states of a pair (one link and one obstacle) in a lazily built result
    ACTIVE: ClassVar[int] = FIELD_ACTIVE  # read at the step (witness points, normal, force)
    EXACT: ClassVar[int] = FIELD_EXACT  # exact distance known, witness points not read
    BOUND: ClassVar[int] = FIELD_BOUND  # only a lower bound of the distance known (a hull's)
    RESOLVED: ClassVar[int] = 3  # computed after the step, when read

    @classmethod
    def _lazy(
        cls,
        field: ForceField,
        tau_e: np.ndarray,
        best: np.ndarray,
        state: np.ndarray,
        pairs: dict[int, tuple[Any, ...]],
        q: np.ndarray | None,
        positions: np.ndarray,
    ) -> FieldResult:
        """A result whose arrays are built on first access (see :meth:`__getattr__`).

        Pair g = i O + o (link i, obstacle o): ``best[g]`` its distance [m] (exact, or a lower
        bound if ``state[g]`` is BOUND), ``pairs[g]`` = (p_link, p_obstacle, normal, |f|) for
        the pairs read at the step (state ACTIVE). Without q (no deferral) every pair
        must be ACTIVE.
        """
        self = object.__new__(cls)
        self.__dict__.update(
            tau_e=tau_e, _field=field, _best=best, _state=state, _pairs=pairs, _q=q,
            _positions=positions,
        )  # fmt: skip
        return self

    def __getattr__(self, name: str) -> Any:
        # only called for attributes not yet in __dict__: the lazily built arrays
        if name in _RESULT_FIELDS and "_field" in self.__dict__:
            self._materialise()
            return self.__dict__[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @property
    def n_bounded(self) -> int:
        """Pairs whose distance the step only bounded from below (deferred mesh distances)."""
        d = self.__dict__
        return int(np.count_nonzero(d["_state"] == self.BOUND)) if "_field" in d else 0

    def _resolve(self, groups: Sequence[int]) -> None:
        """Read or compute what the step left out for pairs ``groups`` (g = i O + o)."""
        d = self.__dict__
        state, best = d["_state"], d["_best"]
        todo = [g for g in groups if state[g] == self.EXACT or state[g] == self.BOUND]
        if not todo:
            return
        O = len(d["_field"].obstacles)
        keys = [(g // O, g % O) for g in todo]
        out = d["_field"]._deferred(d["_q"], d["_positions"], keys)
        for g, key in zip(todo, keys, strict=True):
            dist, p1, p2, nrm, mag = out[key]
            d["_pairs"][g] = (p1, p2, nrm, mag)
            best[g] = dist
            state[g] = self.RESOLVED

    def _materialise(self) -> None:
        d = self.__dict__
        field: ForceField = d["_field"]
        L, O = field.n_links, len(field.obstacles)
        self._resolve(range(L * O))
        # every pair has its record now: stack them in pair order (g = i O + o)
        records = [d["_pairs"][g] for g in range(L * O)]
        eta = np.array(d["_best"], dtype=float).reshape(L, O)
        if records:
            p_link = np.array([r[0] for r in records], dtype=float).reshape(L, O, 3)
            p_obs = np.array([r[1] for r in records], dtype=float).reshape(L, O, 3)
            normal = np.array([r[2] for r in records], dtype=float).reshape(L, O, 3)
            mags = np.array([r[3] for r in records], dtype=float).reshape(L, O, 1)
            force = mags * normal
        else:
            p_link, p_obs, normal, force = (np.zeros((L, O, 3)) for _ in range(4))
        d["eta"] = eta
        d["witness_link"] = p_link
        d["witness_obstacle"] = p_obs
        d["normal"] = normal
        d["force"] = force
        d["clearance"] = eta.min(axis=1) if O else np.full(L, np.inf)
        for key in ("_field", "_best", "_state", "_pairs", "_q", "_positions"):
            del d[key]

    def clearance_lower_bound(self) -> np.ndarray:
        """A lower bound of ``clearance`` [m], (L,), exact for links with no deferred pair."""
        d = self.__dict__
        if "_field" not in d:
            return np.asarray(d["clearance"])
        field: ForceField = d["_field"]
        L, O = field.n_links, len(field.obstacles)
        if not O:
            return np.full(L, np.inf)
        return np.asarray(d["_best"].reshape(L, O).min(axis=1))

    def link_clearance(self, link: int) -> float:
        """The exact clearance [m] of one link (computing only its deferred pairs)."""
        d = self.__dict__
        if "_field" not in d:
            return float(d["clearance"][link])
        O = len(d["_field"].obstacles)
        if not O:
            return math.inf
        groups = range(link * O, (link + 1) * O)
        state = d["_state"]
        # a pair whose exact distance is known needs no new query
        self._resolve([g for g in groups if state[g] == self.BOUND])
        return float(d["_best"][link * O : (link + 1) * O].min())

    def fold_clearance(self, mins: np.ndarray) -> None:
        """Lower running minima by this step's clearance, exactly: mins (L,) [m], in place.

        Equivalent to ``np.minimum(mins, self.clearance, out=mins)`` but computes a deferred
        distance only where its lower bound is below the link's minimum (one compiled call
        otherwise).
        """
        d = self.__dict__
        if "_field" not in d:
            np.minimum(mins, d["clearance"], out=mins)
            return
        O = len(d["_field"].obstacles)
        if not O or not fold_clearance(d["_best"], d["_state"], O, mins):
            return
        for i in range(mins.shape[0]):
            groups = range(i * O, (i + 1) * O)
            if any(d["_state"][g] == self.BOUND and d["_best"][g] < mins[i] for g in groups):
                mins[i] = min(mins[i], self.link_clearance(i))

    @property
    def active(self) -> np.ndarray:
        """Pairs with a non-zero force, (L, O) bool."""
        return np.any(self.force != 0.0, axis=2)
