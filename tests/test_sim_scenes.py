"""Scenes: seeded draws from the description's ranges, placed physically in MuJoCo."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cbl.sim
from cbl.sim.scenes import draw, position_at

SCENES = ["small_front", "small_hidden", "small_left", "small_right", "small_left_moving_right",
          "small_right_moving_left", "large_center"]


@pytest.fixture(scope="module")
def plant():
    return cbl.sim.load("dexter")


@pytest.mark.parametrize("scene", SCENES)
def test_draws_lie_in_the_ranges_and_pick_the_object_by_radius(plant, dexter, scene):
    sd = dexter.scenes[scene]
    for seed in range(20):
        pres = draw(sd, plant.b.objects, np.random.default_rng(seed))
        assert sd.radius.low[0] <= pres.radius <= sd.radius.high[0]
        assert all(lo <= v <= hi for lo, v, hi in zip(sd.velocity.low, pres.velocity, sd.velocity.high))
        ob = plant.b.objects[pres.object]
        assert ob.radius[0] <= pres.radius <= ob.radius[1]
        n = 2 if ob.rest_z is not None else 3  # a resting ball's height comes from its stand
        assert all(lo <= v <= hi for lo, v, hi in zip(sd.position.low[:n], pres.position[:n],
                                                      sd.position.high[:n]))
    assert pres.object == ("large_ball" if scene == "large_center" else "small_ball")


def test_reset_places_the_object_where_drawn(plant):
    for scene in SCENES:
        plant.reset(scene, 3)
        ob = plant.b.objects[plant.presentation.object]
        assert np.allclose(plant.b.signs * plant.data.xpos[ob.body], plant.presentation.position)
        assert plant.model.geom_size[ob.geom, 0] == pytest.approx(plant.presentation.radius)
        others = [o for o in plant.b.objects.values() if o is not ob]
        for o in others:  # parked out of the way
            assert np.linalg.norm(plant.data.xpos[o.body][:2]) > 2.0


def test_the_large_ball_rests_on_its_stand_against_its_backstop(plant):
    plant.reset("large_center", 5)
    ob = plant.b.objects["large_ball"]
    z0 = plant.data.xpos[ob.body][2]
    assert z0 == pytest.approx(ob.rest_z + plant.presentation.radius)
    for _ in range(100):
        plant.step()
    assert np.linalg.norm(plant.data.xpos[ob.body] - plant.b.signs * plant.presentation.position) < 2e-3
    stop = plant.data.mocap_pos[ob.backstop]
    assert stop[0] - ob.backstop_gap == pytest.approx(plant.data.xpos[ob.body][0] + plant.presentation.radius, abs=2e-3)


@pytest.mark.parametrize("scene, side", [("small_right_moving_left", -1), ("small_left_moving_right", 1)])
def test_a_moving_holder_carries_the_ball_across_and_stops(plant, scene, side):
    plant.reset(scene, 2)
    pres = plant.presentation
    stop_y = plant.b.objects["small_ball"].stop_y
    assert pres.stop_time == pytest.approx((side * stop_y - pres.position[1]) / pres.velocity[1])
    assert position_at(pres, 100.0)[1] == pytest.approx(side * stop_y)
    ticks = int(math.ceil((pres.stop_time + 0.5) / plant.control_dt))
    for _ in range(ticks):
        plant.step()
    ob = plant.b.objects["small_ball"]
    y = (plant.b.signs * plant.data.xpos[ob.body])[1]
    assert y == pytest.approx(side * stop_y, abs=0.01)


@pytest.mark.parametrize("scene, locale, scale, motion", [
    ("small_front", "left", "small", "still"),
    ("small_right", "right", "small", "still"),
    ("small_right_moving_left", "right", "small", "left"),
    ("large_center", None, "large", "still"),
])
def test_context_features_at_the_start(plant, scene, locale, scale, motion):
    for seed in range(4):
        plant.reset(scene, seed)
        c = plant.context()
        assert set(c) == set(plant.robot.features)
        assert c["scale"] == scale and c["motion"] == motion
        if locale is not None:
            assert c["locale"] == locale
        assert np.allclose(c["position"], plant.presentation.position, atol=0.01)
        assert np.allclose(c["velocity"], plant.presentation.velocity, atol=0.02)


def test_nothing_perceived_means_no_features(plant):
    plant.reset("small_hidden", 0)
    assert all(v is None for v in plant.context().values())
