"""The trial file: a trial's plan, its episode records, greedy runs and policy, as JSON.

Saved atomically after every episode; loading checks it through (format, stages, every record
in order and in its stage, the greedy runs, the policy). A saved trial resumes only under the
plan it was saved for (:func:`check_resume`), and the refusal says what changed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from cbl.errors import CblDataError
from cbl.learn import jsoncheck as jc
from cbl.learn.learner import Learner
from cbl.learn.plan import Plan, params_text, plan_json
from cbl.learn.store import validate_policy, write_atomic
from cbl.runtime.binding import CyclingBinder
from cbl.runtime.params import RunParams


TRIAL_FORMAT = "cbl-trial"
TRIAL_VERSION = 1


@dataclass
class EpisodeRecord:
    episode: int
    stage: int
    scene: str
    seed: int
    goal: bool
    reward: float
    transitions: int
    ticks: int
    time: float
    message: str = ""
    restores: int = 0  # times the scene was put back within the episode (RunParams.restores)

    @property
    def reward_per_transition(self) -> float:
        return self.reward / self.transitions if self.transitions else 0.0


def trial_doc(plan: Plan, learner: Learner, records: list[EpisodeRecord], *, done: bool,
              greedy: list[dict[str, Any]] | None = None, binder: Any = None) -> dict[str, Any]:
    doc = {
        "format": TRIAL_FORMAT, "version": TRIAL_VERSION, "plan": plan_json(plan), "done": done,
        "records": [r.__dict__ for r in records],
        "greedy": greedy or [],
        "policy": learner.to_policy(plan, len(records)),
    }
    last = binder.last_success if isinstance(binder, CyclingBinder) else None
    if last:  # without psi, the binding that last succeeded goes first: it carries over episodes
        doc["binder"] = {"last_success": {a: [list(p) for p in b] for a, b in sorted(last.items())}}
    return doc


def restore_binder(binder: Any, saved: Any) -> None:
    """A resumed run's binder as the killed run left it (its last successes, without psi)."""
    if isinstance(binder, CyclingBinder) and saved:
        binder.last_success = {a: tuple((s, e) for s, e in b)
                               for a, b in saved["last_success"].items()}


def _binder(v: Any, where: str) -> None:
    """A trial's saved binder state: {"last_success": {ACTION: [[SENSOR, EFFECTOR], ...]}}."""
    v = jc.obj(v, where)
    for a, b in jc.obj(jc.key(v, "last_success", where), f"{where}.last_success").items():
        for i, pair in enumerate(jc.lst(b, f"{where}.last_success.{a}")):
            jc.strings(pair, f"{where}.last_success.{a}[{i}]", 2)


def save_trial(path: Path, doc: dict[str, Any]) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise CblDataError(f"{path}: cannot write the trial file: {e.strerror or e}") from None
    write_atomic(path, json.dumps(doc, allow_nan=False).encode("utf-8"), "trial file")


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number")


