"""cbl.runtime.predicates: the X / - / 0 / 1 symbol of one controller over its ticks (LANGUAGE.md
s.8), and the ``undefined_after`` rule that keeps a chattering reference defined."""

from __future__ import annotations

import pytest

from cbl.runtime.predicates import CONVERGED, MOVING, UNDEFINED, UNKNOWN, Predicate

DT = 0.01


def converged(p: Predicate, phi: float = 1e-3, ticks: int = 200) -> None:
    """Run ``p``'s controller on a still phi until it says converged."""
    for _ in range(ticks):
        p.running(phi, True, DT)
        if p.symbol == CONVERGED:
            return
    raise AssertionError(f"no convergence in {ticks} ticks: {p.symbol}")


def test_unknown_until_first_run_then_moving_then_converged():
    p = Predicate("reach(x, arm)", {})
    assert p.symbol == UNKNOWN
    assert p.idle(True) is False and p.symbol == UNKNOWN  # not yet evaluated: stays X
    phi = 1.0
    changes = []
    for _ in range(400):
        phi *= 0.9  # a controller closing in on its goal
        if p.running(phi, True, DT):
            changes.append(p.symbol)
    assert changes == [MOVING, CONVERGED]


@pytest.mark.parametrize("after", [1, 5, 15])
def test_a_reference_turns_undefined_only_after_it_has_been_missing_that_many_ticks(after):
    p = Predicate("touch(f, hand)", {}, undefined_after=after)
    converged(p)
    for k in range(1, after):  # a fingertip off the ball for fewer ticks: still touching
        assert p.running(0.0, False, DT) is False and p.symbol == CONVERGED, k
    assert p.running(0.0, False, DT) is True and p.symbol == UNDEFINED
    assert p.running(0.0, False, DT) is False  # and stays so, without another change


def test_a_gap_shorter_than_undefined_after_is_forgotten_when_the_reference_returns():
    p = Predicate("touch(f, hand)", {}, undefined_after=5)
    converged(p)
    for _ in range(3):
        p.running(0.0, False, DT)
    p.running(1e-3, True, DT)  # back: the count starts again
    for _ in range(4):
        assert p.running(0.0, False, DT) is False
    assert p.symbol == CONVERGED
    assert p.running(0.0, False, DT) is True and p.symbol == UNDEFINED


def test_an_idle_controller_follows_its_reference_with_the_same_rule():
    p = Predicate("reach(x, arm)", {}, undefined_after=3)
    converged(p)
    assert [p.idle(False) for _ in range(3)] == [False, False, True] and p.symbol == UNDEFINED
    assert p.idle(True) is True and p.symbol == MOVING  # a reference appears where it had none
    assert p.idle(True) is False and p.symbol == MOVING


def test_an_undefined_controller_that_runs_is_undefined_at_once_and_a_rerun_keeps_convergence():
    p = Predicate("reach(x, arm)", {}, undefined_after=15)
    assert p.running(0.0, False, DT) is True and p.symbol == UNDEFINED  # never defined: no grace
    converged(p)
    p.activate()  # run again: a converged controller keeps its estimate
    assert p.running(1e-3, True, DT) is False and p.symbol == CONVERGED
    p.appeared()
    assert p.symbol == MOVING
