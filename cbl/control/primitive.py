"""A concrete controller c(phi, sigma, tau): one potential on one sensor and one effector."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from cbl.control.potentials import SAMPLED, make_potential
from cbl.control.sampled import SampleMemory
from cbl.errors import CblRuntimeError, did_you_mean
from cbl.lang.checked import PotentialDef

if TYPE_CHECKING:
    from cbl.runtime.plant import Plant


class Primitive:
    """c(phi, sigma, tau). ``evaluate()`` reads the plant and fills ``phi`` and ``grad``.

    ``indices``: the effector's motor variables in the plant's motor vector.
    ``grad``: J = dphi/dtau over ``indices``, a buffer reused every tick (read it, don't keep it).
    ``defined``: False when the reference is undefined (no target in the signal); then
    ``phi`` is NaN and ``grad`` zero. A ``sampled`` reference with nothing remembered is not
    undefined: it samples the prior. It is drawn once per activation: call ``resample()``.
    ``memory``: the sample memory of a ``sampled`` potential (a private empty one if none is
    given), else ``None``. ``rng`` defaults to a generator seeded 0, for reproducible runs.
    """

    def __init__(self, potential: PotentialDef, sensor: str, effector: str, plant: "Plant",
                 memory: SampleMemory | None = None, rng: np.random.Generator | None = None):
        robot = plant.robot
        if sensor not in robot.sensors:
            raise CblRuntimeError(f"unknown sensor '{sensor}'"
                                  f"{did_you_mean(sensor, list(robot.sensors))}")
        if effector not in robot.effectors:
            raise CblRuntimeError(f"unknown effector '{effector}'"
                                  f"{did_you_mean(effector, list(robot.effectors))}")
        self.potential, self.sensor, self.effector = potential, sensor, effector
        self.indices = np.asarray(plant.motor_indices(effector), dtype=np.intp)
        self.grad = np.zeros(self.indices.size)
        self.phi = math.nan
        self.defined = False
        # the potential's own size, phi with the signal at zero, where its reference is a fixed
        # value (a touch to 2 N on three fingertips: 6 N^2); inf otherwise or until first defined
        self.scale = math.inf
        self.sampled = potential.params.get("reference") == SAMPLED
        if self.sampled and memory is None:
            memory = SampleMemory(robot.name, effector)
        self.memory = memory if self.sampled else None
        rng = rng if rng is not None else np.random.default_rng(0)
        self._phi_fn = make_potential(potential, plant, sensor, effector, self.memory, rng)

    @property
    def text(self) -> str:
        return f"{self.potential.name}({self.sensor}, {self.effector})"

    def evaluate(self) -> bool:
        """Read the plant: True with ``phi`` and ``grad`` filled, False if undefined."""
        phi = self._phi_fn.evaluate(self.grad)
        if phi is None:
            if self.defined:
                self.grad.fill(0.0)
            self.defined = False
            self.phi = math.nan
            return False
        if not self.defined:  # (the signal's size is known now)
            self.scale = self._phi_fn.scale
        self.defined = True
        self.phi = phi
        return True

    def resample(self) -> None:
        """Draw a new ``sampled`` reference (when an activation starts); else nothing."""
        self._phi_fn.reference.resample()
