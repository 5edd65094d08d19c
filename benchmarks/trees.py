"""The learned procedural trees of a ``cbl learn`` run against the paper's Fig. 8.

For every trial of one condition in RUN_DIR (``cbl learn ... --out RUN_DIR``: the trial files
under ``RUN_DIR/trials/CONDITION/``), psi of one action (default ``reach(x, arm)``) as the
trial left it, read from the trial's saved policy (JSON, validated as ``cbl learn --resume``
reads it). Its tree is taken as ``cbl learn`` draws it (``tree.txt``: sibling cells that choose
the same binding merged), and printed per run:

- cells and depth: the drawn tree's leaves, and its longest path of tests;
- the columns it splits on: how many trees split on each context column, how many on Fig. 8's
  three (position y, velocity y, volume) and on those alone;
- agreement: over the contexts of the trial's own recorded outcomes in which the object was
  perceived, the share in which psi's first choice binds the side of Fig. 8's rule (large:
  both arms or hands; moving along y: the side it moves toward; else the object's side), by
  the rule's arm; and where it does and where it does not, how often the binding psi chooses
  worked in the outcomes that tried it (near y = 0 either arm reaches a static ball).

Nothing runs: it reads the files, in seconds.

    python benchmarks/trees.py RUN_DIR [--condition staged] [--action 'reach(x, arm)']
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

import numpy as np
from _fig8 import COLUMNS, rule_arm  # benchmarks/_fig8.py: Fig. 8's rule


def shape(node, depth: int = 0) -> tuple[int, int, set[int]]:
    """Leaves, depth and the columns tested of a drawn tree (``tree_view``'s nodes)."""
    from cbl.learn.tree_view import ViewLeaf

    if node is None or isinstance(node, ViewLeaf):
        return 1, depth, set()
    a, da, ca = shape(node.left, depth + 1)
    b, db, cb = shape(node.right, depth + 1)
    return a + b, max(da, db), ca | cb | {node.column}


def feature_slices(encoder) -> list[tuple[str, slice]]:
    """Each feature psi reads and its columns in an encoded row, in the encoder's order."""
    from cbl.learn.features import feature_columns

    out, at = [], 0
    for f in encoder.features:
        n = len(feature_columns(f))
        out.append((f.name, slice(at, at + n)))
        at += n
    return out


def context_of(row: np.ndarray, slices: list[tuple[str, slice]]) -> dict[str, object]:
    """A recorded outcome's feature row as the context psi reads (None: not perceived)."""
    return {name: None if np.isnan(row[cols]).any() else row[cols] for name, cols in slices}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, help="a cbl learn --out folder")
    ap.add_argument("--condition", default="staged")
    ap.add_argument("--action", default="reach(x, arm)", help="the abstract action whose psi is read")
    a = ap.parse_args()

    from cbl.errors import CblError
    from cbl.learn.procedural import ProceduralPolicy
    from cbl.learn.trial_file import load_trial
    from cbl.robot import robot_by_name

    folder = a.run / "trials" / a.condition
    files = sorted(folder.glob("trial-*.json"))
    if not files:
        ap.error(f"no trial files in {folder}")
    robots: dict[str, object] = {}
    cells, depths, split_on = [], [], Counter()
    fig8_all = fig8_only = 0
    agree: Counter = Counter()
    asked: Counter = Counter()
    outcome: Counter = Counter()  # outcomes of the binding psi now chooses, by agreeing or not
    outcome_ok: Counter = Counter()
    for f in files:
        try:
            doc = load_trial(f)
            saved = doc["policy"]
            if not saved.get("procedural"):
                ap.error(f"{f}: the trial's policy has no procedural part")
            name = saved["meta"].get("robot", "dexter")
            robot = robots.setdefault(name, robot_by_name(name))
            psi = ProceduralPolicy.from_json(saved["procedural"], robot, np.random.default_rng(0))
        except CblError as e:
            ap.error(f"{f}: {e}")
        if a.action not in psi.models:
            ap.error(f"{f}: no psi for {a.action!r}; learned: {', '.join(psi.models)}")
        columns = psi.encoder.columns
        view, labels = psi.view(a.action)
        n, d, used = shape(view)
        names = {columns[i] for i in used}
        cells.append(n)
        depths.append(d)
        split_on.update(names)
        fig8_all += set(COLUMNS) <= names
        fig8_only += bool(names) and names <= set(COLUMNS)
        model = psi.models[a.action]
        chosen = model.choices.values  # each binding's resources, by the outcome's index
        slices = feature_slices(psi.encoder)
        for row, tried, ok in zip(np.asarray(model.x, dtype=float), model.binding, model.success):
            ctx = context_of(row, slices)
            arm = rule_arm(ctx)
            if arm is None:
                continue
            binding = psi.scores(a.action, ctx)[0][0]
            side = arm.split("_", 1)[1]  # the rule's side: a hand action's binding reads
            asked[arm] += 1  # the same (hand_left for arm_left)
            same = any(str(v).endswith("_" + side) for v in binding.values())
            agree[arm] += same
            if tuple(binding.values()) == tuple(chosen[tried]):  # this outcome was psi's choice
                outcome[same] += 1
                outcome_ok[same] += bool(ok)
    t = len(files)
    print(f"{a.condition}: psi of {a.action} in {t} trial(s) of {a.run}")
    print(f"  cells {np.mean(cells):.1f} on average (at most {max(cells)}), depth {np.mean(depths):.1f} "
          f"(at most {max(depths)})")
    print("  trees splitting on each column: "
          + ", ".join(f"{c} {k}" for c, k in split_on.most_common()))
    print(f"  on all of Fig. 8's columns ({', '.join(COLUMNS)}): {fig8_all} of {t}; on those alone: "
          f"{fig8_only} of {t}")
    total = sum(asked.values())
    if total:
        print(f"  psi's first choice is Fig. 8's arm in {sum(agree.values()) / total:.0%} of the "
              f"{total} perceived contexts of the trials' outcomes: "
              + ", ".join(f"{arm} {agree[arm] / asked[arm]:.0%} of {asked[arm]}" for arm in sorted(asked)))
        for same, what in ((True, "agrees with the rule"), (False, "does not")):
            if outcome[same]:
                print(f"  where psi's choice {what}, that binding worked in {outcome_ok[same] / outcome[same]:.0%} "
                      f"of the {outcome[same]} outcomes that tried it")
    return 0


if __name__ == "__main__":
    sys.exit(main())
