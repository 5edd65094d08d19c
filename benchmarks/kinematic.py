"""The kinematic Dexter's speed, against the MuJoCo plant where it loads.

Prints, for each plant:
- us per control tick of the plant alone, shaped like a touch <| reach tick: the arm's x
  quantity, x_sat and its Jacobian, the hand's forces and their Jacobian, two applies, a step
  (the hand in contact, the arm moving, so kinematics and contact are computed every tick);
- scripted reach-touch episodes per second (cbl.kinematic.scripted, plain numpy loops);
- interpreter episodes per second of programs/reach_touch_by_hand.cbl on small_front (the
  real controllers and predicates), and its us per tick;
then the MuJoCo / kinematic ratios. Wall-clock figures: nothing here is asserted. The scripted
episodes end when the touch holds, which the scripted controller reaches on the kinematic plant
and not in MuJoCo (where each runs its full 4 s): their ratio compares episodes of different
lengths, so read the tick ratios for speed. ``--episodes`` is the kinematic plant's count; the
MuJoCo plant runs 5.

    python benchmarks/kinematic.py [--ticks N] [--episodes N]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from cbl.kinematic import KinematicPlant
from cbl.kinematic.scripted import reach_step, reach_touch, touch_step
from cbl.lang.load import load_program
from cbl.plants import run_params
from cbl.robot import robot_by_name
from cbl.runtime.interpreter import Interpreter
import _args  # benchmarks/_args.py: the shared argument types

PROGRAM = Path(__file__).resolve().parents[1] / "programs" / "reach_touch_by_hand.cbl"


def plant_tick_us(plant, ticks: int) -> float:
    """us per protocol tick, the left hand touching the small ball in front."""
    plant.reset("small_front", 0)
    for _ in range(150):  # reach and touch first
        reach_step(plant, "arm_left")
        touch_step(plant, "hand_left")
        plant.step()
    arm, hand = plant.motor_indices("arm_left"), plant.motor_indices("hand_left")
    wiggle = [np.full(7, 1e-4), np.full(7, -1e-4)]
    dh = np.zeros(4)
    t0 = time.perf_counter()
    for i in range(ticks):
        plant.quantity("arm_left", "x")
        plant.signal("x_sat")
        plant.signal_jacobian("x_sat", "arm_left")
        if plant.signal("f_hand_left") is not None:
            plant.signal_jacobian("f_hand_left", "hand_left")
        plant.apply(arm, wiggle[i & 1])
        plant.apply(hand, dh)
        plant.step()
    return (time.perf_counter() - t0) / ticks * 1e6


def scripted_episodes_per_s(plant, episodes: int) -> tuple[float, int]:
    t0 = time.perf_counter()
    ok = 0
    for seed in range(episodes):
        plant.reset("small_front", seed)
        ok += reach_touch(plant, "arm_left", seconds=4.0).touched
    return episodes / (time.perf_counter() - t0), ok


def interpreter_episodes(plant, checked, episodes: int, kind: str) -> tuple[float, float, int]:
    # the run parameters each plant's description gives (MuJoCo's gains are its own)
    interp = Interpreter(checked, plant, params=run_params(kind, checked.robot))
    t0 = time.perf_counter()
    ticks = ok = 0
    for seed in range(episodes):
        ep = interp.run_episode("reach_touch_by_hand", scene="small_front", seed=seed,
                                only=["arm_left", "hand_left"])
        ticks += interp.ticks
        ok += ep.goal
    wall = time.perf_counter() - t0
    return episodes / wall, wall / max(ticks, 1) * 1e6, ok


def mujoco_plant(robot):
    try:
        from cbl.sim import load
    except ImportError as e:  # mujoco is a dependency, but a broken install should not stop us
        print(f"MuJoCo plant unavailable: {e}")
        return None
    return load(robot)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=_args.positive, default=5000)
    ap.add_argument("--episodes", type=_args.positive, default=20)
    args = ap.parse_args()
    robot = robot_by_name("dexter")
    checked = load_program(PROGRAM)
    plants = {"kinematic": KinematicPlant(robot)}
    mj = mujoco_plant(robot)
    if mj is not None:
        plants["mujoco"] = mj
    results = {}
    for name, plant in plants.items():
        tick = plant_tick_us(plant, args.ticks if name == "kinematic" else args.ticks // 5)
        eps, ok = scripted_episodes_per_s(plant, args.episodes if name == "kinematic" else 5)
        n = args.episodes if name == "kinematic" else 5
        ieps, itick, iok = interpreter_episodes(plant, checked, n, name)
        results[name] = (tick, eps, ieps, itick)
        print(f"{name:9s}  plant tick {tick:8.1f} us   scripted reach-touch {eps:7.1f} episodes/s "
              f"({ok} touched)   interpreter {ieps:6.1f} episodes/s, {itick:6.1f} us/tick "
              f"({iok}/{n} goals)")
    if "mujoco" in results:
        k, m = results["kinematic"], results["mujoco"]
        print(f"ratios (mujoco / kinematic): plant tick {m[0] / k[0]:.1f}x, scripted episodes "
              f"{k[1] / m[1]:.1f}x (episodes of different lengths: see the docstring), "
              f"interpreter episodes {k[2] / m[2]:.1f}x, interpreter tick {m[3] / k[3]:.1f}x")


if __name__ == "__main__":
    main()
