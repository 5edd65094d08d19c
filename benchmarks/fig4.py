"""The greedy policy learned in staged's constrained stage against the paper's Fig. 4 policy.

For each of ``--trials`` staged trials (experiment ``staged`` of programs/experiments.cbl, its
first stage only: 30 episodes with the left arm and hand on small_front and small_hidden), the
learned policy runs greedily (no exploration, no learning) and Fig. 4's policy written by hand
(``reach_touch_by_hand``: ``touch <| reach`` in every state but those with nothing in view,
where SACCADETRACK searches) runs on the same scenes and seeds, ``--repeats`` times per scene,
both restricted to the left arm and hand as in the stage. Printed per policy and scene: the
share of runs at the goal and the mean state transitions (the figure of merit is one reward
over them), then the commonest paths, one state and action per step.

    python benchmarks/fig4.py [--trials 20] [--repeats 4] [--plant mujoco] [--physics-hz 500]
"""

from __future__ import annotations

import argparse
import re
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
import _args  # benchmarks/_args.py: the shared argument types

ROOT = Path(__file__).resolve().parents[1]
FILE = ROOT / "programs" / "experiments.cbl"
SCENES = ("small_front", "small_hidden")
ONLY = frozenset({"arm_left", "hand_left"})


def short(action: str) -> str:
    """``touch(f, hand) <| reach(x, arm)`` -> ``touch<|reach``."""
    return "<|".join(re.sub(r"\(.*?\)", "", p).strip() for p in action.split("<|"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=_args.positive, default=20)
    ap.add_argument("--repeats", type=_args.positive, default=4, help="greedy runs per scene and trial")
    ap.add_argument("--plant", default="mujoco", choices=("mujoco", "kinematic"))
    ap.add_argument("--physics-hz", type=_args.rate, default=None)
    ap.add_argument("--paths", type=_args.positive, default=12, help="commonest paths shown per policy")
    a = ap.parse_args()

    from cbl.lang.load import load_program
    from cbl.learn.learner import interpreter_for, learner_from_policy
    from cbl.learn.plan import plan_of
    from cbl.learn.trial import run_trial
    from cbl.plants import make_plant, rate_options, run_params
    from cbl.runtime.interpreter import Interpreter

    from cbl.errors import CblError

    try:
        options = dict(rate_options(a.plant, a.physics_hz))
    except CblError as e:
        ap.error(str(e).removeprefix("error: "))
    checked = load_program(FILE)
    robot = checked.robot
    params = run_params(a.plant, robot)
    exp = checked.experiments["staged"]
    stage = exp.stages[0].episodes
    runs: dict[tuple[str, str], list[tuple[bool, int]]] = defaultdict(list)
    paths: dict[str, Counter] = defaultdict(Counter)
    for trial in range(a.trials):
        plant = make_plant(a.plant, robot, **options)
        plan = plan_of(exp, seed=0, trial=trial, episodes=stage)
        doc = run_trial(checked, plan, plant, greedy_runs=False, params=params)
        learner = learner_from_policy(checked, doc["policy"], np.random.default_rng(trial))
        policies = (("learned", "reach_touch",
                     interpreter_for(checked, plant, learner, params=params, explore=False,
                                     learning=False)),
                    ("Fig. 4", "reach_touch_by_hand", Interpreter(checked, plant, params=params)))
        for k in range(a.repeats):
            for j, scene in enumerate(SCENES):
                seed = 1000 * trial + 10 * k + j
                for name, program, interp in policies:
                    ep = interp.run_episode(program, scene=scene, seed=seed, only=ONLY)
                    top = ep.top_transitions
                    runs[(name, scene)].append((ep.goal, len(top)))
                    if top:
                        steps = " ".join(f"{''.join(t.state)}>{short(t.action_text)}" for t in top)
                        paths[name][f"{scene}: {steps} {''.join(top[-1].next_state)}"] += 1
    rate = "" if a.physics_hz is None else f" at {a.physics_hz:g} Hz physics"
    print(f"staged's first stage ({stage} episodes, left arm and hand) on {a.plant}{rate}, "
          f"{a.trials} trials x {a.repeats} greedy runs per scene")
    print(f"  {'policy':8s} {'scene':13s} {'runs':>5s} {'goal':>5s} {'transitions':>12s}")
    for name in ("learned", "Fig. 4"):
        for scene in SCENES:
            v = runs[(name, scene)]
            goal = np.mean([g for g, _ in v])
            n = np.mean([t for _, t in v])
            print(f"  {name:8s} {scene:13s} {len(v):5d} {goal:5.2f} {n:12.2f}")
        every = [r for s in SCENES for r in runs[(name, s)]]
        goal = np.mean([g for g, _ in every])
        print(f"  {name:8s} {'both':13s} {len(every):5d} {goal:5.2f} "
              f"{np.mean([t for _, t in every]):12.2f}")
    for name in ("learned", "Fig. 4"):
        print(f"commonest paths, {name}:")
        for p, c in paths[name].most_common(a.paths):
            print(f"  {c:3d}  {p}")


if __name__ == "__main__":
    main()
