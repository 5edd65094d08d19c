"""One learning trial: a program learned over an experiment's stages, saved after every episode.

A trial is independent and reproducible: every episode's random streams (scene choice, plant,
exploration, sampled references, tie-breaks) are seeded from (seed, trial, episode), so a run
resumed from its last saved episode continues exactly as an uninterrupted one would. After the
last episode the greedy policy (no exploration, no learning) runs once per scene of the last
stage; those runs measure the optimum that normalises the learning curve and the transitions
that draw the policy graph.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

import numpy as np

from cbl.control.sampled import SampleMemory
from cbl.errors import CblDataError
from cbl.lang.checked import CheckedProgram, ExperimentDef, ProgramAction, ProgramDef, StageDef
from cbl.learn import jsoncheck as jc
from cbl.learn.binder import ProceduralBinder
from cbl.learn.declarative import QPolicy, new_table, starting_policy
from cbl.learn.procedural import ProceduralPolicy
from cbl.learn.qlearning import QTable
from cbl.learn.store import make_policy, source_hash, validate_policy, write_atomic
from cbl.robot import Robot, description_files
from cbl.runtime.binding import CyclingBinder
from cbl.runtime.interpreter import Interpreter
from cbl.runtime.observer import Observer
from cbl.runtime.params import RunParams
from cbl.runtime.plant import Plant
from cbl.runtime.results import EpisodeResult

TRIAL_FORMAT = "cbl-trial"
TRIAL_VERSION = 1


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


@dataclass
class Learner:
    """The learned parts of one program: Q-table, procedural model, saccade memory, and the
    Q-tables of the programs it runs as actions that learn too (``subtables``, by name: each
    learns from its own transitions while it runs, LANGUAGE.md s.8)."""

    program: ProgramDef
    table: QTable | None
    procedural: ProceduralPolicy | None
    memory: dict[str, SampleMemory] = field(default_factory=dict)
    subtables: dict[str, QTable] = field(default_factory=dict)

    def to_policy(self, plan: Plan, episodes: int, **meta: Any) -> dict[str, Any]:
        if self.procedural is not None:
            meta.setdefault("robot", self.procedural.robot.name)
        return make_policy(
            program=self.program.name, file_hash=plan.file_hash, seed=plan.seed, episodes=episodes,
            qtable=self.table.to_json() if self.table else None,
            procedural=self.procedural.to_json() if self.procedural else None,
            references={e: m.to_json() for e, m in self.memory.items()},
            programs={n: t.to_json() for n, t in sorted(self.subtables.items())},
            trial=plan.trial, condition=plan.condition, **meta)


def learning_subprograms(checked: CheckedProgram, program: str) -> list[str]:
    """The programs ``program`` runs as actions, directly or not, that learn, by name."""
    seen: set[str] = set()
    todo = [program]
    while todo:
        for a in checked.programs[todo.pop()].actions:
            if isinstance(a, ProgramAction) and a.program not in seen and a.program != program:
                seen.add(a.program)
                todo.append(a.program)
    return sorted(n for n in seen if checked.programs[n].learn is not None)


def _sub_rng(name: str) -> np.random.Generator:
    """A sub-program table's own stream (reseeded per episode in a trial: :func:`reseed`)."""
    return np.random.default_rng(list(name.encode("utf-8")))


def new_learner(checked: CheckedProgram, program: str, rng: np.random.Generator) -> Learner:
    prog = checked.programs[program]
    table = new_table(prog, rng) if prog.learn else None
    proc = None
    if prog.procedural is not None and checked.robot is not None:
        proc = ProceduralPolicy(prog.procedural.features, checked.robot, rng,
                                **dict(prog.procedural.params))
    subtables = {n: new_table(checked.programs[n], _sub_rng(n))
                 for n in learning_subprograms(checked, program)}
    return Learner(prog, table, proc, subtables=subtables)


def learner_from_policy(checked: CheckedProgram, policy: Mapping[str, Any],
                        rng: np.random.Generator) -> Learner:
    """Rebuild a learner from a saved policy document (validated)."""
    policy = validate_policy(policy)
    name = policy["meta"]["program"]
    if name not in checked.programs:
        raise CblDataError(f"the policy is for program '{name}', which this file does not declare")
    prog = checked.programs[name]
    robot = policy["meta"].get("robot")
    if robot is not None and checked.robot is not None and robot != checked.robot.name:
        raise CblDataError(f"the policy was learned on robot '{robot}'; this program runs on "
                           f"'{checked.robot.name}'")
    table = None
    if policy.get("qtable") is not None:
        table = _loaded_table(policy["qtable"], prog, rng, "the policy's Q-table", "qtable")
    proc = None
    if policy.get("procedural") is not None and checked.robot is not None:
        proc = ProceduralPolicy.from_json(policy["procedural"], checked.robot, rng)
    memory = {e: SampleMemory.from_json(m) for e, m in (policy.get("references") or {}).items()}
    strange = sorted(e for e in memory if checked.robot is not None and e not in checked.robot.effectors)
    if strange:
        raise CblDataError(f"the policy's references are of effector(s) {', '.join(strange)}, which "
                           f"robot '{checked.robot.name}' does not have")
    saved = policy.get("programs") or {}
    wanted = learning_subprograms(checked, name)
    strange = sorted(set(saved) - set(wanted))
    if strange:
        raise CblDataError(f"the policy holds Q-tables of {', '.join(strange)}, which program "
                           f"'{name}' does not run as actions that learn")
    subtables = {}
    for n in wanted:
        sub = checked.programs[n]
        if n in saved:
            t = _loaded_table(saved[n], sub, _sub_rng(n), f"the policy's Q-table of '{n}'",
                              f"programs.{n}")
        else:  # (a policy saved before programs learned as actions)
            t = new_table(sub, _sub_rng(n))
        subtables[n] = t
    return Learner(prog, table, proc, memory, subtables)


