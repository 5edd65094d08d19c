"""The experimenter puts the scene back (RunParams.restores) when the plant reports a problem it
can mend, and the episode goes on; any other problem, or one past the count, ends it."""

from __future__ import annotations

from pathlib import Path

import pytest

from cbl.lang.load import load_program
from cbl.runtime.interpreter import Interpreter
from cbl.runtime.observer import Observer
from cbl.runtime.params import RunParams
from cbl.testing.planar import PlanarPlant

PROGRAMS = Path(__file__).parent / "programs" / "planar.cbl"
FELL = "the ball fell out of play"


@pytest.fixture(scope="module")
def checked():
    return load_program(PROGRAMS)


class DroppingPlant(PlanarPlant):
    """The planar plant whose ball "falls" ``after`` ticks into each of its first ``falls``
    scene presentations (a reset presents the scene anew)."""

    def __init__(self, robot, *, falls: int, after: int = 3, mendable: bool = True):
        self.falls, self.after, self.mendable = falls, after, mendable
        super().__init__(robot)  # (resets once)
        self.presented = 0
        self.resets: list[tuple[str | None, int]] = []

    def reset(self, scene, seed):
        super().reset(scene, seed)
        if hasattr(self, "resets"):
            self.resets.append((scene, seed))
            self.presented += 1
        self._ticks, self._fell = 0, False

    def step(self):
        super().step()
        self._ticks += 1
        if self.presented <= self.falls and self._ticks >= self.after:
            self._fell = True

    def status(self):
        return FELL if self._fell else None

    def restorable(self):
        return self._fell and self.mendable


class Events(Observer):
    def __init__(self):
        self.log: list[tuple] = []

    def on_transition(self, t):
        self.log.append(("transition", t.reason, t.next_state, t.terminal, t.time))

    def on_restore(self, reason, count):
        self.log.append(("restore", reason, count))


def episode(checked, plant, restores, program="reach_only", scene="front"):
    events = Events()
    interp = Interpreter(checked, plant, params=RunParams(restores=restores), observers=[events])
    return interp.run_episode(program, scene=scene, seed=4), events.log


def test_a_mendable_fall_is_put_back_and_the_episode_goes_on_to_the_goal(checked):
    plant = DroppingPlant(checked.robot, falls=1)
    ep, log = episode(checked, plant, restores=2)
    assert ep.goal and ep.message == "" and ep.restores == (FELL,)
    assert plant.resets == [("front", 4), ("front", 4)]  # the episode's own draw, again
    i = [e[0] for e in log].index("restore")
    assert log[i] == ("restore", FELL, 1)
    assert log[i - 1][:4] == ("transition", "plant", ("X",), False)  # led back to the start
    times = [e[4] for e in log if e[0] == "transition"]
    assert times == sorted(times) and times[-1] > times[0]  # one clock across the restore


def test_without_restores_the_fall_ends_the_episode(checked):
    ep, log = episode(checked, DroppingPlant(checked.robot, falls=1), restores=0)
    assert not ep.goal and ep.result.outcome == "plant" and ep.message == FELL
    assert ep.restores == () and "restore" not in [e[0] for e in log]
    assert log[-1][1:2] == ("plant",) and log[-1][3] is True  # terminal: the run ended there


def test_restores_are_counted_and_the_one_past_the_count_ends_the_episode(checked):
    plant = DroppingPlant(checked.robot, falls=10, after=1)
    ep, log = episode(checked, plant, restores=2)
    assert ep.restores == (FELL, FELL) and ep.message == FELL and ep.result.outcome == "plant"
    assert [e[2] for e in log if e[0] == "restore"] == [1, 2]
    assert len(plant.resets) == 3


def test_a_problem_the_plant_cannot_mend_ends_the_episode(checked):
    ep, _ = episode(checked, DroppingPlant(checked.robot, falls=1, mendable=False), restores=2)
    assert ep.restores == () and ep.message == FELL


def test_a_plant_without_restorable_is_never_put_back(checked):
    class Plain(DroppingPlant):
        restorable = None

    ep, _ = episode(checked, Plain(checked.robot, falls=1), restores=2)
    assert ep.restores == () and ep.message == FELL


def test_a_fall_inside_a_sub_program_is_put_back_by_the_top_program(checked):
    """saccade_track runs inside reach_touch: the top program puts the scene back and goes on."""
    plant = DroppingPlant(checked.robot, falls=1, after=3)
    ep, log = episode(checked, plant, restores=1, program="reach_touch", scene="hidden")
    assert ep.restores == (FELL,) and ep.goal
    fell = [t for t in ep.result.transitions if t.reason == "plant"]
    assert [t.depth for t in fell] == [1, 0] and fell[1].action_text == "saccade_track"
    assert fell[1].next_state == ("X", "X", "X") and not fell[1].terminal


def test_run_program_outside_an_episode_is_never_put_back(checked):
    """A program run by itself (the REPL) has no scene of its own to put back."""
    plant = DroppingPlant(checked.robot, falls=1)
    plant.reset("front", 4)
    interp = Interpreter(checked, plant, params=RunParams(restores=2))
    interp.begin_episode()
    result = interp.run_program("reach_only")
    assert result.outcome == "plant" and len(plant.resets) == 1
