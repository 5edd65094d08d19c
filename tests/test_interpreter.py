"""The interpreter on the planar test plant: programs shaped like those of programs/ run to their goals."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from cbl.errors import CblRuntimeError
from cbl.lang.load import load_program
from cbl.runtime.interpreter import Interpreter
from cbl.runtime.observer import Observer, TickView
from cbl.runtime.results import Transition
from cbl.testing.planar import PlanarPlant

PROGRAMS = Path(__file__).parent / "programs" / "planar.cbl"


@pytest.fixture(scope="module")
def checked():
    return load_program(PROGRAMS)


class Trace(Observer):
    tick_every = 1

    def __init__(self) -> None:
        self.transitions: list[Transition] = []
        self.ticks: list[TickView] = []
        self.events: list[str] = []

    def on_episode_start(self, episode, scene, seed):
        self.events.append("episode")

    def on_transition(self, t):
        self.transitions.append(t)

    def on_tick(self, view):
        self.ticks.append(view)

    def on_episode_end(self, result, context):
        self.events.append("end")


def run(checked, program, scene, seed=1, **kw):
    trace = Trace()
    interp = Interpreter(checked, PlanarPlant(checked.robot), observers=[trace], **kw)
    ep = interp.run_episode(program, scene=scene, seed=seed)
    return ep, trace, interp


def test_reach_walks_x_0_1(checked):
    ep, trace, _ = run(checked, "reach_only", "front")
    assert ep.goal and ep.result.predicate == "1"
    symbols = [v.primitives[0].symbol for v in trace.ticks]
    assert symbols[0] == "0" and symbols[-1] == "1"
    assert [t.state for t in trace.transitions][0] == ("X",)
    # phi falls while the reach runs
    phis = [v.primitives[0].phi for v in trace.ticks]
    assert phis[-1] < 0.01 * phis[0]


def test_target_absent_gives_undefined(checked):
    ep, trace, _ = run(checked, "reach_only", "absent")
    assert not ep.goal and ep.result.predicate == "-"
    assert all(t.next_state == ("-",) for t in trace.transitions)
    assert ep.result.outcome == "limit"


def test_reach_touch_front_follows_fig4(checked):
    ep, trace, _ = run(checked, "reach_touch", "front")
    states = [t.state for t in trace.transitions] + [trace.transitions[-1].next_state]
    assert states[0] == ("X", "X", "X")
    assert states[1] == ("X", "0", "-")  # target in view: reaching, no contact
    assert states[-1][2] == "1"
    assert ep.goal and ep.reward == 1.0


def test_reach_touch_hidden_uses_saccade_track(checked):
    ep, trace, _ = run(checked, "reach_touch", "hidden")
    top = [t for t in trace.transitions if t.depth == 0]
    assert top[0].next_state == ("X", "-", "-")
    assert top[1].action_text == "saccade_track"
    assert top[1].next_state[:2] == ("1", "0")  # found: reach's reference appeared
    inner = [t for t in trace.transitions if t.depth == 1]
    assert inner and {t.program for t in inner} == {"saccade_track"}
    assert ep.goal


def test_saccade_track_loops_until_found(checked):
    ep, trace, _ = run(checked, "saccade_track", "hidden")
    actions = [t.action_text for t in trace.transitions]
    assert actions[0] == "track(q, head)"
    assert "saccade(theta, head)" in actions
    assert trace.transitions[-1].next_state[1] == "1"
    assert ep.goal


def test_program_predicate_is_minus_on_limit_and_one_on_goal(checked):
    ep, trace, _ = run(checked, "outer", "absent")
    first = [t for t in trace.transitions if t.depth == 0][0]
    assert first.action_text == "short_search" and first.next_state[0] == "-"
    ep2, trace2, _ = run(checked, "outer", "front")
    first2 = [t for t in trace2.transitions if t.depth == 0][0]
    assert first2.next_state[0] == "1"
    assert ep2.goal


def test_touch_under_reach_keeps_reach_rate(checked):
    """With touch <| reach, the reach converges as fast as it does alone."""
    def reach_ticks(program):
        ep, trace, _ = run(checked, program, "front", seed=3)
        phis = [next(p.phi for p in v.primitives if p.potential == "reach") for v in trace.ticks]
        return next(i for i, phi in enumerate(phis) if phi < 0.05 * phis[0])

    alone, composed = reach_ticks("reach_only"), reach_ticks("reach_touch")
    assert abs(alone - composed) <= 2


def test_transitions_are_frozen_values(checked):
    ep, trace, _ = run(checked, "reach_only", "front")
    with pytest.raises(dataclasses.FrozenInstanceError):
        trace.transitions[0].reward = 5.0  # type: ignore[misc]
    assert trace.events == ["episode", "end"]


def test_reproducible_with_seed(checked):
    a, _, _ = run(checked, "reach_touch", "hidden", seed=7)
    b, _, _ = run(checked, "reach_touch", "hidden", seed=7)
    assert [t.next_state for t in a.result.transitions] == [t.next_state for t in b.result.transitions]
    assert a.result.ticks == b.result.ticks


def test_learned_program_without_policy_is_a_clear_error(tmp_path, checked):
    src = PROGRAMS.read_text() + """
