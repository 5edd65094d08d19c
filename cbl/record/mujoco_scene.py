"""The MuJoCo scene over time: body poses, contacts and fingertip forces per recorded tick.

Geoms are drawn in their bodies' frames (:mod:`cbl.record.geoms`) at the first episode and
redrawn only when a reset changed them (a scene's ball size). Per tick, ``xpos`` and ``xquat``
of all bodies are copied whole into one preallocated row (a flat copy is cheaper than picking
bodies out); at a flush the bodies that can move (a joint or a mocap on their chain to the
world) are sent, one ``send_columns`` each. Fixed bodies get one pose when first drawn.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import rerun as rr

from cbl.record import paths as P
from cbl.record.buffer import Rows
from cbl.record.geoms import body_name, geom_path, pose, shape, snapshot, visible_geoms, xyzw
from cbl.record.mujoco_forces import Contacts, Fingertips

CONTACTS = f"{P.WORLD}/contacts"
FINGERTIPS = f"{P.WORLD}/fingertip_forces"


class MujocoScene:
    def __init__(self, model: Any, data: Any):
        self.m, self.d = model, data
        self.geoms = visible_geoms(model)
        drawn = sorted({int(model.geom_bodyid[g]) for g in self.geoms} - {0})
        moving = _moving_bodies(model)
        self.moving = np.array([b for b in drawn if moving[b]], dtype=np.intp)
        self.fixed = [b for b in drawn if not moving[b]]
        self.body_paths = [P.path(P.WORLD, body_name(model, int(b))) for b in self.moving]
        self.nbody = int(model.nbody)
        self.poses = Rows(2 + 7 * self.nbody)  # tick, time, xpos (nbody*3), xquat wxyz (nbody*4)
        self.contacts = Contacts(model, data)
        self.fingertips = Fingertips(model, data)
        self._drawn: np.ndarray | None = None

    @property
    def pending(self) -> int:
        return self.poses.n

    def draw(self, rec: rr.RecordingStream) -> None:
        """Log the geoms that changed since the last draw (all of them the first time)."""
        snap = snapshot(self.m, self.geoms) if self.geoms else np.empty((0, 0))
        first = self._drawn is None
        for i, g in enumerate(self.geoms):
            if first or not np.array_equal(snap[i], self._drawn[i]):  # type: ignore[index]
                path = geom_path(self.m, g)
                rec.log(path, pose(self.m, g))
                rec.log(path, shape(self.m, g))
        if first:
            self._draw_once(rec)
        self._drawn = snap

    def sample(self, tick: int, time: float) -> None:
        nb, d = self.nbody, self.d
        row = self.poses.next()
        row[0], row[1] = tick, time
        row[2: 2 + 3 * nb] = d.xpos.reshape(-1)
        row[2 + 3 * nb:] = d.xquat.reshape(-1)
        self.contacts.sample()
        if len(self.fingertips):
            self.fingertips.sample()

    def flush(self, rec: rr.RecordingStream, indexer: P.Indexer = P.index) -> None:
        if not self.poses.n:
            return
        a = self.poses.take()
        index = indexer(a[:, 0], a[:, 1])
        nb = self.nbody
        pos = a[:, 2: 2 + 3 * nb].reshape(-1, nb, 3)
        quat = xyzw(a[:, 2 + 3 * nb:].reshape(-1, nb, 4))
        for b, path in zip(self.moving, self.body_paths):
            rec.send_columns(path, indexes=index, columns=rr.Transform3D.columns(
                translation=pos[:, b], quaternion=quat[:, b]))
        self.contacts.flush(rec, CONTACTS, index)
        if len(self.fingertips):
            self.fingertips.flush(rec, FINGERTIPS, index)

    def eye(self) -> tuple[tuple[float, float, float], tuple[float, float, float]] | None:
        """A three-quarter view from ahead (+x), one side (-y) and above, of the drawn bodies
        where they stand now; median and quartile, so an object parked far away is ignored.
        None when nothing is drawn."""
        bodies = sorted({int(self.m.geom_bodyid[g]) for g in self.geoms} - {0})
        if not bodies:
            return None
        pts = self.d.xpos[bodies]
        target = np.median(pts, axis=0)
        extent = max(0.5, float(np.percentile(np.linalg.norm(pts - target, axis=1), 75)))
        position = target + extent * np.array([2.2, -1.6, 1.1])
        return tuple(map(float, position)), tuple(map(float, target))  # type: ignore[return-value]

    def _draw_once(self, rec: rr.RecordingStream) -> None:
        for b in self.fixed:
            rec.log(P.path(P.WORLD, body_name(self.m, b)), rr.Transform3D(
                translation=self.d.xpos[b], quaternion=rr.Quaternion(xyzw=xyzw(self.d.xquat[b]))))
        if len(self.fingertips):
            rec.log(FINGERTIPS, rr.Arrows3D.from_fields(
                labels=self.fingertips.names, show_labels=False, colors=[(220, 40, 40)]), static=True)
        rec.log(CONTACTS, rr.Arrows3D.from_fields(colors=[(250, 200, 0)]), static=True)


def _moving_bodies(m: Any) -> np.ndarray:
    """True for bodies with a joint or a mocap on their chain to the world."""
    moving = np.zeros(m.nbody, dtype=bool)
    for b in range(1, m.nbody):  # parents come before children in MuJoCo's body order
        moving[b] = m.body_jntnum[b] > 0 or m.body_mocapid[b] >= 0 or moving[m.body_parentid[b]]
    return moving