def load_trial(path: Path) -> dict[str, Any]:
    """A trial file, checked through: its plan's stages, every episode record against them (in
    order, each in its stage, typed), the greedy runs and the policy. A trial said to be done
    holds every episode of its plan."""
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"), parse_constant=_no_constant)
    except RecursionError:
        raise CblDataError(f"{path}: not a readable trial file (nested too deeply)") from None
    except (OSError, ValueError) as e:  # (JSON's and UnicodeDecodeError are ValueErrors)
        raise CblDataError(f"{path}: not a readable trial file: {e}") from None
    where = str(path)
    doc = jc.obj(doc, where)
    if doc.get("format") != TRIAL_FORMAT or doc.get("version") != TRIAL_VERSION:
        raise CblDataError(f"{path}: not a CBL trial file (format {TRIAL_FORMAT} v{TRIAL_VERSION})")
    for k in ("plan", "records", "policy", "done"):
        jc.key(doc, k, where)
    plan = jc.obj(doc["plan"], f"{where}: plan")
    jc.boolean(doc["done"], f"{where}: done")
    stages = [_stage(s, f"{where}: plan.stages[{k}]")
              for k, s in enumerate(jc.lst(jc.key(plan, "stages", f"{where}: plan"), f"{where}: plan.stages"))]
    records = jc.lst(doc["records"], f"{where}: records")
    total = sum(n for n, _ in stages)
    if len(records) > total or (doc["done"] and len(records) != total):
        raise CblDataError(f"{path}: {len(records)} episode records for a plan of {total} episodes"
                           + (" (it says it is done)" if doc["done"] else ""))
    ends = np.cumsum([n for n, _ in stages])
    for i, r in enumerate(records):
        stage = int(np.searchsorted(ends, i, side="right"))
        _record(r, i, stage, stages[stage][1], f"{where}: records[{i}]")
    if "binder" in doc:
        _binder(doc["binder"], f"{where}: binder")
    for i, g in enumerate(jc.lst(doc.get("greedy", []), f"{where}: greedy")):
        w = f"{where}: greedy[{i}]"
        g = jc.obj(g, w)
        jc.string(jc.key(g, "scene", w), f"{w}.scene")
        jc.boolean(jc.key(g, "goal", w), f"{w}.goal")
        jc.number(jc.key(g, "reward", w), f"{w}.reward")
        jc.integer(jc.key(g, "transitions", w), f"{w}.transitions", 0)
    try:
        validate_policy(doc["policy"], "policy")
    except CblDataError as e:
        raise CblDataError(f"{path}: {e.message}") from None
    return doc


def _stage(s: Any, where: str) -> tuple[int, tuple[str, ...]]:
    """(episodes, scenes) of a plan's stage."""
    s = jc.obj(s, where)
    scenes = tuple(jc.strings(jc.key(s, "scenes", where), f"{where}.scenes"))
    return jc.integer(jc.key(s, "episodes", where), f"{where}.episodes", 0), scenes


def _record(r: Any, i: int, stage: int, scenes: tuple[str, ...], where: str) -> None:
    """An episode record as a trial saves it: episode ``i`` of stage ``stage``, on one of the
    stage's ``scenes`` (any, when the stage names none: the robot's)."""
    fields = set(EpisodeRecord.__dataclass_fields__)
    required = fields - {"restores"}  # (trials saved before restores lack it)
    if not isinstance(r, dict) or not required <= set(r) <= fields:
        raise CblDataError(f"{where} is not an episode record")
    if jc.integer(r["episode"], f"{where}.episode") != i:
        raise CblDataError(f"{where}.episode is {r['episode']}, not {i}: the records are not in order")
    if jc.integer(r["stage"], f"{where}.stage") != stage:
        raise CblDataError(f"{where}.stage is {r['stage']}: episode {i} is in stage {stage}")
    scene = jc.string(r["scene"], f"{where}.scene")
    if scenes and scene not in scenes:
        raise CblDataError(f"{where}.scene '{scene}' is not one of its stage's ({', '.join(scenes)})")
    jc.integer(r["seed"], f"{where}.seed", 0)
    jc.boolean(r["goal"], f"{where}.goal")
    jc.number(r["reward"], f"{where}.reward")
    for k in ("transitions", "ticks", "restores"):
        if k in r:
            jc.integer(r[k], f"{where}.{k}", 0)
    jc.number(r["time"], f"{where}.time", 0.0)
    jc.string(r["message"], f"{where}.message")


def check_resume(checkpoint: Path, plan: Plan, params: RunParams | None = None) -> dict[str, Any]:
    """The trial saved at ``checkpoint``, if ``plan`` run with ``params`` may resume it; else a
    CblDataError saying why not (what a caller checks before it opens anything else)."""
    doc = load_trial(checkpoint)
    wanted = replace(plan, params=params_text(params or RunParams()))
    _check_resumable(checkpoint, doc["plan"], plan_json(wanted))
    return doc


