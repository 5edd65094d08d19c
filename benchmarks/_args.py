"""Argument types the benchmark scripts share: a bad value is argparse's one usage line."""

from __future__ import annotations

import argparse
import math


def positive(text: str) -> int:
    """A count: a whole number 1 or more."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be 1 or more, not {v}")
    return v


def rate(text: str) -> float:
    """A rate in Hz: a positive finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (0.0 < v < math.inf):
        raise argparse.ArgumentTypeError(f"must be a positive number, not {text}")
    return v
