"""SampleMemory: the prior, sampling near what was remembered, and its JSON form."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cbl.control.sampled import SampleMemory
from cbl.errors import CblDataError, CblRuntimeError

LOW, HIGH = np.array([-1.6, -0.3]), np.array([1.6, 1.3])


def test_prior_covers_the_joint_range_before_any_success():
    rng = np.random.default_rng(0)
    draws = np.array([SampleMemory().sample(rng, LOW, HIGH) for _ in range(2000)])
    assert np.all(draws >= LOW) and np.all(draws <= HIGH)
    assert np.allclose(draws.mean(axis=0), (LOW + HIGH) / 2, atol=0.05)
    assert np.allclose(draws.min(axis=0), LOW, atol=0.02)
    assert np.allclose(draws.max(axis=0), HIGH, atol=0.02)


def test_after_a_success_most_draws_land_near_it():
    rng = np.random.default_rng(1)
    mem = SampleMemory("planar", "head", explore=0.2, spread=0.05)
    mem.add([0.5, 0.4])
    draws = np.array([mem.sample(rng, LOW, HIGH) for _ in range(2000)])
    near = np.all(np.abs(draws - [0.5, 0.4]) < 4 * 0.05 * (HIGH - LOW), axis=1)
    assert 0.75 < near.mean() < 0.9  # ~80% near it, plus the few prior draws that land near
    assert np.all(draws >= LOW) and np.all(draws <= HIGH)


def test_explore_zero_and_spread_zero_return_a_remembered_configuration():
    rng = np.random.default_rng(2)
    mem = SampleMemory(explore=0.0, spread=0.0, configs=[[0.1, 0.2], [0.3, 0.4]])
    seen = {tuple(mem.sample(rng, LOW, HIGH)) for _ in range(50)}
    assert seen == {(0.1, 0.2), (0.3, 0.4)}


def test_capacity_drops_the_oldest():
    mem = SampleMemory(capacity=2)
    for v in ([0.0, 0.0], [1.0, 1.0], [0.5, 0.5]):
        mem.add(v)
    assert [c.tolist() for c in mem.configs] == [[1.0, 1.0], [0.5, 0.5]]


def test_add_copies_and_validates():
    mem = SampleMemory()
    v = np.array([0.1, 0.2])
    mem.add(v)
    v[0] = 9.0
    assert mem.configs[0][0] == 0.1
    with pytest.raises(CblRuntimeError, match="3 values, the memory holds 2"):
        mem.add([1.0, 2.0, 3.0])
    with pytest.raises(CblRuntimeError, match="finite"):
        mem.add([np.nan, 0.0])
    with pytest.raises(CblRuntimeError, match="finite joint limits"):
        SampleMemory().sample(np.random.default_rng(), np.array([-np.inf]), np.array([1.0]))
    with pytest.raises(CblRuntimeError, match="holds 2 values"):
        mem.sample(np.random.default_rng(), np.zeros(3), np.ones(3))


@settings(deadline=None)
@given(st.lists(st.lists(st.floats(-3, 3), min_size=3, max_size=3), max_size=20),
       st.floats(0, 1), st.floats(0, 1))
def test_json_round_trip(configs, explore, spread):
    mem = SampleMemory("dexter", "head", explore=explore, spread=spread, configs=configs)
    back = SampleMemory.from_json(json.loads(json.dumps(mem.to_json())))
    assert back.to_json() == mem.to_json()
    assert len(back) == len(configs)


BAD = [
    ([], "must be an object"),
    ({"format": "pickle"}, "format"),
    ({"explore": 2.0}, "explore"),
    ({"spread": -1}, "spread"),
    ({"capacity": 0}, "capacity"),
    ({"capacity": True}, "capacity"),
    ({"robot": 3}, "robot"),
    ({"configs": {"a": 1}}, "configs"),
    ({"configs": [[0.0, "x"]]}, r"configs\[0\]"),
    ({"configs": [[0.0], [0.0, 1.0]]}, "differ in length"),
    ({"configs": [[]]}, r"configs\[0\]"),
]


@pytest.mark.parametrize("change,words", BAD)
def test_from_json_rejects_bad_data_clearly(change, words):
    good = SampleMemory("planar", "head", configs=[[0.0, 0.1]]).to_json()
    d = change if isinstance(change, list) else {**good, **change}
    with pytest.raises(CblDataError, match=words):
        SampleMemory.from_json(d)


def test_constructor_refuses_bad_options():
    with pytest.raises(CblRuntimeError):
        SampleMemory(explore=1.5)
    with pytest.raises(CblRuntimeError):
        SampleMemory(capacity=0)
