""":policy's text: rules, rewards, goals, limit, and what a learner has learned."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cbl.lang.load import load_program
from cbl.learn.learner import new_learner
from cbl.repl_policy import policy_lines

PLANAR = Path(__file__).parent / "programs" / "planar.cbl"


def test_hand_written_rules():
    c = load_program(PLANAR)
    assert policy_lines(c.programs["saccade_track"]) == [
        "program saccade_track: state (saccade, track)",
        "policy (first match wins):",
        "  (X, X) => track(q, head)",
        "  (_, -) => saccade(theta, head)",
        "  (_, 0) => track(q, head)",
        "goal (_, 1)",
        "limit 20",
    ]


def test_learned_policy_summary():
    c = load_program(PLANAR)
    prog = c.programs["learn_reach_touch"]
    learner = new_learner(c, prog.name, np.random.default_rng(0))
    lines = policy_lines(prog, learner)
    assert "reward 1 at (_, _, 1)" in lines
    assert "learns by qlearning(alpha = 0.1, gamma = 0.8, epsilon = 0.2)" in lines
    assert "  nothing learned yet: :run it to learn" in lines
    assert "procedural tree(features = [position, velocity, volume])" in lines
    learner.table.update(("X", "X", "X"), 0, 1.0, ("1", "1", "1"), True)
    lines = policy_lines(prog, learner)
    assert "  learned, 1 state(s) seen (greedy action, Q):" in lines
    assert "  (X, X, X) => saccade_track  (0.100)" in lines
    assert lines[lines.index("  (X, X, X) => saccade_track  (0.100)") + 1] == (
        "  transitions known (its bindings judged and cycled through): none yet (an action is "
        "known once it has run with a single compatible binding)")
    learner.table.known.update({1, 3})
    assert "  transitions known (its bindings judged and cycled through): reach(x, arm), "\
        "touch(f, hand) <| reach(x, arm)" in policy_lines(prog, learner)


def test_the_procedural_clause_shows_its_parameters():
    c = load_program(Path(__file__).parents[1] / "programs" / "reach_touch.cbl")
    lines = policy_lines(c.programs["reach_touch"])
    assert ("procedural tree(features = [position, velocity, volume], min_samples_leaf = 4, "
            "ccp_alpha = 0.05)") in lines
