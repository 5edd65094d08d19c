"""Learning curves: the paper's figure of merit over trials, and the summary a researcher wants.

Per episode: reward per state transition of the top program, normalised by the optimum of that
episode's scene. The optimum of a scene is the best reward per transition any trial of the
program reached there, in its greedy runs or in training, over every condition of the run that
learns that program (the optimal policy's value is the most any run can earn, so the best run
seen is its estimate; staged and concurrent, both REACHTOUCH, share it). An epsilon-greedy
learner then tops out near 1 - epsilon (0.8 for the paper's 0.2). The spread is the standard
deviation over trials.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from cbl.learn.reward import best_per_scene


@dataclass(frozen=True)
class Curve:
    condition: str
    mean: np.ndarray  # per episode
    spread: np.ndarray  # standard deviation over trials
    trials: int
    switches: tuple[int, ...]  # first episode of each stage after the first
    optimum: dict[str, float]
    epsilon: float


def scene_optimum(docs: Sequence[dict[str, Any]]) -> dict[str, float]:
    runs = [(r["scene"], r["reward"], r["transitions"])
            for d in docs for r in [*d["records"], *d.get("greedy", [])]]
    return dict(best_per_scene(runs).best)


def shared_optima(docs: Mapping[str, Sequence[dict[str, Any]]],
                  program_of: Mapping[str, str]) -> dict[str, tuple[dict[str, float], list[str]]]:
    """Per condition: the scene optimum measured over every condition that learns the same
    program (``program_of[condition]``), and the names of those conditions."""
    groups: dict[str, list[str]] = {}
    for name, ds in docs.items():
        if ds:
            groups.setdefault(program_of[name], []).append(name)
    best = {p: scene_optimum([d for n in names for d in docs[n]]) for p, names in groups.items()}
    return {n: (best[p], names) for p, names in groups.items() for n in names}


def normalised_matrix(docs: Sequence[dict[str, Any]], optimum: dict[str, float]) -> np.ndarray:
    """trials x episodes of normalised reward per transition (NaN where a trial is shorter)."""
    n = max((len(d["records"]) for d in docs), default=0)
    out = np.full((len(docs), n), np.nan)
    for i, d in enumerate(docs):
        for j, r in enumerate(d["records"]):
            opt = optimum.get(r["scene"])
            rpt = r["reward"] / r["transitions"] if r["transitions"] else 0.0
            out[i, j] = rpt / opt if opt else 0.0
    return out


def curve_of(condition: str, docs: Sequence[dict[str, Any]], epsilon: float = 0.2,
             optimum: dict[str, float] | None = None) -> Curve:
    """The curve of one condition's trials; ``optimum`` per scene, else measured from them."""
    if optimum is None:
        optimum = scene_optimum(docs)
    m = normalised_matrix(docs, optimum)
    with np.errstate(invalid="ignore"):
        mean = np.nanmean(m, axis=0) if m.size else np.zeros(0)
        spread = np.nanstd(m, axis=0) if m.size else np.zeros(0)
    switches: list[int] = []
    if docs:
        n = 0
        for s in docs[0]["plan"]["stages"][:-1]:
            n += s["episodes"]
            switches.append(n)
    return Curve(condition, mean, spread, len(docs), tuple(switches), optimum, epsilon)


def greedy_per_scene(docs: Sequence[dict[str, Any]], optimum: dict[str, float]) -> dict[str, Any]:
    """The learned policies themselves, without exploration: over every trial's greedy runs
    after learning (one per scene of the last stage), per scene the runs, the share that reached
    the goal, the mean transitions and the mean normalised reward per transition (``scenes``),
    and over all of them ``mean`` (None without greedy runs). The gap between ``mean`` and 1 is
    what the policies still lack; the gap between the curve's end and ``mean`` is what
    exploration costs."""
    by: dict[str, list[tuple[float, int, bool]]] = {}
    for d in docs:
        for g in d.get("greedy", []):
            opt = optimum.get(g["scene"])
            rpt = g["reward"] / g["transitions"] if g["transitions"] else 0.0
            by.setdefault(g["scene"], []).append(
                (rpt / opt if opt else 0.0, int(g["transitions"]), bool(g["goal"])))
    scenes: dict[str, Any] = {}
    for scene, runs in by.items():
        v = np.array(runs, dtype=float)
        scenes[scene] = {"runs": len(runs), "goal": float(v[:, 2].mean()),
                         "transitions": float(v[:, 1].mean()), "normalised": float(v[:, 0].mean())}
    values = [r[0] for runs in by.values() for r in runs]
    return {"mean": float(np.mean(values)) if values else None, "scenes": scenes}


