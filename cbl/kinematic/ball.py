"""The scene's object: a ball drawn from a scene's ranges, held on a stick or free on the table.

A ball of radius up to ``held_radius`` is *held* (like the experimenter's stick in the paper's
Fig. 7, and the MuJoCo plant's kinematic holder): it moves at the scene's constant velocity
until the holder stops where the description says (|y| = ``stop_y`` on the side it moves
toward, read from the description's object table, see ``holder_stop``), and contact does not
move it. A larger ball is *free* on the table: it rolls in the table plane
(its centre's height stays) under the pushes of the hands, against a rolling resistance, with
the contact springs' damping acting on the relative velocity along each push axis:

    m dv/dt = sum_h (P_h - c_h (v - v_h) . a_h) a_h - b v

(P_h the push of hand h along its unit axis a_h toward the ball, c_h its contact damping, v_h
its palm velocity), integrated semi-implicitly (the damping terms implicit). One hand only
bumps the ball away. Two hands pressing from opposite sides (axes more than 120 degrees apart)
*squeeze* it: along the squeeze axis it settles within the tick where the two pushes balance
(one Newton step on P_a(x) = P_b(x) with the pushes' stiffnesses: the squeeze's own dynamics,
~10 Hz, are faster than the control loop), so it goes where the palms take it. Across the
axis the pads grip it by friction (coefficient GRIP, the MuJoCo ball's against the hands):
while the pushes' components there stay within GRIP times the squeeze, it moves with the
palms (two hands holding still hold it still, whether or not the arms push); beyond that it
slips and rolls as a free ball under those components (its velocity keeps only that part:
let go, it does not fly off along the old squeeze axis). One hand's push has no grip.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from cbl.robot import Robot, SceneDef


@dataclass
class Ball:
    position: np.ndarray  # (3,) centre, robot frame
    velocity: np.ndarray  # (3,)
    radius: float
    free: bool
    travel: float = math.inf  # seconds a held ball still moves before its holder stops


@dataclass(frozen=True)
class Push:
    """One hand's push on the free ball this tick: along the unit axis (ax, ay) in the table
    plane, ``force`` newtons (the push's part in the plane, P h with h the axis' horizontal
    part), ``stiffness`` S h^2 (N/m, S = -dP/dD: the planar push lost per metre the ball moves
    away in the plane), damping ``damping`` N s/m, the palm moving at (vx, vy) m/s."""

    ax: float
    ay: float
    force: float
    damping: float
    vx: float
    vy: float
    stiffness: float = 0.0


def draw_ball(scene: SceneDef, rng: np.random.Generator, held_radius: float,
              stop_y: Callable[[float], float | None] = lambda r: None) -> Ball:
    """Radius, then position, then velocity, each uniform in the scene's range, in that order
    (so another plant that draws the same way sees the same object for the same seed).
    ``stop_y(radius)``: where a moving holder stops (|y|), or None: it never does."""
    radius = float(rng.uniform(scene.radius.low[0], scene.radius.high[0]))
    position = np.asarray(rng.uniform(scene.position.low, scene.position.high), dtype=float)
    velocity = np.asarray(rng.uniform(scene.velocity.low, scene.velocity.high), dtype=float)
    ball = Ball(position, velocity, radius, radius > held_radius)
    stop = stop_y(radius)
    vy = float(velocity[1])
    if not ball.free and stop is not None and abs(vy) > 1e-12:
        ball.travel = max(0.0, (math.copysign(stop, vy) - float(position[1])) / vy)
        if ball.travel == 0.0:  # it starts where its holder stops
            velocity.fill(0.0)
    return ball


def holder_stop(robot: Robot) -> Callable[[float], float | None]:
    """``stop_y`` of the description's object (``[mujoco.objects.*]``: ``radius`` range,
    ``stop_y``) whose radius range holds a drawn radius: the one number of the MuJoCo tables
    this plant reads, so that both plants present the same scene."""
    objects = robot.plant.get("mujoco", {}).get("objects", {})
    table = []
    if isinstance(objects, dict):
        for o in objects.values():
            r, s = (o.get("radius"), o.get("stop_y")) if isinstance(o, dict) else (None, None)
            if isinstance(r, list) and len(r) == 2 and isinstance(s, (int, float)):
                table.append((float(r[0]), float(r[1]), float(s)))

    def stop_y(radius: float) -> float | None:
        for lo, hi, s in table:
            if lo <= radius <= hi:
                return s
        return None

    return stop_y


def step_ball(ball: Ball, pushes: list[Push], mass: float, rolling: float, dt: float) -> None:
    """Advance the ball one tick: a held ball at constant velocity, a free one as above."""
    v = ball.velocity
    if not ball.free:
        if ball.travel <= dt:
            ball.position += v * ball.travel
            ball.travel = 0.0
            v.fill(0.0)
        else:
            ball.position += v * dt
            ball.travel -= dt
        return
    squeeze = grasped(pushes)
    # (m + dt b) v' + dt sum c (v' . a) a = m v + dt sum (P + c v_h . a) a, in the table plane
    m = mass + dt * rolling
    a11, a12, a22 = m, 0.0, m
    bx, by = mass * float(v[0]), mass * float(v[1])
    for p in pushes:
        c = dt * p.damping
        a11 += c * p.ax * p.ax
        a12 += c * p.ax * p.ay
        a22 += c * p.ay * p.ay
        g = dt * (p.force + p.damping * (p.vx * p.ax + p.vy * p.ay))
        bx += g * p.ax
        by += g * p.ay
    det = a11 * a22 - a12 * a12
    vx = (a22 * bx - a12 * by) / det
    vy = (a11 * by - a12 * bx) / det
    if squeeze:
        vx, vy = _squeeze(ball, pushes[0], pushes[1], vx, vy)
    v[0], v[1], v[2] = vx, vy, 0.0
    ball.position[0] += vx * dt
    ball.position[1] += vy * dt


def grasped(pushes: list[Push]) -> bool:
    """Two pushes from opposite sides (axes more than 120 degrees apart): a squeeze."""
    if len(pushes) != 2:
        return False
    a, b = pushes
    return a.ax * b.ax + a.ay * b.ay <= -0.5


def _axis(a: Push, b: Push) -> tuple[float, float]:
    """The squeeze axis, from hand a toward hand b."""
    nx, ny = a.ax - b.ax, a.ay - b.ay
    n = math.hypot(nx, ny)
    return nx / n, ny / n


MAX_SETTLE = 0.01  # m per tick: the balance step is a linearisation, keep it small
GRIP = 0.7  # friction coefficient of the pads on the ball (the MuJoCo ball's, against the hands)


def _squeeze(ball: Ball, a: Push, b: Push, vx: float, vy: float) -> tuple[float, float]:
    """Settle the ball at the balance along the axis. Across it, friction grips: while the
    pushes' components across the axis stay within GRIP times the squeeze, the ball moves with
    the palms (held still when they are); beyond that it slips, and of the free dynamics'
    velocity (vx, vy) only the part across the axis remains."""
    nx, ny = _axis(a, b)
    s = a.stiffness + b.stiffness
    shift = (a.force - b.force) / s if s > 0.0 else 0.0
    shift = max(-MAX_SETTLE, min(MAX_SETTLE, shift))
    ball.position[0] += shift * nx
    ball.position[1] += shift * ny
    tx, ty = -ny, nx
    across_push = a.force * (a.ax * tx + a.ay * ty) + b.force * (b.ax * tx + b.ay * ty)
    if abs(across_push) <= GRIP * min(a.force, b.force):
        across = 0.5 * ((a.vx + b.vx) * tx + (a.vy + b.vy) * ty)
    else:
        across = vx * tx + vy * ty
    return across * tx, across * ty


def planar_axis(frm: np.ndarray, to: np.ndarray) -> tuple[float, float] | None:
    """The unit vector from ``frm`` toward ``to`` in the table plane, or None if they coincide."""
    dx, dy = float(to[0] - frm[0]), float(to[1] - frm[1])
    n = math.hypot(dx, dy)
    if n < 1e-9:
        return None
    return dx / n, dy / n
