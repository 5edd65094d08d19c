"""The staged dip against a perfect procedural policy: how much of it psi could win back.

Runs the first ``--episodes`` episodes of ``--trials`` staged trials (experiment ``staged`` of
programs/experiments.cbl) twice, on the same seeds:

- ``learned``: as ``cbl learn`` runs them;
- ``rule``: psi replaced by the rule of the paper's Fig. 8 applied to the perceived context
  (volume above 0.004 m^3: both arms and hands; moving along y faster than 0.05 m/s: the side
  it moves toward; else the object's side). The bindings the rule allows come first, in the
  learned ranking's order, then the others; while the object is not perceived the learned
  ranking decides. The declarative policy learns as usual.

Printed: normalised reward per state transition (one optimum per scene, the best either run
reached there, as ``cbl learn`` shares it between conditions) in windows of episodes, and the
rich stage's episodes by how many times the trial had met that scene in the rich stage (at the
first meeting psi has no outcome of that scene to go on).

    python benchmarks/dip.py [--trials 30] [--episodes 60] [--jobs 2] [--plant mujoco]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import time
from collections import defaultdict
from pathlib import Path
from typing import Any, Mapping

import numpy as np
from _fig8 import rule_arm  # benchmarks/_fig8.py: Fig. 8's rule

ROOT = Path(__file__).resolve().parents[1]
FILE = ROOT / "programs" / "experiments.cbl"
WINDOWS = ((0, 10), (10, 20), (20, 30), (30, 35), (35, 40), (40, 50), (50, 60), (60, 80),
           (80, 100), (100, 150), (150, 200))


def run_one(job: tuple[str, int, int, str]) -> tuple[str, int, dict[str, Any]]:
    mode, trial, episodes, plant_kind = job
    from cbl.lang.load import load_program
    from cbl.learn.procedural import ProceduralPolicy
    from cbl.learn.learner import new_learner
    from cbl.learn.plan import on_plant, plan_of, with_program
    from cbl.learn.trial import run_trial
    from cbl.plants import make_plant, run_params

    class RulePsi(ProceduralPolicy):
        def scores(self, action_key, context, only=None):
            ranked = super().scores(action_key, context, only)
            arm = rule_arm(context)
            if arm is None:
                return ranked
            hand = arm.replace("arm_", "hand_")

            def follows(binding: Mapping[str, str]) -> bool:
                return all(r == arm if r.startswith("arm_") else r == hand if r.startswith("hand_")
                           else True for r in binding.values())

            return [x for x in ranked if follows(x[0])] + [x for x in ranked if not follows(x[0])]

    checked = load_program(FILE)
    assert checked.robot is not None
    plan = with_program(plan_of(checked.experiments["staged"], seed=0, trial=trial,
                                episodes=episodes), FILE, checked)
    plan = on_plant(plan, checked.robot, plant_kind)
    learner = new_learner(checked, plan.program, np.random.default_rng([plan.seed, plan.trial]))
    if mode == "rule":  # the same object, its ranking replaced (the same draws of its rng)
        learner.procedural.__class__ = RulePsi
    doc = run_trial(checked, plan, make_plant(plant_kind, checked.robot), learner=learner,
                    params=run_params(plant_kind, checked.robot), greedy_runs=False)
    return mode, trial, doc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--episodes", type=int, default=60)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--plant", default="mujoco", choices=("mujoco", "kinematic"))
    ap.add_argument("--optimum", type=Path, default=None, metavar="SUMMARY.json",
                    help="normalise by staged's optimum_per_scene in a `cbl learn` run's summary "
                         "(a full run's: its best episodes are better than 60 episodes' best)")
    a = ap.parse_args()
    from cbl.lang.load import load_program
    from cbl.learn.curves import normalised_matrix, scene_optimum

    switch = load_program(FILE).experiments["staged"].stages[0].episodes
    if a.trials < 1 or a.episodes <= switch or a.jobs < 1:
        ap.error(f"--trials and --jobs must be positive, --episodes above {switch} (the switch)")

    saved = _saved_optimum(ap, a.optimum) if a.optimum is not None else {}
    jobs = [(mode, t, a.episodes, a.plant) for mode in ("learned", "rule") for t in range(a.trials)]
    docs: dict[str, dict[int, dict[str, Any]]] = defaultdict(dict)
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(a.jobs) as pool:
        for mode, trial, doc in pool.imap_unordered(run_one, jobs):
            docs[mode][trial] = doc
    wall = time.perf_counter() - t0
    every = [d for m in docs.values() for d in m.values()]
    optimum = {**scene_optimum(every), **saved}
    windows = [(lo, hi) for lo, hi in WINDOWS if hi <= a.episodes]
    print(f"staged, {a.trials} trials x {a.episodes} episodes on {a.plant}, learned psi and "
          f"Fig. 8's rule; {wall / 60:.1f} min on {a.jobs} processes; optimum per scene "
          f"{'of ' + str(a.optimum) if a.optimum else 'of these runs'}: "
          + ", ".join(f"{k} {v:.3f}" for k, v in sorted(optimum.items())))
    print("normalised reward per transition by window of episodes:")
    print(f"  {'psi':8s} " + " ".join(f"{f'{lo}-{hi}':>7s}" for lo, hi in windows))
    for mode in ("learned", "rule"):
        m = normalised_matrix([docs[mode][t] for t in range(a.trials)], optimum)
        print(f"  {mode:8s} " + " ".join(f"{np.nanmean(m[:, lo:hi]):7.2f}" for lo, hi in windows))
    print(f"the rich stage by meeting of the episode's scene there (episodes {switch}-"
          f"{switch + 9} | {switch + 10} on):")
    for mode in ("learned", "rule"):
        by: dict[tuple[bool, int], list[float]] = defaultdict(list)
        for t in range(a.trials):
            row = normalised_matrix([docs[mode][t]], optimum)[0]
            met: dict[str, int] = defaultdict(int)
            for r in docs[mode][t]["records"][switch:]:
                k = min(met[r["scene"]], 3)
                met[r["scene"]] += 1
                by[(r["episode"] >= switch + 10, k)].append(row[r["episode"]])
        cells = [" ".join(f"{'1st 2nd 3rd 4th+'.split()[k]} {np.mean(by[(late, k)]):.2f} "
                          f"(n={len(by[(late, k)])})" for k in range(4) if by[(late, k)])
                 for late in (False, True)]
        print(f"  {mode:8s} " + " | ".join(c for c in cells if c))


def _saved_optimum(ap: argparse.ArgumentParser, path: Path) -> dict[str, float]:
    import json

    try:
        got = json.loads(path.read_text())["staged"]["optimum_per_scene"]
        return {str(k): float(v) for k, v in got.items()}
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        ap.error(f"{path}: no staged optimum_per_scene in it ({type(e).__name__}: {e})")


if __name__ == "__main__":
    main()
