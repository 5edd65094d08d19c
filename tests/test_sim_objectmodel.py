"""The object model: features from percepts alone (no simulator)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from cbl.sim.objectmodel import ObjectModel


def model() -> ObjectModel:
    return ObjectModel(sample_s=0.05, window_s=0.25, still_speed=0.05, large_volume=0.002)


@settings(max_examples=50, deadline=None)
@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1))
def test_velocity_is_the_slope_of_a_steady_motion(vx, vy, vz):
    om = model()
    v = np.array([vx, vy, vz])
    for k in range(8):
        t = 0.05 * k
        om.record(t, np.array([0.5, 0.0, 0.8]) + v * t, 0.035)
    assert np.allclose(om.velocity(), v, atol=1e-9)


def test_nothing_is_known_before_seeing_and_motion_needs_half_a_window():
    om = model()
    assert all(f is None for f in om.features().values())
    om.record(0.0, np.array([0.5, -0.1, 0.8]), 0.035)
    f = om.features()
    assert f["locale"] == "left" and f["scale"] == "small" and f["motion"] is None
    assert f["volume"][0] == pytest.approx(4 / 3 * math.pi * 0.035 ** 3)
    om.record(0.05, np.array([0.5, -0.11, 0.8]), 0.035)
    assert om.features()["motion"] is None  # 0.05 s < half the window
    for k in range(2, 5):
        om.record(0.05 * k, np.array([0.5, -0.1 - 0.01 * k, 0.8]), 0.035)
    assert om.features()["motion"] == "left" and om.velocity()[1] == pytest.approx(-0.2)


def test_unseen_percepts_keep_the_last_sighting_and_old_ones_leave_the_window():
    om = model()
    for k in range(10):
        om.record(0.05 * k, np.array([0.5, 0.3, 0.8]), 0.13)
    om.record(0.55, None, math.nan)
    f = om.features()
    assert f["locale"] == "right" and f["scale"] == "large" and f["motion"] == "still"
    om.record(2.0, np.array([0.5, 0.2, 0.8]), 0.13)  # seen again, long after
    assert om.features()["motion"] is None  # one recent sighting: no motion yet
    om.reset()
    assert om.features()["position"] is None
