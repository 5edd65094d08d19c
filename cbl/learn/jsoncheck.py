"""Small validators for saved learning artifacts: each failure is one :class:`CblDataError`
naming the offending key path (``qtable.entries[3].values``), so a bad file gets a one-line reason.
"""

from __future__ import annotations

import math
from typing import Any

from cbl.errors import CblDataError


def fail(where: str, why: str) -> CblDataError:
    return CblDataError(f"{where}: {why}")


def obj(v: Any, where: str) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise fail(where, f"must be an object, not {_kind(v)}")
    return v


def key(d: dict[str, Any], name: str, where: str) -> Any:
    if name not in d:
        raise fail(f"{where}.{name}", "missing")
    return d[name]


def lst(v: Any, where: str, n: int | None = None) -> list[Any]:
    if not isinstance(v, list):
        raise fail(where, f"must be a list, not {_kind(v)}")
    if n is not None and len(v) != n:
        raise fail(where, f"must have {n} items, not {len(v)}")
    return v


def string(v: Any, where: str) -> str:
    if not isinstance(v, str):
        raise fail(where, f"must be a string, not {_kind(v)}")
    return v


def boolean(v: Any, where: str) -> bool:
    if not isinstance(v, bool):
        raise fail(where, f"must be true or false, not {_kind(v)}")
    return v


def integer(v: Any, where: str, low: int | None = None, high: int | None = None) -> int:
    if not isinstance(v, int) or isinstance(v, bool):
        raise fail(where, f"must be an integer, not {_kind(v)}")
    if (low is not None and v < low) or (high is not None and v > high):
        raise fail(where, f"{v} is outside [{low}, {high}]")
    return v


def number(v: Any, where: str, low: float | None = None, high: float | None = None) -> float:
    """A finite number (JSON has no NaN or infinity in our files)."""
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
        raise fail(where, f"must be a finite number, not {_kind(v)}")
    if (low is not None and v < low) or (high is not None and v > high):
        raise fail(where, f"{v} is outside [{low}, {high}]")
    return float(v)


def numbers(v: Any, where: str, n: int | None = None, nullable: bool = False) -> list[float]:
    """A list of finite numbers; with ``nullable``, ``null`` items read as NaN (unknown)."""
    out = []
    for i, x in enumerate(lst(v, where, n)):
        out.append(math.nan if (nullable and x is None) else number(x, f"{where}[{i}]"))
    return out


def strings(v: Any, where: str, n: int | None = None) -> list[str]:
    return [string(x, f"{where}[{i}]") for i, x in enumerate(lst(v, where, n))]


def nan_to_null(xs: Any) -> list[float | None]:
    """Floats for JSON: NaN (an unknown feature) becomes ``null``."""
    return [None if math.isnan(x) else float(x) for x in xs]


def _kind(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return repr(v) if isinstance(v, float) and not math.isfinite(v) else "a number"
    if isinstance(v, str):
        return "a string"
    if isinstance(v, list):
        return "a list"
    if isinstance(v, dict):
        return "an object"
    return type(v).__name__
