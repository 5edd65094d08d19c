"""What the head's cameras make of the saturated target: blobs, and a stereo percept.

A :class:`Blob` is what one camera reports of the target: its image position and apparent
radius, or nothing when the target is outside the image, behind the camera or hidden. Blobs
come from the geometry through the camera model (:meth:`Stereo.blobs`, the default) or from
rendered, segmented images (``cbl.sim.render``). :meth:`Stereo.percept` then works from the
blobs alone: triangulation for the position, the apparent size and that depth for the radius.

:class:`Stereo` holds views of MuJoCo's arrays made once (each attribute access of
``MjData`` makes a new array): a percept runs every control tick, right after the physics
has pushed the interpreter's working set out of the caches, where every array made costs
microseconds.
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
RIM = 0.7  # the silhouette points tested for occlusion lie at this fraction of the radius


class Stereo:
    """The stereo pair of ``vision`` in one model and its data."""

    def __init__(self, m: mujoco.MjModel, d: mujoco.MjData, vision: Vision):
        self.m, self.d, self.vision = m, d, vision
        left, right = vision.cameras
        self._ids = (left.id, right.id)
        self._cam_xpos, self._cam_xmat = d.cam_xpos, d.cam_xmat
        self._eyes = (d.cam_xpos[left.id], d.cam_xpos[right.id])  # row views
        self._xpos, self._geom_size = d.xpos, m.geom_size
        self._vec = np.zeros(3)  # a ray's direction
        self._hit = np.zeros(1, dtype=np.int32)
        self._rows: dict[int, np.ndarray] = {}  # body -> its xpos row (a view, made once)

    def poses(self) -> tuple[Pose, Pose]:
        """The stereo pair's positions and rotations now, as floats."""
        pos, mat = self._cam_xpos.tolist(), self._cam_xmat.tolist()
        a, b = self._ids
        return (pos[a], mat[a]), (pos[b], mat[b])

    def blobs(self, obj: ObjectBinding, rng: np.random.Generator | None,
              poses: tuple[Pose, Pose]) -> tuple[Blob | None, Blob | None]:
        """Each camera's blob of ``obj`` by projecting its centre and silhouette."""
        p = self._rows.get(obj.body)
        if p is None:
            p = self._rows[obj.body] = self._xpos[obj.body]
        pl = p.tolist()
        r = self._geom_size.item(obj.geom, 0)
        left, right = self.vision.cameras
        return (self._blob(left, poses[0], self._eyes[0], obj, p, pl, r, rng),
                self._blob(right, poses[1], self._eyes[1], obj, p, pl, r, rng))

    def _blob(self, c: Camera, pose: Pose, eye: np.ndarray, obj: ObjectBinding, p: np.ndarray,
              pl: list[float], r: float, rng: np.random.Generator | None) -> Blob | None:
        u, v, s, r_px = cam.sphere(c.f, c.width, c.height, pose[0], pose[1], pl, r)
        if s <= r:
            return None
        vision = self.vision
        if rng is not None and vision.pixel_noise > 0.0:
            u, v = u + rng.normal(0.0, vision.pixel_noise), v + rng.normal(0.0, vision.pixel_noise)
        if not cam.inside(c.width, c.height, u, v):
            return None
        # the line of sight to the centre first, then (blocked) to the silhouette
        if vision.occlusion and self._first(eye, p) != obj.geom and self._rim_hidden(eye, p, obj, r):
            return None
        return Blob(u, v, r_px)

    def _rim_hidden(self, eye: np.ndarray, p: np.ndarray, obj: ObjectBinding, r: float) -> bool:
        """With the line of sight to the target's centre blocked: True when something else is
        the first surface on the lines to four points of its silhouette too (a partly covered
        ball still shows)."""
        vx, vy, vz = (float(c) for c in p - eye)
        # two unit vectors across the line of sight (the silhouette's plane)
        ax, ay, az = (-vy, vx, 0.0) if abs(vz) < 0.9 * math.sqrt(vx * vx + vy * vy + vz * vz) \
            else (0.0, -vz, vy)
        n = math.sqrt(ax * ax + ay * ay + az * az)
        ax, ay, az = ax / n, ay / n, az / n
        bx, by, bz = vy * az - vz * ay, vz * ax - vx * az, vx * ay - vy * ax
        n = math.sqrt(bx * bx + by * by + bz * bz)
        r = RIM * r
        a, b = np.array((ax, ay, az)) * r, np.array((bx, by, bz)) * (r / n)
        return all(self._first(eye, q) != obj.geom for q in (p + a, p - a, p + b, p - b))

    def _first(self, eye: np.ndarray, q: np.ndarray) -> int:
        """The geom a ray from ``eye`` toward ``q`` meets first (-1: none). MuJoCo's ray
        takes any direction's length (it returns distances in units of it)."""
        np.subtract(q, eye, out=self._vec)
        mujoco.mj_ray(self.m, self.d, eye, self._vec, None, 1, -1, self._hit)
        return self._hit.item(0)

    def percept(self, blobs: tuple[Blob | None, Blob | None], poses: tuple[Pose, Pose]) -> Percept:
        """Triangulate the two blobs; estimate the radius from apparent size and distance."""
        bl, br = blobs
        if bl is None or br is None:
            return Percept(bl, br, None, math.nan)
        (o1, m1), (o2, m2) = poses
        c1, c2 = self.vision.cameras
        x = cam.triangulate(o1, cam.ray(c1.f, c1.width, c1.height, m1, bl.u, bl.v),
                            o2, cam.ray(c2.f, c2.width, c2.height, m2, br.u, br.v))
        if x is None:
            return Percept(bl, br, None, math.nan)
        radius = 0.5 * cam.radius_from_image(c1.f, c1.width, c1.height, bl.u, bl.v, bl.r_px,
                                             math.dist(x, o1))
        radius += 0.5 * cam.radius_from_image(c2.f, c2.width, c2.height, br.u, br.v, br.r_px,
                                              math.dist(x, o2))
        return Percept(bl, br, np.array(x), radius)
