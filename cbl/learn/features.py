"""Context features -> the real vector a decision tree reads.

A continuous feature of dimension 3 becomes three columns ``NAME_x NAME_y NAME_z`` (of
dimension 1, one column ``NAME``; otherwise ``NAME_0 ..``). A discrete feature is one-hot, one
column ``NAME=VALUE`` per value, so a tree splits on "is it left" rather than on an arbitrary
order of the value names. A feature given as ``None`` (not perceived) reads as NaN in all its
columns; the fitted trees route NaN as scikit-learn learned to.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from cbl.errors import CblResourceError, CblRuntimeError, did_you_mean
from cbl.robot import FeatureDef, Robot

Context = Mapping[str, "np.ndarray | str | float | None"]
_AXES = ("x", "y", "z")


@dataclass(frozen=True)
class FeatureEncoder:
    features: tuple[FeatureDef, ...]
    columns: tuple[str, ...]

    @classmethod
    def for_robot(cls, robot: Robot, names: tuple[str, ...]) -> FeatureEncoder:
        defs = []
        for n in names:
            if n not in robot.features:
                raise CblResourceError(
                    f"unknown context feature '{n}'{did_you_mean(n, list(robot.features))}")
            defs.append(robot.features[n])
        if len(set(names)) != len(names):
            raise CblResourceError(f"a context feature is named twice in {list(names)}")
        cols = tuple(c for f in defs for c in feature_columns(f))
        return cls(tuple(defs), cols)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.features)

    def encode(self, context: Context) -> np.ndarray:
        """The column vector of one context (float64, NaN where unknown)."""
        parts = []
        for f in self.features:
            if f.name not in context:
                have = ", ".join(sorted(context)) or "nothing"
                raise CblRuntimeError(f"the context has no feature '{f.name}' (it has {have})")
            parts.append(_encode_one(f, context[f.name]))
        return np.concatenate(parts) if parts else np.zeros(0)

    def split_text(self, column: int, threshold: float) -> tuple[str, str]:
        """How ``x[column] <= threshold`` and its negation read to a person."""
        name = self.columns[column]
        if threshold == float("inf"):  # sklearn's "known values left, NaN right" split
            return f"{name} known", f"{name} unknown"
        if "=" in name and 0.0 < threshold < 1.0:  # a one-hot column
            feat, value = name.split("=", 1)
            return f"{feat} != {value}", f"{feat} = {value}"
        le, t, gt = threshold_split(threshold)
        return f"{name} {le} {t}", f"{name} {gt} {t}"


def threshold_split(threshold: float) -> tuple[str, str, str]:
    """A split's threshold in the fewest digits that decide as the tree does: ('<=', '0.0043199',
    '>') or ('<', '0.0041', '>='). The tree reads its inputs as float32 and sends x left when
    x <= threshold, so what goes left is x <= a, the largest float32 at or below the threshold,
    which is also x < b, the next float32 above a; the shorter of the two is written. Every
    input then goes where the text says (``:.4g`` printed 0.00432 for 0.0043199, and a context
    at the printed value went the other way)."""
    a = np.float32(threshold)
    if float(a) > threshold:
        a = np.nextafter(a, np.float32(-np.inf))
    b = np.nextafter(a, np.float32(np.inf))
    ta, tb = _short(a), _short(b)
    return ("<=", ta, ">") if len(ta) <= len(tb) else ("<", tb, ">=")


def _short(v: np.float32) -> str:
    """A float32's shortest decimal, as a person writes it: 0 not 0.0 or -0.0, 2 not 2.0."""
    if v == 0:
        return "0"
    text = str(v)
    return text[:-2] if text.endswith(".0") else text


def feature_columns(f: FeatureDef) -> tuple[str, ...]:
    if f.kind == "discrete":
        return tuple(f"{f.name}={v}" for v in f.values)
    if f.dim == 1:
        return (f.name,)
    if f.dim <= len(_AXES):
        return tuple(f"{f.name}_{a}" for a in _AXES[: f.dim])
    return tuple(f"{f.name}_{i}" for i in range(f.dim))


def _encode_one(f: FeatureDef, v: object) -> np.ndarray:
    n = len(f.values) if f.kind == "discrete" else f.dim
    if v is None:
        return np.full(n, np.nan)
    if f.kind == "discrete":
        if not isinstance(v, str) or v not in f.values:
            raise CblRuntimeError(
                f"context feature '{f.name}' is {v!r}, not one of {', '.join(f.values)}")
        return (np.array(f.values) == v).astype(float)
    if isinstance(v, str):
        raise CblRuntimeError(f"context feature '{f.name}' must be numbers, not {v!r}")
    try:
        a = np.asarray(v, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise CblRuntimeError(f"context feature '{f.name}' must be numbers, not {v!r}") from None
    if a.shape != (n,):
        raise CblRuntimeError(f"context feature '{f.name}' must have {n} numbers, not {a.size}")
    if np.isinf(a).any():
        raise CblRuntimeError(f"context feature '{f.name}' is infinite: {a.tolist()}")
    return a
