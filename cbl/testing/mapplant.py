"""MapPlant: a plant whose signals and quantities are plain functions of the motor vector.

For property tests of the control maths (finite-difference Jacobians, priority under ``<|``)
on random linear or nonlinear maps. Each :class:`Map` gives a value and its Jacobian with
respect to the whole motor vector; ``signal_jacobian(sensor, effector)`` takes the effector's
columns. Values are recomputed on every call (this double is for correctness, not speed).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np

from cbl.errors import CblRuntimeError
from cbl.robot import EffectorDef, Robot, SensorDef, TypeDef


@dataclass(frozen=True)
class Map:
    """value(q) -> (m,) or None (undefined), jacobian(q) -> (m, n_motor)."""

    value: Callable[[np.ndarray], np.ndarray | None]
    jacobian: Callable[[np.ndarray], np.ndarray]


def linear_map(A: np.ndarray, b: np.ndarray) -> Map:
    """q -> A q + b."""
    return Map(lambda q: A @ q + b, lambda q: A)


def make_robot(name: str, sensors: Mapping[str, str], effectors: Sequence[str]) -> Robot:
    """A robot description from sensor types (x, f, q, theta or any) and effector names."""
    types = {t: TypeDef(t, None) for t in {*sensors.values(), "theta"}}
    return Robot(name, Path("."), types,
                 {s: SensorDef(s, t) for s, t in sensors.items()},
                 {e: EffectorDef(e, "theta") for e in effectors}, {}, {}, {})


@dataclass
class MapPlant:
    """The Plant protocol over maps. ``effectors``: name -> motor indices."""

    robot: Robot
    n_motor: int
    effectors: Mapping[str, Sequence[int]]
    signals: Mapping[str, Map]
    quantities: Mapping[tuple[str, str], Map] = field(default_factory=dict)
    named: Mapping[tuple[str, str], np.ndarray] = field(default_factory=dict)
    limits: tuple[np.ndarray, np.ndarray] | None = None
    unmoved: frozenset[tuple[str, str]] = frozenset()  # (sensor, effector): Jacobian is None
    control_dt: float = 0.01
    q: np.ndarray = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.q is None:
            self.q = np.zeros(self.n_motor)
        self._t = 0.0

    @property
    def time(self) -> float:
        return self._t

    def motor_indices(self, effector: str) -> np.ndarray:
        return np.asarray(self.effectors[effector], dtype=np.intp)

    def motor_limits(self, effector: str) -> tuple[np.ndarray, np.ndarray]:
        i = self.motor_indices(effector)
        if self.limits is None:
            return np.full(i.size, -np.pi), np.full(i.size, np.pi)
        return self.limits[0][i], self.limits[1][i]

    def signal(self, sensor: str) -> np.ndarray | None:
        if sensor not in self.signals:
            raise CblRuntimeError(f"no sensor '{sensor}'")
        v = self.signals[sensor].value(self.q)
        return None if v is None else np.asarray(v, dtype=float)

    def signal_jacobian(self, sensor: str, effector: str) -> np.ndarray | None:
        if (sensor, effector) in self.unmoved:
            return None
        J = np.asarray(self.signals[sensor].jacobian(self.q), dtype=float)
        return J[:, self.motor_indices(effector)]

    def quantity(self, effector: str, type_: str) -> tuple[np.ndarray, np.ndarray] | None:
        m = self.quantities.get((effector, type_))
        if m is None:
            return None
        v = m.value(self.q)
        if v is None:
            return None
        J = np.asarray(m.jacobian(self.q), dtype=float)
        return np.asarray(v, dtype=float), J[:, self.motor_indices(effector)]

    def named_reference(self, name: str, sensor: str) -> np.ndarray | None:
        return self.named.get((name, sensor))

    def apply(self, indices: np.ndarray, dq: np.ndarray) -> None:
        self.q[indices] += dq
        if self.limits is not None:
            np.clip(self.q, self.limits[0], self.limits[1], out=self.q)

    def step(self) -> None:
        self._t += self.control_dt

    def context(self) -> Mapping[str, np.ndarray | str]:
        return {}

    def reset(self, scene: str | None, seed: int) -> None:
        self.q[:] = 0.0
        self._t = 0.0

    def status(self) -> str | None:
        return None
