"""The paper's programs on the MuJoCo Dexter through the interpreter and the real controllers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cbl.lang.load import load_program
from cbl.plants import run_params
from cbl.runtime.interpreter import Interpreter
from cbl.runtime.observer import Observer

pytest.importorskip("mujoco")
PROGRAMS = Path(__file__).resolve().parents[1] / "programs"


@pytest.fixture(scope="module")
def by_hand():
    return load_program(PROGRAMS / "reach_touch_by_hand.cbl")


@pytest.fixture(scope="module")
def plant(by_hand):
    from cbl.sim import load

    return load(by_hand.robot)


class Forces(Observer):
    """The touching hand's fingertip forces over the last ticks of the episode (the first of
    ``sensors`` in contact)."""

    tick_every = 1

    def __init__(self, plant, sensors=("f_hand_left", "f_hand_right", "f_hand_both")):
        self.plant, self.sensors, self.last = plant, sensors, []

    def on_episode_start(self, *a):
        self.last = []

    def on_tick(self, view):
        for hand in self.sensors:
            f = self.plant.signal(hand)
            if f is not None:
                self.last = (self.last + [(hand, np.array(f))])[-10:]
                return


def run(checked, plant, program, scene, seed, sensors=("f_hand_left", "f_hand_right", "f_hand_both"),
        **params):
    forces = Forces(plant, sensors)
    interp = Interpreter(checked, plant, observers=[forces],
                         params=run_params("mujoco", checked.robot, **params))
    ep = interp.run_episode(program, scene=scene, seed=seed)
    return ep, forces


@pytest.mark.parametrize("scene,hand", [("small_front", "f_hand_left"), ("small_left", "f_hand_left"),
                                        ("small_right", "f_hand_right")])
def test_reach_touch_by_hand_touches_with_the_right_hand_at_2_newtons(by_hand, plant, scene, hand):
    ok = 0
    for seed in range(3):
        ep, forces = run(by_hand, plant, "reach_touch_by_hand", scene, seed)
        if ep.goal and forces.last and forces.last[-1][0] == hand:
            ok += bool(np.all(np.abs(forces.last[-1][1] - 2.0) < 0.5))
    assert ok >= 2, (scene, ok)


def test_the_trace_follows_fig4(by_hand, plant):
    ep, _ = run(by_hand, plant, "reach_touch_by_hand", "small_front", 1)
    states = [t.state for t in ep.top_transitions] + [ep.top_transitions[-1].next_state]
    assert states[0] == ("X", "X", "X") and states[1] == ("X", "0", "-")
    assert ("X", "0", "0") in states and states[-1][2] == "1"


def test_hidden_object_is_found_by_saccade_track(by_hand, plant):
    ep, forces = run(by_hand, plant, "reach_touch_by_hand", "small_hidden", 1)
    top = ep.top_transitions
    assert top[0].next_state == ("X", "-", "-")  # not in view at first
    assert "saccade_track" in [t.action_text for t in top]
    assert ep.goal and np.all(np.abs(forces.last[-1][1] - 2.0) < 0.5)


def test_saccade_track_centres_the_target(by_hand, plant):
    ep, _ = run(by_hand, plant, "saccade_track", "small_hidden", 2)
    assert ep.goal
    q = plant.signal("q_sat")
    centre = plant.named_reference("center", "q_sat")
    assert q is not None and np.linalg.norm(q - centre) < 5.0  # pixels


def test_touch_under_reach_keeps_reach_rate(plant):
    """touch <| reach: the reach's phi falls as fast as with the reach alone."""
    src = """robot dexter
potential reach : x -> theta = quadratic()
potential touch : f -> theta = quadratic(reference = 2.0)
program alone { actions { reach(x_sat, arm_left) } state (reach) policy { (_) => reach } goal (1) limit 10 }
program under { actions { touch(f_hand_left, hand_left) <| reach(x_sat, arm_left) } state (reach, touch)
    policy { (_, _) => touch(f_hand_left, hand_left) <| reach(x_sat, arm_left) } goal (1, _) limit 10 }
"""
    from cbl.lang.load import check_text

    checked = check_text(src, "<test>", base_dir=PROGRAMS)

    class Phi(Observer):
        tick_every = 1

        def __init__(self):
            self.phi = []

        def on_tick(self, v):
            self.phi.append(next(p.phi for p in v.primitives if p.potential == "reach"))

    def ticks_to_half(program):
        o = Phi()
        Interpreter(checked, plant, observers=[o], params=run_params("mujoco", checked.robot)) \
            .run_episode(program, scene="small_front", seed=4)
        phi = np.array(o.phi)
        phi = phi[np.isfinite(phi)]
        assert phi.size > 10, program
        return int(np.argmax(phi < 0.5 * phi[0]))

    alone, under = ticks_to_half("alone"), ticks_to_half("under")
    assert alone > 0 and abs(alone - under) <= max(3, 0.1 * alone), (alone, under)


