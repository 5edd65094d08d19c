"""Motor commands: the commanded configuration the position servos follow.

Controllers give changes dq per tick (``add``); ``commit`` integrates them into the COMMANDED
q (integrating the measured q would make a servo's steady lag shrink every step), clips to the
joint limits, and stops a command from running away from the measured q: a change may take the
command at most ``band`` from the measured q (further only if it already was, say because
something pushed the joint back, and then no further). That is the anti-windup of a real arm:
a blocked joint's command cannot run away, so the force it presses with stays bounded (servo
kp * band), and a joint that something pushes keeps its command and pushes back. A change is
also capped at the joint's speed limit (the motors' top speed).
"""

from __future__ import annotations

import mujoco
import numpy as np

from cbl.sim.binding import Motors


class Commands:
    def __init__(self, motors: Motors, dt: float):
        self.m = motors
        self.dt = dt
        self.step = motors.speed * dt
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

    def preset(self, indices: np.ndarray, q: np.ndarray) -> None:
        """Command these motors to ``q`` outright (a pre-shape): the servos take them there."""
        self.q[indices] = np.clip(q, self.m.lower[indices], self.m.upper[indices])

    def add(self, indices: np.ndarray, dq: np.ndarray) -> None:
        self.pending[indices] += dq

    def commit(self, d: mujoco.MjData) -> None:
        """Integrate this tick's commands and write the servo targets."""
        q = self.measured(d)
        np.subtract(q, self.m.band, out=self._lo)
        np.minimum(self._lo, self.q, out=self._lo)
        np.add(q, self.m.band, out=self._hi)
        np.maximum(self._hi, self.q, out=self._hi)
        np.clip(self.pending, -self.step, self.step, out=self.pending)
        self.q += self.pending
        self.pending.fill(0.0)
        np.clip(self.q, self._lo, self._hi, out=self.q)
        np.clip(self.q, self.m.lower, self.m.upper, out=self.q)
        self.write(d)

    def write(self, d: mujoco.MjData) -> None:
        np.take(self.q, self.m.servo_motor, out=self._ctrl)
        d.ctrl[self.m.servo] = self._ctrl
