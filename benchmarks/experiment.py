"""Wall time of the paper's Fig. 5 run (staged, concurrent, flat: 3 x 100 trials x 200 episodes).

By default a sample of trials per condition runs in this process, as ``cbl learn`` runs them
(the robot's run parameters, the greedy runs after learning), with timers around the plant's
physics (MuJoCo's substeps, ``plant.physics``; the kinematic plant's whole ``plant.step``), the
rest of the plant's step (MuJoCo: kinematics, health checks, perception), the control
(controllers, their signals and Jacobians, predicates and the interpreter's loop) and learning
(Q-learning, psi's ranking and recording, tree fits); the full run's wall time on this
machine is extrapolated from it for ``--jobs`` parallel processes. ``--full`` runs the real
thing through ``cbl learn`` and times it, then prints the shares from a timed sample of
``--sample`` trials per condition (0: none).

    python benchmarks/experiment.py --plant mujoco --sample 2
    python benchmarks/experiment.py --plant mujoco --sample 2 --physics-hz 200
    python benchmarks/experiment.py --plant kinematic --sample 4
    python benchmarks/experiment.py --plant kinematic --full --jobs 2 --out DIR
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
import _args  # benchmarks/_args.py: the shared argument types

ROOT = Path(__file__).resolve().parents[1]
FILE = ROOT / "programs" / "experiments.cbl"
CONDITIONS = ("staged", "concurrent", "flat")


class Timer:
    def __init__(self) -> None:
        self.total = 0.0

    def wrap(self, obj, name: str) -> None:
        fn = getattr(obj, name)
        timer = self

        def timed(*a, **k):
            t = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                timer.total += time.perf_counter() - t

        setattr(obj, name, timed)


def sample(plant_kind: str, trials: int, episodes: int, **options: float) -> dict[str, float]:
    from cbl.lang.load import load_program
    from cbl.learn import binder as binder_mod
    from cbl.learn import declarative, procedural
    from cbl.learn.plan import plan_of
    from cbl.learn.trial import run_trial
    from cbl.plants import make_plant, run_params

    checked = load_program(FILE)
    physics, step, learning = Timer(), Timer(), Timer()
    learning.wrap(declarative.QPolicy, "choose")
    learning.wrap(declarative.QPolicy, "observe")
    learning.wrap(binder_mod.ProceduralBinder, "rank")
    learning.wrap(binder_mod.ProceduralBinder, "record")
    learning.wrap(procedural.ProceduralPolicy, "fit")
    out: dict[str, float] = {}
    total_wall = 0.0
    for cond in CONDITIONS:
        t0 = time.perf_counter()
        for trial in range(trials):
            plant = make_plant(plant_kind, checked.robot, **options)
            step.wrap(plant, "step")
            if hasattr(plant, "physics"):  # MuJoCo: its substeps alone, inside step
                physics.wrap(plant, "physics")
            plan = plan_of(checked.experiments[cond], seed=0, trial=trial, episodes=episodes)
            # as cbl learn runs a trial: the robot's run parameters for this plant (tick
            # budgets, restores, ...), and the greedy runs after learning
            run_trial(checked, plan, plant, params=run_params(plant_kind, checked.robot))
        wall = time.perf_counter() - t0
        out[cond] = wall / trials
        total_wall += wall
    if physics.total:  # the plant's step, less its physics: kinematics, health, perception
        out["physics"], out["plant"] = physics.total / total_wall, (step.total - physics.total) / total_wall
    else:  # a plant whose step is its physics (the kinematic model)
        out["physics"], out["plant"] = step.total / total_wall, 0.0
    out["learning"] = learning.total / total_wall
    out["control"] = 1.0 - out["physics"] - out["plant"] - out["learning"]
    return out


def shares(s: dict[str, float]) -> str:
    plant = f", the rest of the plant's step {s['plant']:.0%}" if s["plant"] else ""
    return (f"physics {s['physics']:.0%}{plant}, control {s['control']:.0%}, "
            f"learning {s['learning']:.0%}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--plant", default="mujoco", choices=("mujoco", "kinematic"))
    ap.add_argument("--sample", type=_args.nonnegative, default=2,
                    help="trials per condition to time (with --full, 0: none)")
    ap.add_argument("--episodes", type=_args.positive, default=200)
    ap.add_argument("--trials", type=_args.positive, default=100, help="trials of the full run")
    ap.add_argument("--jobs", type=_args.positive, default=os.cpu_count() or 1)
    ap.add_argument("--physics-hz", type=_args.rate, help="MuJoCo's physics rate (default: the plant's, 500)")
    ap.add_argument("--full", action="store_true", help="run the whole thing with cbl learn")
    ap.add_argument("--out", type=Path, help="with --full: keep cbl learn's outputs here (else a "
                    "temporary folder)")
    a = ap.parse_args()
    if a.sample == 0 and not a.full:
        ap.error("--sample 0 needs --full: there is nothing else to time")
    options = {"physics_hz": a.physics_hz} if a.physics_hz else {}
    label = a.plant + (f" at {a.physics_hz:g} Hz physics" if a.physics_hz else "")
    if a.full:
        with tempfile.TemporaryDirectory() as tmp:
            out = str(a.out) if a.out else tmp
            t = time.perf_counter()
            cmd = [sys.executable, "-m", "cbl.cli", "learn", str(FILE), "--out", out,
                   "--plant", a.plant, "--trials", str(a.trials), "--episodes", str(a.episodes),
                   "--jobs", str(a.jobs)]
            if a.physics_hz:
                cmd += ["--physics-hz", str(a.physics_hz)]
            for c in CONDITIONS:
                cmd += ["--experiment", c]
            subprocess.run(cmd, check=True)
            wall = time.perf_counter() - t
        print(f"full Fig. 5 run, {label}: 3 x {a.trials} x {a.episodes} in {wall / 60:.1f} min "
              f"on {a.jobs} processes")
        if a.sample > 0:  # the shares, from a timed sample in this process (cbl learn's own
            s = sample(a.plant, a.sample, a.episodes, **options)  # processes carry no timers)
            print(f"  shares of the time ({a.sample} timed trial(s) per condition in one process): "
                  + shares(s))
        return
    s = sample(a.plant, a.sample, a.episodes, **options)
    per_trial = sum(s[c] for c in CONDITIONS)
    full = per_trial * a.trials / a.jobs
    print(f"plant {label}, {a.sample} trial(s) x {a.episodes} episodes per condition, one process")
    for c in CONDITIONS:
        print(f"  {c:<11} {s[c]:8.1f} s per trial  ({s[c] / a.episodes * 1000:6.1f} ms per episode)")
    print(f"  shares of the time: {shares(s)}")
    print(f"full Fig. 5 run (3 x {a.trials} x {a.episodes}) on {a.jobs} processes: "
          f"~{full / 60:.1f} min (target < 15 min); ratio to target {full / 900:.2f}")


if __name__ == "__main__":
    main()
