"""Controller predicates X / - / 0 / 1 (paper s.2.2.2) and the evaluation rule of LANGUAGE.md s.8.

One :class:`Predicate` per concrete controller c(phi, sigma, tau) per episode. While its
controller runs it is ``-`` with no reference, else ``0`` while moving and ``1`` once the
convergence estimator says |dphi/dt| <= eps. While it does not run it keeps its last value,
turns ``-`` when its reference disappears and ``0`` when a reference appears where it had
none; ``X`` until it is first evaluated.

A reference must be missing for ``undefined_after`` consecutive ticks before a defined
predicate turns ``-``: a fingertip that chatters on and off the object for a tick or two is
still touching it (the estimator keeps running on the last value meanwhile).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from cbl.control.predicate import ConvergenceEstimator

UNKNOWN, UNDEFINED, MOVING, CONVERGED = "X", "-", "0", "1"


class Predicate:
    __slots__ = ("key", "symbol", "estimator", "undefined_after", "_missing")

    def __init__(self, key: str, options: Mapping[str, Any], undefined_after: int = 1):
        self.key = key
        self.symbol = UNKNOWN
        self.estimator = ConvergenceEstimator(**options)
        self.undefined_after = max(1, int(undefined_after))
        self._missing = 0

    def activate(self) -> None:
        """Its controller starts running. A converged controller keeps its estimate, so
        re-running it stays ``1`` unless it really moves."""
        if self.symbol != CONVERGED:
            self.estimator.reset()

    def running(self, phi: float, defined: bool, dt: float, scale: float = math.inf) -> bool:
        """A tick of its controller: phi now, whether it was defined, and the potential's own
        size (``Primitive.scale``), which caps the estimate's reference scale. True when the
        symbol changed."""
        if not defined:
            self._missing += 1
            if self.symbol in (MOVING, CONVERGED) and self._missing < self.undefined_after:
                return False
            if self.symbol == UNDEFINED:
                return False
            self.estimator.reset()
            self.symbol = UNDEFINED
            return True
        self._missing = 0
        est = self.estimator
        est.scale = scale
        est.update(phi, dt)
        symbol = CONVERGED if est.converged else MOVING
        if symbol == self.symbol:
            return False
        self.symbol = symbol
        return True

    def appeared(self) -> None:
        """Its reference is there and the state item that shows it had none: ``0``, a new
        estimate."""
        self.estimator.reset()
        self.symbol = MOVING
        self._missing = 0

    def idle(self, defined: bool) -> bool:
        """A tick of another controller: whether this one's reference is there. True when the
        symbol changed."""
        if self.symbol == UNKNOWN:
            return False
        if not defined:
            self._missing += 1
            if self.symbol == UNDEFINED or self._missing < self.undefined_after:
                return False
            self.symbol = UNDEFINED
            return True
        self._missing = 0
        if self.symbol == UNDEFINED:
            self.estimator.reset()
            self.symbol = MOVING
            return True
        return False
