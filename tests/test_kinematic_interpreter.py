"""The paper's programs, unchanged, on the kinematic Dexter with the real controllers and
interpreter (cbl.control, cbl.runtime)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cbl.kinematic import KinematicPlant
from cbl.lang.load import load_program
from cbl.runtime.binding import CyclingBinder, compatible_bindings
from cbl.runtime.interpreter import Interpreter


@pytest.fixture(scope="module")
def by_hand(programs_dir):
    return load_program(programs_dir / "reach_touch_by_hand.cbl")


def run(checked, program, scene, seed=0, only=None):
    plant = KinematicPlant(checked.robot)
    interp = Interpreter(checked, plant)
    ep = interp.run_episode(program, scene=scene, seed=seed, only=only)
    return ep, plant


def last_binding(ep):
    return [t.binding for t in ep.result.transitions if t.depth == 0 and t.binding][-1]


def test_reach_touch_by_hand_touches_the_small_ball_in_front(by_hand):
    ep, plant = run(by_hand, "reach_touch_by_hand", "small_front", only=["arm_left", "hand_left"])
    assert ep.goal and ep.result.transitions[-1].next_state[-1] == "1"
    states = [t.next_state for t in ep.result.transitions if t.depth == 0]
    assert ("X", "0", "-") in states  # reaching before any contact, as in Fig. 4
    assert max(abs(f - 2.0) for f in plant.signal("f_hand_left")) < 0.3


def test_cycling_through_hands_finds_the_right_one(by_hand):
    ep, _ = run(by_hand, "reach_touch_by_hand", "small_right")
    assert ep.goal
    assert ("f_hand_right", "hand_right") in last_binding(ep)


def test_a_two_handed_touch_holds_the_large_ball(by_hand):
    ep, plant = run(by_hand, "reach_touch_by_hand", "large_center", only=["arm_both", "hand_both"])
    assert ep.goal
    assert ("x_sat", "arm_both") in last_binding(ep)
    assert max(abs(f - 2.0) for f in plant.signal("f_hand_both")) < 0.4


def test_one_hand_on_the_large_ball_never_reaches_the_goal(by_hand):
    ep, _ = run(by_hand, "reach_touch_by_hand", "large_center", only=["arm_left", "hand_left"])
    assert not ep.goal


def test_saccade_track_finds_the_hidden_ball(by_hand):
    ep, plant = run(by_hand, "saccade_track", "small_hidden", seed=2)
    assert ep.goal
    assert plant.signal("q_sat") is not None


# the potentials of the small test programs below (as in programs/reach_touch.cbl)
HEADER = """robot dexter
potential reach : x -> theta = quadratic()
potential touch : f -> theta = quadratic(reference = 2.0)
"""

ENGAGED = HEADER + """program engaged {
    actions { touch(f, hand) <| reach(x, arm)   touch(f, hand) }
    state (reach, touch)
    policy {
        (_, 0) => touch(f, hand)
        (_, _) => touch(f, hand) <| reach(x, arm)
    }
    goal (_, 1)
    limit 12
}
"""


def test_an_engaged_controller_is_kept_by_the_next_action(programs_dir):
    """(_, 0) reached by touch <| reach with the right hand: `touch` is that touch, not the
    left hand's, which comes first in the cycling order."""
    from cbl.lang.load import check_text

    checked = check_text(ENGAGED, "<test>", base_dir=programs_dir)
    ep, plant = run(checked, "engaged", "small_right")
    top = [t for t in ep.result.transitions if t.depth == 0]
    touches = [t for t in top if t.action_text == "touch(f, hand)"]
    assert ep.goal and touches
    assert all(t.binding == (("f_hand_right", "hand_right"),) for t in touches), \
        [(t.action_text, t.binding) for t in top]
    composite = [t for t in top if t.action_text != "touch(f, hand)"]
    assert composite[0].binding[1] == ("x_sat", "arm_left")  # tried first, and failed


