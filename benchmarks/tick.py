"""Microseconds per control tick of Composite.tick, against the floor of the same numpy work.

Two controllers on a 7-joint arm and a 4-joint hand: reach(x_sat, arm) alone, and
touch(f_hand, hand) <| reach(x_sat, arm) over the 11-variable union. The plant is a fake
that returns preset arrays (its cost is ~0), so the figures are the control layer's own. The
floor is the same numpy operations written out by hand in one straight-line function, with
every buffer preallocated; the ratio is ours over the floor (target <= 1.5).

    python benchmarks/tick.py [--ticks N] [--rounds R]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Callable

import numpy as np

from cbl.control import Composite, Primitive
from cbl.lang.checked import PotentialDef
from cbl.robot import EffectorDef, Robot, SensorDef, TypeDef
import _args  # benchmarks/_args.py: the shared argument types

ARM, HAND = np.arange(7), np.arange(7, 11)


class PresetPlant:
    """Signals, Jacobians and quantities fixed at construction; apply and step do nothing."""

    def __init__(self, seed: int = 0):
        rng = np.random.default_rng(seed)
        types = {t: TypeDef(t, None) for t in ("x", "f", "theta")}
        self.robot = Robot("bench", Path("."), types,
                           {"x_sat": SensorDef("x_sat", "x"), "f_hand": SensorDef("f_hand", "f")},
                           {"arm": EffectorDef("arm", "theta"), "hand": EffectorDef("hand", "theta")},
                           {}, {}, {})
        self.n_motor, self.control_dt, self.time = 11, 0.01, 0.0
        # small errors, so that both controllers' steps fit under the cap and the
        # nullspace path runs every tick
        self.x_sat, self.f = rng.normal(size=3), 2.0 + 0.01 * rng.normal(size=3)
        self.palm, self.palm_jac = self.x_sat + 0.005 * rng.normal(size=3), rng.normal(size=(3, 7))
        self.f_jac = rng.normal(size=(3, 4))

    def motor_indices(self, effector: str) -> np.ndarray:
        return ARM if effector == "arm" else HAND

    def motor_limits(self, effector: str) -> tuple[np.ndarray, np.ndarray]:
        n = self.motor_indices(effector).size
        return np.full(n, -3.0), np.full(n, 3.0)

    def signal(self, sensor: str) -> np.ndarray | None:
        return self.x_sat if sensor == "x_sat" else self.f

    def signal_jacobian(self, sensor: str, effector: str) -> np.ndarray | None:
        return self.f_jac if (sensor, effector) == ("f_hand", "hand") else None

    def quantity(self, effector: str, type_: str) -> tuple[np.ndarray, np.ndarray] | None:
        return (self.palm, self.palm_jac) if (effector, type_) == ("arm", "x") else None

    def named_reference(self, name: str, sensor: str) -> np.ndarray | None:
        return None

    def apply(self, indices: np.ndarray, dq: np.ndarray) -> None:
        pass


def floor_single(plant: PresetPlant) -> Callable[[], np.ndarray]:
    e, g, dtau = np.zeros(3), np.zeros(7), np.zeros(7)
    damping, gain, cap = 0.5, 1.0, 0.05

    def tick() -> np.ndarray:
        s = plant.signal("x_sat")
        x, J = plant.quantity("arm", "x")
        np.subtract(x, s, out=e)
        np.matmul(e, J, out=g)
        phi = 0.5 * float(e @ e)
        gg = float(g @ g)
        w = phi / max(gg, (damping * phi) ** 2)
        np.multiply(g, -gain * w, out=dtau)
        norm2 = float(dtau @ dtau)
        if norm2 > cap * cap:
            np.multiply(dtau, cap / np.sqrt(norm2), out=dtau)
        plant.apply(ARM, dtau)
        return dtau

    return tick


def floor_two_level(plant: PresetPlant) -> Callable[[], np.ndarray]:
    e1, e2 = np.zeros(3), np.zeros(3)
    g1, g2 = np.zeros(11), np.zeros(11)  # embedded rows: arm columns, hand columns
    h, tmp, term, dtau = np.zeros(11), np.zeros(11), np.zeros(11), np.zeros(11)
    union = np.arange(11)
    damping, gain, cap = 0.5, 1.0, 0.05

    def tick() -> np.ndarray:
        s = plant.signal("x_sat")
        x, Jx = plant.quantity("arm", "x")
        np.subtract(x, s, out=e1)
        np.matmul(e1, Jx, out=g1[:7])
        phi1 = 0.5 * float(e1 @ e1)
        f = plant.signal("f_hand")
        Jf = plant.signal_jacobian("f_hand", "hand")
        np.subtract(f, 2.0, out=e2)
        np.matmul(e2, Jf, out=g2[7:])
        phi2 = 0.5 * float(e2 @ e2)
        # reach, the superior
        gg1 = float(g1 @ g1)
        eps1 = (damping * phi1) ** 2
        np.multiply(g1, -gain * phi1 / max(gg1, eps1), out=dtau)
        norm2 = float(dtau @ dtau)
        if norm2 > cap * cap:
            np.multiply(dtau, cap / np.sqrt(norm2), out=dtau)
            plant.apply(union, dtau)
            return dtau
        # touch in reach's nullspace: h = (I - w g1 g1^T) g2
        np.multiply(g1, float(g1 @ g2) / max(gg1, eps1), out=tmp)
        np.subtract(g2, tmp, out=h)
        gg2 = float(g2 @ g2)
        np.multiply(h, -gain * phi2 / max(gg2, (damping * phi2) ** 2), out=term)
        tt, dt, room = float(term @ term), float(dtau @ term), cap * cap - norm2
        if tt + 2 * dt <= room:
            np.add(dtau, term, out=dtau)
        else:
            np.multiply(term, (-dt + np.sqrt(max(dt * dt + tt * room, 0.0))) / tt, out=term)
            np.add(dtau, term, out=dtau)
        plant.apply(union, dtau)
        return dtau

    return tick


def per_tick_us(fns: list[Callable[[], object]], ticks: int, rounds: int) -> list[float]:
    """Best time per call of each function, in interleaved rounds (robust to a busy machine)."""
    best = [float("inf")] * len(fns)
    for _ in range(rounds):
        for k, fn in enumerate(fns):
            t0 = time.perf_counter()
            for _ in range(ticks):
                fn()
            best[k] = min(best[k], time.perf_counter() - t0)
    return [b / ticks * 1e6 for b in best]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=_args.positive, default=2000, help="ticks per timed round")
    ap.add_argument("--rounds", type=_args.positive, default=30)
    args = ap.parse_args()
    plant = PresetPlant()
    reach = Primitive(PotentialDef("reach", "x", "theta", "quadratic"), "x_sat", "arm", plant)
    touch = Primitive(PotentialDef("touch", "f", "theta", "quadratic", {"reference": 2.0}),
                      "f_hand", "hand", plant)
    single, double = Composite([reach]), Composite([touch, reach])
    cases = [
        ("reach (7 joints)", single, floor_single(plant)),
        ("touch <| reach (7 + 4 joints)", double, floor_two_level(plant)),
    ]
    for name, comp, floor in cases:  # the floor does the same work: same command
        comp.tick(plant)
        assert np.allclose(comp.dtau, floor(), rtol=1e-12, atol=1e-15), name
    print(f"{'controller':34} {'ours us':>9} {'floor us':>9} {'ratio':>6}")
    for name, comp, floor in cases:
        a, b = per_tick_us([lambda: comp.tick(plant), floor], args.ticks, args.rounds)
        print(f"{name:34} {a:9.2f} {b:9.2f} {a / b:6.2f}")


if __name__ == "__main__":
    main()
