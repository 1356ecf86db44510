"""The field's parameters: gamma, eta0, eta_min, f_max and the force law (eqs. 27-28)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from vffnull.errors import ScenarioError
from vffnull.field import law

__all__ = ["MESH_MODES", "FieldParams"]

#: valid values of :attr:`FieldParams.meshes`
MESH_MODES = ("exact", "convex_hull")


@dataclass(frozen=True)
class FieldParams:
    """Parameters of the force field (the law is :mod:`vffnull.field.law`).

    Attributes:
        gamma: Intensity gamma [N m^3] (exact gradient) or [N m] (printed law).
        eta0: Range eta0 [m]: no force beyond it.
        eta_min: Saturation distance [m]: the force is f_max below it.
        f_max: The largest force [N], at and below eta_min (and a cap on the law above it);
            None: the force at eta_min (continuous field).
        enabled: False: distances are still computed (for the clearance) but no force acts.
        exact_gradient: True: f = -grad U; False: the paper's printed eq. (28).
        meshes: How link meshes enter the distances: ``"exact"`` (coal's distance to the mesh
            itself) or ``"convex_hull"`` (to the mesh's convex hull: a lower bound of the mesh
            distance, a few times cheaper, and differentiable outside the hull, where a
            non-convex mesh's distance gradient can jump). Primitives are used as they are.
    """

    gamma: float
    eta0: float
    eta_min: float
    f_max: float | None = None
    enabled: bool = True
    exact_gradient: bool = True
    meshes: str = "exact"

    def __post_init__(self) -> None:
        for name in ("gamma", "eta0", "eta_min") + (("f_max",) if self.f_max is not None else ()):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ScenarioError(f"field.{name} must be a number, got {value!r}")
        for name in ("enabled", "exact_gradient"):
            value = getattr(self, name)
            if not isinstance(value, bool | np.bool_):
                raise ScenarioError(f"field.{name} must be true or false, got {value!r}")
        if not self.gamma >= 0:
            raise ScenarioError(f"field.gamma must be >= 0, got {self.gamma}")
        if not 0 < self.eta_min < self.eta0:
            raise ScenarioError(
                f"field: need 0 < eta_min < eta0, got eta_min={self.eta_min}, eta0={self.eta0}"
            )
        if self.f_max is not None and not self.f_max > 0:
            raise ScenarioError(f"field.f_max must be > 0, got {self.f_max}")
        if self.meshes not in MESH_MODES:
            valid = ", ".join(repr(m) for m in MESH_MODES)
            raise ScenarioError(f"field.meshes must be one of {valid}, got {self.meshes!r}")
        if not math.isfinite(self.saturation):
            raise ScenarioError(
                f"field: the saturated force at eta_min is not finite (gamma = {self.gamma:g}, "
                f"eta_min = {self.eta_min:g}): raise eta_min, lower gamma, or set field.f_max"
            )

    @cached_property
    def constants(self) -> np.ndarray:
        """The law's constants as the compiled law takes them, (6,) read-only.

        ``(gamma, eta0, eta_min, f_sat, exact, enabled)`` (:func:`vffnull.field.law.law_constants`);
        computed on first read and kept (a :func:`functools.cached_property`: the parameters
        are frozen, so the constants never change).
        """
        return law.law_constants(
            self.gamma, self.eta0, self.eta_min, self.f_max, self.exact_gradient, self.enabled
        )

    @property
    def saturation(self) -> float:
        """The force magnitude at and below eta_min [N] (f_max, or the law's force there)."""
        return float(self.constants[3])

    def force_magnitude(self, eta: float) -> float:
        """|f| [N] at distance eta [m] (eq. 28 corrected, saturated below eta_min).

        The compiled law the field's step uses (:func:`vffnull.kernel.force_magnitude`).
        """
        return law.force_magnitude(eta, self.constants)

    def potential(self, eta: float) -> float:
        """U [J] at distance eta [m] for eta > eta_min (eq. 27)."""
        return law.potential(eta, self.gamma, self.eta0)