def _loaded_table(d: Any, prog: ProgramDef, rng: np.random.Generator, what: str,
                  where: str) -> QTable:
    """A saved Q-table of ``prog`` (``what`` names it in errors): as many actions as the
    program, the same ones in order, and only states the program can be in."""
    table = QTable.from_json(d, rng, start=starting_policy(prog), where=where)
    if table.n_actions != len(prog.actions):
        raise CblDataError(f"{what} has {table.n_actions} actions; program '{prog.name}' has "
                           f"{len(prog.actions)}")
    _check_actions(table, prog, what)
    _check_states(table, prog)
    return table


def _check_actions(table: QTable, prog: ProgramDef, what: str) -> None:
    """The table's columns are ``prog``'s actions in order (a table that names them: since
    session 18); from here on it names them as the program writes them."""
    texts = tuple(a.text for a in prog.actions)
    if table.actions is not None and table.actions != texts:
        i = next(k for k, (a, b) in enumerate(zip(table.actions, texts)) if a != b)
        raise CblDataError(f"{what} was learned over other actions: its action {i + 1} is "
                           f"'{table.actions[i]}', program '{prog.name}' has '{texts[i]}' there")
    table.actions = texts


def _check_states(table: QTable, prog: ProgramDef) -> None:
    """Every state of a loaded Q-table is one of ``prog``'s: one symbol per state item, each
    a value that item takes."""
    items = prog.state
    # a feature's item is one of its values, or X while the feature is not perceived
    symbols = [(*it.values, "X") if it.kind == "feature" else it.values for it in items]
    for state in table.states():
        if len(state) != len(items) or any(s not in v for s, v in zip(state, symbols)):
            shown = "(" + ", ".join(state) + ")"
            want = "(" + ", ".join(f"{it.name}: {'/'.join(v)}" for it, v in zip(items, symbols)) + ")"
            raise CblDataError(f"the policy's Q-table has state {shown}, which program "
                               f"'{prog.name}' cannot be in; its states are {want}")


def interpreter_for(checked: CheckedProgram, plant: Plant, learner: Learner, *,
                    params: RunParams | None = None, observers: tuple[Observer, ...] = (),
                    explore: bool = True, learning: bool = True) -> Interpreter:
    policies = {}
    if learner.table is not None:
        policies[learner.program.name] = QPolicy(learner.table, explore=explore, learning=learning)
    for name, table in learner.subtables.items():
        policies[name] = QPolicy(table, explore=explore, learning=learning)
    binder = (ProceduralBinder(learner.procedural, learning=learning) if learner.procedural
              else CyclingBinder(checked.robot))
    return Interpreter(checked, plant, params=params, policies=policies, binder=binder,
                       memory=learner.memory, observers=observers, remember=learning)


def episode_seed(plan: Plan, episode: int, stream: int = 0) -> np.random.Generator:
    return np.random.default_rng([plan.seed, plan.trial, episode, stream])


def choose_scene(plan: Plan, stage: StageDef, episode: int, scenes_all: tuple[str, ...]) -> str:
    scenes = stage.scenes or scenes_all
    if not scenes:
        raise CblDataError("the robot describes no scenes ([scenes.NAME] in its robot.toml): "
                           "an episode draws its object from one")
    return scenes[int(episode_seed(plan, episode, 0).integers(len(scenes)))]


def reseed(interp: Interpreter, learner: Learner, plan: Plan, episode: int) -> None:
    """Every random stream of this episode from (seed, trial, episode)."""
    interp.rng.bit_generator.state = episode_seed(plan, episode, 2).bit_generator.state
    if learner.table is not None:
        learner.table.rng.bit_generator.state = episode_seed(plan, episode, 3).bit_generator.state
    if learner.procedural is not None:
        learner.procedural.rng.bit_generator.state = episode_seed(plan, episode, 4).bit_generator.state
    for i, name in enumerate(sorted(learner.subtables)):
        learner.subtables[name].rng.bit_generator.state = \
            episode_seed(plan, episode, 5 + i).bit_generator.state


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


