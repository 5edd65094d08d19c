"""The control basis maths: potentials and references, primitive controllers c(phi, sigma, tau),
prioritized nullspace composition, the damped pseudo-inverse, convergence estimation and the
sample memory behind ``sampled`` references. Pure: numpy only, plants behind the Plant protocol.
"""

from cbl.control.compose import LAWS, Composite
from cbl.control.linalg import damped_pinv, nullspace, row_pinv
from cbl.control.potentials import KINDS, Quadratic, make_potential
from cbl.control.predicate import ConvergenceEstimator
from cbl.control.primitive import Primitive
from cbl.control.sampled import SampleMemory

__all__ = [
    "KINDS", "LAWS", "Composite", "ConvergenceEstimator", "Primitive", "Quadratic",
    "SampleMemory", "damped_pinv", "make_potential", "nullspace", "row_pinv",
]
