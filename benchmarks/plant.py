"""The MuJoCo plant's overhead over bare MuJoCo, and its real-time factor.

Prints, for the Dexter model at the given rates (defaults 500 Hz physics, 100 Hz control):
- bare: us per control tick of ``mj_step(m, d, substeps)`` alone (the same model and state:
  the left hand holding the small ball in front, so contacts are computed);
- plant: us per control tick of what a controller tick does through the plant (the arm's x
  quantity and Jacobian, x_sat, the hand's forces and their Jacobian, two applies) plus
  ``plant.step()`` (commit, substeps, kinematics, health, the object model's sampling);
- the ratio plant / bare (target <= 1.5) and the real-time factor (simulated s per wall s).
Timing: many short chunks (20 ticks) of each, interleaved, and the fastest chunk of each kept:
on a shared machine the other processes only ever slow a chunk down. Nothing is asserted.

    python benchmarks/plant.py [--chunks N] [--physics-hz F] [--control-hz F]
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

import cbl.sim


def settle(plant) -> None:
    """Reach the small ball in front and close the hand on it (a plain numpy loop)."""
    plant.reset("small_front", 0)
    arm, hand = plant.motor_indices("arm_left"), plant.motor_indices("hand_left")
    for _ in range(400):
        x, J = plant.quantity("arm_left", "x")
        xs = plant.signal("x_sat")
        if xs is not None:
            plant.apply(arm, 0.1 * J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(3), xs - x))
        f = plant.signal("f_hand_left")
        if f is not None:
            A = plant.signal_jacobian("f_hand_left", "hand_left")
            plant.apply(hand, 0.3 * np.linalg.pinv(A) @ (2.0 - f))
        plant.step()


def bare_us(plant, ticks: int) -> float:
    m, d = plant.model, plant.data
    n = plant.substeps
    t = time.perf_counter()
    for _ in range(ticks):
        mujoco.mj_step(m, d, n)
    return (time.perf_counter() - t) / ticks * 1e6


def plant_us(plant, ticks: int) -> float:
    arm, hand = plant.motor_indices("arm_left"), plant.motor_indices("hand_left")
    da, dh = np.full(7, 1e-5), np.full(4, 1e-5)
    t = time.perf_counter()
    for k in range(ticks):
        plant.quantity("arm_left", "x")
        plant.signal("x_sat")
        plant.signal("f_hand_left")
        plant.signal_jacobian("f_hand_left", "hand_left")
        s = 1.0 if k % 2 else -1.0
        plant.apply(arm, s * da)
        plant.apply(hand, s * dh)
        plant.step()
    return (time.perf_counter() - t) / ticks * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--chunks", type=int, default=150, help="chunks of 20 ticks of each")
    ap.add_argument("--physics-hz", type=float, default=500.0)
    ap.add_argument("--control-hz", type=float, default=100.0)
    a = ap.parse_args()
    plant = cbl.sim.load("dexter", physics_hz=a.physics_hz, control_hz=a.control_hz)
    settle(plant)
    contacts = plant.data.ncon
    bares, ticks = [], []
    for _ in range(a.chunks):
        bares.append(bare_us(plant, 20))
        ticks.append(plant_us(plant, 20))
    bare, tick = min(bares), min(ticks)
    print(f"Dexter MuJoCo plant, physics {a.physics_hz:g} Hz, control {a.control_hz:g} Hz "
          f"({plant.substeps} substeps), {contacts} contacts, fastest of {a.chunks} chunks of "
          f"20 ticks (medians: bare {np.median(bares):.0f}, plant {np.median(ticks):.0f} us)")
    print(f"  bare mj_step x{plant.substeps}:          {bare:8.1f} us/tick "
          f"({bare / plant.substeps:.1f} us/step)")
    print(f"  plant tick (signals, Jacobians, apply, step): {tick:8.1f} us/tick")
    print(f"  ratio plant / bare:           {tick / bare:8.2f}  (target <= 1.5)")
    print(f"  real-time factor:             {plant.control_dt / (tick * 1e-6):8.1f} x")
    if plant.status():
        print(f"  status: {plant.status()}")


if __name__ == "__main__":
    main()
