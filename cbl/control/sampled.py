"""The memory behind ``reference = sampled``: theta_ref ~ P(theta | the feature was tracked).

One memory per robot and effector keeps the configurations at which the paired tracking
potential converged (the interpreter adds them). Sampling draws from a uniform prior over the
joint range until something is remembered; after that, with probability ``explore`` it still
draws from the prior, and otherwise it picks a remembered configuration uniformly and adds
Gaussian noise of ``spread`` times the joint range, clipped to the range. The memory is plain
data: ``to_json`` / ``from_json`` (which validates and raises :class:`CblDataError`).
"""

from __future__ import annotations

import math
from typing import Any, Iterable

import numpy as np

from cbl.errors import CblDataError, CblRuntimeError

FORMAT = "cbl.sample_memory"
VERSION = 1


class SampleMemory:
    """Configurations where tracking converged, for one robot and effector.

    ``explore``: probability of a prior draw once something is remembered (0..1).
    ``spread``: noise around a remembered configuration, as a fraction of the joint range.
    ``capacity``: the most configurations kept (the oldest go first).
    """

    def __init__(self, robot: str = "", effector: str = "", *, explore: float = 0.2,
                 spread: float = 0.05, capacity: int = 200,
                 configs: Iterable[Iterable[float]] = ()):
        if not 0.0 <= explore <= 1.0:
            raise CblRuntimeError(f"sample memory: explore must be in [0, 1], not {explore}")
        if not spread >= 0.0:
            raise CblRuntimeError(f"sample memory: spread must be >= 0, not {spread}")
        if capacity < 1:
            raise CblRuntimeError(f"sample memory: capacity must be >= 1, not {capacity}")
        self.robot, self.effector = robot, effector
        self.explore, self.spread, self.capacity = float(explore), float(spread), int(capacity)
        self._configs: list[np.ndarray] = []
        for c in configs:
            self.add(c)

    def __len__(self) -> int:
        return len(self._configs)

    @property
    def configs(self) -> tuple[np.ndarray, ...]:
        return tuple(c.copy() for c in self._configs)

    @property
    def dim(self) -> int | None:
        return self._configs[0].size if self._configs else None

    def add(self, config: Iterable[float]) -> None:
        """Remember a configuration (copied) at which tracking converged."""
        c = np.array(config, dtype=float).ravel()
        if c.size == 0 or not np.all(np.isfinite(c)):
            raise CblRuntimeError("sample memory: a configuration must be finite numbers")
        if self.dim is not None and c.size != self.dim:
            raise CblRuntimeError(f"sample memory: configuration of {c.size} values, "
                                  f"the memory holds {self.dim}")
        self._configs.append(c)
        if len(self._configs) > self.capacity:
            del self._configs[0]

    def sample(self, rng: np.random.Generator, low: np.ndarray, high: np.ndarray) -> np.ndarray:
        """A configuration in [low, high]: the prior first, then near what was remembered."""
        low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
        if low.shape != high.shape or not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            raise CblRuntimeError("sample memory: a sampled reference needs finite joint limits")
        if self.dim is not None and self.dim != low.size:
            raise CblRuntimeError(f"sample memory of {self.effector or 'an effector'} holds "
                                  f"{self.dim} values, the limits have {low.size}")
        if not self._configs or rng.random() < self.explore:
            return rng.uniform(low, high)
        base = self._configs[int(rng.integers(len(self._configs)))]
        return np.clip(base + rng.normal(0.0, 1.0, low.shape) * self.spread * (high - low),
                       low, high)

    def to_json(self) -> dict[str, Any]:
        return {
            "format": FORMAT, "version": VERSION, "robot": self.robot, "effector": self.effector,
            "explore": self.explore, "spread": self.spread, "capacity": self.capacity,
            "configs": [c.tolist() for c in self._configs],
        }

    @classmethod
    def from_json(cls, d: Any) -> "SampleMemory":
        """Rebuild a memory saved by ``to_json``; anything malformed is a CblDataError."""
        if not isinstance(d, dict):
            raise CblDataError("sample memory: must be an object")
        if d.get("format") != FORMAT or d.get("version") != VERSION:
            raise CblDataError(f"sample memory: format must be '{FORMAT}' version {VERSION}")
        robot, effector = _string(d, "robot"), _string(d, "effector")
        explore = _number(d, "explore", 0.0, 1.0)
        spread = _number(d, "spread", 0.0, math.inf)
        capacity = d.get("capacity")
        if not isinstance(capacity, int) or isinstance(capacity, bool) or capacity < 1:
            raise CblDataError("sample memory: capacity must be a positive integer")
        configs = d.get("configs")
        if not isinstance(configs, list) or len(configs) > capacity:
            raise CblDataError("sample memory: configs must be a list of at most capacity items")
        rows = [_row(c, i) for i, c in enumerate(configs)]
        if len({len(r) for r in rows}) > 1:
            raise CblDataError("sample memory: configs differ in length")
        return cls(robot, effector, explore=explore, spread=spread, capacity=capacity,
                   configs=rows)


def _string(d: dict[str, Any], key: str) -> str:
    v = d.get(key)
    if not isinstance(v, str):
        raise CblDataError(f"sample memory: {key} must be a string")
    return v


def _number(d: dict[str, Any], key: str, low: float, high: float) -> float:
    v = d.get(key)
    if (not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v)
            or not low <= v <= high):
        raise CblDataError(f"sample memory: {key} must be a number in [{low}, {high}]")
    return float(v)


def _row(c: Any, i: int) -> list[float]:
    if (not isinstance(c, list) or not c or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
            for x in c)):
        raise CblDataError(f"sample memory: configs[{i}] must be a non-empty list of finite numbers")
    return [float(x) for x in c]
