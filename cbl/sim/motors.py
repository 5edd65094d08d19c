"""Motor commands: the commanded configuration the position servos follow.

Controllers give changes dq per tick (``add``); ``commit`` integrates them into the COMMANDED
q (integrating the measured q would make a servo's steady lag shrink every step), clips to the
joint limits and to a following-error band around the measured q, and writes the servo
targets. The band is the anti-windup of a real arm: a blocked joint's command cannot run away,
so the force it presses with stays bounded (servo kp * band).
"""

from __future__ import annotations

import mujoco
import numpy as np

from cbl.sim.binding import Motors


class Commands:
    def __init__(self, motors: Motors):
        self.m = motors
        n = len(motors.joints)
        self.q = np.zeros(n)  # commanded
        self.pending = np.zeros(n)
        self._meas = np.zeros(n)
        self._lo = np.zeros(n)
        self._hi = np.zeros(n)
        self._ctrl = np.zeros(motors.servo.size)

    def reset(self, d: mujoco.MjData) -> None:
        """Command the configuration the data is in (after a reset)."""
        np.take(d.qpos, self.m.qadr, out=self.q)
        self.pending.fill(0.0)
        self.write(d)

    def measured(self, d: mujoco.MjData) -> np.ndarray:
        """The measured motor configuration (a buffer of this object)."""
        return np.take(d.qpos, self.m.qadr, out=self._meas)

    def add(self, indices: np.ndarray, dq: np.ndarray) -> None:
        self.pending[indices] += dq

    def commit(self, d: mujoco.MjData) -> None:
        """Integrate this tick's commands and write the servo targets."""
        q = self.measured(d)
        self.q += self.pending
        self.pending.fill(0.0)
        np.subtract(q, self.m.band, out=self._lo)
        np.maximum(self._lo, self.m.lower, out=self._lo)
        np.add(q, self.m.band, out=self._hi)
        np.minimum(self._hi, self.m.upper, out=self._hi)
        np.clip(self.q, self._lo, self._hi, out=self.q)
        self.write(d)

    def write(self, d: mujoco.MjData) -> None:
        np.take(self.q, self.m.servo_motor, out=self._ctrl)
        d.ctrl[self.m.servo] = self._ctrl