class Recording(CyclingBinder):
    """A cycling binder that keeps every outcome it is told: (action, context, binding, success)."""

    def __init__(self, robot):
        super().__init__(robot)
        self.outcomes = []

    def record(self, action, context, binding, success):
        self.outcomes.append((action.text, dict(context), binding, success))


def test_every_option_tried_is_recorded_in_the_context_of_the_first_choice(by_hand):
    """The large ball, one hand at a time: the left hand pushes the ball away and fails, then
    the right one is tried on the displaced ball, and so on. Every outcome answers the same
    question (which hand, for this ball as it was when the choice was first made), so all are
    recorded with that context, not where the ball had been pushed to."""
    binder = Recording(by_hand.robot)
    plant = KinematicPlant(by_hand.robot)
    Interpreter(by_hand, plant, binder=binder).run_episode(
        "reach_touch_by_hand", scene="large_center", only=["arm_left", "hand_left", "arm_right", "hand_right"])
    composite = [o for o in binder.outcomes if "<|" in o[0]]
    assert {o[2][1][1] for o in composite} == {"arm_left", "arm_right"}  # both were tried
    first = composite[0][1]["position"]
    assert all(list(o[1]["position"]) == list(first) for o in composite)
    assert np.linalg.norm(plant.context()["position"] - first) > 0.05  # the ball did move


def test_contact_made_then_lost_is_one_failure_not_a_success(by_hand):
    """One hand on the large ball makes contact and then loses it as the ball rolls away. A
    policy that judges contact a step in the right direction (as a learned one does, by its
    values) first passes that hand, but for psi the hand failed there: no success is recorded
    for it."""
    from cbl.runtime.policy import RulePolicy

    class ContactIsProgress(RulePolicy):
        def judge(self, t, by_predicates):
            if t.state[2] not in "01" and t.next_state[2] in "01":
                return True
            return by_predicates

    binder = Recording(by_hand.robot)
    plant = KinematicPlant(by_hand.robot)
    ep = Interpreter(by_hand, plant, binder=binder,
                     policies={"reach_touch_by_hand": ContactIsProgress()}).run_episode(
        "reach_touch_by_hand", scene="large_center", only=["arm_left", "hand_left", "arm_right", "hand_right"])
    states = [t.next_state for t in ep.result.transitions if t.depth == 0]
    assert not ep.goal and any(s[2] in "01" for s in states)  # contact was made, and lost
    composite = [o for o in binder.outcomes if "<|" in o[0]]
    assert composite and not any(ok for _, _, _, ok in composite), composite


def test_a_contact_lost_once_is_left_to_the_count_of_losses(by_hand):
    """A learned policy values a touch item at `-` below one at `0`, so it calls the step that
    loses contact a failure. One lost contact is not enough to fail the hand that had it (a
    fingertip bouncing off the ball): the next step binds the same hand again, and the hand
    fails only at its third loss or at the episode's end."""
    from cbl.runtime.cycle import LOSSES_TO_FAIL
    from cbl.runtime.policy import RulePolicy

    class LostIsFailure(RulePolicy):
        def judge(self, t, by_predicates):
            if t.state[2] in "01" and t.next_state[2] == "-":
                return False
            return by_predicates

    binder = Recording(by_hand.robot)
    ep = Interpreter(by_hand, KinematicPlant(by_hand.robot), binder=binder,
                     policies={"reach_touch_by_hand": LostIsFailure()}).run_episode(
        "reach_touch_by_hand", scene="large_center", only=["arm_left", "hand_left", "arm_right", "hand_right"])
    top = [t for t in ep.result.transitions if t.depth == 0]
    lost = [i for i, t in enumerate(top) if t.state[2] in "01" and t.next_state[2] == "-"]
    assert lost and lost[0] + 1 < len(top), [(t.state, t.next_state) for t in top]
    assert top[lost[0] + 1].binding == top[lost[0]].binding  # the same hand again
    failed = [b for text, _, b, ok in binder.outcomes if "<|" in text and not ok]
    assert top[lost[0]].binding in failed  # and it did fail in the end
    assert LOSSES_TO_FAIL > 1


