"""The pan/tilt head and its stereo pair of pinhole cameras: pose, projection, image Jacobian,
triangulation.

The head turns about a vertical pan axis through the neck point N, then about its own lateral
(tilt) axis through N: R = Rz(pan) Ry(tilt), so positive tilt looks down. Its frame has
forward ``f`` = R e_x, lateral ``l`` = R e_y and up ``u`` = R e_z. The cameras sit at
N + R (ahead, -+baseline/2, above) (left camera on the robot's left, -y), both looking along f.

Projection follows MuJoCo's camera model (a camera looks along its -z with y up, so its x axis,
image right, is -l): for a point p with r = p - o,

    u_px = cx - F (r . l) / (r . f),    v_px = cy - F (r . u) / (r . f),    F = (H/2) / tan(fovy/2)

pixels from the top-left corner, v down. A point is in view when r . f > ``near`` and
0 <= u_px < W, 0 <= v_px < H.

The image Jacobian d(u, v)/d(pan, tilt) is analytic: turning by d theta about an axis w through
N moves the camera frame by w x (.) and its origin by w x (o - N). Triangulation takes the
midpoint of the shortest segment between the two pixel rays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class HeadGeometry:
    neck: tuple[float, float, float]  # the pan/tilt pivot N (m)
    ahead: float  # cameras ahead of N along f (m)
    above: float  # cameras above N along u (m)
    baseline: float  # distance between the two cameras (m)
    width: int  # image size (pixels)
    height: int
    fovy: float  # vertical field of view (degrees)
    near: float  # nearest visible depth along f (m)

    @property
    def focal(self) -> float:
        return 0.5 * self.height / math.tan(math.radians(self.fovy) / 2.0)


Vec = tuple[float, float, float]


class HeadPose:
    """The head frame and camera origins for one (pan, tilt); plain floats."""

    __slots__ = ("f", "l", "u", "left", "right", "tilt_axis")

    def __init__(self, g: HeadGeometry, pan: float, tilt: float):
        cp, sp, ct, st = math.cos(pan), math.sin(pan), math.cos(tilt), math.sin(tilt)
        # R = Rz(pan) Ry(tilt): columns f, l, u
        self.f: Vec = (cp * ct, sp * ct, -st)
        self.l: Vec = (-sp, cp, 0.0)
        self.u: Vec = (cp * st, sp * st, ct)
        self.tilt_axis = self.l
        nx, ny, nz = g.neck
        h = 0.5 * g.baseline
        f, l, u = self.f, self.l, self.u
        bx = nx + g.ahead * f[0] + g.above * u[0]
        by = ny + g.ahead * f[1] + g.above * u[1]
        bz = nz + g.ahead * f[2] + g.above * u[2]
        self.left: Vec = (bx - h * l[0], by - h * l[1], bz - h * l[2])
        self.right: Vec = (bx + h * l[0], by + h * l[1], bz + h * l[2])


def project(g: HeadGeometry, pose: HeadPose, origin: Vec, p: Vec) -> tuple[float, float] | None:
    """Pixel coordinate of ``p`` in the camera at ``origin``, or None when out of view."""
    rx, ry, rz = p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]
    f, l, u = pose.f, pose.l, pose.u
    depth = rx * f[0] + ry * f[1] + rz * f[2]
    if depth <= g.near:
        return None
    F = g.focal
    px = 0.5 * g.width - F * (rx * l[0] + ry * l[1] + rz * l[2]) / depth
    py = 0.5 * g.height - F * (rx * u[0] + ry * u[1] + rz * u[2]) / depth
    if 0.0 <= px < g.width and 0.0 <= py < g.height:
        return px, py
    return None


def image_jacobian(g: HeadGeometry, pose: HeadPose, p: Vec) -> tuple[float, float, float, float]:
    """d(u, v)/d(pan, tilt) of ``p`` in the left camera, row-major (du/dpan, du/dtilt,
    dv/dpan, dv/dtilt)."""
    o, f, l, u = pose.left, pose.f, pose.l, pose.u
    N = g.neck
    r = (p[0] - o[0], p[1] - o[1], p[2] - o[2])
    arm = (o[0] - N[0], o[1] - N[1], o[2] - N[2])
    a, bl, bu = _dot(r, f), _dot(r, l), _dot(r, u)
    F = g.focal
    out = []
    for w in ((0.0, 0.0, 1.0), pose.tilt_axis):
        dr = _cross(w, arm)  # d o; d r = -d o
        da = -_dot(dr, f) + _dot(r, _cross(w, f))
        dbl = -_dot(dr, l) + _dot(r, _cross(w, l))
        dbu = -_dot(dr, u) + _dot(r, _cross(w, u))
        out.append((-F * (dbl * a - bl * da) / (a * a), -F * (dbu * a - bu * da) / (a * a)))
    (du_pan, dv_pan), (du_tilt, dv_tilt) = out
    return du_pan, du_tilt, dv_pan, dv_tilt


def ray(g: HeadGeometry, pose: HeadPose, px: float, py: float) -> Vec:
    """The (unnormalised) direction through pixel (px, py): f at unit depth."""
    F = g.focal
    a = (px - 0.5 * g.width) / F
    b = (py - 0.5 * g.height) / F
    f, l, u = pose.f, pose.l, pose.u
    return (f[0] - a * l[0] - b * u[0], f[1] - a * l[1] - b * u[1], f[2] - a * l[2] - b * u[2])


def triangulate(o1: Vec, d1: Vec, o2: Vec, d2: Vec) -> Vec | None:
    """Midpoint of the shortest segment between rays o1 + s d1 and o2 + t d2 (None if parallel)."""
    w = (o1[0] - o2[0], o1[1] - o2[1], o1[2] - o2[2])
    a, b, c = _dot(d1, d1), _dot(d1, d2), _dot(d2, d2)
    d, e = _dot(d1, w), _dot(d2, w)
    den = a * c - b * b
    if den <= 1e-12 * a * c:
        return None
    s = (b * e - c * d) / den
    t = (a * e - b * d) / den
    return (0.5 * (o1[0] + s * d1[0] + o2[0] + t * d2[0]),
            0.5 * (o1[1] + s * d1[1] + o2[1] + t * d2[1]),
            0.5 * (o1[2] + s * d1[2] + o2[2] + t * d2[2]))


def _dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
