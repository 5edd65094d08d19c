"""The recording's clock: plant time and ticks made continuous across episodes."""

from __future__ import annotations

import pytest

from cbl.record.clock import Clock


def test_episodes_lie_side_by_side():
    c = Clock(dt=0.01)
    c.start_episode(0)
    c.at(100, 1.0)
    c.end_episode(100, 1.0)
    c.start_episode(1)
    assert c.global_tick() == 101 and c.global_time() == pytest.approx(1.01)
    c.at(5, 0.05)
    assert c.global_tick() == 106 and c.global_time() == pytest.approx(1.06)


def test_time_alone_gives_the_tick():
    c = Clock(dt=0.02)
    c.start_episode(0)
    c.at_time(0.2)
    assert c.tick == 10


def test_without_dt_the_tick_stays_and_time_never_runs_back():
    c = Clock()
    c.start_episode(0)
    c.at(7, 0.7)
    c.at_time(0.5)  # an older time from a nested program's report
    assert (c.tick, c.time) == (7, 0.7)
    c.end_episode(7, 0.7)
    c.start_episode(1)
    assert c.global_tick() == 8 and c.global_time() == pytest.approx(0.7)


def test_a_row_buffered_across_episodes_is_given_its_own_episode():
    import numpy as np

    c = Clock(dt=0.01)
    assert list(c.episodes_at(np.array([0, 5]))) == [0, 0]  # no episode yet (the REPL)
    c.start_episode(7)  # a resumed run begins past 0
    c.at(10, 0.1)
    c.end_episode(10, 0.1)
    c.start_episode(8)  # its first tick is 11
    c.at(3, 0.03)
    assert list(c.episodes_at(np.array([0, 10, 11, 14]))) == [7, 7, 8, 8]
    names = [col.timeline_name() for col in c.index(np.array([0, 11]), np.array([0.0, 0.11]))]
    assert names == ["episode", "tick", "sim_time"]
