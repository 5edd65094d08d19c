"""The scene's object: a ball drawn from a scene's ranges, held on a stick or free on the table.

A ball of radius up to ``held_radius`` is *held* (like the experimenter's stick in the paper's
Fig. 7, and the MuJoCo plant's kinematic holder): it moves at the scene's constant velocity
and contact does not move it. A larger ball is *free* on the table: it rolls in the table plane
(its centre's height stays) under the pushes of the hands, against a small rolling resistance,
with the contact springs' damping acting on the relative velocity along each push axis:

    m dv/dt = sum_h (P_h - c_h (v - v_h) . a_h) a_h - b v

(P_h the push of hand h along its unit axis a_h toward the ball, c_h its contact damping, v_h
its palm velocity), integrated semi-implicitly (the damping terms implicit), so one hand bumps
the ball away while two opposed hands squeeze it still.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cbl.robot import SceneDef


@dataclass
class Ball:
    position: np.ndarray  # (3,) centre, robot frame
    velocity: np.ndarray  # (3,)
    radius: float
    free: bool


@dataclass(frozen=True)
class Push:
    """One hand's push on the free ball this tick: along the unit axis (ax, ay) in the table
    plane, ``force`` newtons, damping ``damping`` N s/m, the hand moving at ``hand_speed``
    m/s along the axis."""

    ax: float
    ay: float
    force: float
    damping: float
    hand_speed: float


def draw_ball(scene: SceneDef, rng: np.random.Generator, held_radius: float) -> Ball:
    """Radius, then position, then velocity, each uniform in the scene's range, in that order
    (so another plant that draws the same way sees the same object for the same seed)."""
    radius = float(rng.uniform(scene.radius.low[0], scene.radius.high[0]))
    position = rng.uniform(scene.position.low, scene.position.high)
    velocity = rng.uniform(scene.velocity.low, scene.velocity.high)
    return Ball(np.asarray(position, dtype=float), np.asarray(velocity, dtype=float), radius,
                radius > held_radius)


def step_ball(ball: Ball, pushes: list[Push], mass: float, rolling: float, dt: float) -> None:
    """Advance the ball one tick: a held ball at constant velocity, a free one as above."""
    v = ball.velocity
    if not ball.free:
        ball.position += v * dt
        return
    # (m + dt b) v' + dt sum c (v' . a) a = m v + dt sum (P + c v_h) a, in the table plane
    m = mass + dt * rolling
    a11, a12, a22 = m, 0.0, m
    bx, by = mass * float(v[0]), mass * float(v[1])
    for p in pushes:
        c = dt * p.damping
        a11 += c * p.ax * p.ax
        a12 += c * p.ax * p.ay
        a22 += c * p.ay * p.ay
        g = dt * (p.force + p.damping * p.hand_speed)
        bx += g * p.ax
        by += g * p.ay
    det = a11 * a22 - a12 * a12
    vx = (a22 * bx - a12 * by) / det
    vy = (a11 * by - a12 * bx) / det
    v[0], v[1], v[2] = vx, vy, 0.0
    ball.position[0] += vx * dt
    ball.position[1] += vy * dt


def planar_axis(frm: np.ndarray, to: np.ndarray) -> tuple[float, float] | None:
    """The unit vector from ``frm`` toward ``to`` in the table plane, or None if they coincide."""
    dx, dy = float(to[0] - frm[0]), float(to[1] - frm[1])
    n = math.hypot(dx, dy)
    if n < 1e-9:
        return None
    return dx / n, dy / n
