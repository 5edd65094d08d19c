"""One two-level control step of ours against mink's solve_ik on Dexter's left arm.

Ours: the composite ``touch(f_hand_left, hand_left) <| reach(x_sat, arm_left)`` on the MuJoCo
Dexter, in contact with the small ball (both levels defined): evaluating both potentials from the
plant (signals, Jacobians), the prioritized composition and the motor command (``Composite.tick``).
mink: ``solve_ik`` with a ``FrameTask`` on the same control point (position only) and a
``PostureTask``, QP solver daqp, plus ``Configuration.update`` (its kinematics). mink is an
optional benchmark dependency (``pip install 'cbl[bench]'``), never a runtime one.

    python benchmarks/vs_mink.py
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def best_us(fn, n: int = 2000, rounds: int = 5) -> float:
    best = float("inf")
    for _ in range(rounds):
        t = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t) / n)
    return best * 1e6


def ours() -> float:
    from cbl.control.compose import Composite
    from cbl.control.primitive import Primitive
    from cbl.lang.load import load_program
    from cbl.plants import run_params
    from cbl.runtime.interpreter import Interpreter
    from cbl.sim import load

    checked = load_program(ROOT / "programs" / "reach_touch_by_hand.cbl")
    plant = load(checked.robot)
    Interpreter(checked, plant, params=run_params("mujoco", checked.robot)).run_episode(
        "reach_touch_by_hand", scene="small_front", seed=0)  # ends touching the ball
    assert plant.signal("f_hand_left") is not None, "not in contact: the benchmark needs a touch"
    pots = checked.potentials
    touch = Primitive(pots["touch"], "f_hand_left", "hand_left", plant)
    reach = Primitive(pots["reach"], "x_sat", "arm_left", plant)
    comp = Composite([touch, reach], gain=0.0)  # gain 0: the command changes nothing
    comp.tick(plant)
    assert touch.defined and reach.defined
    return best_us(lambda: comp.tick(plant))


def theirs() -> float:
    import mink
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(ROOT / "robots" / "dexter" / "dexter.xml"))
    config = mink.Configuration(model, model.key("home").qpos.copy())
    frame = mink.FrameTask("left_cp", "site", position_cost=1.0, orientation_cost=0.0)
    posture = mink.PostureTask(model, cost=1e-2)
    posture.set_target_from_configuration(config)
    target = config.get_transform_frame_to_world("left_cp", "site")
    frame.set_target(mink.SE3.from_translation(target.translation() + np.array([0.05, 0.0, 0.0])))
    tasks = [frame, posture]
    q = config.q.copy()

    def step() -> None:
        config.update(q)
        mink.solve_ik(config, tasks, 0.01, "daqp", damping=1e-3)

    step()
    return best_us(step, n=500)


def main() -> None:
    import argparse

    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()  # (no options)
    a = ours()
    try:
        b = theirs()
    except ImportError:
        print(f"ours (touch <| reach, 4 + 7 joints): {a:.1f} us per step")
        print("mink is not installed: pip install 'cbl[bench]' to compare")
        return
    print(f"ours (touch <| reach, 4 + 7 joints, from plant signals): {a:7.1f} us per step")
    print(f"mink (FrameTask + PostureTask, daqp, update + solve_ik): {b:7.1f} us per step")
    print(f"ratio ours / mink: {a / b:.2f}")


if __name__ == "__main__":
    main()
