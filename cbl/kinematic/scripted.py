"""Scripted closed loops in plain numpy on any Dexter plant: the tests' and benchmarks' drivers.

These are not CBL's controllers (cbl.control); they are the simplest loops that exercise a
plant through its protocol alone, so that a plant can be checked before, and independently
of, the control basis: a damped-least-squares reach on ``quantity``/``x_sat``, a force loop on
the fingers (pseudo-inverse of the force Jacobian), a pan/tilt loop on ``q_sat``.

A touch *succeeds* when every fingertip force of the touching hand(s) stays within
``tolerance`` of the reference for ``hold`` consecutive ticks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cbl.runtime.plant import Plant

HANDS = {"arm_left": "hand_left", "arm_right": "hand_right", "arm_both": "hand_both"}
FORCES = {"hand_left": "f_hand_left", "hand_right": "f_hand_right", "hand_both": "f_hand_both"}


@dataclass(frozen=True)
class Outcome:
    touched: bool
    time: float  # plant time when the touch succeeded, or when the loop gave up
    forces: tuple[float, ...] | None  # the last force reading
    contact_ticks: int  # ticks with the force signal defined


def reach_step(plant: Plant, arm: str, gain: float = 0.5, damping: float = 0.02) -> bool:
    """One DLS step of the arm's control point(s) toward x_sat; False when x_sat is undefined."""
    target = plant.signal("x_sat")
    got = plant.quantity(arm, "x")
    if target is None or got is None:
        return False
    x, J = got
    e = x - np.tile(target, x.size // 3)
    JJt = J @ J.T
    JJt[np.diag_indices_from(JJt)] += damping * damping
    plant.apply(plant.motor_indices(arm), -J.T @ np.linalg.solve(JJt, gain * e))
    return True


def touch_step(plant: Plant, hand: str, reference: float = 2.0, gain: float = 0.5) -> np.ndarray | None:
    """One force-loop step of the hand's flexions; the forces, or None without contact."""
    sensor = FORCES[hand]
    f = plant.signal(sensor)
    if f is None:
        return None
    A = plant.signal_jacobian(sensor, hand)
    assert A is not None
    plant.apply(plant.motor_indices(hand), -np.linalg.pinv(A, rcond=1e-6) @ (gain * (f - reference)))
    return f


def track_step(plant: Plant, gain: float = 0.5) -> np.ndarray | None:
    """One pan/tilt step centring q_sat; the pixel error, or None when out of view."""
    q = plant.signal("q_sat")
    if q is None:
        return None
    centre = plant.named_reference("center", "q_sat")
    J = plant.signal_jacobian("q_sat", "head")
    assert centre is not None and J is not None
    e = q - centre
    plant.apply(plant.motor_indices("head"), -np.linalg.solve(J, gain * e))
    return e


def reach_touch(plant: Plant, arm: str, *, seconds: float = 6.0, reference: float = 2.0,
                tolerance: float = 0.25, hold: int = 30) -> Outcome:
    """Reach with ``arm`` and touch with its hand until the touch holds or ``seconds`` pass."""
    hand = HANDS[arm]
    steady = 0
    contact = 0
    last = None
    ticks = int(round(seconds / plant.control_dt))
    for _ in range(ticks):
        reach_step(plant, arm)
        f = touch_step(plant, hand, reference)
        if f is not None:
            contact += 1
            last = tuple(float(v) for v in f)
            steady = steady + 1 if np.all(np.abs(f - reference) <= tolerance) else 0
        else:
            steady = 0
        plant.step()
        if steady >= hold:
            return Outcome(True, plant.time, last, contact)
    return Outcome(False, plant.time, last, contact)
