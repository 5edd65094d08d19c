"""Cycle-through on its own: bindings chosen, judged, failed and recorded, without a plant or a loop.

The interpreter's tests run these rules through whole episodes; here each rule is one short
script of predicate symbols, against a binder that ranks in a fixed order and keeps what it is told.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from cbl.lang.load import load_program
from cbl.runtime.binding import compatible_bindings, controller_key
from cbl.runtime.cycle import LOSSES_TO_FAIL, CycleThrough
from cbl.runtime.predicates import CONVERGED, MOVING, UNDEFINED

PROGRAM = Path(__file__).parents[1] / "programs" / "reach_touch.cbl"


class Symbol:
    """A predicate as cycle-through reads it: its symbol."""

    def __init__(self, symbol: str):
        self.symbol = symbol


class Scene:
    """What cycle-through asks of a plant: the context, and whether a sensor has a signal."""

    def context(self):
        return {"position": (0.5, 0.3, 0.8), "velocity": (0.0, 0.0, 0.0), "volume": 0.0005}

    def signal(self, sensor):
        return (0.5, 0.3, 0.8)


class InOrder:
    """Ranks the bindings in the robot's order, and keeps every outcome."""

    def __init__(self, robot):
        self.robot = robot
        self.outcomes: list[tuple[tuple, bool]] = []

    def rank(self, action, context, only):
        return compatible_bindings(action, self.robot, only)

    def record(self, action, context, binding, success):
        self.outcomes.append((binding, success))


@pytest.fixture
def setup():
    checked = load_program(PROGRAM)
    reach = next(a for a in checked.programs["reach_touch"].actions if a.text == "reach(x, arm)")
    binder = InOrder(checked.robot)
    predicates: dict[str, Symbol] = {}
    cycle = CycleThrough(checked.robot, binder, Scene(), predicates)
    cycle.begin_episode(None)
    return cycle, reach, binder, predicates


def key(binding) -> str:
    (sensor, effector), = binding
    return controller_key("reach", sensor, effector)


def step(cycle, action, predicates, symbol, reason):
    """One step of ``action``: bound, run until its reach shows ``symbol``, judged."""
    b = cycle.bind(action, {})
    predicates[key(b)] = Symbol(symbol)
    cycle.judge(action, b, reason)
    return b


def test_a_failed_binding_waits_until_every_other_has_failed(setup):
    cycle, reach, binder, predicates = setup
    options = cycle.compatible(reach)
    assert len(options) == 3 and cycle.chooses(reach)
    tried = [step(cycle, reach, predicates, MOVING, "budget") for _ in range(4)]
    assert tried == options + options[:1]  # each once, then the cycle again from psi's best
    assert binder.outcomes == [(b, False) for b in options] + [(options[0], False)]


def test_a_binding_under_test_runs_on_until_judged(setup):
    cycle, reach, binder, predicates = setup
    first = step(cycle, reach, predicates, MOVING, "state")  # the state changed: no verdict yet
    assert cycle.bind(reach, {}) == first and binder.outcomes == []


def test_a_success_is_recorded_at_the_end_only_if_it_earned_the_reward(setup):
    cycle, reach, binder, predicates = setup
    b = step(cycle, reach, predicates, CONVERGED, "settled")
    assert binder.outcomes == []  # not at once: it may still fail (the ball rolls away)
    cycle.earn([key(b)])
    cycle.end_episode()
    assert binder.outcomes == [(b, True)]

    cycle.begin_episode(None)
    binder.outcomes.clear()
    b = step(cycle, reach, predicates, CONVERGED, "settled")
    cycle.end_episode()  # converged, but the reward came from no controller of it
    assert binder.outcomes == [(b, False)]


def test_a_binding_fails_at_its_third_loss_of_a_reference(setup):
    cycle, reach, binder, predicates = setup
    first = cycle.bind(reach, {})
    for loss in range(1, LOSSES_TO_FAIL + 1):
        predicates[key(first)] = Symbol(MOVING)  # the reference is had (again) ...
        cycle.judge(reach, first, "state")
        predicates[key(first)] = Symbol(UNDEFINED)  # ... and lost
        cycle.judge(reach, first, "state")
        failed = cycle.bind(reach, {}) != first
        assert failed == (loss == LOSSES_TO_FAIL), loss
    assert binder.outcomes == [(first, False)]


def test_a_binding_that_never_had_a_reference_is_let_go_unjudged(setup):
    cycle, reach, binder, predicates = setup
    step(cycle, reach, predicates, UNDEFINED, "settled")  # nothing in view
    assert binder.outcomes == []


def test_a_restore_fails_the_binding_in_progress_and_keeps_one_that_earned(setup):
    cycle, reach, binder, predicates = setup
    b = step(cycle, reach, predicates, MOVING, "state")
    cycle.restore()  # the ball fell while it ran
    assert binder.outcomes == [(b, False)]
    assert cycle.bind(reach, {}) != b  # and it is not tried again first

    cycle.begin_episode(None)
    binder.outcomes.clear()
    b = step(cycle, reach, predicates, CONVERGED, "settled")
    cycle.earn([key(b)])
    cycle.restore()
    assert binder.outcomes == [(b, True)]
