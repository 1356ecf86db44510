"""What the decomposition does near a singularity of the task Jacobian."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from vffnull.errors import ScenarioError, SingularityError

__all__ = ["SingularityPolicy"]


@dataclass(frozen=True)
class SingularityPolicy:
    """What to do when the task Jacobian nears a singularity.

    Below ``threshold`` the decomposition is damped (damped least squares, see
    :mod:`vffnull.kernel.decompose`) with lambda^2 = damping^2 (1 - (sigma/threshold)^2);
    with mode ``"raise"`` a :class:`~vffnull.errors.SingularityError` is raised instead.

    Attributes:
        threshold: Smallest singular value of J [m/rad] below which the policy acts.
        mode: ``"damp"`` (damped least squares) or ``"raise"``.
        damping: lambda_max [m/rad], the damping reached at sigma = 0.

    Raises:
        ScenarioError: An unknown mode, or a threshold or damping that is not > 0.
    """

    threshold: float = 1e-2
    mode: str = "damp"
    damping: float = 5e-2

    def __post_init__(self) -> None:
        if self.mode not in ("damp", "raise"):
            raise ScenarioError(f"singularity mode {self.mode!r}: valid modes are 'damp', 'raise'")
        if not self.threshold > 0 or not self.damping > 0:
            raise ScenarioError("singularity threshold and damping must be > 0")

    @cached_property
    def kernel_parameters(self) -> np.ndarray:
        """(threshold, damping) as the decomposition kernel takes them, (2,), read-only
        (computed once)."""
        out = np.array((self.threshold, self.damping))
        out.flags.writeable = False
        return out

    def check(self, sigma_min: float) -> None:
        """Raise if ``sigma_min`` is below the threshold and the mode is ``"raise"``.

        Raises:
            SingularityError: As said.
        """
        if self.mode == "raise" and sigma_min < self.threshold:
            raise SingularityError(
                f"the task Jacobian is near a singularity: smallest singular value "
                f"{sigma_min:.3g} < threshold {self.threshold:.3g}; move the reference "
                "away from the workspace boundary or use singularity mode 'damp'"
            )
