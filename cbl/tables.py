"""Typed reads from plain TOML tables (robot descriptions, plant tables), naming the key on every failure."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

from cbl.errors import CblResourceError


class Tables:
    """Typed reads from plain description tables; errors name ``robot.toml`` and the key."""

    def __init__(self, file: Path):
        self.file = file

    def fail(self, key: str, why: str) -> CblResourceError:
        return CblResourceError(f"{self.file}: key '{key}': {why}")

    def table(self, raw: Mapping[str, Any], name: str, key: str, required: bool = True) -> dict:
        v = raw.get(name)
        if v is None:
            if required:
                raise self.fail(key, "missing")
            return {}
        if not isinstance(v, dict):
            raise self.fail(key, "must be a table")
        return v

    def string(self, raw: Mapping[str, Any], name: str, key: str, default: str | None = None) -> str:
        v = raw.get(name, default)
        if not isinstance(v, str):
            raise self.fail(key, "missing" if v is None else "must be a string")
        return v

    def number(self, raw: Mapping[str, Any], name: str, key: str, default: float | None = None,
               positive: bool = False, *, minimum: float | None = None) -> float:
        v = raw.get(name, default)
        if v is None:
            raise self.fail(key, "missing")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or v != v:  # nan: no number
            raise self.fail(key, "must be a number")
        if not math.isfinite(v):  # TOML's inf: no length, rate or force of a robot
            raise self.fail(key, f"must be a finite number, not {v}")
        if positive and v <= 0:
            raise self.fail(key, "must be positive")
        if minimum is not None and v < minimum:
            raise self.fail(key, f"must be {minimum:g} or more, not {v:g}")
        return float(v)

    def flag(self, raw: Mapping[str, Any], name: str, key: str, default: bool) -> bool:
        v = raw.get(name, default)
        if not isinstance(v, bool):
            raise self.fail(key, "must be true or false")
        return v

    def strings(self, raw: Mapping[str, Any], name: str, key: str, n: int | None = None) -> list[str]:
        v = raw.get(name)
        if not isinstance(v, list) or not v or not all(isinstance(x, str) for x in v):
            raise self.fail(key, "must be a non-empty list of names")
        if n is not None and len(v) != n:
            raise self.fail(key, f"must name {n}, not {len(v)}")
        return list(v)

    def numbers(self, raw: Mapping[str, Any], name: str, key: str, n: int) -> tuple[float, ...]:
        v = raw.get(name)
        if (not isinstance(v, list) or len(v) != n
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
            raise self.fail(key, f"must be a list of {n} numbers")
        if not all(math.isfinite(x) for x in v):
            raise self.fail(key, f"must be a list of {n} finite numbers")
        return tuple(float(x) for x in v)