def check_resume(checkpoint: Path, plan: Plan, params: RunParams | None = None) -> dict[str, Any]:
    """The trial saved at ``checkpoint``, if ``plan`` run with ``params`` may resume it; else a
    CblDataError saying why not (what a caller checks before it opens anything else)."""
    doc = load_trial(checkpoint)
    wanted = replace(plan, params=params_text(params or RunParams()))
    _check_resumable(checkpoint, doc["plan"], plan_json(wanted))
    return doc


def run_trial(
    checked: CheckedProgram,
    plan: Plan,
    plant: Plant,
    *,
    checkpoint: Path | None = None,
    resume: bool = False,
    params: RunParams | None = None,
    observers: tuple[Observer, ...] = (),
    on_episode: Callable[[EpisodeRecord], None] | None = None,
    learner: Learner | None = None,
    explore: bool = True,
    learning: bool = True,
    greedy_runs: bool = True,
) -> dict[str, Any]:
    """Run (or resume) one trial; returns the trial document that is also saved to
    ``checkpoint`` after every episode. ``learner`` (a fresh one by default) is updated in
    place, also when resuming; ``explore``/``learning`` off run its policy greedily as it is."""
    rng = np.random.default_rng([plan.seed, plan.trial])
    if learner is None:
        learner = new_learner(checked, plan.program, rng)
    records: list[EpisodeRecord] = []
    plan = replace(plan, params=params_text(params or RunParams()))
    if resume and checkpoint is not None and checkpoint.exists():
        doc = check_resume(checkpoint, plan, params)
        records = [EpisodeRecord(**r) for r in doc["records"]]
        saved = learner_from_policy(checked, doc["policy"], rng)
        learner.table, learner.procedural, learner.memory = saved.table, saved.procedural, saved.memory
        learner.subtables = saved.subtables
        if doc.get("done"):
            return doc
    interp = interpreter_for(checked, plant, learner, params=params, observers=observers,
                             explore=explore, learning=learning)
    if resume and records:  # (saved: checked by load_trial)
        _restore_binder(interp.binder, doc.get("binder"))
    scenes_all = tuple(checked.robot.scenes) if checked.robot else ()
    qpolicies = [p for p in interp.policies.values() if isinstance(p, QPolicy)]
    for episode in range(len(records), plan.episodes):
        stage_index, stage = plan.stage_of(episode)
        if plan.explore_after is not None:
            for qpolicy in qpolicies:  # (the top program's and those it runs as actions)
                qpolicy.explore = episode < plan.explore_after
        scene = choose_scene(plan, stage, episode, scenes_all)
        seed = int(episode_seed(plan, episode, 1).integers(2**31 - 1))
        reseed(interp, learner, plan, episode)
        ep = interp.run_episode(plan.program, episode=episode, scene=scene, seed=seed,
                                only=stage.only or None)
        if learner.procedural is not None and learning:
            learner.procedural.fit()
        rec = record_of(ep, stage_index)
        records.append(rec)
        if checkpoint is not None:
            save_trial(checkpoint, trial_doc(plan, learner, records, done=False,
                                             binder=interp.binder))
        if on_episode is not None:
            on_episode(rec)
    greedy = greedy_runs_of(checked, plan, plant, learner, params=params) if greedy_runs else []
    doc = trial_doc(plan, learner, records, done=True, greedy=greedy, binder=interp.binder)
    if checkpoint is not None:
        save_trial(checkpoint, doc)
    return doc


def record_of(ep: EpisodeResult, stage: int) -> EpisodeRecord:
    top = ep.top_transitions
    return EpisodeRecord(ep.episode, stage, ep.scene or "", ep.seed, ep.goal, float(ep.reward),
                         len(top), ep.result.ticks, float(top[-1].time) if top else 0.0, ep.message,
                         len(ep.restores))


def greedy_runs_of(checked: CheckedProgram, plan: Plan, plant: Plant, learner: Learner, *,
                params: RunParams | None = None) -> list[dict[str, Any]]:
    """The learned policy without exploration or learning, once per scene of the last stage."""
    if not plan.stages:
        return []
    interp = interpreter_for(checked, plant, learner, params=params, explore=False, learning=False)
    scenes = plan.stages[-1].scenes or (tuple(checked.robot.scenes) if checked.robot else ())
    out = []
    for k, scene in enumerate(scenes):
        episode = plan.episodes + k
        reseed(interp, learner, plan, episode)
        ep = interp.run_episode(plan.program, episode=episode, scene=scene,
                                seed=int(episode_seed(plan, episode, 1).integers(2**31 - 1)),
                                only=plan.stages[-1].only or None)
        top = ep.top_transitions
        out.append({
            "scene": scene, "goal": ep.goal, "reward": float(ep.reward), "transitions": len(top),
            "path": [{"state": list(t.state), "action": t.action_text,
                      "binding": [list(p) for p in t.binding], "next": list(t.next_state)}
                     for t in top],
        })
    return out


# --- the trial document -------------------------------------------------------------------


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


def _plant_text(plant: Any) -> str:
    if not isinstance(plant, dict):
        return repr(plant)
    return " ".join([str(plant.get("kind", "?"))]
                    + [f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                       for k, v in plant.items() if k != "kind"])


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


def _restore_binder(binder: Any, saved: Any) -> None:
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
