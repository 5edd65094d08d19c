"""What the kinematic Dexter perceives: x_sat, q_sat and the context features, honestly derived
from the two camera views (no ground truth behind the robot's back)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cbl.kinematic import KinematicPlant


@pytest.fixture(scope="module")
def plant(dexter):
    return KinematicPlant(dexter)


def visible(plant, scene, seeds=range(20)):
    for seed in seeds:
        plant.reset(scene, seed)
        if plant.signal("x_sat") is not None:
            return seed
    pytest.skip(f"{scene} is never in view at reset")


def test_before_anything_is_perceived(plant):
    """Nothing perceived is nothing known (as in the MuJoCo plant): no made-up object at the
    origin for psi's tree or the flat learner's state bits."""
    plant.reset(None, 0)
    ctx = plant.context()
    assert plant.signal("x_sat") is None and plant.signal("q_sat") is None
    assert all(ctx[k] is None for k in ("position", "velocity", "volume", "locale", "scale",
                                        "motion")), ctx


def test_an_object_out_of_view_at_the_start_is_unknown_until_seen():
    """small_hidden starts outside both views: its features are None, then the head finds it."""
    from pathlib import Path

    from cbl.lang.load import load_program
    from cbl.plants import run_params
    from cbl.runtime.interpreter import Interpreter

    checked = load_program(Path(__file__).parents[1] / "programs" / "saccade_track.cbl")
    plant = KinematicPlant(checked.robot)
    plant.reset("small_hidden", 3)
    assert plant.context()["position"] is None and plant.context()["locale"] is None
    interp = Interpreter(checked, plant, params=run_params("kinematic", checked.robot))
    ep = interp.run_episode("saccade_track", scene="small_hidden", seed=3)
    ctx = plant.context()
    assert ep.goal and ctx["locale"] == "left" and ctx["motion"] == "still"
    assert np.allclose(ctx["position"], plant.ball.position, atol=0.02)


@pytest.mark.parametrize("scene", ["small_front", "small_right", "large_center"])
def test_static_object_model(plant, scene):
    visible(plant, scene)
    ball = plant.ball
    ctx = plant.context()
    assert np.allclose(plant.signal("x_sat"), ball.position, atol=1e-9)
    assert np.allclose(ctx["position"], ball.position, atol=1e-9)
    assert np.allclose(ctx["velocity"], 0.0)
    assert math.isclose(ctx["volume"][0], 4 / 3 * math.pi * ball.radius ** 3, rel_tol=1e-6)
    assert ctx["locale"] == ("left" if ball.position[1] < 0 else "right")
    assert ctx["scale"] == ("large" if scene.startswith("large") else "small")
    assert ctx["motion"] == "still"


@pytest.mark.parametrize("scene,motion", [("small_left_moving_right", "right"),
                                          ("small_right_moving_left", "left")])
def test_a_moving_ball_is_seen_moving_from_the_first_tick(plant, scene, motion):
    visible(plant, scene)
    v = plant.ball.velocity.copy()
    ctx = plant.context()
    assert np.allclose(ctx["velocity"], v, atol=1e-9)
    assert ctx["motion"] == motion
    for _ in range(5):
        plant.step()
    assert np.allclose(plant.context()["velocity"], v, atol=1e-9)


def test_context_values_are_snapshots(plant):
    visible(plant, "small_left_moving_right")
    ctx = plant.context()
    before = ctx["position"].copy()
    assert not ctx["position"].flags.writeable
    plant.step()
    assert np.array_equal(ctx["position"], before)  # a kept value does not change under us
    assert not np.array_equal(plant.context()["position"], before)


def test_the_model_keeps_its_last_values_when_the_ball_leaves_the_view(plant):
    visible(plant, "small_front")
    for _ in range(80):  # look far to the right
        if plant.signal("x_sat") is not None:
            seen = plant.context()["position"].copy()
        plant.apply(plant.motor_indices("head"), np.array([0.05, 0.0]))
        plant.step()
    assert plant.signal("q_sat") is None and plant.signal("x_sat") is None
    assert np.array_equal(plant.context()["position"], seen)
    assert np.allclose(seen, plant.ball.position)


def test_pixel_noise_makes_estimates_noisy_but_close(dexter):
    noisy = KinematicPlant(dexter, pixel_noise=0.2)
    visible(noisy, "small_front")
    errors, motions = [], []
    for _ in range(50):
        noisy.step()
        errors.append(np.linalg.norm(noisy.signal("x_sat") - noisy.ball.position))
        motions.append(noisy.context()["motion"])
    assert 0 < np.mean(errors) < 0.02  # stereo depth amplifies pixel noise: ~cm at 0.1 m baseline
    assert max(errors) > 1e-4
    again = KinematicPlant(dexter, pixel_noise=0.2)
    visible(again, "small_front")
    for _ in range(50):
        again.step()
    assert np.array_equal(again.signal("x_sat"), noisy.signal("x_sat"))  # seeded
