"""References of the ``quadratic`` family: how a controller turns plant signals into an error.

Each reference kind of LANGUAGE.md s.3 is one small class with ``error() -> (e, de/dtau)``,
or ``None`` when the reference is undefined (the plant has no target in that signal):

- a number or a vector: e = signal - r (a number applies to every component);
- ``center`` (any name the plant knows): r = plant.named_reference(name, sensor);
- ``sampled``: r drawn from a :class:`SampleMemory` once per activation (``resample``);
- the default (no reference): e = the effector's own quantity of the sensor's type minus the
  sensor's value, tiled when the quantity stacks several points (``arm_both``: two palms).

For a given reference de/dtau = plant.signal_jacobian(sensor, effector); for the default it is
the quantity's Jacobian (minus the signal's own, where the effector moves the signal too).
The error vector ``e`` is this object's buffer, reused every tick; de/dtau may be the plant's.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np

from cbl.control.sampled import SampleMemory
from cbl.errors import CblRuntimeError

if TYPE_CHECKING:  # the protocol only; runtime imports control, not the other way round
    from cbl.runtime.plant import Plant

Error = tuple[np.ndarray, np.ndarray]


class Reference(Protocol):
    def error(self) -> Error | None:
        """(e, de/dtau) now, or ``None`` when the reference is undefined."""

    def resample(self) -> None:
        """Draw a new reference, where the kind draws one (``sampled``); else nothing."""


class _SignalError:
    """e = signal - r, de/dtau = d signal / d tau, for a reference r from ``target()``."""

    def __init__(self, plant: Plant, sensor: str, effector: str):
        self.plant, self.sensor, self.effector = plant, sensor, effector
        self._e = np.zeros(0)

    def target(self) -> np.ndarray | float:
        raise NotImplementedError

    def resample(self) -> None:
        pass

    def error(self) -> Error | None:
        s = self.plant.signal(self.sensor)
        if s is None:
            return None
        r = self.target()
        if self._e.shape != s.shape:
            self._e = np.zeros(s.shape)
            _check_size(r, s, self.sensor)
        np.subtract(s, r, out=self._e)
        A = self.plant.signal_jacobian(self.sensor, self.effector)
        if A is None:
            raise CblRuntimeError(f"effector '{self.effector}' does not move sensor "
                                  f"'{self.sensor}': no controller can use that pair")
        return self._e, A


class FixedReference(_SignalError):
    """A number (every component) or a vector."""

    def __init__(self, plant: Plant, sensor: str, effector: str, value: float | tuple[float, ...]):
        super().__init__(plant, sensor, effector)
        self.value: np.ndarray | float = (
            float(value) if isinstance(value, (int, float)) else np.asarray(value, dtype=float)
        )

    def target(self) -> np.ndarray | float:
        return self.value


class NamedReference(_SignalError):
    """A reference the plant knows by name (``center``: the image centre)."""

    def __init__(self, plant: Plant, sensor: str, effector: str, name: str):
        super().__init__(plant, sensor, effector)
        self.name = name
        if plant.named_reference(name, sensor) is None:
            raise CblRuntimeError(f"the plant knows no reference '{name}' for sensor '{sensor}'; "
                                  "references: a number, a vector, center, sampled, or none")

    def target(self) -> np.ndarray:
        r = self.plant.named_reference(self.name, self.sensor)
        if r is None:
            raise CblRuntimeError(f"the plant lost its reference '{self.name}' for '{self.sensor}'")
        return r


class SampledReference(_SignalError):
    """theta_ref ~ P(theta | tracked before): drawn from a memory once per activation."""

    def __init__(self, plant: Plant, sensor: str, effector: str, memory: SampleMemory,
                 rng: np.random.Generator):
        super().__init__(plant, sensor, effector)
        self.memory, self.rng = memory, rng
        self.low, self.high = (np.asarray(a, dtype=float) for a in plant.motor_limits(effector))
        self.value: np.ndarray | None = None  # drawn at the first use, not at construction,
        # so building a controller consumes no random draw (a resumed run repeats exactly)

    def resample(self) -> None:
        self.value = self.memory.sample(self.rng, self.low, self.high)

    def target(self) -> np.ndarray:
        if self.value is None:
            self.resample()
        assert self.value is not None
        return self.value


class OwnQuantity:
    """The default reference: e = quantity(effector, type(sensor)) - tile(signal)."""

    def __init__(self, plant: "Plant", sensor: str, effector: str):
        self.plant, self.sensor, self.effector = plant, sensor, effector
        self.type = plant.robot.sensors[sensor].type
        if plant.quantity(effector, self.type) is None:
            raise CblRuntimeError(f"effector '{effector}' has no quantity of type '{self.type}' "
                                  f"to bring to sensor '{sensor}'; give the potential a reference")
        self._e = np.zeros(0)
        self._A = np.zeros((0, 0))
        self._k = 1  # points the quantity stacks
        self._ns = -1

    def resample(self) -> None:
        pass

    def error(self) -> Error | None:
        s = self.plant.signal(self.sensor)
        if s is None:
            return None
        got = self.plant.quantity(self.effector, self.type)
        if got is None:
            raise CblRuntimeError(f"effector '{self.effector}' lost its '{self.type}' quantity")
        x, Jx = got
        if x.shape != self._e.shape or s.size != self._ns:
            self._k, self._ns = _points(x.size, s.size, self.effector, self.sensor), s.size
            self._e = np.zeros(x.shape)
        k, e = self._k, self._e
        if k == 1:
            np.subtract(x, s, out=e)
        else:
            np.subtract(x.reshape(k, s.size), s, out=e.reshape(k, s.size))
        Js = self.plant.signal_jacobian(self.sensor, self.effector)
        if Js is None:
            return e, Jx
        if self._A.shape != Jx.shape:
            self._A = np.zeros(Jx.shape)
        if k == 1:
            np.subtract(Jx, Js, out=self._A)
        else:
            n = Jx.shape[1]
            np.subtract(Jx.reshape(k, s.size, n), Js, out=self._A.reshape(k, s.size, n))
        return e, self._A


def _points(nx: int, ns: int, effector: str, sensor: str) -> int:
    if ns == 0 or nx % ns:
        raise CblRuntimeError(f"the quantity of '{effector}' ({nx} values) does not stack "
                              f"copies of sensor '{sensor}' ({ns} values)")
    return nx // ns


def _check_size(r: np.ndarray | float, s: np.ndarray, sensor: str) -> None:
    if isinstance(r, np.ndarray) and r.shape != s.shape:
        raise CblRuntimeError(f"reference has {r.size} values but sensor '{sensor}' gives "
                              f"{s.size}")
