"""MuJoCo's pinhole camera: projection, back-projection, stereo triangulation, image Jacobian.

A MuJoCo camera looks along its -z with y up; with K = [[f, 0, W/2], [0, f, H/2], [0, 0, 1]]
a point at (x, y, z) in the camera frame lands on pixel u = W/2 + f x / s, v = H/2 - f y / s
with depth s = -z (top-left origin, v down). This equals the ``camprojection`` sensor.

Points and poses are plain float tuples here (a camera pose is its position and its rotation
matrix, row-major, 9 floats): a percept is a few dozen flops, where numpy's per-call cost
would dominate the control tick.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

Vec = Sequence[float]


def to_camera(pos: Vec, mat: Vec, p: Vec) -> tuple[float, float, float]:
    """World point ``p`` in the frame of a camera at ``pos`` with rotation ``mat``: R^T (p - c)."""
    dx, dy, dz = p[0] - pos[0], p[1] - pos[1], p[2] - pos[2]
    return (mat[0] * dx + mat[3] * dy + mat[6] * dz,
            mat[1] * dx + mat[4] * dy + mat[7] * dz,
            mat[2] * dx + mat[5] * dy + mat[8] * dz)


def pixel(f: float, width: int, height: int, pc: Vec) -> tuple[float, float, float]:
    """(u, v, depth) of camera-frame point ``pc``; depth <= 0 means behind the camera."""
    s = -pc[2]
    if s <= 1e-9:
        return math.nan, math.nan, s
    return 0.5 * width + f * pc[0] / s, 0.5 * height - f * pc[1] / s, s


def inside(width: int, height: int, u: float, v: float) -> bool:
    return 0.0 <= u < width and 0.0 <= v < height


def ray(f: float, width: int, height: int, mat: Vec, u: float, v: float
        ) -> tuple[float, float, float]:
    """World direction (unit) of the ray from the camera centre through pixel (u, v)."""
    a, b = (u - 0.5 * width) / f, -(v - 0.5 * height) / f
    x = mat[0] * a + mat[1] * b - mat[2]
    y = mat[3] * a + mat[4] * b - mat[5]
    z = mat[6] * a + mat[7] * b - mat[8]
    n = math.sqrt(x * x + y * y + z * z)
    return x / n, y / n, z / n


def triangulate(o1: Vec, d1: Vec, o2: Vec, d2: Vec) -> tuple[float, float, float] | None:
    """Midpoint of the shortest segment between rays o + t d (unit d); None when parallel
    or when the rays meet behind a camera."""
    w = (o1[0] - o2[0], o1[1] - o2[1], o1[2] - o2[2])
    b = d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2]
    den = 1.0 - b * b
    if den < 1e-12:
        return None
    e1 = d1[0] * w[0] + d1[1] * w[1] + d1[2] * w[2]
    e2 = d2[0] * w[0] + d2[1] * w[1] + d2[2] * w[2]
    t1 = (b * e2 - e1) / den
    t2 = (e2 - b * e1) / den
    if t1 <= 0.0 or t2 <= 0.0:
        return None
    return (0.5 * (o1[0] + t1 * d1[0] + o2[0] + t2 * d2[0]),
            0.5 * (o1[1] + t1 * d1[1] + o2[1] + t2 * d2[1]),
            0.5 * (o1[2] + t1 * d1[2] + o2[2] + t2 * d2[2]))


def apparent_radius(f: float, pc: Vec, r: float) -> float:
    """Equal-area radius (px) of the image of a sphere of radius ``r`` centred at camera-frame
    ``pc``. Its silhouette is a cone of half-angle asin(r / D); off the optical axis, at angle
    t, the image is an ellipse with semi-axes f tan(a) / cos(t) and f tan(a) / cos(t)^2, so
    the equal-area radius is f tan(a) / cos(t)^1.5."""
    d2 = pc[0] * pc[0] + pc[1] * pc[1] + pc[2] * pc[2]
    tan_a = r / math.sqrt(max(d2 - r * r, 1e-12))
    cos_t = -pc[2] / math.sqrt(d2)
    return f * tan_a / cos_t ** 1.5


def sphere(f: float, width: int, height: int, pos: Vec, mat: Vec, p: Vec, r: float
           ) -> tuple[float, float, float, float]:
    """(u, v, depth, apparent radius) of the sphere of radius ``r`` centred at world ``p``:
    :func:`to_camera`, :func:`pixel` and :func:`apparent_radius` in one call, the very same
    operations (a percept projects two of them per control tick). Not in front of the camera
    (depth <= r): u, v and the radius are nan."""
    dx, dy, dz = p[0] - pos[0], p[1] - pos[1], p[2] - pos[2]
    x = mat[0] * dx + mat[3] * dy + mat[6] * dz
    y = mat[1] * dx + mat[4] * dy + mat[7] * dz
    z = mat[2] * dx + mat[5] * dy + mat[8] * dz
    s = -z
    if s <= r or s <= 1e-9:
        return math.nan, math.nan, s, math.nan
    d2 = x * x + y * y + z * z
    tan_a = r / math.sqrt(max(d2 - r * r, 1e-12))
    cos_t = -z / math.sqrt(d2)
    return 0.5 * width + f * x / s, 0.5 * height - f * y / s, s, f * tan_a / cos_t ** 1.5


def radius_from_image(f: float, width: int, height: int, u: float, v: float, r_px: float,
                      distance: float) -> float:
    """Invert :func:`apparent_radius`: the sphere radius seen as ``r_px`` at pixel (u, v) and
    ``distance`` from the camera."""
    du, dv = u - 0.5 * width, v - 0.5 * height
    cos_t = f / math.sqrt(f * f + du * du + dv * dv)
    tan_a = r_px * cos_t ** 1.5 / f
    return distance * tan_a / math.sqrt(1.0 + tan_a * tan_a)


def image_jacobian(f: float, pos: np.ndarray, mat: np.ndarray, p: np.ndarray,
                   jacp: np.ndarray, jacr: np.ndarray) -> np.ndarray:
    """d(u, v)/d joints (2 x k) for a world-fixed point ``p`` seen by a moving camera.

    ``mat`` (3x3) is the camera's rotation; ``jacp``/``jacr`` (3 x k) its centre's linear and
    angular velocity per joint. The camera-frame point moves as R^T ([p - c]x w - c_dot), and
    the pinhole maps that through du = f (dx / s + x dz / s^2), dv = -f (dy / s + y dz / s^2).
    """
    return image_jacobian_rows(f, pos, mat, p) @ np.vstack((jacr, jacp))


def image_jacobian_rows(f: float, pos: np.ndarray, mat: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The image Jacobian's factor M (2 x 6) with d(u, v)/d joints = M [jacr; jacp]: the hot
    path's form (the plant stacks both Jacobians in one buffer, so a tick makes one product).

    With P the pinhole's 2 x 3 derivative at the camera-frame point and A = P R^T, the rows
    are A_i [r]x = (A_i x r)^T on the angular part and -A_i on the linear one (r = p - c).
    Scalar arithmetic: a dozen 3-vectors in numpy cost more than the sums.
    """
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = mat.ravel().tolist()
    px, py, pz = p.tolist()
    cx, cy, cz = pos.tolist()
    rx, ry, rz = px - cx, py - cy, pz - cz
    x = m00 * rx + m10 * ry + m20 * rz
    y = m01 * rx + m11 * ry + m21 * rz
    s = -(m02 * rx + m12 * ry + m22 * rz)
    a, bx, by = f / s, f * x / (s * s), f * y / (s * s)
    a0x, a0y, a0z = a * m00 + bx * m02, a * m10 + bx * m12, a * m20 + bx * m22
    a1x, a1y, a1z = -a * m01 - by * m02, -a * m11 - by * m12, -a * m21 - by * m22
    return np.array([
        [a0y * rz - a0z * ry, a0z * rx - a0x * rz, a0x * ry - a0y * rx, -a0x, -a0y, -a0z],
        [a1y * rz - a1z * ry, a1z * rx - a1x * rz, a1x * ry - a1y * rx, -a1x, -a1y, -a1z]])