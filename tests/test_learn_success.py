"""Laplace's estimate of Pr(success) from counted outcomes."""

from __future__ import annotations

import numpy as np

from cbl.learn.success import PRIOR, laplace


def test_laplace():
    assert laplace(0, 0) == PRIOR == 0.5
    assert laplace(1, 0) == 2 / 3 and laplace(0, 1) == 1 / 3
    assert np.allclose(laplace(np.array([9.0, 0.0]), np.array([0.0, 9.0])), [10 / 11, 1 / 11])
