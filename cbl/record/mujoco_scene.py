"""The MuJoCo scene over time: body poses, contact forces and fingertip forces per recorded tick.

Geoms are drawn once in their bodies' frames (:mod:`cbl.record.geoms`) and redrawn only when
an episode's reset changed them. Per tick only the poses of the bodies that can move (a joint
or a mocap on their chain to the world) are buffered, copied with ``np.take(..., out=)`` into
preallocated rows; contacts and force sensors are few and go in ragged blocks.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
import rerun as rr

from cbl.record import paths as P
from cbl.record.buffer import Ragged, Rows
from cbl.record.geoms import body_name, geom_path, pose, shape, snapshot, visible_geoms, xyzw

FORCE_SCALE = 0.05  # metres of arrow per newton
MAX_ARROW = 0.5  # metres: a kN spike stays on screen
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
        nb = len(self.moving)
        self.poses = Rows(2 + 7 * nb)  # tick, time, xpos (nb*3), xquat wxyz (nb*4)
        self.contacts = Ragged(6)  # origin, vector; one block per pose row
        self.forces = Ragged(6)
        self.sensors = _force_sensors(model)
        self._f6 = np.zeros(6)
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
            for b in self.fixed:
                rec.log(P.path(P.WORLD, body_name(self.m, b)), _body_pose(self.d, b))
            if self.sensors[0]:
                rec.log(FINGERTIPS, rr.Arrows3D.from_fields(labels=self.sensors[0],
                                                            colors=[(220, 40, 40)]), static=True)
            rec.log(CONTACTS, rr.Arrows3D.from_fields(colors=[(250, 200, 0)]), static=True)
        self._drawn = snap

    def sample(self, tick: int, time: float) -> None:
        nb = len(self.moving)
        row = self.poses.next()
        row[0], row[1] = tick, time
        np.take(self.d.xpos, self.moving, axis=0, out=row[2: 2 + 3 * nb].reshape(nb, 3))
        np.take(self.d.xquat, self.moving, axis=0, out=row[2 + 3 * nb:].reshape(nb, 4))
        self._sample_contacts()
        if self.sensors[0]:
            self.forces.add(self._fingertip_arrows())

    def flush(self, rec: rr.RecordingStream) -> None:
        if self.poses.n:
            a = self.poses.take()
            index = P.index(a[:, 0], a[:, 1])
            nb = len(self.moving)
            pos = a[:, 2: 2 + 3 * nb].reshape(-1, nb, 3)
            quat = xyzw(a[:, 2 + 3 * nb:].reshape(-1, nb, 4))
            for j, path in enumerate(self.body_paths):
                rec.send_columns(path, indexes=index, columns=rr.Transform3D.columns(
                    translation=pos[:, j], quaternion=quat[:, j]))
            self._send_arrows(rec, CONTACTS, index, *self.contacts.take())
            if self.forces.n:
                self._send_arrows(rec, FINGERTIPS, index, *self.forces.take())

    def _sample_contacts(self) -> None:
        m, d = self.m, self.d
        n = int(d.ncon)
        block = np.empty((n, 6))
        for i in range(n):  # a loop over contacts (a few), never over joints
            mujoco.mj_contactForce(m, d, i, self._f6)
            block[i, 3:] = d.contact.frame[i].reshape(3, 3).T @ self._f6[:3]
        block[:, :3] = d.contact.pos[:n]
        self.contacts.add(block)

    def _fingertip_arrows(self) -> np.ndarray:
        _, sites, adrs = self.sensors
        mats = self.d.site_xmat[sites].reshape(-1, 3, 3)
        local = self.d.sensordata[adrs[:, None] + np.arange(3)]
        out = np.empty((len(sites), 6))
        out[:, :3] = self.d.site_xpos[sites]
        out[:, 3:] = np.einsum("kij,kj->ki", mats, local)
        return out

    @staticmethod
    def _send_arrows(rec: rr.RecordingStream, path: str, index: list[rr.TimeColumn],
                     rows: np.ndarray, lengths: np.ndarray) -> None:
        vectors = rows[:, 3:] * FORCE_SCALE
        norm = np.linalg.norm(vectors, axis=1, keepdims=True)
        vectors *= np.minimum(1.0, MAX_ARROW / np.maximum(norm, 1e-12))
        cols = rr.Arrows3D.columns(vectors=vectors, origins=rows[:, :3]).partition(lengths)
        rec.send_columns(path, indexes=index, columns=cols)


def _body_pose(d: Any, b: int) -> rr.Transform3D:
    return rr.Transform3D(translation=d.xpos[b], quaternion=rr.Quaternion(xyzw=xyzw(d.xquat[b])))


def _moving_bodies(m: Any) -> np.ndarray:
    """True for bodies with a joint or a mocap on their chain to the world."""
    moving = np.zeros(m.nbody, dtype=bool)
    for b in range(1, m.nbody):  # parents come before children in MuJoCo's body order
        moving[b] = m.body_jntnum[b] > 0 or m.body_mocapid[b] >= 0 or moving[m.body_parentid[b]]
    return moving


def _force_sensors(m: Any) -> tuple[list[str], np.ndarray, np.ndarray]:
    """(names, site ids, data addresses) of the force sensors: the fingertip load cells."""
    names, sites, adrs = [], [], []
    for s in range(m.nsensor):
        if m.sensor_type[s] == mujoco.mjtSensor.mjSENS_FORCE and m.sensor_objtype[s] == mujoco.mjtObj.mjOBJ_SITE:
            names.append(m.sensor(s).name or f"force{s}")
            sites.append(int(m.sensor_objid[s]))
            adrs.append(int(m.sensor_adr[s]))
    return names, np.array(sites, dtype=np.intp), np.array(adrs, dtype=np.intp)