def trailing_mean(x: np.ndarray, window: int = 10) -> np.ndarray:
    """Mean of the last ``window`` values at each episode (fewer at the start)."""
    c = np.cumsum(np.insert(np.nan_to_num(x), 0, 0.0))
    idx = np.arange(1, len(x) + 1)
    lo = np.maximum(idx - window, 0)
    return (c[idx] - c[lo]) / (idx - lo)


def episodes_to(curve: Curve, level: float, start: int = 0, window: int = 10) -> int | None:
    """Episodes from ``start`` until the mean over the last ``window`` episodes (all after
    ``start``) first reaches ``level``; None if it never does."""
    seg = curve.mean[start:]
    if len(seg) < window:
        return None
    tm = trailing_mean(seg, window)[window - 1:]
    hits = np.flatnonzero(tm >= level)
    return int(hits[0]) + window if len(hits) else None


def plateau_episodes(episodes: int) -> int | None:
    """How many of a run's last episodes make its plateau: the last quarter, at least 10
    (episodes 150-200 of a 200-episode run); None for a run of fewer than 10."""
    return None if episodes < 10 else max(10, episodes // 4)


def own_plateau(curve: Curve) -> float | None:
    """The condition's own plateau: the mean over its :func:`plateau_episodes`."""
    k = plateau_episodes(len(curve.mean))
    return None if k is None else float(np.mean(curve.mean[-k:]))


def goal_share_at_plateau(docs: Sequence[dict[str, Any]], episodes: int) -> float | None:
    """The share of the plateau's episodes (:func:`plateau_episodes`) that reached the goal,
    over every trial in ``docs``."""
    k = plateau_episodes(episodes)
    if k is None:
        return None
    goals = [bool(r["goal"]) for d in docs for r in d["records"] if r["episode"] >= episodes - k]
    return float(np.mean(goals)) if goals else None


def summary_of(curve: Curve, window: int = 10) -> dict[str, Any]:
    """Per condition: trials, episodes, episodes to 90 % of the epsilon-greedy optimum
    (1 - epsilon) and of the condition's own plateau (:func:`own_plateau`), the final mean,
    and for staged runs the recovery after each switch, against both."""
    optimum = 1.0 - curve.epsilon
    plateau = own_plateau(curve)
    out: dict[str, Any] = {
        "trials": curve.trials,
        "episodes": int(len(curve.mean)),
        "epsilon_greedy_optimum": optimum,
        "episodes_to_90_percent": episodes_to(curve, 0.9 * optimum, 0, window),
        "plateau": plateau,
        "episodes_to_90_percent_of_plateau":
            None if plateau is None else episodes_to(curve, 0.9 * plateau, 0, window),
        "final_mean": float(np.mean(curve.mean[-window:])) if len(curve.mean) else None,
        "optimum_per_scene": curve.optimum,
    }
    recov = []
    for s in curve.switches:
        w = min(window, 5)
        recov.append({"switch": s,
                      "episodes_to_within_10_percent": episodes_to(curve, 0.9 * optimum, s, window=w),
                      "episodes_to_within_10_percent_of_plateau":
                          None if plateau is None else episodes_to(curve, 0.9 * plateau, s, window=w)})
    if recov:
        out["after_switch"] = recov
    return out


def curves_csv(curves: Iterable[Curve]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["condition", "episode", "mean", "spread", "trials"])
    for c in curves:
        for e, (m, s) in enumerate(zip(c.mean, c.spread)):
            w.writerow([c.condition, e, f"{m:.6f}", f"{s:.6f}", c.trials])
    return buf.getvalue()
