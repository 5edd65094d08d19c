"""The best learned policy of a `cbl learn` run, and the run's curves normalised by it.

`cbl learn` normalises each episode by the best reward per transition any episode of the run
reached in its scene: the luckiest episode, an upper bound on what the optimal policy earns on
average. This script estimates that average from below: the best final greedy policy of the
run's trials, measured on episodes it did not train on.

1. screen: every trial's final policy (``trials/COND/trial-NNN.json``) runs ``--screen`` greedy
   episodes (no exploration, no learning, no stage restriction) in each scene of its stages;
2. shortlist: per scene, the ``--top`` policies with the best screening mean run ``--runs``
   more episodes on new seeds;
3. confirm: per scene, the shortlist's best runs ``--runs`` episodes on seeds again new, and
   that mean is the estimate (the shortlist's own best mean is biased upward by the choice).

Printed per scene: the run's optimum (best episode), the best policy and its confirmed mean
reward per transition, transitions and goal rate, and their ratio; then the run's curves by
window of episodes under both normalisers. ``--json FILE`` writes the estimate as a summary
(``{condition: {"optimum_per_scene": ...}}``) that ``benchmarks/dip.py --optimum`` reads.

    python benchmarks/best_policy.py RUN_DIR [--conditions staged concurrent] [--screen 2]
        [--top 6] [--runs 16] [--jobs 2] [--file programs/experiments.cbl] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
WINDOWS = ((0, 10), (10, 20), (20, 30), (30, 35), (35, 40), (40, 50), (50, 60), (60, 80),
           (80, 100), (100, 150), (150, 200))
SEED_BASE = {"screen": 71, "shortlist": 72, "confirm": 73}  # seed streams apart from training's

_worker: dict[str, Any] = {}


def _init(file: str, plant: dict[str, Any]) -> None:
    from cbl.lang.load import load_program
    from cbl.plants import make_plant, run_params

    checked = load_program(file)
    kind = plant["kind"]
    options = {k: v for k, v in plant.items() if k != "kind"}
    _worker.update(checked=checked, plant=make_plant(kind, checked.robot, **options),
                   params=run_params(kind, checked.robot))


def _evaluate(job: tuple[str, str, int, str, str, int]) -> tuple[str, int, str, list[tuple[float, int, bool]]]:
    """(path, condition, trial, scene, phase, runs) -> the runs' (reward per transition,
    transitions, goal)."""
    from cbl.learn.learner import interpreter_for, learner_from_policy
    from cbl.learn.trial_file import load_trial

    path, cond, trial, scene, phase, runs = job
    doc = load_trial(Path(path))
    learner = learner_from_policy(_worker["checked"], doc["policy"], np.random.default_rng(trial))
    interp = interpreter_for(_worker["checked"], _worker["plant"], learner,
                             params=_worker["params"], explore=False, learning=False)
    scene_index = sorted(_worker["checked"].robot.scenes).index(scene)
    out = []
    for k in range(runs):
        rng = np.random.default_rng([SEED_BASE[phase], trial, k, scene_index])
        seed = int(rng.integers(2**31 - 1))
        interp.rng.bit_generator.state = rng.bit_generator.state
        ep = interp.run_episode(doc["plan"]["program"], scene=scene, seed=seed)
        n = len(ep.top_transitions)
        out.append(((float(ep.reward) / n) if n else 0.0, n, bool(ep.goal)))
    return cond, trial, scene, out


def _reported_trials(run: Path, cond: str) -> list[int] | None:
    """The trials of ``cond`` the folder's summary.json reports (``trial_numbers``; a summary
    from before session 18 gives only their count, trials 0..N-1); None: no summary says."""
    try:
        s = json.loads((run / "summary.json").read_text(encoding="utf-8"))[cond]
        numbers = s.get("trial_numbers")
        if isinstance(numbers, list) and all(isinstance(t, int) for t in numbers):
            return numbers
        n = s["trials"]
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    return list(range(n)) if isinstance(n, int) and not isinstance(n, bool) and n > 0 else None


def _trials(ap: argparse.ArgumentParser, run: Path, conditions: list[str]) -> dict[str, list[dict[str, Any]]]:
    from cbl.errors import CblError
    from cbl.learn.trial_file import load_trial

    docs: dict[str, list[dict[str, Any]]] = {}
    for cond in conditions:
        files = sorted((run / "trials" / cond).glob("trial-*.json"))
        ran = _reported_trials(run, cond)
        if ran is not None:  # an earlier run's trials that this report is not of are not candidates
            files = [f for f in files if f.name in {f"trial-{t:03d}.json" for t in ran}]
        if not files:
            ap.error(f"{run}: no trials/{cond}/trial-*.json (a `cbl learn --out` folder)")
        try:
            docs[cond] = [dict(load_trial(f), path=str(f)) for f in files]
        except CblError as e:
            ap.error(str(e))
        undone = [Path(d["path"]).name for d in docs[cond] if not d["done"]]
        if undone:
            ap.error(f"{run}: {cond} has unfinished trials ({', '.join(undone[:3])}): resume the run first")
    return docs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, metavar="RUN_DIR")
    ap.add_argument("--conditions", nargs="+", default=["staged", "concurrent"],
                    help="conditions whose trials are candidates (they should learn one program)")
    ap.add_argument("--screen", type=int, default=2, help="screening runs per policy and scene")
    ap.add_argument("--top", type=int, default=6, help="policies shortlisted per scene")
    ap.add_argument("--runs", type=int, default=16, help="runs of each shortlisted policy, and of the best")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--file", type=Path, default=ROOT / "programs" / "experiments.cbl")
    ap.add_argument("--json", type=Path, default=None, metavar="FILE")
    a = ap.parse_args()
    if min(a.screen, a.top, a.runs, a.jobs) < 1:
        ap.error("--screen, --top, --runs and --jobs must be positive")
    from cbl.errors import CblError
    from cbl.lang.load import load_program
    from cbl.learn.curves import normalised_matrix, scene_optimum
    from cbl.learn.store import source_hash

    docs = _trials(ap, a.run, a.conditions)
    every = [d for ds in docs.values() for d in ds]
    programs = {d["plan"]["program"] for d in every}
    plants = {json.dumps(d["plan"].get("plant", {"kind": "mujoco"}), sort_keys=True) for d in every}
    if len(programs) != 1 or len(plants) != 1:
        ap.error(f"the conditions learn {sorted(programs)} on {sorted(plants)}: one program on one plant, please")
    try:
        if source_hash(a.file.read_bytes()) != every[0]["plan"]["file_hash"]:
            ap.error(f"{a.file} is not the file the run learned (its hash differs): --file FILE")
        robot = load_program(a.file).robot
    except (OSError, CblError) as e:
        ap.error(str(e))
    plant = json.loads(plants.pop())
    scenes = sorted({s for d in every for st in d["plan"]["stages"] for s in (st["scenes"] or robot.scenes)})
    best_episode = scene_optimum(every)

    t0 = time.perf_counter()
    ctx = mp.get_context("spawn")
    with ctx.Pool(a.jobs, initializer=_init, initargs=(str(a.file), plant)) as pool:
        def phase(name: str, picks: list[tuple[str, int, str]], runs: int) -> dict[tuple[str, int, str], list]:
            paths = {(c, d["plan"]["trial"]): d["path"] for c, ds in docs.items() for d in ds}
            jobs = [(paths[(c, t)], c, t, s, name, runs) for c, t, s in picks]
            return {(c, t, s): out for c, t, s, out in pool.imap_unordered(_evaluate, jobs)}

        screened = phase("screen", [(c, d["plan"]["trial"], s) for c, ds in docs.items() for d in ds
                                    for s in scenes], a.screen)
        shortlist = [key for s in scenes
                     for key in sorted((k for k in screened if k[2] == s),
                                       key=lambda k: -np.mean([o[0] for o in screened[k]]))[:a.top]]
        listed = phase("shortlist", shortlist, a.runs)
        winners = [max((k for k in listed if k[2] == s), key=lambda k: np.mean([o[0] for o in listed[k]]))
                   for s in scenes]
        confirmed = phase("confirm", winners, a.runs)
    wall = time.perf_counter() - t0

    n_policies = sum(len(ds) for ds in docs.values())
    print(f"{a.run}: {n_policies} final policies of {', '.join(a.conditions)} ({programs.pop()}); "
          f"{a.screen} screening runs each per scene, the best {a.top} per scene {a.runs} runs, the "
          f"best of those {a.runs} new runs; {wall / 60:.1f} min on {a.jobs} processes")
    print(f"{'scene':24s} {'best episode':>12s} {'best policy':>16s} {'its mean':>9s} "
          f"{'transitions':>11s} {'goal':>5s} {'ratio':>6s} {'screened mean':>13s}")
    estimate: dict[str, float] = {}
    for (c, t, s) in winners:
        out = confirmed[(c, t, s)]
        mean = float(np.mean([o[0] for o in out]))
        estimate[s] = mean
        everyone = float(np.mean([o[0] for k, v in screened.items() if k[2] == s for o in v]))
        opt = best_episode.get(s, float("nan"))
        print(f"{s:24s} {opt:12.4f} {f'{c} {t}':>16s} {mean:9.4f} {np.mean([o[1] for o in out]):11.2f} "
              f"{np.mean([o[2] for o in out]):5.2f} {mean / opt:6.2f} {everyone / opt:13.2f}")
    print("(screened mean: every final policy's screening runs, as a fraction of the best episode)")
    usable = {s: v for s, v in estimate.items() if v > 0.0}
    print("normalised reward per transition by window (by the best episode | by the best policy):")
    for cond, ds in docs.items():
        m1 = normalised_matrix(ds, best_episode)
        m2 = normalised_matrix(ds, {**best_episode, **usable})
        n = m1.shape[1]
        cells = [f"{lo}-{hi} {np.nanmean(m1[:, lo:hi]):.2f} | {np.nanmean(m2[:, lo:hi]):.2f}"
                 for lo, hi in WINDOWS if hi <= n]
        print(f"  {cond}: " + ", ".join(cells))
    if a.json is not None:
        from cbl.learn.store import write_atomic

        doc = {c: {"optimum_per_scene": {**best_episode, **usable}, "optimum_from": "best_policy",
                   "best_policy": {s: {"condition": c2, "trial": t2, "mean": estimate[s]}
                                   for c2, t2, s in winners}}
               for c in docs}
        write_atomic(a.json, json.dumps(doc, indent=1, allow_nan=False).encode("utf-8"), "summary")
        print(f"wrote {a.json}")


if __name__ == "__main__":
    sys.exit(main())
