"""Scripted reaches on the kinematic Dexter, scene by scene, in plain numpy (cbl.kinematic.scripted):
the right hand choice touches, the wrong ones do not, as in the paper's s.4.2."""

from __future__ import annotations

import numpy as np
import pytest

from cbl.kinematic import KinematicPlant
from cbl.kinematic.scripted import reach_step, reach_touch, touch_step, track_step

SEEDS = range(3)
# scene -> the arm that must succeed (the others must fail)
CORRECT = {
    "small_front": "arm_left",
    "small_left": "arm_left",
    "small_right": "arm_right",
    "small_right_moving_left": "arm_left",  # moving toward -y: the left hand meets it
    "small_left_moving_right": "arm_right",
    "large_center": "arm_both",
}
ARMS = ("arm_left", "arm_right", "arm_both")


@pytest.fixture(scope="module")
def plant(dexter):
    return KinematicPlant(dexter)


def test_left_reach_and_touch_gets_each_fingertip_to_two_newtons(plant):
    plant.reset("small_front", 0)
    out = reach_touch(plant, "arm_left", seconds=4.0)
    assert out.touched, out
    assert np.allclose(out.forces, 2.0, atol=0.25)
    for _ in range(50):  # and it holds
        reach_step(plant, "arm_left")
        touch_step(plant, "hand_left")
        plant.step()
    assert np.allclose(plant.signal("f_hand_left"), 2.0, atol=0.02)
    assert np.linalg.norm(plant.arm("left").cp - plant.ball.position) < 0.01


def look_at_the_ball(plant) -> None:
    """The head starts turned right (as Dexter's MJCF keyframe): sweep it left until the ball
    is in view, then centre it (what SACCADETRACK does, scripted)."""
    head = plant.motor_indices("head")
    for pan in np.linspace(0.6, -1.0, 17):
        if plant.signal("x_sat") is not None:
            break
        for _ in range(30):
            plant.apply(head, np.array([pan, 0.9]) - plant.signal("theta_head"))
            plant.step()
    for _ in range(100):
        track_step(plant)
        plant.step()
    assert plant.signal("x_sat") is not None


@pytest.mark.parametrize("scene", sorted(CORRECT))
def test_only_the_right_hand_choice_touches(plant, scene):
    for seed in SEEDS:
        for arm in ARMS:
            plant.reset(scene, seed)
            look_at_the_ball(plant)
            out = reach_touch(plant, arm, seconds=5.0)
            assert out.touched == (arm == CORRECT[scene]), (scene, seed, arm, out)


def test_one_hand_never_holds_the_large_ball_two_hands_do(plant):
    for seed in SEEDS:
        for arm in ("arm_left", "arm_right"):
            plant.reset("large_center", seed)
            start = plant.ball.position.copy()
            one = reach_touch(plant, arm, seconds=5.0)
            assert not one.touched and one.contact_ticks > 0  # it touched, and
            assert np.linalg.norm(plant.ball.position - start) > 0.03  # bumped the ball away
        plant.reset("large_center", seed)
        two = reach_touch(plant, "arm_both", seconds=5.0)
        assert two.touched and np.allclose(two.forces, 2.0, atol=0.25)
        # held between the palms (a grasp carries it with them: it may creep, not escape)
        assert plant.arm("left").cp[1] < plant.ball.position[1] < plant.arm("right").cp[1]
        assert np.linalg.norm(plant.ball.velocity) < 0.2


def test_head_loop_centres_the_target(plant):
    plant.reset("small_right", 0)
    for _ in range(150):
        e = track_step(plant)
        plant.step()
    assert e is not None and np.abs(e).max() < 0.5


def test_the_hidden_ball_is_out_of_view_until_the_head_turns_to_it(plant):
    for seed in range(20):
        plant.reset("small_hidden", seed)
        assert plant.signal("q_sat") is None and plant.signal("x_sat") is None, seed
    # a saccade toward the left finds it, tracking centres it, the left hand touches it
    head = plant.motor_indices("head")
    target = np.array([-0.5, 0.8])
    for _ in range(200):
        if plant.signal("q_sat") is not None:
            break
        plant.apply(head, 0.3 * (target - plant.q[head]))
        plant.step()
    for _ in range(100):
        track_step(plant)
        plant.step()
    assert plant.signal("x_sat") is not None
    assert reach_touch(plant, "arm_left", seconds=5.0).touched


def test_episodes_are_reproducible(plant):
    runs = []
    for _ in range(2):
        plant.reset("small_right_moving_left", 5)
        out = reach_touch(plant, "arm_left", seconds=5.0)
        runs.append((out, plant.q.copy(), plant.ball.position.copy()))
    assert runs[0][0] == runs[1][0]
    assert np.array_equal(runs[0][1], runs[1][1]) and np.array_equal(runs[0][2], runs[1][2])


def test_touch_still_succeeds_with_sensor_noise(dexter):
    # stereo depth amplifies pixel noise (~30 mm per px at 0.8 m with a 0.1 m baseline) and
    # the scripted reach follows x_sat unfiltered, so this is a small pixel noise
    noisy = KinematicPlant(dexter, pixel_noise=0.02, force_noise=0.02)
    noisy.reset("small_front", 0)
    assert reach_touch(noisy, "arm_left", seconds=5.0, tolerance=0.3).touched
