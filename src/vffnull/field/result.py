"""The field at one step (:class:`FieldResult`), its arrays built when first read.

A result holds ``tau_e`` at once; the distances, witness points, normals and forces are filled
on first access, computing then the distances that the step deferred (see :mod:`vffnull.field`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .force_field import ForceField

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

    @classmethod
    def _lazy(
        cls,
        field: ForceField,
        tau_e: np.ndarray,
        pairs: dict[tuple[int, int], tuple[Any, ...]],
        pending: dict[tuple[int, int], float],
        q: np.ndarray | None,
        positions: np.ndarray,
        exact: set[tuple[int, int]] | None = None,
    ) -> FieldResult:
        """A result whose arrays are built on first access (see :meth:`__getattr__`).

        ``exact``: the pending pairs whose value in ``pending`` is their exact distance
        (computed at the step, only the witness points were not read).
        """
        self = object.__new__(cls)
        d = self.__dict__
        d["tau_e"] = tau_e
        d["_field"] = field
        d["_pairs"] = pairs
        d["_pending"] = pending
        d["_exact"] = exact if exact is not None else set()
        # per link: the smallest value over its pairs (exact unless a pair has only a bound)
        low = [math.inf] * field.n_links
        inexact: set[int] = set()
        for (i, _), value in pending.items():
            if value < low[i]:
                low[i] = value
        for (i, _), rec in pairs.items():
            if rec[0] < low[i]:
                low[i] = rec[0]
        for key in pending:
            if key not in d["_exact"]:
                inexact.add(key[0])
        d["_low"] = low
        d["_inexact"] = inexact
        d["_q"] = q
        d["_positions"] = positions
        return self

    def __getattr__(self, name: str) -> Any:
        # only called for attributes not yet in __dict__: the lazily built arrays
        if name in _RESULT_FIELDS and "_field" in self.__dict__:
            self._materialise()
            return self.__dict__[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def _resolve(self, keys: Sequence[tuple[int, int]]) -> None:
        """Compute the exact distances of deferred pairs ``keys``."""
        d = self.__dict__
        todo = [k for k in keys if k in d["_pending"]]
        if todo:
            d["_pairs"].update(d["_field"]._deferred(d["_q"], d["_positions"], todo))
            for k in todo:
                del d["_pending"][k]

    def _materialise(self) -> None:
        d = self.__dict__
        field: ForceField = d["_field"]
        self._resolve(list(d["_pending"]))
        L, O = field.n_links, len(field.obstacles)
        eta = np.full((L, O), np.inf)
        p_link = np.zeros((L, O, 3))
        p_obs = np.zeros((L, O, 3))
        normal = np.zeros((L, O, 3))
        force = np.zeros((L, O, 3))
        for (i, o), (dist, p1, p2, nrm, mag) in d["_pairs"].items():
            eta[i, o] = dist
            p_link[i, o] = p1
            p_obs[i, o] = p2
            normal[i, o] = nrm
            if mag != 0.0:
                force[i, o] = mag * np.asarray(nrm)
        d["eta"] = eta
        d["witness_link"] = p_link
        d["witness_obstacle"] = p_obs
        d["normal"] = normal
        d["force"] = force
        d["clearance"] = eta.min(axis=1) if O else np.full(L, np.inf)
        for key in (
            "_field",
            "_pairs",
            "_pending",
            "_exact",
            "_low",
            "_inexact",
            "_q",
            "_positions",
        ):
            del d[key]

    def clearance_lower_bound(self) -> np.ndarray:
        """A lower bound of ``clearance`` [m], (L,), exact for links with no deferred pair."""
        d = self.__dict__
        if "_field" not in d:
            return np.asarray(d["clearance"])
        return np.array(d["_low"])

    def link_clearance(self, link: int) -> float:
        """The exact clearance [m] of one link (computing only its deferred pairs)."""
        d = self.__dict__
        if "_field" not in d:
            return float(d["clearance"][link])
        if link not in d["_inexact"]:
            return float(d["_low"][link])
        field: ForceField = d["_field"]
        keys = [(link, o) for o in range(len(field.obstacles))]
        pending, exact = d["_pending"], d["_exact"]
        # a pending pair whose distance was computed at the step needs no new query
        self._resolve([k for k in keys if k in pending and k not in exact])
        values = [rec[0] for (i, _), rec in d["_pairs"].items() if i == link]
        values += [pending[k] for k in keys if k in pending]
        return float(min(values)) if values else math.inf

    @property
    def active(self) -> np.ndarray:
        """Pairs with a non-zero force, (L, O) bool."""
        return np.any(self.force != 0.0, axis=2)