program learner {
    actions { reach(x, arm) }
    state (reach)
    learn qlearning()
    goal (1)
}
"""
    f = tmp_path / "learner.cbl"
    f.write_text(src)
    c = load_program(f)
    with pytest.raises(CblRuntimeError, match="learns its policy"):
        Interpreter(c, PlanarPlant(c.robot)).run_episode("learner", scene="front")


def test_where_tracking_converged_is_remembered_for_the_sampled_saccade():
    """saccade's reference is theta_ref ~ P(theta | q = center) (paper s.2.2.1): each time track
    converges on the head, the head's configuration then joins the head's sample memory, and
    the next search draws around it."""
    from cbl.lang.load import load_program
    from cbl.testing.planar import PlanarPlant

    checked = load_program(Path(__file__).parent / "programs" / "planar.cbl")
    plant = PlanarPlant(checked.robot)

    class Converged(Observer):
        """The head's configuration at each tick track is converged (what should be kept)."""

        tick_every = 1

        def __init__(self):
            self.configs = []

        def on_tick(self, view):
            for s in view.primitives:
                if s.key.startswith("track(") and s.symbol == "1":
                    self.configs.append(np.array(plant.signal("theta_head"), dtype=float))

    seen = Converged()
    interp = Interpreter(checked, plant, observers=[seen])
    assert "head" not in interp.memory
    ep = interp.run_episode("saccade_track", scene="hidden", seed=3)
    assert ep.goal and seen.configs
    memory = interp.memory["head"]
    assert len(memory) >= 1
    kept = memory.configs[-1]
    assert min(np.linalg.norm(kept - c) for c in seen.configs) < 1e-9
    before = len(memory)
    ep2 = interp.run_episode("saccade_track", scene="hidden", seed=4)
    assert ep2.goal and len(interp.memory["head"]) > before


def test_a_run_that_learns_nothing_adds_nothing_to_the_sample_memory():
    """--greedy and the greedy runs after learning: no exploration, no learning, and the
    saccade's memory of where tracking converged is learned data too."""
    from cbl.lang.load import load_program
    from cbl.testing.planar import PlanarPlant

    checked = load_program(Path(__file__).parent / "programs" / "planar.cbl")
    plant = PlanarPlant(checked.robot)
    learning = Interpreter(checked, plant)
    assert learning.run_episode("saccade_track", scene="hidden", seed=3).goal
    kept = [c.copy() for c in learning.memory["head"].configs]
    greedy = Interpreter(checked, plant, memory=learning.memory, remember=False)
    assert greedy.run_episode("saccade_track", scene="hidden", seed=4).goal
    assert [c.tolist() for c in learning.memory["head"].configs] == [c.tolist() for c in kept]


def test_a_sample_memory_of_another_size_is_one_error_naming_its_effector():
    """A policy's references.head learned on another robot or plant: said where the memory is
    first used, naming the effector and the policy's key, not deep in a draw."""
    from cbl.control.sampled import SampleMemory
    from cbl.errors import CblDataError
    from cbl.lang.load import load_program
    from cbl.testing.planar import PlanarPlant

    checked = load_program(Path(__file__).parent / "programs" / "planar.cbl")
    plant = PlanarPlant(checked.robot)
    interp = Interpreter(checked, plant, memory={"head": SampleMemory(configs=[[0.1, 0.2, 0.3]])})
    with pytest.raises(CblDataError, match=r"the sample memory of head \(a policy's references.head\) "
                                           r"holds configurations of 3 values; head has 2"):
        interp.run_episode("saccade_track", scene="hidden", seed=3)
