"""The policy graph of a program: states as nodes, actions as labelled nodes between them."""

from __future__ import annotations

from pathlib import Path

from cbl.lang.checked import PatternDef
from cbl.lang.load import load_program
from cbl.record.graph import CURRENT, GOAL, PolicyGraph, action_label, state_label

PROGRAMS = Path(__file__).parent / "programs" / "planar.cbl"
from cbl.runtime.results import Transition


def _t(s, a, text, s2):
    return Transition("p", 0, s, a, text, (), s2, 0.0, 10, 0.1, False, "state")


def _nodes(g):
    snap = g.snapshot()
    return list(snap.ids), list(snap.colors), list(snap.edges)


def test_labels_follow_the_paper():
    assert state_label(("X", "0", "-")) == "(X0-)"
    assert state_label(("left", "0")) == "(left, 0)"


def test_fig4_walk():
    g = PolicyGraph(goals=(PatternDef(("_", "_", "1")),))
    assert g.visit(("X", "X", "X"))
    assert not g.visit(("X", "X", "X"))  # nothing new to draw
    g.transition(_t(("X", "X", "X"), 2, "touch <| reach", ("X", "0", "-")))
    g.transition(_t(("X", "0", "-"), 2, "touch <| reach", ("X", "1", "1")))
    ids, colors, edges = _nodes(g)
    assert ids == ["s:X,X,X", "s:X,0,-", "s:X,1,1", "a:X,X,X|2", "a:X,0,-|2"]
    assert len(edges) == 4
    # the current state (a goal) is drawn as current
    assert dict(zip(ids, colors))["s:X,1,1"] == CURRENT
    g.visit(("X", "X", "X"))
    ids, colors, _ = _nodes(g)
    assert dict(zip(ids, colors))["s:X,1,1"] == GOAL
    assert ("s:X,X,X", "a:X,X,X|2") in edges


def test_action_nodes_carry_short_labels():
    c = load_program(PROGRAMS)
    p = c.programs["reach_touch"]
    labels = [action_label(a) for a in p.actions]
    assert labels == ["saccade_track", "touch <| reach"]
    g = PolicyGraph(p.goals, labels)
    g.transition(_t(("X", "X", "X"), 1, p.actions[1].text, ("X", "0", "-")))
    assert "touch <| reach" in g.snapshot().labels


def test_repeated_transitions_add_nothing():
    g = PolicyGraph()
    for _ in range(3):
        g.transition(_t(("X",), 0, "reach", ("1",)))
    ids, _, edges = _nodes(g)
    assert len(ids) == 3 and len(edges) == 2