SHORT = HEADER + """program short {
    actions { reach(x, arm)   touch(f, hand) <| reach(x, arm) }
    state (reach, touch)
    policy {
        (X, X) => reach(x, arm)
        (_, _) => touch(f, hand) <| reach(x, arm)
    }
    goal (_, 1)
    limit 12
}
"""


def test_a_reach_that_converged_short_is_a_failure_once_another_hand_touches(programs_dir):
    """On the right-hand ball the left arm (first in the cycling order) reaches and converges
    short of it: by its predicates the reach made its transition, but the touch that ends the
    run is the right hand's, so psi learns that the left arm failed there."""
    from cbl.lang.load import check_text

    checked = check_text(SHORT, "<test>", base_dir=programs_dir)
    binder = Recording(checked.robot)
    ep = Interpreter(checked, KinematicPlant(checked.robot), binder=binder).run_episode(
        "short", scene="small_right")
    assert ep.goal
    reach = [(b, ok) for text, _, b, ok in binder.outcomes if text == "reach(x, arm)"]
    assert reach and all(b == (("x_sat", "arm_left"),) and not ok for b, ok in reach), reach
    won = [b for _, _, b, ok in binder.outcomes if ok]
    assert won and all(("x_sat", "arm_right") in b for b in won), binder.outcomes


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_two_hands_hold_the_large_ball_while_touch_alone_closes_the_fingers(programs_dir, seed):
    """Contact made by `touch <| reach`, then `touch` alone (the arms hold still): the pads'
    grip keeps the ball between the hands, as in MuJoCo, and the touch converges with every
    fingertip pressing. (The one-link fingers of this model reach 0.9-1.6 N from where the
    contact was made; MuJoCo's three-link fingers 1.6-2.2 N.)"""
    from cbl.lang.load import check_text

    checked = check_text(ENGAGED, "<test>", base_dir=programs_dir)
    ep, plant = run(checked, "engaged", "large_center", seed=seed, only=["arm_both", "hand_both"])
    assert ep.goal and len(ep.result.transitions) <= 4, [t.next_state for t in ep.result.transitions]
    assert min(plant.signal("f_hand_both")) > 0.5


def test_a_discrete_feature_is_X_in_the_state_until_the_object_is_perceived():
    """A flat program's state bits (locale, scale, motion) do not invent an object before the
    robot has seen one: X while the ball is out of view, its value names once found."""
    from pathlib import Path

    from cbl.lang.load import check_text

    src = """robot dexter
import "saccade_track.cbl"
program look {
    actions { saccade_track }
    state (saccade_track, locale, scale, motion)
    policy { (_, _, _, _) => saccade_track }
    goal (1, _, _, _)
    limit 3
}
"""
    checked = check_text(src, "<look>", base_dir=Path(__file__).parents[1] / "programs")
    plant = KinematicPlant(checked.robot)
    plant.reset("small_hidden", 3)
    assert plant.context()["locale"] is None  # out of view at the start
    ep = Interpreter(checked, plant).run_episode("look", scene="small_hidden", seed=3)
    top = [t for t in ep.result.transitions if t.depth == 0]
    assert top[0].state == ("X", "X", "X", "X")
    assert ep.goal and top[-1].next_state == ("1", "left", "small", "still")


class BySide:
    """A binder that ranks by the perceived side of the object (the right arm first while
    nothing is perceived) and keeps what it ranked and was told: a stand-in for a learned psi."""

    def __init__(self, robot):
        self.robot = robot
        self.ranked, self.recorded = [], []

    def rank(self, action, context, only):
        out = compatible_bindings(action, self.robot, only)
        pos = context.get("position")
        side = "right" if pos is None or pos[1] > 0 else "left"
        out.sort(key=lambda b: not all(e.endswith(side) for _, e in b))
        self.ranked.append((pos is not None, out[0]))
        return out

    def record(self, action, context, binding, success):
        self.recorded.append((binding, success))


