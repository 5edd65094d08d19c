"""Context features flattened into tree columns."""

from __future__ import annotations

from hypothesis import given, settings, strategies as st

import numpy as np
import pytest

from cbl.errors import CblResourceError, CblRuntimeError
from cbl.learn.features import FeatureEncoder
from cbl.robot import robot_by_name

DEXTER = robot_by_name("dexter")
CONTEXT = {"position": np.array([0.5, -0.2, 0.8]), "velocity": np.array([0.0, 0.2, 0.0]),
           "volume": 2e-4, "locale": "left", "scale": "small", "motion": "right"}


def test_columns_flatten_continuous_and_one_hot_discrete():
    e = FeatureEncoder.for_robot(DEXTER, ("position", "volume", "motion"))
    assert e.columns == ("position_x", "position_y", "position_z", "volume",
                         "motion=left", "motion=right", "motion=still")
    assert e.encode(CONTEXT).tolist() == [0.5, -0.2, 0.8, 2e-4, 0.0, 1.0, 0.0]
    assert e.names == ("position", "volume", "motion")


def test_volume_as_a_one_element_array_and_unknown_as_nan():
    e = FeatureEncoder.for_robot(DEXTER, ("volume", "locale"))
    assert e.encode({"volume": np.array([3e-3]), "locale": "right"}).tolist() == [3e-3, 0.0, 1.0]
    x = e.encode({"volume": None, "locale": None})
    assert np.isnan(x).all() and x.shape == (3,)


@pytest.mark.parametrize("context, words", [
    ({"volume": 1.0}, "no feature 'position'"),
    ({**CONTEXT, "position": np.zeros(2)}, "must have 3 numbers, not 2"),
    ({**CONTEXT, "position": "left"}, "must be numbers"),
    ({**CONTEXT, "position": [1.0, "a", 2.0]}, "must be numbers"),
    ({**CONTEXT, "position": np.array([np.inf, 0, 0])}, "infinite"),
    ({**CONTEXT, "locale": "middle"}, "not one of left, right"),
    ({**CONTEXT, "locale": 1.0}, "not one of left, right"),
])
def test_bad_contexts_are_clear_errors(context, words):
    e = FeatureEncoder.for_robot(DEXTER, ("position", "locale"))
    with pytest.raises(CblRuntimeError, match=words):
        e.encode(context)


def test_unknown_or_repeated_feature():
    with pytest.raises(CblResourceError, match="did you mean position"):
        FeatureEncoder.for_robot(DEXTER, ("positon",))
    with pytest.raises(CblResourceError, match="named twice"):
        FeatureEncoder.for_robot(DEXTER, ("volume", "volume"))


def test_split_text():
    e = FeatureEncoder.for_robot(DEXTER, ("volume", "locale"))
    assert e.split_text(0, 0.0041) == ("volume < 0.0041", "volume >= 0.0041")  # (float32(0.0041) > 0.0041)
    assert e.split_text(0, 0.0043199) == ("volume < 0.0043199", "volume >= 0.0043199")
    assert e.split_text(0, 0.5) == ("volume <= 0.5", "volume > 0.5")
    assert e.split_text(1, 0.5) == ("locale != left", "locale = left")
    assert e.split_text(0, float("inf")) == ("volume known", "volume unknown")


@settings(max_examples=300, deadline=None)
@given(st.floats(-1e6, 1e6, allow_nan=False, width=32), st.integers(1, 1000))
def test_a_printed_threshold_decides_every_input_as_the_tree_does(a, gap):
    """The tree casts inputs to float32 and goes left when x <= threshold (a float64, the
    midpoint of two float32 values in sklearn). The printed test must send each float32 input
    the same way: the largest one the text sends left goes left, the next one above goes right."""
    import numpy as np

    from cbl.learn.features import threshold_split

    lo = np.float32(a)
    hi = lo
    for _ in range(gap):
        hi = np.nextafter(hi, np.float32(np.inf))
    for t in ((float(lo) + float(hi)) / 2.0, float(lo)):
        le, text, _ = threshold_split(t)
        p = np.float32(float(text))
        last_left = p if le == "<=" else np.nextafter(p, np.float32(-np.inf))
        assert float(last_left) <= t < float(np.nextafter(last_left, np.float32(np.inf)))
