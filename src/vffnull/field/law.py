"""The field's force law, the paper's eqs. (27)-(28) corrected, and where it is stated.

For one pair of a link and an obstacle at distance eta [m] (surface to surface)::

    U(eta) = 1/2 gamma (1/eta - 1/eta0)^2                    eta <= eta0, 0 beyond    (27)
    |f|    = min(-dU/deta, f_sat)                            eta_min < eta <= eta0    (28)
           = min(gamma (1/eta - 1/eta0) / eta^2, f_sat)
    |f|    = f_sat                                           eta <= eta_min
    |f|    = 0                                               eta > eta0, or disabled

gamma [N m^3], eta0 the range [m], eta_min the saturation distance [m], f_sat the largest force
[N] (the paper's f_max, "the maximum repulsive force"). f_sat defaults to the unsaturated force
at eta_min, so that |f| is continuous there and the cap never binds above eta_min; a smaller
f_max caps the law wherever it exceeds f_max, so that the force never falls as the link nears
the obstacle; at eta0 it falls to zero continuously. The paper's printed eq. (28),
``gamma (1/eta - 1/eta0)`` without the 1/eta^2 factor (gamma then in [N m]), is kept behind
``exact_gradient=False``; it is not -dU/deta.

The force magnitude is computed in one place only, the compiled
:func:`vffnull.kernel.force_magnitude` (in :mod:`vffnull.kernel.field`, beside
:func:`~vffnull.kernel.unsaturated_magnitude`): the field's per-step pair selection
(:func:`vffnull.kernel.select_pairs`) calls it for every pair, and
:meth:`vffnull.field.FieldParams.force_magnitude` calls it through :func:`force_magnitude`
below. The kernel takes the parameters as one float64 array, :func:`law_constants`. The
potential (27) is used for checks (tests assert |f| = -dU/deta by finite differences).
"""

from __future__ import annotations

import numpy as np

from vffnull.kernel import LAW_CONSTANTS, unsaturated_magnitude
from vffnull.kernel import force_magnitude as _force_magnitude

__all__ = ["LAW_CONSTANTS", "force_magnitude", "law_constants", "potential"]


def law_constants(
    gamma: float,
    eta0: float,
    eta_min: float,
    f_max: float | None,
    exact_gradient: bool,
    enabled: bool,
) -> np.ndarray:
    """The law's parameters as the compiled law takes them, (6,) read-only.

    Args:
        gamma: Intensity gamma [N m^3] (exact gradient) or [N m] (printed law).
        eta0: Range [m].
        eta_min: Saturation distance [m], 0 < eta_min < eta0.
        f_max: The largest force [N]; None: the unsaturated force at eta_min.
        exact_gradient: True: |f| = -dU/deta; False: the paper's printed eq. (28).
        enabled: False: no force at any distance.

    Returns:
        ``(gamma, eta0, eta_min, f_sat, exact, enabled)`` (see
        :data:`vffnull.kernel.LAW_CONSTANTS`).
    """
    consts = np.array(
        [gamma, eta0, eta_min, 0.0, float(exact_gradient), float(enabled)], dtype=np.float64
    )
    consts[3] = f_max if f_max is not None else unsaturated_magnitude(eta_min, consts)
    consts.flags.writeable = False
    return consts


def force_magnitude(eta: float, consts: np.ndarray) -> float:
    """|f| [N] at distance eta [m] (negative in penetration): the compiled law, eq. (28).

    Args:
        eta: Distance [m].
        consts: The law's constants, from :func:`law_constants`.
    """
    return float(_force_magnitude(float(eta), consts))


def potential(eta: float, gamma: float, eta0: float) -> float:
    """U [J] at distance eta [m], eq. (27): meaningful for eta > eta_min, 0 beyond eta0."""
    if eta > eta0:
        return 0.0
    return 0.5 * gamma * (1.0 / eta - 1.0 / eta0) ** 2