def _check_resumable(checkpoint: Path, saved: dict[str, Any], wanted: dict[str, Any]) -> None:
    """A checkpoint resumes only the plan it was saved for: the same experiment, seed and
    episodes, the same run parameters, the same plant, and the same program (its file's hash
    and its imports'), on the same robot description (its files' hash). A file saved before
    plans named their run parameters, their plant, the imports' or the robot's hash or (cbl
    run's) the file's hash, or a caller that names no plant, is not compared on what it lacks."""
    saved, wanted = dict(saved), dict(wanted)
    from cbl.plants import plain_plant

    for plan in (saved, wanted):  # a rate at its default is no option (older plans named it)
        if isinstance(plan.get("plant"), dict):
            plan["plant"] = plain_plant(plan["plant"])
    if "params" not in saved:
        wanted.pop("params", None)
    elif not isinstance(saved["params"], dict):
        raise CblDataError(f"{checkpoint}: plan.params: must be an object of run parameters")
    elif saved["params"] != wanted["params"]:
        changed = sorted(k for k in set(saved["params"]) | set(wanted["params"])
                         if saved["params"].get(k) != wanted["params"].get(k))
        raise CblDataError(f"{checkpoint}: saved with other run parameters ("
                           + ", ".join(f"{k} {saved['params'].get(k)!r}, now "
                                       f"{wanted['params'].get(k)!r}" for k in changed)
                           + "); remove it or drop --resume")
    if "plant" in saved and "plant" in wanted and saved["plant"] != wanted["plant"]:
        raise CblDataError(f"{checkpoint}: saved for another plant ({_plant_text(saved['plant'])}, "
                           f"not {_plant_text(wanted['plant'])}); remove it or drop --resume")
    if "plant" not in saved or "plant" not in wanted:
        saved.pop("plant", None)
        wanted.pop("plant", None)
    for key in ("imports_hash", "robot_hash"):  # saved before plans named these hashes
        if key not in saved:
            wanted.pop(key, None)
    if not saved.get("file_hash"):  # (cbl run's progress files named no hash before session 14)
        wanted.pop("file_hash", None)
        saved.pop("file_hash", None)
    if saved != wanted:
        changed = {k for k in set(saved) | set(wanted) if saved.get(k) != wanted.get(k)}
        if changed <= set(_FILES):
            of = " and of ".join(w for w, keys in (("the program", {"file_hash", "imports_hash"}),
                                                   ("the robot description", {"robot_hash"}))
                                 if changed & keys)
            files = " and ".join(_FILES[k] for k in sorted(changed))
            raise CblDataError(f"{checkpoint}: saved for another version of {of} ({files} "
                               "changed since); remove it or drop --resume")
        if changed <= {"start_policy", "greedy"}:
            raise CblDataError(f"{checkpoint}: saved for a run {_how(saved)}, not "
                               f"{_how(wanted)}: a resume goes on as the run began; remove it "
                               "or drop --resume")
        raise CblDataError(f"{checkpoint}: saved for another plan (experiment, seed or "
                           "episodes differ); remove it or drop --resume")


def _how(plan: dict[str, Any]) -> str:
    """How `cbl run` ran a plan: from which --policy, whether --greedy."""
    parts = (["--greedy"] if plan.get("greedy") else []) + (
        [f"--policy {plan['start_policy'][7:19]}..."] if plan.get("start_policy") else [])
    return "with " + " and ".join(parts) if parts else "without --policy or --greedy"


_FILES = {"file_hash": "the program's file", "imports_hash": "a file it imports",
          "robot_hash": "the robot's robot.toml or the plant's model files"}


def _plant_text(plant: Any) -> str:
    if not isinstance(plant, dict):
        return repr(plant)
    return " ".join([str(plant.get("kind", "?"))]
                    + [f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                       for k, v in plant.items() if k != "kind"])