def test_a_choice_made_before_the_object_is_seen_is_ranked_again_once_it_is(by_hand):
    """small_left starts out of view: the first choice (made blind, the right arm) gets no
    reference and is let go; when saccade_track finds the ball, that arm's reach has a
    reference but never ran with one, so it is not kept: the binder ranks again with the
    perceived position and the left hand touches, with no right-handed attempt judged."""
    plant = KinematicPlant(by_hand.robot)
    seed = next(s for s in range(20)
                if plant.reset("small_left", s) or plant.context()["position"] is None)
    binder = BySide(by_hand.robot)
    ep = Interpreter(by_hand, plant, binder=binder).run_episode(
        "reach_touch_by_hand", scene="small_left", seed=seed)
    assert ep.goal
    seen_first, first = binder.ranked[0]
    assert not seen_first and ("x_sat", "arm_right") in first  # the blind first choice
    assert any(seen for seen, _ in binder.ranked)
    assert binder.recorded and all(("x_sat", "arm_left") in b for b, _ in binder.recorded)
    assert ("f_hand_left", "hand_left") in last_binding(ep)



class LateVelocity:
    """The kinematic plant, but the object's velocity is unknown for its first ``hidden``
    ticks (as a camera needs a second frame to see motion)."""

    def __init__(self, plant, hidden):
        self._plant, self._hidden, self._ticks = plant, hidden, 0

    def __getattr__(self, name):
        return getattr(self._plant, name)

    def reset(self, scene=None, seed=0):
        self._ticks = 0
        return self._plant.reset(scene, seed)

    def step(self):
        self._ticks += 1
        return self._plant.step()

    def context(self):
        c = dict(self._plant.context())
        if self._ticks < self._hidden:
            c["velocity"] = None
        return c


class ByMotion:
    """Ranks by the side the object moves to once its velocity is perceived (by its side
    until then); ``strict`` False: no preference between bindings (a model without data)."""

    def __init__(self, robot, strict=True):
        self.robot, self.strict = robot, strict
        self.ranked, self.recorded = [], []

    def rank(self, action, context, only):
        out = compatible_bindings(action, self.robot, only)
        pos, vel = context.get("position"), context.get("velocity")
        y = 0.0 if pos is None else pos[1]
        if vel is not None and abs(vel[1]) > 0.2:
            y = vel[1]
        side = "right" if y > 0 else "left"
        out.sort(key=lambda b: not all(e.endswith(side) for _, e in b))
        self.ranked.append((vel is not None, out[0]))
        return out

    def prefers(self, action, context, better, than):
        return self.strict and self.rank(action, context, None)[0] == better

    def record(self, action, context, binding, success):
        self.recorded.append((binding, context.get("velocity") is not None, success))


def test_a_choice_made_before_the_velocity_is_seen_is_made_again_once_it_is(by_hand):
    """A ball in view at the start, moving from the left to the right hand: psi's first choice
    is made before its velocity is perceived (the left arm, by its side). At the first step
    after the velocity is seen the choice is made again: the right arm, which touches it. The
    left arm is let go unjudged (no outcome recorded for it), and what is recorded carries
    the perceived velocity."""
    seed = 2  # in view at the start (its first context has a position)
    plant = LateVelocity(KinematicPlant(by_hand.robot), hidden=30)
    binder = ByMotion(by_hand.robot)
    ep = Interpreter(by_hand, plant, binder=binder).run_episode(
        "reach_touch_by_hand", scene="small_left_moving_right", seed=seed)
    assert ep.goal
    knew, first = binder.ranked[0]
    assert not knew and ("x_sat", "arm_left") in first  # chosen before the velocity was seen
    bound = [t.binding for t in ep.result.transitions if t.depth == 0 and t.binding]
    assert ("x_sat", "arm_left") in bound[0] and ("x_sat", "arm_right") in bound[-1]
    assert binder.recorded
    assert all(("x_sat", "arm_right") in b and knew for b, knew, _ in binder.recorded)
    assert ("f_hand_right", "hand_right") in last_binding(ep)


