"""The kinematic Dexter's object: drawn from a scene, held on a stick or free and pushed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cbl.kinematic.ball import Ball, Push, draw_ball, holder_stop, step_ball
from cbl.robot import Range, SceneDef

DT = 0.01


def scene(velocity=((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), radius=(0.03, 0.04)):
    return SceneDef("s", Range((radius[0],), (radius[1],)),
                    Range((0.4, -0.3, 0.8), (0.5, -0.2, 0.8)), Range(*velocity))


def test_draws_are_in_range_and_seeded():
    sc = scene(((0.0, 0.1, 0.0), (0.0, 0.2, 0.0)))
    a = draw_ball(sc, np.random.default_rng(3), 0.08)
    b = draw_ball(sc, np.random.default_rng(3), 0.08)
    assert a.radius == b.radius and np.array_equal(a.position, b.position)
    assert 0.03 <= a.radius <= 0.04 and 0.4 <= a.position[0] <= 0.5 and 0.1 <= a.velocity[1] <= 0.2
    assert not a.free
    # the documented draw order: radius, position, velocity
    rng = np.random.default_rng(3)
    assert a.radius == rng.uniform(0.03, 0.04)
    assert np.array_equal(a.position, rng.uniform(sc.position.low, sc.position.high))


def test_a_held_ball_moves_at_constant_velocity_until_its_holder_stops():
    ball = draw_ball(scene(((0.0, 0.5, 0.0), (0.0, 0.5, 0.0))), np.random.default_rng(0), 0.08,
                     lambda r: 0.35)
    y0 = float(ball.position[1])
    assert math.isclose(ball.travel, (0.35 - y0) / 0.5)
    for _ in range(10):
        step_ball(ball, [], 1.0, 1.0, DT)
    assert math.isclose(ball.position[1], y0 + 0.05)
    for _ in range(300):
        step_ball(ball, [], 1.0, 1.0, DT)
    assert math.isclose(ball.position[1], 0.35) and not ball.velocity.any()


def test_holder_stop_reads_the_description(dexter):
    stop = holder_stop(dexter)
    objects = dexter.plant.get("mujoco", {}).get("objects", {})
    small = [o for o in objects.values() if "stop_y" in o]
    if not small:
        pytest.skip("the description gives no holder stop")
    lo, hi = small[0]["radius"]
    assert stop((lo + hi) / 2) == small[0]["stop_y"]
    assert stop(10.0) is None


def free_ball():
    return Ball(np.array([0.5, 0.0, 0.75]), np.zeros(3), 0.13, True)


def test_one_push_sends_the_free_ball_away_and_it_rolls_to_a_stop():
    ball = free_ball()
    step_ball(ball, [Push(0.0, 1.0, 6.0, 3.0, 0.0, 0.0)], 0.5, 2.0, DT)
    assert ball.velocity[1] > 0
    for _ in range(500):
        step_ball(ball, [], 0.5, 2.0, DT)
    assert ball.position[1] > 0 and abs(ball.velocity[1]) < 1e-3


def test_opposed_pushes_squeeze_the_ball_to_their_balance():
    ball = free_ball()
    # equal pushes from both sides, the palms still: it stays
    step_ball(ball, [Push(0.0, 1.0, 6.0, 3.0, 0.0, 0.0, 1000.0),
                     Push(0.0, -1.0, 6.0, 3.0, 0.0, 0.0, 1000.0)], 0.5, 2.0, DT)
    assert np.allclose(ball.position, [0.5, 0.0, 0.75]) and not ball.velocity.any()
    # the stronger push moves it toward the weaker hand, to where the linearised pushes balance
    step_ball(ball, [Push(0.0, 1.0, 6.0, 3.0, 0.0, 0.0, 1000.0),
                     Push(0.0, -1.0, 4.0, 3.0, 0.0, 0.0, 1000.0)], 0.5, 2.0, DT)
    assert np.isclose(ball.position[1], 2.0 / 2000.0) and ball.position[0] == 0.5


def test_a_squeeze_grips_across_its_axis_within_friction_and_slips_beyond():
    ball = free_ball()
    # pushes 17 degrees off the axis: within the pads' friction cone (tan 17 deg < 0.7), held
    tilted = [Push(0.3, 0.954, 6.0, 3.0, 0.0, 0.0, 1000.0), Push(0.3, -0.954, 6.0, 3.0, 0.0, 0.0, 1000.0)]
    step_ball(ball, tilted, 0.5, 2.0, DT)
    assert not ball.velocity.any()
    # the palms carrying it together across the axis: it goes with them
    carried = [Push(0.0, 1.0, 6.0, 3.0, 0.1, 0.0, 1000.0), Push(0.0, -1.0, 6.0, 3.0, 0.1, 0.0, 1000.0)]
    step_ball(ball, carried, 0.5, 2.0, DT)
    assert np.allclose(ball.velocity, [0.1, 0.0, 0.0])
    # a strong push off the axis against a weak one: beyond the grip it slips forward
    ball = free_ball()
    slipping = [Push(0.3, 0.954, 6.0, 3.0, 0.0, 0.0, 1000.0), Push(0.0, -1.0, 1.0, 3.0, 0.0, 0.0, 1000.0)]
    step_ball(ball, slipping, 0.5, 2.0, DT)
    assert ball.velocity[0] > 0
    side = [Push(0.0, 1.0, 6.0, 3.0, 0.0, 0.0), Push(1.0, 0.0, 6.0, 3.0, 0.0, 0.0)]  # not opposed
    ball = free_ball()
    step_ball(ball, side, 0.5, 2.0, DT)
    assert ball.velocity[0] > 0 and ball.velocity[1] > 0
