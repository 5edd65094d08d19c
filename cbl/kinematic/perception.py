"""What the head's cameras make of the ball each tick, and the object model built from it.

Per frame: the ball's centre is projected into both cameras (``q_left``, ``q_right``; None when
out of that view), with optional Gaussian pixel noise; ``x_hat`` is triangulated from the two
pixel rays (None unless the ball is in both views); the apparent radius in the left image,
F tan(asin(r / distance)) pixels (plus noise), gives the radius estimate
r_hat = d_hat sin(atan(radius_px / F)) at the triangulated distance d_hat. Occlusion (by the
hands, say) is not modelled.

The object model (the context features F of the paper) is updated on every frame with
``x_hat``: ``position`` = x_hat, ``velocity`` = the finite difference of x_hat over the last
``window`` perceived frames, ``volume`` = 4/3 pi r_hat^3; ``locale`` is ``left`` when
position y < 0, ``scale`` is ``large`` when r_hat exceeds ``large_radius``, ``motion`` is
``left`` / ``right`` when velocity y is below / above -+``motion_threshold`` (left: toward -y),
else ``still``. When the ball leaves the views the model keeps its last values. A feature
not perceived yet is None, as in the MuJoCo plant's object model: position, volume, locale and
scale until the ball has been in both views, velocity and motion until it has been seen twice.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Mapping

import numpy as np

from cbl.kinematic.camera import HeadGeometry, HeadPose, project, ray, triangulate


class Perception:
    def __init__(self, head: HeadGeometry, window: int, large_radius: float,
                 motion_threshold: float):
        self.head = head
        self.window = window
        self.large_radius = large_radius
        self.motion_threshold = motion_threshold
        self.q_left: tuple[float, float] | None = None
        self.q_right: tuple[float, float] | None = None
        self.x_hat: tuple[float, float, float] | None = None
        self.r_hat = 0.0
        self._history: deque[tuple[float, tuple[float, float, float]]] = deque(maxlen=window + 1)
        self.velocity: tuple[float, float, float] | None = None
        self.seen = False
        self._context: dict[str, np.ndarray | str | None] | None = None

    def clear(self) -> None:
        self.q_left = self.q_right = self.x_hat = None
        self.r_hat = 0.0
        self._history.clear()
        self.velocity = None
        self.seen = False
        self._context = None

    def frame(self, pose: HeadPose, centre: tuple[float, float, float], radius: float,
              time: float, noise: np.ndarray | None) -> None:
        """One camera frame of a ball at ``centre``; ``noise``: 5 standard normal draws times
        the pixel noise (u, v left; u, v right; apparent radius), or None."""
        g = self.head
        ql = project(g, pose, pose.left, centre)
        qr = project(g, pose, pose.right, centre)
        if noise is not None:
            ql = _noisy(g, ql, noise[0], noise[1])
            qr = _noisy(g, qr, noise[2], noise[3])
        self.q_left, self.q_right = ql, qr
        if ql is None or qr is None:
            self.x_hat = None
            return
        x = triangulate(pose.left, ray(g, pose, *ql), pose.right, ray(g, pose, *qr))
        self.x_hat = x
        if x is None:
            return
        o = pose.left
        dist = math.dist(centre, o)
        F = g.focal
        rad_px = F * math.tan(math.asin(min(1.0, radius / dist))) if dist > radius else F
        if noise is not None:
            rad_px = max(0.0, rad_px + float(noise[4]))
        self.r_hat = math.dist(x, o) * math.sin(math.atan(rad_px / F))
        self._update_model(time, x)

    def repeat(self, time: float) -> None:
        """A frame identical to the last (nothing in view moved, no noise): record it again."""
        if self.x_hat is not None:
            self._update_model(time, self.x_hat)

    def _update_model(self, time: float, x: tuple[float, float, float]) -> None:
        h = self._history
        h.append((time, x))
        if len(h) >= 2:
            t0, x0 = h[0]
            dt = time - t0
            if dt > 0:
                self.velocity = ((x[0] - x0[0]) / dt, (x[1] - x0[1]) / dt, (x[2] - x0[2]) / dt)
        self.seen = True
        self._context = None

    def context(self) -> Mapping[str, np.ndarray | str | None]:
        """The object model as context features: fresh read-only arrays, rebuilt only when the
        model changed, so a caller may keep what it got; None where not perceived yet."""
        if self._context is None:
            self._context = self._build()
        return self._context

    def _build(self) -> dict[str, np.ndarray | str | None]:
        if not self.seen:
            return {"position": None, "velocity": None, "volume": None,
                    "locale": None, "scale": None, "motion": None}
        vel = self.velocity
        motion = None if vel is None else (
            "left" if vel[1] < -self.motion_threshold
            else "right" if vel[1] > self.motion_threshold else "still")
        pos, r = self._history[-1][1], self.r_hat
        return {
            "position": _frozen(pos),
            "velocity": None if vel is None else _frozen(vel),
            "volume": _frozen((4.0 / 3.0 * math.pi * r ** 3,)),
            "locale": "left" if pos[1] < 0.0 else "right",
            "scale": "large" if r > self.large_radius else "small",
            "motion": motion,
        }


def _noisy(g: HeadGeometry, q: tuple[float, float] | None, du: float, dv: float
           ) -> tuple[float, float] | None:
    if q is None:
        return None
    u, v = q[0] + du, q[1] + dv
    if 0.0 <= u < g.width and 0.0 <= v < g.height:
        return u, v
    return None


def _frozen(values: tuple[float, ...]) -> np.ndarray:
    a = np.array(values, dtype=float)
    a.setflags(write=False)
    return a