def test_a_choice_is_not_made_again_without_a_preference(by_hand):
    """The same episode with a binder that rates no binding above another: the first choice
    stays under test (as it does for a binder without a model), and it is the left arm's
    outcome that is recorded."""
    plant = LateVelocity(KinematicPlant(by_hand.robot), hidden=30)
    binder = ByMotion(by_hand.robot, strict=False)
    ep = Interpreter(by_hand, plant, binder=binder).run_episode(
        "reach_touch_by_hand", scene="small_left_moving_right", seed=2)
    bound = [t.binding for t in ep.result.transitions if t.depth == 0 and t.binding]
    assert ("x_sat", "arm_left") in bound[0]
    assert any(("x_sat", "arm_left") in b for b, _, _ in binder.recorded)

FOLLOW = HEADER + """program follow {
    actions {
        touch(f_hand_left, hand_left) <| reach(x_sat, arm_left)
        reach(x_sat, arm_right)
        touch(f, hand)
    }
    state (reach, touch)
    policy {
        (X, X) => touch(f_hand_left, hand_left) <| reach(x_sat, arm_left)
        (_, 0) => touch(f, hand)
        (_, _) => reach(x_sat, arm_right)
    }
    goal (_, 1)
    limit 8
}
"""


@pytest.mark.parametrize("seed", [0, 1])
def test_the_touch_item_follows_the_hand_that_finds_a_reference(programs_dir, seed):
    """The touch last bound is the left hand's, which never touches the ball on the right.
    When the right arm's reach brings its hand onto the ball, the state's touch item turns
    ``0`` (the abstract touch has a reference, on another hand), and the touch that follows
    binds the right hand, which has it, though the cycling order puts the left hand first."""
    from cbl.lang.load import check_text

    checked = check_text(FOLLOW, "<test>", base_dir=programs_dir)
    ep, plant = run(checked, "follow", "small_right", seed=seed)
    top = [t for t in ep.result.transitions if t.depth == 0]
    reach = [t for t in top if t.action_text == "reach(x_sat, arm_right)"]
    assert reach and reach[0].next_state[1] == "0", [(t.action_text, t.next_state) for t in top]
    touches = [t for t in top if t.action_text == "touch(f, hand)"]
    assert touches and touches[0].binding == (("f_hand_right", "hand_right"),)
    assert ep.goal and len(top) == 3


class Pessimist:
    """A learned policy's values at their worst: every step that earns nothing is called a
    failure. The rules of the program choose the actions."""

    def __init__(self):
        from cbl.runtime.policy import RulePolicy

        self.rules = RulePolicy()

    def begin(self, program):
        pass

    def choose(self, program, state):
        return self.rules.choose(program, state)

    def observe(self, t):
        pass

    def judge(self, t, by_predicates):
        return t.reward > 0.0


def test_the_values_fault_a_binding_only_where_its_controllers_stopped_short(by_hand):
    """The left hand on the ball on the left, judged by values that call every step without
    reward a failure. While the reach still moves (the state changed under it) and once every
    controller has converged, the values cannot fault the resources: the left hand is never
    failed and touches. The right hand, tried nowhere here, is not needed."""
    binder = Recording(by_hand.robot)
    ep = Interpreter(by_hand, KinematicPlant(by_hand.robot), binder=binder,
                     policies={"reach_touch_by_hand": Pessimist()}).run_episode(
        "reach_touch_by_hand", scene="small_left", only=["arm_left", "hand_left", "arm_right", "hand_right"])
    top = [t for t in ep.result.transitions if t.depth == 0]
    moving = [t for t in top if t.binding and t.reason == "state" and t.next_state[1] == "0"]
    assert ep.goal and moving, [(t.state, t.action_text, t.next_state, t.reason) for t in top]
    assert all(("x_sat", "arm_left") in t.binding or ("f_hand_left", "hand_left") in t.binding
               for t in top if t.binding), [(t.action_text, t.binding) for t in top]
    left = [(text, ok) for text, _, b, ok in binder.outcomes if any(e.endswith("_left") for _, e in b)]
    assert left and all(ok for _, ok in left), binder.outcomes


