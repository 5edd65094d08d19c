"""Jacobians of the image coordinate and of the fingertip forces.

Image: d(u, v)/d(pan, tilt) of q_sat at the perceived target (cbl.kinematic.camera); before
the target is triangulated, at the point on its pixel's ray at the last triangulated depth (a
nominal 0.8 m before any): the image Jacobian needs a depth, and a robot only has its own.

Forces: a hand's three forces depend on its own flexions (df_i/dbeta_i, cbl.kinematic.hand;
the spread column is zero) and on its arm through the distance delta = |cp - c| between
control point and ball centre: df_i/dq_arm = df_i/dD u^T J_cp, with u = (cp - c) / delta. A
sensor and an effector on different sides have no entry (``None``); the unions
(``hand_both``, ``arm_both``, ``f_hand_both``) are assembled from the per-hand blocks, each
Jacobian into its own preallocated buffer.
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


def force_jacobians(plant: "KinematicPlant") -> dict[tuple[str, str], Callable[[], np.ndarray]]:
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
                n = sum(WIDTH[k] for k, _ in cols)
                out[sensor, effector] = _assembler(plant, np.zeros((3 * len(rows), n)), blocks)
    return out


def _assembler(plant: "KinematicPlant", J: np.ndarray,
               blocks: list[tuple[str, str, int, int]]) -> Callable[[], np.ndarray]:
    diag = np.arange(3)

    def jacobian() -> np.ndarray:
        for kind, side, ro, co in blocks:
            c = plant.contact(side)
            if kind == "hand":
                J[ro + diag, co + 1 + diag] = c.dforce
            else:
                np.outer(c.dforce_dD, _distance_gradient(plant, side), out=J[ro:ro + 3, co:co + 7])
        return J

    return jacobian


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
