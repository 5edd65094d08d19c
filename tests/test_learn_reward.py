"""Rewards on each transition into a matching state, goals, and the normalised figure of merit."""

from __future__ import annotations

import numpy as np
import pytest

from cbl.errors import CblDataError
from cbl.lang.checked import PatternDef, ProgramAction, ProgramDef, RewardDef, StateItem
from cbl.learn.qlearning import QTable
from cbl.learn.reward import (Optimum, RewardFunction, best_per_scene, normalised,
                              optimal_reward_per_transition, reward_per_transition)

STATE = (StateItem("program", "saccade_track"), StateItem("potential", "reach"),
         StateItem("potential", "touch"))


def program(rewards=(), goals=()) -> ProgramDef:
    return ProgramDef("reach_touch", (ProgramAction("saccade_track"),), STATE,
                      rewards=tuple(RewardDef(v, PatternDef(p)) for v, p in rewards),
                      goals=tuple(PatternDef(g) for g in goals))


def test_reward_paid_on_each_transition_into_a_matching_state():
    """LANGUAGE.md s.5: "R on each transition into a state that matches", from wherever."""
    r = RewardFunction.of(program(rewards=[(1.0, ("_", "_", "1"))], goals=[("_", "_", "1")]))
    assert r(("X", "0", "0"), ("X", "1", "1")) == 1.0
    assert r(("X", "1", "1"), ("X", "1", "1")) == 1.0  # a self-loop into it is a transition into it
    assert r(("X", "0", "1"), ("X", "1", "1")) == 1.0
    assert r(("X", "X", "X"), ("X", "0", "-")) == 0.0
    assert r.is_goal(("1", "1", "1")) and not r.is_goal(("1", "1", "0"))


def test_a_step_cost_is_paid_on_every_transition():
    r = RewardFunction.of(program(rewards=[(-0.1, ("_", "_", "_")), (1.0, ("_", "_", "1"))]))
    assert r(("X", "X", "X"), ("X", "0", "-")) == -0.1
    assert r(("X", "0", "-"), ("X", "0", "-")) == -0.1
    assert r(("X", "0", "0"), ("X", "1", "1")) == pytest.approx(0.9)


def test_several_reward_lines_add_up():
    r = RewardFunction.of(program(rewards=[(1.0, ("_", "_", "1")), (-0.5, ("_", "1", "_"))]))
    assert r(("X", "0", "0"), ("X", "1", "1")) == 0.5
    assert r(("X", "1", "0"), ("X", "1", "1")) == 0.5
    assert r(("X", "0", "1"), ("X", "1", "0")) == -0.5


def test_no_reward_line_means_one_on_entering_a_goal():
    r = RewardFunction.of(program(goals=[("_", "_", "1"), ("1", "_", "_")]))
    assert r(("X", "0", "0"), ("X", "1", "1")) == 1.0
    assert r(("X", "0", "0"), ("1", "1", "1")) == 2.0  # entering two goal patterns at once
    assert RewardFunction.of(program())(("X",) * 3, ("1",) * 3) == 0.0


def test_figure_of_merit():
    assert reward_per_transition(1.0, 4) == 0.25
    assert reward_per_transition(0.0, 0) == 0.0
    opt = optimal_reward_per_transition(1.0, 3)
    assert opt == pytest.approx(1 / 3)
    assert normalised(reward_per_transition(1.0, 3), opt) == pytest.approx(1.0)
    assert normalised(reward_per_transition(1.0, 5), opt) == pytest.approx(0.6)
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(CblDataError, match="must be positive"):
            normalised(0.5, bad)
    with pytest.raises(CblDataError):
        optimal_reward_per_transition(1.0, 0)
    with pytest.raises(CblDataError):
        reward_per_transition(1.0, -1)


def test_optimum_per_scene_keeps_the_best_greedy_run():
    o = best_per_scene([("front", 1.0, 3), ("front", 1.0, 4), ("hidden", 1.0, 5), ("hidden", 0.0, 9)])
    assert o.of("front") == pytest.approx(1 / 3) and o.of("hidden") == pytest.approx(0.2)
    assert o.normalise("hidden", 1.0, 10) == pytest.approx(0.5)
    with pytest.raises(CblDataError, match="no optimum measured for scene 'left'"):
        o.of("left")
    assert Optimum.from_json(o.to_json()) == o
    with pytest.raises(CblDataError, match="optimum.best.front"):
        Optimum.from_json({"best": {"front": "x"}})


def chain_episode(q: QTable, explore: bool, reward: RewardFunction) -> tuple[float, int]:
    """A three-step chain: action 0 advances an item from 0 to 1, action 1 does nothing useful."""
    s, total, n = ("X", "0", "0"), 0.0, 0
    order = [("1", "0", "0"), ("1", "1", "0"), ("1", "1", "1")]
    k = 0
    while not reward.is_goal(s) and n < 50:
        a = q.choose(s, explore=explore)
        nxt = order[k] if a == 0 else s
        k += a == 0
        r = reward(s, nxt)
        q.update(s, a, r, nxt, reward.is_goal(nxt))
        s, total, n = nxt, total + r, n + 1
    return total, n


def test_learned_greedy_policy_scores_one_and_exploration_less():
    """End to end on a scripted program: learn, measure the optimum greedily, normalise."""
    reward = RewardFunction.of(program(rewards=[(1.0, ("_", "_", "1"))], goals=[("_", "_", "1")]))
    q = QTable(2, 0.1, 0.8, 0.2, np.random.default_rng(0))
    for _ in range(300):
        chain_episode(q, True, reward)
    opt = best_per_scene([("chain", *chain_episode(q, False, reward)) for _ in range(3)])
    assert opt.of("chain") == pytest.approx(1 / 3)
    explored = [opt.normalise("chain", *chain_episode(q, True, reward)) for _ in range(400)]
    assert 0.6 < np.mean(explored) < 0.95
