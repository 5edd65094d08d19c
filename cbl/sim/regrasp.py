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

from typing import Any, Sequence

import numpy as np

from cbl.sim.motors import Commands


class Regrasp:
    """The reflex of one hand: its touch sensor and the fingers that press its fingertips."""

    def __init__(self, sensor: str, motors: np.ndarray, after: int):
        self.sensor = sensor  # the hand's touch sensor (a reading: some fingertip in contact)
        self.motors = motors  # the motor (flexion joint) beside each fingertip
        self.after = after
        self.home = np.zeros(motors.size)
        self.had = False  # the hand has touched since the last regrasp (or the episode began)
        self.since = 0  # control ticks without contact since it last touched

    def reset(self, commands: Commands) -> None:
        """A new episode: the home angles are the commands the episode begins with."""
        self.home[:] = commands.q[self.motors]
        self.had, self.since = False, 0

    def tick(self, touching: bool, commands: Commands, holders: Sequence[Any]) -> None:
        """After a control tick's physics: ``touching``, the sensor has a reading this tick;
        ``holders``, the pre-shapes that hold these fingers while they are ``on`` (asked only
        when the reflex is due, not every tick)."""
        if touching:
            self.had, self.since = True, 0
            return
        if not self.had:
            return
        self.since += 1
        if self.since >= self.after:
            self.had, self.since = False, 0
            if not any(h.on for h in holders):
                q = commands.q[self.motors]
                commands.preset(self.motors, np.maximum(q, self.home))