def test_a_controller_picked_again_runs_on_as_if_never_interrupted(plant):
    """The policy re-picks touch <| reach at each change of the reach's predicate: the touch
    keeps running, and its convergence estimate with it, so the episode is the very one where
    the state shows the touch alone and nothing interrupts it."""
    from cbl.lang.load import check_text

    act = "touch(f_hand_left, hand_left) <| reach(x_sat, arm_left)"
    checked = check_text(f"""robot dexter
potential reach : x -> theta = quadratic()
potential touch : f -> theta = quadratic(reference = 2.0)
program watched {{ actions {{ {act} }} state (reach, touch) policy {{ (_, _) => {act} }} goal (_, 1) limit 50 }}
program alone {{ actions {{ {act} }} state (touch) policy {{ (_) => {act} }} goal (1) limit 50 }}
""", "<test>", base_dir=PROGRAMS)
    for seed in range(4):
        ticks = {}
        for program in ("watched", "alone"):
            ep, _ = run(checked, plant, program, "small_front", seed)
            assert ep.goal, (program, seed)
            ticks[program] = (len(ep.top_transitions), sum(t.ticks for t in ep.top_transitions))
        assert ticks["watched"][0] > ticks["alone"][0], seed  # the reach's changes were decisions
        assert ticks["watched"][1] == ticks["alone"][1], (seed, ticks)


HANDS = {"left": ("f_hand_left", "hand_left", "arm_left"), "right": ("f_hand_right", "hand_right", "arm_right"),
         "both": ("f_hand_both", "hand_both", "arm_both")}


@pytest.fixture(scope="module")
def fixed_hands():
    """touch <| reach with one fixed binding per program: the large ball's physics, per hand."""
    from cbl.lang.load import check_text

    src = ["robot dexter", "potential reach : x -> theta = quadratic()",
           "potential touch : f -> theta = quadratic(reference = 2.0)"]
    for name, (f, h, a) in HANDS.items():
        act = f"touch({f}, {h}) <| reach(x_sat, {a})"
        src.append(f"program {name} {{ actions {{ {act} }} state (reach, touch) "
                   f"policy {{ (_, _) => {act} }} goal (_, 1) limit 20 }}")
    return check_text("\n".join(src) + "\n", "<large>", base_dir=PROGRAMS)


def ball_moved(plant) -> float:
    ob = plant.b.objects["large_ball"]
    return float(np.linalg.norm(plant.b.signs * plant.data.xpos[ob.body] - plant.presentation.position))


def test_two_hands_touch_the_large_ball_at_2_newtons_on_every_fingertip(fixed_hands, plant):
    ok = 0
    for seed in range(3):
        ep, forces = run(fixed_hands, plant, "both", "large_center", seed, sensors=("f_hand_both",))
        assert plant.context()["scale"] == "large"
        states = [t.next_state for t in ep.top_transitions]
        assert states[0] == ("0", "-")  # reaching, no contact yet (Fig. 4)
        if ep.goal and forces.last:
            f = forces.last[-1][1]
            assert f.size == 6 and ball_moved(plant) < 0.05, (seed, f)  # two hands keep it
            ok += bool(np.all(np.abs(f - 2.0) < 0.5))
    assert ok >= 2, ok


@pytest.mark.parametrize("hand", ["left", "right"])
def test_one_hand_cannot_hold_the_large_ball(fixed_hands, plant, hand):
    """The ball leaves a single hand (off its stand, off the table): no goal, and the plant
    ends the episode saying so (no experimenter puts it back here: restores = 0)."""
    for seed in range(3):
        ep, _ = run(fixed_hands, plant, hand, "large_center", seed, sensors=(HANDS[hand][0],),
                    restores=0)
        assert not ep.goal and ball_moved(plant) > 0.2, (hand, seed)
        assert "large_ball fell out of play" in ep.message, (hand, seed, ep.message)
        assert ep.restores == ()


