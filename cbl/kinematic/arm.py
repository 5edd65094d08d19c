"""Forward kinematics of one of Dexter's 7-DoF arms and the analytic Jacobian of its control point.

The chain is WAM-like, from the shoulder: joints about the local axes z, y, z, y, z, y, z
(shoulder yaw, shoulder pitch, upper-arm twist, elbow, forearm twist, wrist pitch, wrist roll),
with links along the local -z axis, so at q = 0 the arm hangs straight down. Joints 1-3 meet at
the shoulder S, joint 4 is the elbow E (upper arm ``upper`` below S), joints 5-7 meet at the
wrist W (forearm ``forearm`` beyond E), and the control point ``cp`` (between palm and fingers,
where a grasped small ball's centre sits) lies ``hand`` beyond W on the wrist-roll axis. So the
wrist roll turns the hand about the line to cp and its Jacobian column is zero, as on the WAM.

The positional (geometric) Jacobian: column k = axis_k x (cp - origin_k), the origins being
S, S, S, E, W, W, W.

The right arm is the mirror image of the left in the plane y = shoulder y: its z-axis joints
turn the other way (``MIRROR_SIGN``), so equal angles give mirrored postures, and the limits
of its z joints are the left's negated and swapped (``mirror_limits``).

Why plain floats: a 7-link chain is ~250 scalar operations; written out, CPython does it in
a few microseconds, where the same chain in numpy costs tens of (one call per small array op).
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import numpy as np

N_JOINTS = 7
AXES = "zyzyzyz"
_PACK = struct.Struct("30d")  # cp, elbow, wrist, then the Jacobian row-major
MIRROR_SIGN = np.array([-1.0 if a == "z" else 1.0 for a in AXES])


@dataclass(frozen=True)
class ArmGeometry:
    shoulder: tuple[float, float, float]
    upper: float  # shoulder to elbow (m)
    forearm: float  # elbow to wrist (m)
    hand: float  # wrist to control point (m)
    mirrored: bool  # the right arm: mirror image of the left in y


def mirror_limits(low: np.ndarray, high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The right arm's joint limits from the left's."""
    z = MIRROR_SIGN < 0
    return np.where(z, -high, low), np.where(z, -low, high)


class ArmKinematics:
    """One arm. ``update(q)`` (7 angles) fills ``cp`` (3,) and ``jac`` (3, 7), and the joint
    centres ``elbow``, ``wrist`` (3,): views of one buffer that every update rewrites."""

    def __init__(self, geometry: ArmGeometry):
        self.geometry = geometry
        self._buf = np.zeros(30)
        self.cp = self._buf[0:3]
        self.elbow = self._buf[3:6]
        self.wrist = self._buf[6:9]
        self.jac = self._buf[9:30].reshape(3, N_JOINTS)

    def update(self, q: np.ndarray) -> None:
        g = self.geometry
        sx, sy, sz = g.shoulder
        q1, q2, q3, q4, q5, q6, q7 = q.tolist()  # plain floats: math on numpy scalars is slow
        if g.mirrored:
            cp, el, wr, (x, y, z) = chain(-q1, q2, -q3, q4, -q5, q6, -q7,
                                          g.upper, g.forearm, g.hand)
            # mirror y (row 1 flips); a mirrored z joint's column flips as well
            _PACK.pack_into(self._buf, 0,
                            sx + cp[0], sy - cp[1], sz + cp[2],
                            sx + el[0], sy - el[1], sz + el[2],
                            sx + wr[0], sy - wr[1], sz + wr[2],
                            -x[0], x[1], -x[2], x[3], -x[4], x[5], -x[6],
                            y[0], -y[1], y[2], -y[3], y[4], -y[5], y[6],
                            -z[0], z[1], -z[2], z[3], -z[4], z[5], -z[6])
        else:
            cp, el, wr, J = chain(q1, q2, q3, q4, q5, q6, q7, g.upper, g.forearm, g.hand)
            _PACK.pack_into(self._buf, 0,
                            sx + cp[0], sy + cp[1], sz + cp[2],
                            sx + el[0], sy + el[1], sz + el[2],
                            sx + wr[0], sy + wr[1], sz + wr[2], *J[0], *J[1], *J[2])


