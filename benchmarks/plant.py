"""A REACHTOUCH episode on the MuJoCo plant against the same physics alone, and its real-time factor.

For each seed, ``reach_touch_by_hand`` (programs/reach_touch_by_hand.cbl, the paper's Fig. 4
policy) runs one episode through the interpreter on Dexter (default: scene small_front, 500 Hz
physics, 100 Hz control). Printed per episode:

- ticks and mj_steps: control ticks, and the physics steps they ran;
- episode: wall ms of ``run_episode`` (reset, controllers, predicates, interpreter, plant);
- bare: wall ms of the same ``mj_step`` calls alone, replayed from the episode's first state
  with the episode's recorded motor targets (mocap holder positions, disable flags) written
  before each call, so the physics (contacts, solver iterations) is the very same; the replay
  must end in the episode's final state, or the script says so;
- the ratio episode / bare (target <= 1.5) and the real-time factor (simulated s per wall s);
- a breakdown from one instrumented run per seed (exclusive timers around the plant's protocol calls,
  the controllers and the predicates): physics (mj_step), plant step (commit, kinematics,
  health, object-model sampling), reset, sensing (x_sat triangulation, occlusion rays, forces,
  Jacobians, context), control math (potentials, composition, predicates), and interpreter
  (everything else: the loop, states, binding, rewards, observers' hooks, timer overhead).
- mj_step's own time per tick inside the episodes (fastest of ``--repeats`` runs timing only
  it), against the bare replay's (on a quiet machine the same physics runs slower after a
  Python tick than after another mj_step: caches);

Then, for a fixed tick in contact (the left hand on the ball), the per-tick plant overhead: the
signals and Jacobians that touch <| reach reads, two applies and ``plant.step()``, against
``mj_step(m, d, substeps)`` from the same state.
Timing: fastest of ``--repeats`` runs of each episode and of 2 * repeats - 1 replays,
interleaved (the machine is shared: other processes only ever slow a run down); ``--clock
process`` times with this process's CPU time instead of wall time, which leaves out the time
other processes hold the core. Nothing is asserted.

    python benchmarks/plant.py [--seeds 0 1 2] [--scene small_front] [--repeats N] [--clock process]
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict
from pathlib import Path

import mujoco
import numpy as np

import cbl.sim
from cbl.errors import CblError
from cbl.control.compose import Composite
from cbl.lang.load import load_program
from cbl.plants import run_params
from cbl.runtime.interpreter import Interpreter
from cbl.runtime.predicates import Predicate
from cbl.sim.plant import MujocoPlant
import _args  # benchmarks/_args.py: the shared argument types

ROOT = Path(__file__).resolve().parents[1]
PROGRAM = "reach_touch_by_hand"
STATE = mujoco.mjtState.mjSTATE_INTEGRATION  # qpos, qvel, act, warm start, ctrl, mocap, ...
SENSING = ("signal", "signal_jacobian", "quantity", "context", "named_reference", "status",
           "percept")
clock = time.perf_counter  # or time.process_time (--clock process)
CATEGORIES = ("physics", "plant step", "reset", "sensing", "control math", "interpreter")


class Recording:
    """Patches ``mujoco.mj_step`` for one episode: the state before the first call, then the
    motor targets, mocap positions and disable flags each call stepped with (the plant skips
    the sensors on all but a tick's last substep), and the steps it ran."""

    def __init__(self) -> None:
        self.first: np.ndarray | None = None
        self.ctrl: list[np.ndarray] = []
        self.mocap: list[np.ndarray] = []
        self.nstep: list[int] = []
        self.flags: list[int] = []

    def __enter__(self) -> "Recording":
        self._step = step = mujoco.mj_step

        def recorded(m, d, nstep=1):
            if self.first is None:
                self.first = np.zeros(mujoco.mj_stateSize(m, STATE))
                mujoco.mj_getState(m, d, self.first, STATE)
            self.ctrl.append(d.ctrl.copy())
            self.mocap.append(d.mocap_pos.copy())
            self.nstep.append(nstep)
            self.flags.append(m.opt.disableflags)
            step(m, d, nstep)

        mujoco.mj_step = recorded
        return self

    def __exit__(self, *exc) -> None:
        mujoco.mj_step = self._step


class Split:
    """Exclusive wall time per category: a wrapped call's time minus its wrapped callees'."""

    def __init__(self) -> None:
        self.total: dict[str, float] = defaultdict(float)
        self._stack: list[float] = []
        self._undo: list[tuple[object, str, object]] = []

    def wrap(self, owner: object, name: str, category: str) -> None:
        fn = getattr(owner, name)
        stack, total = self._stack, self.total

        def timed(*a, **k):
            stack.append(0.0)
            t = clock()
            try:
                return fn(*a, **k)
            finally:
                dt = clock() - t
                total[category] += dt - stack.pop()
                if stack:
                    stack[-1] += dt

        self._undo.append((owner, name, fn))
        setattr(owner, name, timed)

    def undo(self) -> None:
        for owner, name, fn in reversed(self._undo):
            setattr(owner, name, fn)
        self._undo.clear()


def episode(checked, plant, scene: str, seed: int):
    interp = Interpreter(checked, plant, params=run_params("mujoco", checked.robot))
    t = clock()
    ep = interp.run_episode(PROGRAM, scene=scene, seed=seed)
    return clock() - t, ep, interp.ticks


def bare(plant, rec: Recording) -> float:
    """Wall s of the recorded mj_step calls from the recorded first state."""
    m, d = plant.model, plant.data
    mujoco.mj_setState(m, d, rec.first, STATE)
    ctrl, mocap, nstep, step = rec.ctrl, rec.mocap, rec.nstep, mujoco.mj_step
    opt, flags0 = m.opt, m.opt.disableflags
    t = clock()
    for c, p, n, f in zip(ctrl, mocap, nstep, rec.flags):
        d.ctrl[:] = c
        d.mocap_pos[:] = p
        opt.disableflags = f
        step(m, d, n)
    dt = clock() - t
    opt.disableflags = flags0
    return dt


def breakdown(checked, plant, scene: str, seed: int) -> tuple[dict[str, float], float]:
    """Exclusive seconds per category over one instrumented episode, and its wall s."""
    split = Split()
    split.wrap(mujoco, "mj_step", "physics")
    split.wrap(MujocoPlant, "step", "plant step")
    split.wrap(MujocoPlant, "reset", "reset")
    for name in SENSING:
        split.wrap(MujocoPlant, name, "sensing")
    split.wrap(Composite, "tick", "control math")
    split.wrap(Predicate, "running", "control math")
    split.wrap(Predicate, "idle", "control math")
    try:
        wall, _, _ = episode(checked, plant, scene, seed)
    finally:
        split.undo()
    out = dict(split.total)
    out["interpreter"] = wall - sum(out.values())
    return out, wall


def physics_inside(checked, plant, scene: str, seed: int) -> float:
    """Wall s of the mj_step calls inside one episode (only they are timed)."""
    step, total = mujoco.mj_step, [0.0]

    def timed(m, d, nstep=1):
        t = clock()
        step(m, d, nstep)
        total[0] += clock() - t

    mujoco.mj_step = timed
    try:
        episode(checked, plant, scene, seed)
    finally:
        mujoco.mj_step = step
    return total[0]


def report_episodes(checked, plant, scene: str, seeds: list[int], repeats: int) -> None:
    print(f"{PROGRAM} on Dexter in MuJoCo, scene {scene}, physics {1 / plant.model.opt.timestep:g} Hz, "
          f"control {1 / plant.control_dt:g} Hz ({plant.substeps} substeps), fastest of {repeats}"
          + (" (process CPU time)" if clock is time.process_time else ""))
    print(f"  {'seed':>4} {'goal':>5} {'ticks':>6} {'steps':>6} {'episode ms':>11} {'bare ms':>8} "
          f"{'ratio':>6} {'x real time':>11}")
    sums = np.zeros(4)
    shares: dict[str, float] = defaultdict(float)
    physics = 0.0  # mj_step seconds inside the instrumented episodes
    for seed in seeds:
        with Recording() as rec:
            wall, ep, ticks = episode(checked, plant, scene, seed)
        final = np.concatenate([plant.data.qpos, plant.data.qvel])
        walls, bares = [wall], [bare(plant, rec)]
        same = np.array_equal(final, np.concatenate([plant.data.qpos, plant.data.qvel]))
        for _ in range(repeats - 1):  # interleaved, so that both see the same load
            walls.append(episode(checked, plant, scene, seed)[0])
            bares += [bare(plant, rec), bare(plant, rec)]
        w, b, steps = min(walls), min(bares), sum(rec.nstep)
        sim = ticks * plant.control_dt
        print(f"  {seed:>4} {str(ep.goal):>5} {ticks:>6} {steps:>6} {w * 1e3:>11.1f} {b * 1e3:>8.1f} "
              f"{w / b:>6.2f} {sim / w:>11.1f}" + ("" if same else "  (replay diverged!)"))
        sums += (w, b, ticks, steps)
        split, instrumented = breakdown(checked, plant, scene, seed)
        for k, v in split.items():
            shares[k] += v / instrumented
        physics += min(physics_inside(checked, plant, scene, seed) for _ in range(repeats))
    w, b, ticks, steps = sums
    print(f"  all  {'':>5} {ticks:>6.0f} {steps:>6.0f} {w * 1e3:>11.1f} {b * 1e3:>8.1f} {w / b:>6.2f} "
          f"{ticks * plant.control_dt / w:>11.1f}   (target ratio <= 1.5)")
    print(f"  per tick: episode {w / ticks * 1e6:.0f} us, bare {b / ticks * 1e6:.0f} us, "
          f"overhead {(w - b) / ticks * 1e6:.0f} us")
    print("  breakdown (instrumented runs, share of their wall time): " + ", ".join(
        f"{k} {shares[k] / len(seeds):.0%}" for k in CATEGORIES))
    print(f"  mj_step inside the episodes {physics / ticks * 1e6:.0f} us per tick vs "
          f"{b / ticks * 1e6:.0f} us replayed bare")


def settle(plant) -> None:
    """Reach the small ball in front and close the hand on it (the plant-agnostic scripted loops
    of cbl/kinematic/scripted.py)."""
    from cbl.kinematic.scripted import reach_step, touch_step

    plant.reset("small_front", 0)
    for _ in range(400):
        reach_step(plant, "arm_left", gain=0.1, damping=0.01)
        touch_step(plant, "hand_left", reference=2.0, gain=0.3)
        plant.step()


def bare_tick(plant, ticks: int) -> float:
    """mj_step's time per tick as the plant steps it (``plant.physics``: sensors on the last
    substep only)."""
    physics = plant.physics
    t = clock()
    for _ in range(ticks):
        physics()
    return (clock() - t) / ticks


def plant_tick(plant, ticks: int) -> float:
    arm, hand = plant.motor_indices("arm_left"), plant.motor_indices("hand_left")
    da, dh = np.full(7, 1e-5), np.full(4, 1e-5)
    t = clock()
    for k in range(ticks):
        plant.quantity("arm_left", "x")
        plant.signal("x_sat")
        plant.signal("f_hand_left")
        plant.signal_jacobian("f_hand_left", "hand_left")
        s = 1.0 if k % 2 else -1.0
        plant.apply(arm, s * da)
        plant.apply(hand, s * dh)
        plant.step()
    return (clock() - t) / ticks


def report_tick(plant, chunks: int) -> None:
    settle(plant)
    contacts = plant.data.ncon
    bares, ticks = [], []
    for _ in range(chunks):
        bares.append(bare_tick(plant, 20))
        ticks.append(plant_tick(plant, 20))
    b, t = min(bares), min(ticks)
    print(f"one tick in contact ({contacts} contacts), fastest of {chunks} chunks of 20 ticks: "
          f"plant {t * 1e6:.0f} us vs bare mj_step x{plant.substeps} {b * 1e6:.0f} us "
          f"(ratio {t / b:.2f}; overhead {(t - b) * 1e6:.0f} us)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--scene", default="small_front")
    ap.add_argument("--repeats", type=_args.positive, default=7, help="runs of each episode; fastest kept")
    ap.add_argument("--chunks", type=_args.positive, default=60, help="chunks of 20 ticks for the tick figure")
    ap.add_argument("--clock", choices=("wall", "process"), default="wall")
    ap.add_argument("--physics-hz", type=_args.rate, default=500.0)
    ap.add_argument("--control-hz", type=_args.rate, default=100.0)
    a = ap.parse_args()
    global clock
    clock = time.process_time if a.clock == "process" else time.perf_counter
    checked = load_program(ROOT / "programs" / f"{PROGRAM}.cbl")
    if a.scene not in checked.robot.scenes:
        ap.error(f"--scene {a.scene}: robot dexter's scenes are {', '.join(checked.robot.scenes)}")
    try:
        plant = cbl.sim.load(checked.robot, physics_hz=a.physics_hz, control_hz=a.control_hz)
    except CblError as e:
        ap.error(e.message)
    episode(checked, plant, a.scene, a.seeds[0])  # warm up (imports, first allocations)
    report_episodes(checked, plant, a.scene, a.seeds, a.repeats)
    report_tick(plant, a.chunks)


if __name__ == "__main__":
    main()
