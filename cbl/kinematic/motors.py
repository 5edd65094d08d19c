"""The motor vector and what happens to one tick's commands before the joints move.

Motor vector (24): arm_left 0-6, arm_right 7-13, hand_left 14-17 (spread, three flexions),
hand_right 18-21, head 22-23 (pan, tilt); ``arm_both`` and ``hand_both`` are the unions.

A tick's summed command dq goes through, in order:

1. the midline: each arm's control point stays on its own side of the plane y = 0 (by
   ``margin``), the arms' shared workspace ending there as if at the torso and the other arm.
   A command whose linear prediction y + J_y dq crosses it is projected, at least joint
   motion, onto it: dq -= J_y^T (y + J_y dq - wall) / |J_y|^2, so the hand slides along it;
2. the speed limit: each body part (an arm, a hand, the head) scales its whole command so that
   no joint exceeds its speed (the direction of motion is kept);
3. the joint limits: q + dq is clipped.

The joints then are where they were commanded: no servo dynamics.
"""

from __future__ import annotations

import numpy as np

EFFECTORS: dict[str, tuple[int, int]] = {
    "arm_left": (0, 7), "arm_right": (7, 14), "arm_both": (0, 14),
    "hand_left": (14, 18), "hand_right": (18, 22), "hand_both": (14, 22),
    "head": (22, 24),
}
N_MOTOR = 24
PARTS = np.array([0, 7, 14, 18, 22])  # the body parts that are speed-limited on their own
ARM = {"left": slice(0, 7), "right": slice(7, 14)}
HAND = {"left": slice(14, 18), "right": slice(18, 22)}
HEAD = slice(22, 24)


def midline(dq: np.ndarray, y: float, jac_y: np.ndarray, wall: float, side: int) -> None:
    """Project one arm's command ``dq`` (7,) in place so that side * (y' - wall) <= 0, where
    y' = y + jac_y . dq and side = +1 for the left arm (y <= wall), -1 for the right."""
    excess = side * (y + float(jac_y @ dq) - wall)
    if excess > 0.0:
        n2 = float(jac_y @ jac_y)
        if n2 > 1e-12:
            dq -= jac_y * (side * excess / n2)


class SpeedLimit:
    """Scales each body part's command to its joints' speed limits; buffers preallocated."""

    def __init__(self, per_tick: np.ndarray):
        self.per_tick = per_tick  # (24,) largest |dq| per joint per tick
        self._ratio = np.zeros(N_MOTOR)
        self._part = np.repeat(np.arange(PARTS.size), np.diff(np.append(PARTS, N_MOTOR)))
        self._scale = np.zeros(PARTS.size)

    def apply(self, dq: np.ndarray) -> None:
        r = np.divide(np.abs(dq, out=self._ratio), self.per_tick, out=self._ratio)
        if r.max() > 1.0:  # the common case needs no scaling
            worst = np.maximum.reduceat(r, PARTS)
            np.maximum(worst, 1.0, out=self._scale)
            dq /= self._scale[self._part]