def test_a_binding_still_under_test_at_the_goal_is_a_success_when_it_earned_it(programs_dir):
    """`touch <| reach` makes contact with the reach still moving; `touch` alone then closes
    the fingers and ends the run, the reach not yet at 1. The composite's binding was never
    judged (its controllers never stopped short), and at the episode's end it is recorded as
    the success it was, not failed as a run that ended short of 1."""
    from cbl.lang.load import check_text

    checked = check_text(ENGAGED, "<test>", base_dir=programs_dir)
    binder = Recording(checked.robot)
    ep = Interpreter(checked, KinematicPlant(checked.robot), binder=binder,
                     policies={"engaged": Pessimist()}).run_episode(
        "engaged", scene="small_front", only=["arm_left", "hand_left", "arm_right", "hand_right"])
    assert ep.goal and ep.result.transitions[-1].next_state == ("0", "1")
    composite = [(b, ok) for text, _, b, ok in binder.outcomes if "<|" in text]
    assert composite == [((("f_hand_left", "hand_left"), ("x_sat", "arm_left")), True)], binder.outcomes


RERUN = HEADER + """program rerun {
    actions { touch(f, hand) <| reach(x, arm)   reach(x, arm) }
    state (reach, touch)
    policy {
        (1, -) => reach(x, arm)
        (_, _) => touch(f, hand) <| reach(x, arm)
    }
    goal (_, 1)
    limit 12
}
"""


def test_a_step_that_changed_nothing_is_put_to_the_values_even_with_every_controller_at_1(programs_dir):
    """On the ball on the right the left arm (first in the cycling order) converges short of
    it, (1, -), and the rules then re-run `reach` alone, which keeps the engaged left arm: it
    converges again and nothing changes. Every controller is at 1, but the step did nothing,
    so the values fail it and cycle-through moves on to the other arms, which touch."""
    from cbl.lang.load import check_text

    checked = check_text(RERUN, "<test>", base_dir=programs_dir)
    binder = Recording(checked.robot)
    ep = Interpreter(checked, KinematicPlant(checked.robot), binder=binder,
                     policies={"rerun": Pessimist()}).run_episode(
        "rerun", scene="small_right", only=["arm_left", "hand_left", "arm_right", "hand_right"])
    top = [t for t in ep.result.transitions if t.depth == 0]
    rerun = [t for t in top if t.action_text == "reach(x, arm)"]
    assert ep.goal, [(t.state, t.action_text, t.binding, t.next_state, t.reason) for t in top]
    assert rerun and rerun[0].binding == (("x_sat", "arm_left"),) and rerun[0].reason == "settled"
    assert ((("x_sat", "arm_left"),), False) in [(b, ok) for text, _, b, ok in binder.outcomes
                                                  if text == "reach(x, arm)"]


# ENGAGED, rewarded for contact: (_, 0) earns 1 before the goal
EARNED = ENGAGED.replace("program engaged", "program earned").replace(
    "    goal (_, 1)", "    reward 1 at (_, 0)\n    goal (_, 1)")


