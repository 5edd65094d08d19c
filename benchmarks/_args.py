"""Argument types the benchmark scripts share: a bad value is argparse's one usage line."""

from __future__ import annotations

import argparse
import math

from cbl.commands import whole


positive = whole(1)  # a count: a whole number 1 or more
nonnegative = whole(0)  # a count that may be 0


def rate(text: str) -> float:
    """A rate in Hz: a positive finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (0.0 < v < math.inf):
        raise argparse.ArgumentTypeError(f"must be a positive number, not {text}")
    return v
