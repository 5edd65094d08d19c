"""MuJoCo's pinhole camera: projection, back-projection, stereo triangulation, image Jacobian.

A MuJoCo camera looks along its -z with y up; with K = [[f, 0, W/2], [0, f, H/2], [0, 0, 1]]
a point at (x, y, z) in the camera frame lands on pixel u = W/2 + f x / s, v = H/2 - f y / s
with depth s = -z (top-left origin, v down). This equals the ``camprojection`` sensor.
"""

from __future__ import annotations

import math

import numpy as np


def to_camera(pos: np.ndarray, mat: np.ndarray, p: np.ndarray) -> np.ndarray:
    """World point ``p`` in the frame of a camera at ``pos`` with rotation ``mat`` (3x3)."""
    return mat.T @ (p - pos)


def pixel(f: float, width: int, height: int, pc: np.ndarray) -> tuple[float, float, float]:
    """(u, v, depth) of camera-frame point ``pc``; depth <= 0 means behind the camera."""
    s = -pc[2]
    if s <= 1e-9:
        return math.nan, math.nan, s
    return 0.5 * width + f * pc[0] / s, 0.5 * height - f * pc[1] / s, s


def inside(width: int, height: int, u: float, v: float) -> bool:
    return 0.0 <= u < width and 0.0 <= v < height


def ray(f: float, width: int, height: int, pos: np.ndarray, mat: np.ndarray,
        u: float, v: float) -> np.ndarray:
    """World direction (unit) of the ray from the camera centre through pixel (u, v)."""
    dc = np.array([(u - 0.5 * width) / f, -(v - 0.5 * height) / f, -1.0])
    dw = mat @ dc
    return dw / math.sqrt(dw @ dw)


def triangulate(o1: np.ndarray, d1: np.ndarray, o2: np.ndarray, d2: np.ndarray) -> np.ndarray | None:
    """Midpoint of the shortest segment between rays o + t d (unit d); None when parallel."""
    w = o1 - o2
    b = d1 @ d2
    den = 1.0 - b * b
    if den < 1e-12:
        return None
    e1, e2 = d1 @ w, d2 @ w
    t1 = (b * e2 - e1) / den
    t2 = (e2 - b * e1) / den
    if t1 <= 0.0 or t2 <= 0.0:
        return None
    return 0.5 * (o1 + t1 * d1 + o2 + t2 * d2)


def apparent_radius(f: float, pc: np.ndarray, r: float) -> float:
    """Image radius (px) of a sphere of radius ``r`` centred at camera-frame ``pc``: the
    half-angle of its silhouette cone, asin(r / D), through the focal length."""
    d2 = float(pc @ pc)
    return f * r / math.sqrt(max(d2 - r * r, 1e-12))


def radius_from_image(f: float, r_px: float, distance: float) -> float:
    """Invert :func:`apparent_radius`: the sphere radius seen as ``r_px`` at ``distance``."""
    return r_px * distance / math.sqrt(f * f + r_px * r_px)


def image_jacobian(f: float, pos: np.ndarray, mat: np.ndarray, p: np.ndarray,
                   jacp: np.ndarray, jacr: np.ndarray) -> np.ndarray:
    """d(u, v)/d joints for a world-fixed point ``p`` seen by a moving camera.

    ``jacp``/``jacr`` (3 x k): the camera centre's linear and angular velocity per joint.
    The camera-frame point moves as R^T ([p - c]x w - c_dot); the pinhole maps that through
    du = f (dx / s + x ds / s^2)... with s = -z.
    """
    pc = mat.T @ (p - pos)
    x, y, z = pc
    s = -z
    r = p - pos
    skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    dpc = mat.T @ (skew @ jacr - jacp)
    proj = np.array([[f / s, 0.0, f * x / (s * s)], [0.0, -f / s, -f * y / (s * s)]])
    return proj @ dpc