class FallsAfterContact(KinematicPlant):
    """The kinematic Dexter whose ball "falls" (a problem the experimenter can mend) once the
    left hand has touched it for a few ticks, in the scene's first presentation only."""

    def __init__(self, robot, after=3):
        self.after, self.presented, self.touched = after, 0, 0
        super().__init__(robot)

    def reset(self, scene, seed):
        super().reset(scene, seed)
        self.presented += 1
        self.touched = 0

    def step(self):
        super().step()
        if self.signal("f_hand_left") is not None:
            self.touched += 1

    def status(self):
        if self.presented == 2 and self.touched >= self.after:  # (the constructor resets once)
            return "the ball fell out of play"
        return super().status()

    def restorable(self):
        return True


def test_a_binding_that_earned_a_reward_before_a_restore_is_recorded_as_a_success(programs_dir):
    """Contact earns the reward at (_, 0); the ball then falls and the scene is put back. The
    binding that made the contact earned what it was run for: it is recorded as a success at
    the restore (as at the end of an episode), not failed with the fall."""
    from cbl.lang.load import check_text
    from cbl.runtime.params import RunParams

    checked = check_text(EARNED, "<test>", base_dir=programs_dir)
    binder = Recording(checked.robot)
    plant = FallsAfterContact(checked.robot)
    ep = Interpreter(checked, plant, binder=binder, params=RunParams(restores=1),
                     policies={"earned": Pessimist()}).run_episode(
        "earned", scene="small_front", only=["arm_left", "hand_left", "arm_right", "hand_right"])
    assert ep.restores == ("the ball fell out of play",)
    composite = [(b[1][1], ok) for text, _, b, ok in binder.outcomes if "<|" in text]
    assert composite and composite[0] == ("arm_left", True), binder.outcomes


def test_a_lost_reference_counts_once_until_it_is_had_again(monkeypatch):
    """Cycle-through fails a binding at its third loss of a reference it had. A step that began
    and ended without the reference (the ball still out of view) is no new loss: two losses of
    one binding are never counted on consecutive steps (before, 7 bindings in 80 concurrent
    episodes were failed by such counts, some of them the hand the paper's rule picks)."""
    from cbl.lang.load import load_program
    from cbl.learn import plan as P
    from cbl.learn import trial as T
    from cbl.plants import make_plant, run_params
    from cbl.runtime import cycle as C
    from cbl.runtime import interpreter as I

    checked = load_program(Path(__file__).parents[1] / "programs" / "experiments.cbl")
    counted: dict[tuple, list[int]] = {}
    where = {"episode": None, "steps": 0}  # the episode running, and its steps so far
    original, run_episode, step = C.CycleThrough._fail_using, I.Interpreter.run_episode, I.Interpreter._step

    def watched(self, failed, *, losses=0):
        if losses:
            for cyc in self._cycles.values():
                if (cyc.current is not None and cyc.current not in cyc.failed
                        and C.keys_of(cyc.action, cyc.current) & failed):
                    key = (where["episode"], cyc.action.text, cyc.current)
                    counted.setdefault(key, []).append(where["steps"])
        return original(self, failed, losses=losses)

    def episode(self, program, **kw):
        where["episode"], where["steps"] = (kw.get("scene"), kw.get("seed")), 0
        return run_episode(self, program, **kw)

    def counting(self, *a, **kw):
        t = step(self, *a, **kw)
        where["steps"] += 1
        return t

    monkeypatch.setattr(C.CycleThrough, "_fail_using", watched)
    monkeypatch.setattr(I.Interpreter, "run_episode", episode)
    monkeypatch.setattr(I.Interpreter, "_step", counting)
    plan = P.plan_of(checked.experiments["concurrent"], seed=0, trial=0, episodes=40)
    T.run_trial(checked, plan, make_plant("kinematic", checked.robot),
                params=run_params("kinematic", checked.robot), greedy_runs=False)
    assert counted, "no loss of a reference in 40 episodes: the test shows nothing"
    again = [(k, v) for k, v in counted.items() if any(b == a + 1 for a, b in zip(v, v[1:]))]
    assert not again, again[:3]
