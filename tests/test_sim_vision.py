"""Stereo vision of the saturated target: where it is, when it is seen, how big it looks."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import cbl.sim
from cbl.sim.scenes import Presentation, place

# the scenes whose object the head sees from its initial pose (it starts turned to the right)
SEEN = ["small_front", "small_right", "small_right_moving_left", "large_center"]


@pytest.fixture(scope="module")
def plant():
    return cbl.sim.load("dexter")


def _true_position(plant) -> np.ndarray:
    ob = plant.b.objects[plant.presentation.object]
    return plant.b.signs * plant.data.xpos[ob.body]


@pytest.mark.parametrize("scene", SEEN)
def test_x_sat_is_within_a_centimetre_of_the_object(plant, scene):
    for seed in range(3):
        plant.reset(scene, seed)
        x = plant.signal("x_sat")
        assert x is not None, f"{scene} seed {seed}: not seen at the start"
        assert np.linalg.norm(x - _true_position(plant)) < 0.01
        assert np.allclose(x, plant.presentation.position, atol=0.01)  # the robot frame


def test_q_sat_is_the_left_cameras_camprojection(plant):
    plant.reset("small_front", 1)
    mujoco.mj_forward(plant.model, plant.data)
    plant.step()  # a fresh tick: the percept is of this state
    mujoco.mj_forward(plant.model, plant.data)
    plant.refresh()  # the forward above moved nothing, but read the senses anew
    q = plant.signal("q_sat")
    assert np.allclose(q, plant.data.sensor("small_ball_left").data, atol=1e-6)


def test_the_hidden_ball_is_not_seen_until_the_head_turns(plant):
    for seed in range(5):
        plant.reset("small_hidden", seed)
        assert plant.signal("x_sat") is None and plant.signal("q_sat") is None
    head = plant.motor_indices("head")
    seen = None
    for k in range(200):
        plant.apply(head, np.array([0.012, 0.0]))  # pan toward the robot's left
        plant.step()
        if plant.signal("x_sat") is not None:
            seen = k
            break
    assert seen is not None
    assert np.linalg.norm(plant.signal("x_sat") - _true_position(plant)) < 0.01


def test_no_object_no_signal(plant):
    plant.reset(None, 0)
    assert plant.signal("x_sat") is None and plant.signal("q_sat") is None
    assert plant.signal_jacobian("q_sat", "head") is None


def test_an_object_behind_the_head_is_not_seen(plant):
    plant.reset(None, 0)
    _present(plant, (-0.5, 0.0, 1.5))
    assert plant.signal("x_sat") is None and plant.signal("q_sat") is None


def test_an_object_hidden_behind_the_hand_is_not_seen(plant):
    """Put the ball right behind the left palm on the line of sight of both cameras."""
    plant.reset(None, 0)
    d = plant.data
    cp = d.site_xpos[plant.b.effectors["arm_left"].sites[0]].copy()
    eyes = 0.5 * (d.cam_xpos[plant.b.vision.cameras[0].id] + d.cam_xpos[plant.b.vision.cameras[1].id])
    palm = d.xpos[plant.model.body("left_palm").id]
    behind = palm + 0.08 * (palm - eyes) / np.linalg.norm(palm - eyes)
    _present(plant, plant.b.signs * behind, radius=0.02)
    assert plant.signal("x_sat") is None
    _present(plant, plant.b.signs * (cp + np.array([0.25, 0.0, 0.0])), radius=0.03)
    assert plant.signal("x_sat") is not None  # the same ball in the open is seen
    del d


def test_the_perceived_volume_tells_small_from_large(plant):
    for scene, lo, hi in (("small_front", 0.03, 0.04), ("large_center", 0.12, 0.15)):
        for seed in range(3):
            plant.reset(scene, seed)
            c = plant.context()
            r = (3 * float(c["volume"][0]) / (4 * math.pi)) ** (1 / 3)
            assert r == pytest.approx(plant.presentation.radius, rel=0.02)
            assert lo <= plant.presentation.radius <= hi
            assert c["scale"] == ("small" if scene.startswith("small") else "large")


def test_pixel_noise_blurs_the_percept_reproducibly(dexter, tmp_path):
    import shutil

    from cbl.robot import load_robot

    d = tmp_path / "dexter"
    shutil.copytree(dexter.path, d)
    toml = d / "robot.toml"
    toml.write_text(toml.read_text().replace("pixel_noise = 0.0", "pixel_noise = 0.5"))
    noisy = cbl.sim.load(load_robot(d), seed=3)
    xs = []
    for _ in range(2):
        noisy.reset("small_front", 1)
        xs.append(noisy.signal("x_sat").copy())
    assert np.array_equal(xs[0], xs[1])
    err = np.linalg.norm(xs[0] - _true_position(noisy))
    assert 0 < err < 0.03


def _present(plant, position, radius=0.035):
    plant.presentation = Presentation("probe", "small_ball", radius, tuple(map(float, position)),
                                      (0.0, 0.0, 0.0), 0.0)
    place(plant.model, plant.data, plant.b.objects, plant.presentation, plant.b.signs)
    mujoco.mj_forward(plant.model, plant.data)
    plant.refresh()


def test_the_cameras_see_at_their_frame_rate_and_the_object_model_at_the_frames_times(plant):
    """30 frames per simulated second whatever the control rate: between frames x_sat is the
    last frame's (the ball moves on), and the object model holds one percept per frame, taken
    when the frame was."""
    plant.reset("small_left_moving_right", 2)
    frames, last, lag = 0, plant.signal("x_sat").copy(), []
    for _ in range(100):  # one second at 100 Hz
        plant.step()
        x = plant.signal("x_sat")
        if not np.array_equal(x, last):
            frames += 1
            last = x.copy()
            lag.append(0.0)
        else:  # a held frame: the ball has moved on since
            lag.append(float(np.linalg.norm(x - _true_position(plant))))
    assert frames == 30
    assert max(lag) > 0.005  # the ball moves ~0.5 m/s: a held frame is centimetres behind
    om = plant.object_model
    n = min(om._n, len(om._t))
    times = np.sort(om._t[:n])
    gaps = np.diff(times[times >= 0.0])
    assert np.all((gaps > 0.029) & (gaps < 0.041))  # one per frame, 30 or 40 ms apart


@pytest.mark.parametrize("key, good, bad, why", [
    ("frame_hz", "30.0", "0.0", "must be positive"),
    ("frame_hz", "30.0", "nan", "must be a number"),
    ("frame_hz", "30.0", '"fast"', "must be a number"),
    ("frame_hz", "30.0", "inf", "must be a finite number, not inf"),
    ("pixel_noise", "0.0", "-0.5", "must be 0 or more, not -0.5"),
    ("pixel_noise", "0.0", "inf", "must be a finite number"),
])
def test_a_bad_vision_number_is_one_clear_error(dexter, tmp_path, key, good, bad, why):
    import shutil

    from cbl.errors import CblError
    from cbl.robot import load_robot

    d = tmp_path / "dexter"
    shutil.copytree(dexter.path, d)
    toml = d / "robot.toml"
    text = toml.read_text()
    assert f"{key} = {good} " in text
    toml.write_text(text.replace(f"{key} = {good} ", f"{key} = {bad} "))
    with pytest.raises(CblError, match=f"mujoco.vision.{key}'?: {why}"):
        cbl.sim.load(load_robot(d))
