"""What a trial runs: its plan, in plain values (picklable for worker processes).

Besides the experiment's program, stages and seed, a plan names what a resumed trial must find
unchanged: the plant and its options, the run parameters, and the hashes of the program's
files and of the robot's description (:func:`cbl.learn.trial_file.check_resume` compares them).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any, Iterable

from cbl.lang.checked import CheckedProgram, ExperimentDef, StageDef
from cbl.learn.store import source_hash
from cbl.robot import Robot, description_files
from cbl.runtime.params import RunParams


@dataclass(frozen=True)
class Plan:
    """What a trial runs: the program, its stages, the seed; plain values (picklable for
    worker processes)."""

    program: str
    stages: tuple[StageDef, ...]
    seed: int = 0
    trial: int = 0
    condition: str = ""
    file_hash: str = ""
    explore_after: int | None = None  # episodes after which exploration turns off (Fig. 6)
    # the plant the trial runs on, (("kind", "mujoco"), ("physics_hz", 200.0), ...): a resumed
    # trial must go on with the same one (empty: not recorded, as before it was)
    plant: tuple[tuple[str, Any], ...] = ()
    # the run parameters (tick budgets, gain, restores, ...) as canonical JSON text: a resumed
    # trial must go on with the same ones (empty: not recorded, as before session 13)
    params: str = ""
    # the hash of the files the program imports (``imports_hash``): a resumed trial must go on
    # with the same ones, as with the program's own file (``file_hash``); empty: no imports,
    # or not recorded (before session 14)
    imports: str = ""
    # the hash of the robot's description as the plant reads it (``robot_hash``: robot.toml
    # and the plant's model file): a resumed trial must go on with the same scenes, resources
    # and model; empty: not recorded (before session 15)
    robot: str = ""
    # how `cbl run` ran it: from which starting policy (its file's hash; empty: a new learner)
    # and whether greedily (no exploration, no learning): a resume goes on only the same way
    start: str = ""
    greedy: bool = False

    @property
    def episodes(self) -> int:
        return sum(s.episodes for s in self.stages)

    def stage_of(self, episode: int) -> tuple[int, StageDef]:
        n = 0
        for i, s in enumerate(self.stages):
            n += s.episodes
            if episode < n:
                return i, s
        raise IndexError(episode)


def plan_of(experiment: ExperimentDef, *, seed: int, trial: int, file_hash: str = "",
            episodes: int | None = None) -> Plan:
    """The plan of one trial of ``experiment``; ``episodes`` caps the total (stages cut)."""
    stages = experiment.stages
    if episodes is not None:
        stages = _cap(stages, episodes)
    return Plan(experiment.program, stages, seed, trial, experiment.name, file_hash)


def _cap(stages: tuple[StageDef, ...], total: int) -> tuple[StageDef, ...]:
    out, left = [], total
    for s in stages:
        if left <= 0:
            break
        n = min(s.episodes, left)
        out.append(StageDef(n, s.scenes, s.only, s.span))
        left -= n
    return tuple(out)


def plan_json(plan: Plan) -> dict[str, Any]:
    out = {
        "program": plan.program, "seed": plan.seed, "trial": plan.trial,
        "condition": plan.condition, "file_hash": plan.file_hash,
        "explore_after": plan.explore_after,
        "stages": [{"episodes": s.episodes, "scenes": list(s.scenes), "only": list(s.only)}
                   for s in plan.stages],
    }
    if plan.plant:
        out["plant"] = dict(plan.plant)
    if plan.params:
        out["params"] = json.loads(plan.params)
    if plan.imports:
        out["imports_hash"] = plan.imports
    if plan.robot:
        out["robot_hash"] = plan.robot
    if plan.start:
        out["start_policy"] = plan.start
    if plan.greedy:
        out["greedy"] = True
    return out


def imports_hash(checked: CheckedProgram) -> str:
    """``sha256:HEX`` of the text of every file the program imports, in load order; empty when
    it imports none."""
    texts = [text for _, text in checked.sources[1:]]
    return source_hash("\0".join(texts)) if texts else ""


def with_program(plan: Plan, path: str | Path, checked: CheckedProgram) -> Plan:
    """``plan`` naming the program it runs: its file's hash and its imports' (what a resume
    compares, :func:`_check_resumable`)."""
    return replace(plan, file_hash=source_hash(Path(path).read_bytes()), imports=imports_hash(checked))


def robot_hash(robot: Robot, plant: str) -> str:
    """``sha256:HEX`` of the files that describe ``robot`` to ``plant`` (each file's path in the
    robot's folder and its bytes, :func:`cbl.robot.description_files`; a missing one as such)."""
    parts = []
    for f in description_files(robot, plant):
        try:
            name = f.relative_to(robot.path).as_posix()
        except ValueError:
            name = str(f)
        body = f.read_bytes() if f.is_file() else b"\0(missing)"
        parts.append(name.encode("utf-8") + b"\0" + body)
    return source_hash(b"\0".join(parts))


def on_plant(plan: Plan, robot: Robot, kind: str, options: Iterable[tuple[str, Any]] = ()) -> Plan:
    """``plan`` naming the plant it runs on: its kind and options, and the robot description
    as that plant reads it (what a resume compares, :func:`_check_resumable`)."""
    return replace(plan, plant=(("kind", kind), *options), robot=robot_hash(robot, kind))


def params_text(params: RunParams) -> str:
    """The run parameters as canonical JSON text (what a plan records)."""
    return json.dumps(asdict(params), sort_keys=True, allow_nan=False, default=str)
