"""Forces in a MuJoCo scene as arrows: every contact, and each fingertip's force sensor.

Per tick only raw numbers are copied (contact positions, frames and contact-frame forces;
fingertip site poses and sensor readings); the rotation into the world frame happens once per
flush, vectorised over all rows. Arrows are ``FORCE_SCALE`` metres per newton, clipped to
``MAX_ARROW``. A contact arrow is the force geom1 exerts on geom2 (MuJoCo's convention).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
import rerun as rr

from cbl.record.buffer import Ragged, Rows

FORCE_SCALE = 0.05  # metres of arrow per newton
MAX_ARROW = 0.5  # metres: a kN spike stays on screen
_NO_CONTACT = np.empty((0, 15))


def arrows(origins: np.ndarray, forces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(origins, vectors) of force arrows, scaled and clipped."""
    v = forces * FORCE_SCALE
    norm = np.linalg.norm(v, axis=1, keepdims=True)
    v *= np.minimum(1.0, MAX_ARROW / np.maximum(norm, 1e-12))
    return origins, v


def _send(rec: rr.RecordingStream, path: str, index: list[rr.TimeColumn], origins: np.ndarray,
          forces: np.ndarray, lengths: np.ndarray) -> None:
    o, v = arrows(origins, forces)
    rec.send_columns(path, indexes=index,
                     columns=rr.Arrows3D.columns(vectors=v, origins=o).partition(lengths))


class Contacts:
    """Rows of (pos 3, frame 9, force in the contact frame 3) per contact, ragged per tick."""

    def __init__(self, model: Any, data: Any):
        self.m, self.d = model, data
        self.rows = Ragged(15)
        self._f6 = np.zeros(6)

    def sample(self) -> None:
        n = int(self.d.ncon)
        if n == 0:
            self.rows.add(_NO_CONTACT, copy=False)
            return
        con = self.d.contact
        block = np.empty((n, 15))
        block[:, :3] = con.pos[:n]
        block[:, 3:12] = con.frame[:n]
        for i in range(n):  # a loop over contacts (a few), never over joints
            mujoco.mj_contactForce(self.m, self.d, i, self._f6)
            block[i, 12:] = self._f6[:3]
        self.rows.add(block, copy=False)

    def flush(self, rec: rr.RecordingStream, path: str, index: list[rr.TimeColumn]) -> None:
        rows, lengths = self.rows.take()
        frames = rows[:, 3:12].reshape(-1, 3, 3)
        world = np.einsum("kji,kj->ki", frames, rows[:, 12:])  # frame.T @ f: rows are the axes
        _send(rec, path, index, rows[:, :3], world, lengths)


class Fingertips:
    """The force sensors on sites (Dexter's fingertip load cells): one arrow each per tick."""

    def __init__(self, model: Any, data: Any):
        self.d = data
        names, sites, adrs = [], [], []
        for s in range(model.nsensor):
            if (model.sensor_type[s] == mujoco.mjtSensor.mjSENS_FORCE
                    and model.sensor_objtype[s] == mujoco.mjtObj.mjOBJ_SITE):
                names.append(model.sensor(s).name or f"force{s}")
                sites.append(int(model.sensor_objid[s]))
                adrs.append(int(model.sensor_adr[s]))
        self.names = names
        self.sites = np.array(sites, dtype=np.intp)
        self.data_index = (np.array(adrs, dtype=np.intp)[:, None] + np.arange(3)).ravel()
        k = len(names)
        self.rows = Rows(15 * k)  # site xpos (k*3), site xmat (k*9), local force (k*3)

    def __len__(self) -> int:
        return len(self.names)

    def sample(self) -> None:
        k, d = len(self.names), self.d
        row = self.rows.next()
        np.take(d.site_xpos, self.sites, axis=0, out=row[: 3 * k].reshape(k, 3))
        np.take(d.site_xmat, self.sites, axis=0, out=row[3 * k: 12 * k].reshape(k, 9))
        np.take(d.sensordata, self.data_index, out=row[12 * k:])

    def flush(self, rec: rr.RecordingStream, path: str, index: list[rr.TimeColumn]) -> None:
        k = len(self.names)
        a = self.rows.take()
        n = len(a)
        origins = a[:, : 3 * k].reshape(n * k, 3)
        mats = a[:, 3 * k: 12 * k].reshape(n * k, 3, 3)
        world = np.einsum("kij,kj->ki", mats, a[:, 12 * k:].reshape(n * k, 3))  # site to world
        _send(rec, path, index, origins, world, np.full(n, k, dtype=np.int64))
