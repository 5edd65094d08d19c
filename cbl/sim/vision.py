"""What the head's cameras make of the saturated target: blobs, and a stereo percept.

A :class:`Blob` is what one camera reports of the target: its image position and apparent
radius, or nothing when the target is outside the image, behind the camera or hidden. Blobs
come from the geometry through the camera model (:func:`geometric_blobs`, the default) or from
rendered, segmented images (``cbl.sim.render``). :func:`percept` then works from the blobs
alone: triangulation for the position, the apparent size and that depth for the radius.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np

from cbl.sim import camera as cam
from cbl.sim.binding import Camera, Vision
from cbl.sim.objects import ObjectBinding


class Blob(NamedTuple):
    u: float
    v: float
    r_px: float  # apparent radius (pixels)


class Percept(NamedTuple):
    """The target as the robot perceives it (world frame); ``x`` None unless seen twice."""

    left: Blob | None
    right: Blob | None
    x: np.ndarray | None
    radius: float  # nan unless triangulated

    @property
    def volume(self) -> float:
        return 4.0 / 3.0 * math.pi * self.radius ** 3


Pose = tuple[list[float], list[float]]  # a camera's position and rotation (row-major), as floats


def geometric_blobs(m: mujoco.MjModel, d: mujoco.MjData, vision: Vision, obj: ObjectBinding,
                    rng: np.random.Generator | None, poses: tuple[Pose, Pose] | None = None
                    ) -> tuple[Blob | None, Blob | None]:
    """Each camera's blob of ``obj`` by projecting its centre and silhouette (``poses``: the
    cameras' :func:`camera_poses` now, if the caller has them)."""
    p = d.xpos[obj.body]
    pl = p.tolist()
    r = float(m.geom_size[obj.geom, 0])
    left, right = vision.cameras
    poses = poses or camera_poses(d, vision)
    return (_blob(m, d, vision, left, poses[0], obj, p, pl, r, rng),
            _blob(m, d, vision, right, poses[1], obj, p, pl, r, rng))


def camera_poses(d: mujoco.MjData, vision: Vision) -> tuple[Pose, Pose]:
    """The stereo pair's positions and rotations now, as floats."""
    pos, mat = d.cam_xpos.tolist(), d.cam_xmat.tolist()
    left, right = vision.cameras
    return (pos[left.id], mat[left.id]), (pos[right.id], mat[right.id])


def _blob(m: mujoco.MjModel, d: mujoco.MjData, vision: Vision, c: Camera, pose: Pose,
          obj: ObjectBinding, p: np.ndarray, pl: list[float], r: float,
          rng: np.random.Generator | None) -> Blob | None:
    pc = cam.to_camera(pose[0], pose[1], pl)
    u, v, s = cam.pixel(c.f, c.width, c.height, pc)
    if s <= r:
        return None
    if rng is not None and vision.pixel_noise > 0.0:
        u, v = u + rng.normal(0.0, vision.pixel_noise), v + rng.normal(0.0, vision.pixel_noise)
    if not cam.inside(c.width, c.height, u, v):
        return None
    if vision.occlusion and _hidden(m, d, d.cam_xpos[c.id], p, obj):
        return None
    return Blob(u, v, cam.apparent_radius(c.f, pc, r))


_geomid = np.zeros(1, dtype=np.int32)
RIM = 0.7  # the silhouette points tested for occlusion lie at this fraction of the radius


def _hidden(m: mujoco.MjModel, d: mujoco.MjData, pos: np.ndarray, p: np.ndarray,
            obj: ObjectBinding) -> bool:
    """True when something else is the first surface on every line of sight to the target:
    to its centre and to four points of its silhouette (a partly covered ball still shows)."""
    if _first(m, d, pos, p) == obj.geom:
        return False
    vx, vy, vz = (float(c) for c in p - pos)
    # two unit vectors across the line of sight (the silhouette's plane)
    ax, ay, az = (-vy, vx, 0.0) if abs(vz) < 0.9 * math.sqrt(vx * vx + vy * vy + vz * vz) \
        else (0.0, -vz, vy)
    n = math.sqrt(ax * ax + ay * ay + az * az)
    ax, ay, az = ax / n, ay / n, az / n
    bx, by, bz = vy * az - vz * ay, vz * ax - vx * az, vx * ay - vy * ax
    n = math.sqrt(bx * bx + by * by + bz * bz)
    r = RIM * float(m.geom_size[obj.geom, 0])
    a, b = np.array((ax, ay, az)) * r, np.array((bx, by, bz)) * (r / n)
    return all(_first(m, d, pos, q) != obj.geom for q in (p + a, p - a, p + b, p - b))


_dir = np.zeros(3)


def _first(m: mujoco.MjModel, d: mujoco.MjData, pos: np.ndarray, q: np.ndarray) -> int:
    """The geom a ray from ``pos`` toward ``q`` meets first (-1: none)."""
    np.subtract(q, pos, out=_dir)
    np.multiply(_dir, 1.0 / math.sqrt(float(_dir.dot(_dir))), out=_dir)
    mujoco.mj_ray(m, d, pos, _dir, None, 1, -1, _geomid)
    return int(_geomid[0])


def percept(d: mujoco.MjData, vision: Vision, blobs: tuple[Blob | None, Blob | None],
            poses: tuple[Pose, Pose] | None = None) -> Percept:
    """Triangulate the two blobs; estimate the radius from apparent size and distance."""
    bl, br = blobs
    if bl is None or br is None:
        return Percept(bl, br, None, math.nan)
    (o1, m1), (o2, m2) = poses or camera_poses(d, vision)
    c1, c2 = vision.cameras
    x = cam.triangulate(o1, cam.ray(c1.f, c1.width, c1.height, m1, bl.u, bl.v),
                        o2, cam.ray(c2.f, c2.width, c2.height, m2, br.u, br.v))
    if x is None:
        return Percept(bl, br, None, math.nan)
    radius = 0.5 * cam.radius_from_image(c1.f, c1.width, c1.height, bl.u, bl.v, bl.r_px,
                                         math.dist(x, o1))
    radius += 0.5 * cam.radius_from_image(c2.f, c2.width, c2.height, br.u, br.v, br.r_px,
                                          math.dist(x, o2))
    return Percept(bl, br, np.array(x), radius)
