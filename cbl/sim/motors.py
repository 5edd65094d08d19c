"""Motor commands: the commanded configuration the position servos follow.

Controllers give changes dq per tick (``add``); ``commit`` integrates them into the COMMANDED
q (integrating the measured q would make a servo's steady lag shrink every step), clips to the
joint limits, and stops a command from running away from the measured q: a change may take the
command at most ``band`` from the measured q (further only if it already was, say because
something pushed the joint back, and then no further). That is the anti-windup of a real arm:
a blocked joint's command cannot run away, so the force it presses with stays bounded (servo
kp * band), and a joint that something pushes keeps its command and pushes back. A change is
also capped at the joint's speed limit (the motors' top speed).

The tick's arithmetic runs on preallocated buffers and on views of the MuJoCo data made once,
with ufuncs called directly (``np.clip`` and ``np.take`` add microseconds of Python per call).
"""

from __future__ import annotations

import mujoco
import numpy as np

from cbl.sim.binding import Motors

try:  # the clip ufunc itself: np.clip checks its arguments in Python first
    from numpy._core.umath import clip as _clip
except ImportError:  # numpy < 2
    from numpy.core.umath import clip as _clip  # type: ignore[no-redef]


class Commands:
    def __init__(self, motors: Motors, dt: float, d: mujoco.MjData):
        self.m = motors
        self.dt = dt
        self.step = motors.speed * dt
        self._neg_step = -self.step
        n = len(motors.joints)
        self.q = np.zeros(n)  # commanded
        self.pending = np.zeros(n)
        self._meas = np.zeros(n)
        self._lo = np.zeros(n)
        self._hi = np.zeros(n)
        self._ctrl = np.zeros(motors.servo.size)
        self._qpos, self._ctrl_all = d.qpos, d.ctrl
        # every actuator a servo: ctrl is q taken in actuator order (no scatter)
        self._by_actuator: np.ndarray | None = None
        if np.array_equal(np.sort(motors.servo), np.arange(d.ctrl.size)):
            order = np.empty_like(motors.servo)
            order[motors.servo] = motors.servo_motor
            self._by_actuator = order
        # id(indices) -> (indices, where they are in pending, a view of them there or None)
        self._where: dict[int, tuple[np.ndarray, slice | np.ndarray, np.ndarray | None]] = {}

    def reset(self, d: mujoco.MjData) -> None:
        """Command the configuration the data is in (after a reset)."""
        self._qpos.take(self.m.qadr, out=self.q)
        _clip(self.q, self.m.lower, self.m.upper, out=self.q)  # commands keep to the limits
        self.pending.fill(0.0)
        self._where.clear()
        self.write(d)

    def measured(self, d: mujoco.MjData) -> np.ndarray:
        """The measured motor configuration (a buffer of this object)."""
        return self._qpos.take(self.m.qadr, out=self._meas)

    def preset(self, indices: np.ndarray, q: np.ndarray) -> None:
        """Command these motors to ``q`` outright (a pre-shape): the servos take them there."""
        self.q[indices] = np.clip(q, self.m.lower[indices], self.m.upper[indices])

    def add(self, indices: np.ndarray, dq: np.ndarray) -> None:
        got = self._where.get(id(indices))
        if got is None or got[0] is not indices:
            where = _as_slice(indices)  # consecutive motors: a view of pending, made once
            got = self._where[id(indices)] = (indices, where, self.pending[where]
                                              if isinstance(where, slice) else None)
        view = got[2]
        if view is not None:
            np.add(view, dq, out=view)
        else:
            self.pending[got[1]] += dq

    def commit(self, d: mujoco.MjData) -> None:
        """Integrate this tick's commands and write the servo targets."""
        m, lo, hi, cmd, pending = self.m, self._lo, self._hi, self.q, self.pending
        q = self.measured(d)
        # the command may end at most band from q, or where it was if that is further, and
        # within the limits: as lower <= cmd <= upper, the two clips are one, to
        # [clip(q - band, lower, cmd), clip(q + band, cmd, upper)]
        np.subtract(q, m.band, out=lo)
        _clip(lo, m.lower, cmd, out=lo)
        np.add(q, m.band, out=hi)
        _clip(hi, cmd, m.upper, out=hi)
        _clip(pending, self._neg_step, self.step, out=pending)
        cmd += pending
        pending.fill(0.0)
        _clip(cmd, lo, hi, out=cmd)
        self.write(d)

    def write(self, d: mujoco.MjData) -> None:
        if self._by_actuator is not None:
            self.q.take(self._by_actuator, out=self._ctrl_all)
            return
        self.q.take(self.m.servo_motor, out=self._ctrl)
        self._ctrl_all[self.m.servo] = self._ctrl


def _as_slice(indices: np.ndarray) -> slice | np.ndarray:
    """A slice where ``indices`` are consecutive and ascending (a basic, faster index)."""
    ix = np.asarray(indices)
    if ix.ndim == 1 and ix.size and np.array_equal(ix, np.arange(ix[0], ix[0] + ix.size)):
        return slice(int(ix[0]), int(ix[0]) + ix.size)
    return ix
