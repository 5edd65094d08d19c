"""Jacobians of the image coordinate and of the fingertip forces.

Image: d(u, v)/d(pan, tilt) of q_sat at the perceived target (cbl.kinematic.camera); before
the target is triangulated, at the point on its pixel's ray at the last triangulated depth (a
nominal 0.8 m before any): the image Jacobian needs a depth, and a robot only has its own.

Forces: a hand's three forces depend on its own flexions (df_i/dbeta_i, cbl.kinematic.hand;
the spread column is zero) and on its arm through the distance delta = |cp - c| between
control point and ball centre: df_i/dq_arm = df_i/dD u^T J_cp, with u = (cp - c) / delta.
While two hands grasp the free ball it sits where their pushes balance (cbl.kinematic.ball),
so a change of either hand moves it along the squeeze axis by

    dx = (h_a dP_a - h_b dP_b) / (S_a h_a^2 + S_b h_b^2),   dP = dP/dbeta dbeta - S ddelta

and every force of both hands changes with it (df_a += df_a/dD h_a dx, df_b -= df_b/dD h_b dx):
the quasi-static Jacobian, without which a touch controller would fight the coupling. All six
forces' Jacobian over (hand_left, hand_right, arm_left, arm_right) is built once per tick and
each (sensor, effector) pair takes its rows and columns into its own buffer; a sensor and an
effector on different sides have no entry (``None``: the grasp's cross-coupling is in the
``f_hand_both`` Jacobians only).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import numpy as np

from cbl.kinematic.camera import image_jacobian, ray

if TYPE_CHECKING:
    from cbl.kinematic.plant import KinematicPlant

NOMINAL_DEPTH = 0.8  # m
ROWS = {"f_hand_left": ("left",), "f_hand_right": ("right",), "f_hand_both": ("left", "right")}
COLUMNS = {
    "arm_left": (("arm", "left"),), "arm_right": (("arm", "right"),),
    "arm_both": (("arm", "left"), ("arm", "right")),
    "hand_left": (("hand", "left"),), "hand_right": (("hand", "right"),),
    "hand_both": (("hand", "left"), ("hand", "right")),
}
WIDTH = {"arm": 7, "hand": 4}


def image_jacobian_of(plant: "KinematicPlant") -> Callable[[], np.ndarray]:
    J = np.zeros((2, 2))
    head = plant._head
    flat = J.reshape(-1)

    def jacobian() -> np.ndarray:
        p, pose = plant.perception, plant._pose
        if p.x_hat is not None:
            point = p.x_hat
        else:
            q = p.q_left if p.q_left is not None else (head.width / 2.0, head.height / 2.0)
            o = pose.left
            depth = NOMINAL_DEPTH
            if p.seen:
                last = p.context()["position"]
                f = pose.f
                depth = max(2.0 * head.near, sum((last[i] - o[i]) * f[i] for i in range(3)))
            d = ray(head, pose, q[0], q[1])
            point = (o[0] + depth * d[0], o[1] + depth * d[1], o[2] + depth * d[2])
        flat[:] = image_jacobian(head, pose, point)
        return J

    return jacobian


COLS = {"hand_left": (0, 4), "hand_right": (4, 8), "hand_both": (0, 8),
        "arm_left": (8, 15), "arm_right": (15, 22), "arm_both": (8, 22)}
ROW_SPAN = {"f_hand_left": (0, 3), "f_hand_right": (3, 6), "f_hand_both": (0, 6)}
SIDE_OF = {"left": 0, "right": 1}


def force_jacobians(plant: "KinematicPlant") -> dict[tuple[str, str], Callable[[], np.ndarray]]:
    full = _FullForceJacobian(plant)
    out: dict[tuple[str, str], Callable[[], np.ndarray]] = {}
    for sensor, rows in ROWS.items():
        for effector, cols in COLUMNS.items():
            blocks = []
            for ri, hand in enumerate(rows):
                co = 0
                for kind, side in cols:
                    if side == hand:
                        blocks.append((kind, side, 3 * ri, co))
                    co += WIDTH[kind]
            if blocks:
                out[sensor, effector] = _assembler(plant, full, ROW_SPAN[sensor], COLS[effector],
                                                   blocks)
    return out


def _assembler(plant: "KinematicPlant", full: "_FullForceJacobian", rows: tuple[int, int],
               cols: tuple[int, int], blocks: list[tuple[str, str, int, int]]
               ) -> Callable[[], np.ndarray]:
    """One (sensor, effector) Jacobian: its own hand and arm blocks, or, while the hands squeeze
    the free ball, its rows and columns of the coupled six-force Jacobian."""
    J = np.zeros((rows[1] - rows[0], cols[1] - cols[0]))
    diag = np.arange(3)
    coupled = [False]  # J holds a squeeze's coupling terms, which the blocks below do not write

    def jacobian() -> np.ndarray:
        ball = plant.ball
        if ball is not None and ball.free and plant.grasp() is not None:
            J[:] = full.now()[rows[0]:rows[1], cols[0]:cols[1]]
            coupled[0] = True
            return J
        if coupled[0]:
            J.fill(0.0)
            coupled[0] = False
        for kind, side, ro, co in blocks:
            c = plant.contact(side)
            if kind == "hand":
                J[ro + diag, co + 1 + diag] = c.dforce
            else:
                np.outer(c.dforce_dD, _distance_gradient(plant, side), out=J[ro:ro + 3, co:co + 7])
        return J

    return jacobian


class _FullForceJacobian:
    """d(six forces)/d(hand_left, hand_right, arm_left, arm_right), once per tick."""

    def __init__(self, plant: "KinematicPlant"):
        self.plant = plant
        self.F = np.zeros((6, 22))
        self._dx = np.zeros(22)
        self._tick = -1
        self._diag = np.arange(3)

    def now(self) -> np.ndarray:
        p = self.plant
        if self._tick == p.tick:
            return self.F
        F = self.F
        F.fill(0.0)
        grad = {}
        for side, s in SIDE_OF.items():
            c = p.contact(side)
            r = 3 * s
            F[r + self._diag, 4 * s + 1 + self._diag] = c.dforce
            grad[side] = _distance_gradient(p, side)
            np.outer(c.dforce_dD, grad[side], out=F[r:r + 3, 8 + 7 * s:15 + 7 * s])
        g = p.grasp()
        if g is not None:
            self._couple(g, grad)
        self._tick = p.tick
        return F

    def _couple(self, pushes, grad) -> None:
        p, F, dx = self.plant, self.F, self._dx
        a, b = pushes  # left, right
        denom = a.stiffness + b.stiffness
        if denom <= 0.0:
            return
        ca, cb = p.contact("left"), p.contact("right")
        ha, hb = _horizontal(p, "left"), _horizontal(p, "right")
        Sa, Sb = ca.stiffness, cb.stiffness
        dx.fill(0.0)
        dx[1:4] = np.multiply(ca.dpush, ha / denom)
        dx[5:8] = np.multiply(cb.dpush, -hb / denom)
        dx[8:15] = grad["left"] * (-Sa * ha / denom)
        dx[15:22] = grad["right"] * (Sb * hb / denom)
        F[0:3] += np.outer(np.multiply(ca.dforce_dD, ha), dx)
        F[3:6] += np.outer(np.multiply(cb.dforce_dD, -hb), dx)


def _horizontal(plant: "KinematicPlant", side: str) -> float:
    d = plant.ball.position - plant.arm(side).cp
    n = float(np.sqrt(d @ d))
    return float(np.hypot(d[0], d[1])) / max(n, 1e-12)


def _distance_gradient(plant: "KinematicPlant", side: str) -> np.ndarray:
    """d|cp - c|/dq of one arm (7,); zero when the control point sits on the centre."""
    k = plant.arm(side)
    ball = plant.ball
    if ball is None:
        return np.zeros(7)
    d = k.cp - ball.position
    n = float(np.sqrt(d @ d))
    if n < 1e-12:
        return np.zeros(7)
    return (d / n) @ k.jac