def test_cycle_through_finds_both_hands_for_the_large_ball_when_it_is_put_back(by_hand, plant):
    """The paper's cycle-through within one episode: reach_touch_by_hand's first binding (left)
    pushes the large ball off the table, the experimenter puts it back (the description's
    restores = 2), the right hand fails the same way, and both hands touch it."""
    assert run_params("mujoco", by_hand.robot).restores == 2
    for seed in range(3):
        ep, _ = run(by_hand, plant, "reach_touch_by_hand", "large_center", seed)
        hands = [dict(t.binding).get("f_hand_left", dict(t.binding).get("f_hand_right",
                 dict(t.binding).get("f_hand_both"))) for t in ep.top_transitions]
        tried = list(dict.fromkeys(h for h in hands if h))
        assert ep.goal and tried == ["hand_left", "hand_right", "hand_both"], (seed, tried)
        assert len(ep.restores) == 2 and all("large_ball fell out of play" in r for r in ep.restores)
        assert ball_moved(plant) < 0.05 and ep.message == ""
        times = [t.time for t in ep.top_transitions]
        assert times == sorted(times) and times[-1] > 3.0  # one clock across the restores


@pytest.fixture(scope="module")
def psi(by_hand):
    """A procedural policy taught the paper's rule (Fig. 8) by cycle-through on synthetic
    contexts of Dexter's scenes, used (not trained) on the MuJoCo robot."""
    from cbl.lang.checked import ControllerAction
    from cbl.learn.binder import ProceduralBinder
    from cbl.learn.procedural import ProceduralPolicy
    from cbl.learn.synthetic import train_by_cycling

    rng = np.random.default_rng(0)
    action = next(a for a in by_hand.programs["reach_touch_by_hand"].actions
                  if isinstance(a, ControllerAction) and len(a.primitives) == 2)
    p = ProceduralPolicy(("position", "velocity", "volume"), by_hand.robot, rng)
    p.choices(action.text, action)
    train_by_cycling(p, action.text, by_hand.robot, 150, rng)
    return ProceduralBinder(p, learning=False)


def test_psi_binds_both_hands_to_the_large_ball_and_they_keep_it(by_hand, plant, psi):
    """With psi, reach_touch_by_hand binds both arms and hands to the perceived large ball at the
    first try (no one-handed attempt pushes it away first) and touches it at 2 N."""
    ok = 0
    for seed in range(3):
        forces = Forces(plant, ("f_hand_both",))
        interp = Interpreter(by_hand, plant, binder=psi, observers=[forces],
                             params=run_params("mujoco", by_hand.robot))
        ep = interp.run_episode("reach_touch_by_hand", scene="large_center", seed=seed)
        used = {e for t in ep.top_transitions if t.binding for _, e in t.binding}
        assert used == {"arm_both", "hand_both"}, (seed, used)
        if ep.goal and forces.last and ball_moved(plant) < 0.05:
            ok += bool(np.all(np.abs(forces.last[-1][1] - 2.0) < 0.5))
    assert ok >= 2, ok


@pytest.mark.parametrize("seed", [1, 4])
def test_a_palm_stalled_on_the_ball_is_not_a_converged_reach(by_hand, plant, seed):
    """Fig. 4's policy on the small ball in front: (X, 0, -), (X, 0, 0), (X, 1, 0), (X, 1, 1).
    The palm stalls on the ball as the fingers close and then slides further in; with the
    interpreter's default vote filter (7 votes to converge, 5 to move again) the reach was
    converged on the stall and moving on the slide, two transitions more. Dexter's filter in
    MuJoCo (robot.toml, ``[mujoco.control.predicate]``) waits the stall out."""
    def states(**params):
        ep, _ = run(by_hand, plant, "reach_touch_by_hand", "small_front", seed, **params)
        assert ep.result.outcome == "goal"
        return ["".join(t.next_state) for t in ep.result.transitions if t.depth == 0]

    assert states() == ["X0-", "X00", "X10", "X11"]
    assert states(predicate={}) == ["X0-", "X00", "X10", "X00", "X10", "X11"]
