"""The dynamics stage: per-step terms (M, C, g, J, dJ), the null-space basis and the
task / null-space decomposition.

    Robot -> TermsComputer.compute(q, v) -> Terms -> compute_decomposition -> Decomposition
"""

from vffnull.dynamics.decomposition import Decomposition, compute_decomposition
from vffnull.dynamics.nullspace import NullSpaceBasis, orthonormal_kernel
from vffnull.dynamics.singularity import SingularityPolicy
from vffnull.dynamics.terms import Terms, TermsComputer

__all__ = [
    "Decomposition",
    "NullSpaceBasis",
    "SingularityPolicy",
    "Terms",
    "TermsComputer",
    "compute_decomposition",
    "orthonormal_kernel",
]
