"""Controller predicates X / - / 0 / 1 (paper s.2.2.2) and the evaluation rule of LANGUAGE.md s.8.

One :class:`Predicate` per concrete controller c(phi, sigma, tau) per episode. While its
controller runs it is ``-`` with no reference, else ``0`` while moving and ``1`` once the
convergence estimator says |dphi/dt| <= eps. While it does not run it keeps its last value,
turns ``-`` when its reference disappears and ``0`` when a reference appears where it had
none; ``X`` until it is first evaluated.
"""

from __future__ import annotations

from typing import Any, Mapping

from cbl.control.predicate import ConvergenceEstimator

UNKNOWN, UNDEFINED, MOVING, CONVERGED = "X", "-", "0", "1"


class Predicate:
    __slots__ = ("key", "symbol", "estimator")

    def __init__(self, key: str, options: Mapping[str, Any]):
        self.key = key
        self.symbol = UNKNOWN
        self.estimator = ConvergenceEstimator(**options)

    def activate(self) -> None:
        """Its controller starts running. A converged controller keeps its estimate, so
        re-running it stays ``1`` unless it really moves."""
        if self.symbol != CONVERGED:
            self.estimator.reset()

    def running(self, phi: float, defined: bool, dt: float) -> None:
        if not defined:
            if self.symbol != UNDEFINED:
                self.estimator.reset()
            self.symbol = UNDEFINED
            return
        self.estimator.update(phi, dt)
        self.symbol = CONVERGED if self.estimator.converged else MOVING

    def idle(self, defined: bool) -> None:
        if self.symbol == UNKNOWN:
            return
        if not defined:
            self.symbol = UNDEFINED
        elif self.symbol == UNDEFINED:
            self.estimator.reset()
            self.symbol = MOVING
