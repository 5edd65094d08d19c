"""The robot's joints: configuration, the tick's summed commands, and the arms' kinematics,
computed once per change and reused for the rest of the tick.

``move()`` applies one tick's commands as cbl.kinematic.motors describes (midline, speed,
joint limits), touching only the body parts that were commanded.
"""

from __future__ import annotations

import numpy as np

from cbl.kinematic.arm import MIRROR_SIGN, ArmKinematics, mirror_limits
from cbl.kinematic.model import DexterModel
from cbl.kinematic.motors import ARM, N_MOTOR, PARTS, SpeedLimit, midline

SIDES = ("left", "right")
PART_OF = np.repeat(np.arange(PARTS.size), np.diff(np.append(PARTS, N_MOTOR)))
ARM_PART = {"left": 0, "right": 1}
HEAD_PART = 4


class Body:
    def __init__(self, m: DexterModel):
        self.low, self.high, self.rest = limits(m)
        self.q = self.rest.copy()
        self._dq = np.zeros(N_MOTOR)
        speeds = np.concatenate([np.full(14, m.arm_speed), np.full(8, m.hand_speed),
                                 np.full(2, m.head_speed)])
        self._speed = SpeedLimit(speeds * m.control_dt)
        self._walls = {"left": (1.0, -m.midline_margin), "right": (-1.0, m.midline_margin)}
        self._arms = {s: ArmKinematics(m.arm(s)) for s in SIDES}
        self._fresh = {s: False for s in SIDES}
        self._parts: set[int] = set()
        self._parts_of: dict[bytes, tuple[int, ...]] = {}
        self.version = 0  # counts configuration changes: caches of others compare it

    def reset(self) -> None:
        self.q[:] = self.rest
        self._dq.fill(0.0)
        self._parts.clear()
        self._fresh = {s: False for s in SIDES}
        self.version += 1

    def reset_cache(self) -> None:
        """Forget the arms' kinematics (after ``q`` was written directly)."""
        self._fresh = {s: False for s in SIDES}
        self.version += 1

    def apply(self, indices: np.ndarray, dq: np.ndarray) -> None:
        self._dq[indices] += dq
        key = indices.tobytes()
        parts = self._parts_of.get(key)
        if parts is None:
            parts = self._parts_of[key] = tuple(sorted(set(PART_OF[indices].tolist())))
        self._parts.update(parts)

    def fk(self, side: str) -> ArmKinematics:
        k = self._arms[side]
        if not self._fresh[side]:
            k.update(self.q[ARM[side]])
            self._fresh[side] = True
        return k

    def move(self) -> tuple[int, ...]:
        """Apply the tick's commands; returns the body parts that were commanded."""
        parts = tuple(self._parts)
        if not parts:
            return parts
        dq = self._dq
        for side in SIDES:
            if ARM_PART[side] in self._parts:
                k = self.fk(side)
                sign, wall = self._walls[side]
                midline(dq[ARM[side]], float(k.cp[1]), k.jac[1], wall, sign)
                self._fresh[side] = False
        self._speed.apply(dq)
        q = self.q
        q += dq
        np.maximum(q, self.low, out=q)
        np.minimum(q, self.high, out=q)
        dq.fill(0.0)
        self._parts.clear()
        self.version += 1
        return parts


def limits(m: DexterModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint limits and the rest posture over the motor vector (the right arm mirrored)."""
    al, ah = np.array(m.arm_low), np.array(m.arm_high)
    rl, rh = mirror_limits(al, ah)
    hl = np.array([m.spread_low] + [m.flex_low] * 3)
    hh = np.array([m.spread_high] + [m.flex_high] * 3)
    low = np.concatenate([al, rl, hl, hl, [m.pan_low, m.tilt_low]])
    high = np.concatenate([ah, rh, hh, hh, [m.pan_high, m.tilt_high]])
    arm = np.array(m.arm_rest)
    rest = np.concatenate([arm, arm * MIRROR_SIGN, m.hand_rest, m.hand_rest, m.head_rest])
    if np.any(rest < low) or np.any(rest > high) or np.any(low > high):
        from cbl.errors import CblUsageError

        raise CblUsageError("kinematic plant: the rest posture lies outside the joint limits")
    return low, high, rest