def chain(q1: float, q2: float, q3: float, q4: float, q5: float, q6: float, q7: float,
          upper: float, forearm: float, hand: float):
    """The chain in the shoulder's frame: (cp, elbow, wrist, (Jx, Jy, Jz)), Jacobian rows as
    7-tuples. R's columns are rotated in place: R <- R Rz(q) mixes columns 0 and 1,
    R <- R Ry(q) mixes columns 0 and 2."""
    cos, sin = math.cos, math.sin
    # joint 1 (z) on R = I
    c, s = cos(q1), sin(q1)
    r00, r01, r02 = c, -s, 0.0
    r10, r11, r12 = s, c, 0.0
    r20, r21, r22 = 0.0, 0.0, 1.0
    a1 = (0.0, 0.0, 1.0)
    # joint 2 (y)
    c, s = cos(q2), sin(q2)
    a2 = (r01, r11, r21)
    r00, r02 = c * r00 - s * r02, s * r00 + c * r02
    r10, r12 = c * r10 - s * r12, s * r10 + c * r12
    r20, r22 = c * r20 - s * r22, s * r20 + c * r22
    # joint 3 (z), then the upper arm along -z
    c, s = cos(q3), sin(q3)
    a3 = (r02, r12, r22)
    r00, r01 = c * r00 + s * r01, c * r01 - s * r00
    r10, r11 = c * r10 + s * r11, c * r11 - s * r10
    r20, r21 = c * r20 + s * r21, c * r21 - s * r20
    ex, ey, ez = -upper * r02, -upper * r12, -upper * r22
    # joint 4 (y), then the forearm
    c, s = cos(q4), sin(q4)
    a4 = (r01, r11, r21)
    r00, r02 = c * r00 - s * r02, s * r00 + c * r02
    r10, r12 = c * r10 - s * r12, s * r10 + c * r12
    r20, r22 = c * r20 - s * r22, s * r20 + c * r22
    wx, wy, wz = ex - forearm * r02, ey - forearm * r12, ez - forearm * r22
    # joint 5 (z)
    c, s = cos(q5), sin(q5)
    a5 = (r02, r12, r22)
    r00, r01 = c * r00 + s * r01, c * r01 - s * r00
    r10, r11 = c * r10 + s * r11, c * r11 - s * r10
    r20, r21 = c * r20 + s * r21, c * r21 - s * r20
    # joint 6 (y); joint 7 (z) leaves the z column, the line to cp, unchanged
    c, s = cos(q6), sin(q6)
    a6 = (r01, r11, r21)
    r02, r12, r22 = s * r00 + c * r02, s * r10 + c * r12, s * r20 + c * r22
    px, py, pz = wx - hand * r02, wy - hand * r12, wz - hand * r22
    # columns: axis x (cp - origin); origins S (= 0 here), S, S, E, W, W, W
    lx, ly, lz = px, py, pz
    j1 = (a1[1] * lz - a1[2] * ly, a1[2] * lx - a1[0] * lz, a1[0] * ly - a1[1] * lx)
    j2 = (a2[1] * lz - a2[2] * ly, a2[2] * lx - a2[0] * lz, a2[0] * ly - a2[1] * lx)
    j3 = (a3[1] * lz - a3[2] * ly, a3[2] * lx - a3[0] * lz, a3[0] * ly - a3[1] * lx)
    lx, ly, lz = px - ex, py - ey, pz - ez
    j4 = (a4[1] * lz - a4[2] * ly, a4[2] * lx - a4[0] * lz, a4[0] * ly - a4[1] * lx)
    lx, ly, lz = px - wx, py - wy, pz - wz
    j5 = (a5[1] * lz - a5[2] * ly, a5[2] * lx - a5[0] * lz, a5[0] * ly - a5[1] * lx)
    j6 = (a6[1] * lz - a6[2] * ly, a6[2] * lx - a6[0] * lz, a6[0] * ly - a6[1] * lx)
    J = ((j1[0], j2[0], j3[0], j4[0], j5[0], j6[0], 0.0),
         (j1[1], j2[1], j3[1], j4[1], j5[1], j6[1], 0.0),
         (j1[2], j2[2], j3[2], j4[2], j5[2], j6[2], 0.0))
    return (px, py, pz), (ex, ey, ez), (wx, wy, wz), J
