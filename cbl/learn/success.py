"""Pr(p = 1 | c, a, f) from counted outcomes (paper Eq. 10).

A binding with s successes and f failures in a context cell estimates Laplace's
(s + 1) / (s + f + 2): the mean of a uniform prior updated by those outcomes. An untried binding
has the prior's mean, :data:`PRIOR`, so a binding that failed once there ranks below one never
tried, and one that succeeded once above it: the order cycle-through needs.
"""

from __future__ import annotations

import numpy as np

PRIOR = 0.5


def laplace(successes: np.ndarray | float, failures: np.ndarray | float) -> np.ndarray:
    s = np.asarray(successes, dtype=float)
    return (s + 1.0) / (s + np.asarray(failures, dtype=float) + 2.0)
