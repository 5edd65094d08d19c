"""A hand that has lost its grip takes its pre-grasp shape again.

The touch controller holds each fingertip at its reference force by opening or closing the
finger beside it. Pressing on a ball that the reach holds in place, it opens a finger, the
contact goes, and with it the touch's reference: the touch cannot run without one (its
predicate is ``-``), and the reach, converged with the ball between the opened fingers, has
nothing left to do. The hand stayed so for the rest of the episode, whatever ran (the concurrent
learner on Dexter lost ~2 % of its late episodes so, session 22). A real hand's grasp
controller re-forms its pre-grasp shape when it loses its grip; this is that reflex, below the
control basis: once a hand has had no fingertip contact for ``after`` control ticks (after having
had one), every finger commanded more open than its home angle is commanded back to it. A
finger more closed than home is left as it is, and nothing moves while a pre-shape holds the hand
(a two-handed reach opens both hands on purpose). Configured per touch sensor in the robot
description (``regrasp_after``, robots/dexter/README.md); absent, there is no reflex.
"""

from __future__ import annotations

import numpy as np

from cbl.sim.motors import Commands


class Regrasp:
    """The reflex of one hand: its fingertips' touch sensors and the fingers that press them."""

    def __init__(self, adr: np.ndarray, motors: np.ndarray, after: int, contact_n: float):
        self.adr = adr  # sensordata address of each fingertip's touch sensor
        self.motors = motors  # the motor (flexion joint) beside each fingertip
        self.after = after
        self.contact_n = contact_n
        self.home = np.zeros(motors.size)
        self.had = False  # the hand has touched since the last regrasp (or the episode began)
        self.since = 0  # control ticks without contact since it last touched
        self._forces = np.zeros(adr.size)
        self._view: tuple[int, int, int] | None = None  # adr as a slice, where it is one
        step = int(adr[1] - adr[0]) if adr.size > 1 else 1
        if step > 0 and np.array_equal(adr, adr[0] + step * np.arange(adr.size)):
            self._view = (int(adr[0]), int(adr[-1]) + 1, step)
        self._data: np.ndarray | None = None
        self._read: np.ndarray | None = None

    def reset(self, commands: Commands) -> None:
        """A new episode: the home angles are the commands the episode begins with."""
        self.home[:] = commands.q[self.motors]
        self.had, self.since = False, 0

    def tick(self, sensordata: np.ndarray, commands: Commands, held: bool) -> None:
        """After a control tick's physics; ``held``: a pre-shape holds these fingers now."""
        if max(self._forces_in(sensordata).tolist()) >= self.contact_n:
            self.had, self.since = True, 0
            return
        if not self.had:
            return
        self.since += 1
        if self.since >= self.after:
            self.had, self.since = False, 0
            if not held:
                q = commands.q[self.motors]
                commands.preset(self.motors, np.maximum(q, self.home))

    def _forces_in(self, sensordata: np.ndarray) -> np.ndarray:
        """The fingertips' readings: a view of ``sensordata`` made once (the plant passes the
        same array every tick), or a copy where the addresses are not evenly spaced."""
        if self._view is None:
            return sensordata.take(self.adr, out=self._forces)
        if sensordata is not self._data:
            self._data = sensordata
            self._read = sensordata[slice(*self._view)]
        assert self._read is not None
        return self._read
