"""The moving half of a REPL session: the plant, the runs on it, the recording.

The plant is made on first use (``mujoco`` is imported only then) and lives on between runs:
``:run`` continues from wherever the last run left the robot, ``:scene`` resets it. Each run
gets a fresh interpreter (so its predicates start at ``X``) sharing the session's sampled
references and, per learning program, one learner that keeps learning over the runs.
Ctrl-C during a run asks the interpreter to stop at the next tick; a second one interrupts.
"""

from __future__ import annotations

import signal
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from cbl.errors import CblDataError, CblUsageError
from cbl.lang.checked import CheckedProgram, ControllerAction, ProgramDef
from cbl.repl_printer import RunPrinter
from cbl.robot import Robot
from cbl.runtime.results import ProgramResult

RECORD_EVERY = 2  # ticks per recorded row, as `cbl run`
DEBOUNCE_S = 0.05  # a second Ctrl-C sooner than this after the first is the same press


@dataclass(frozen=True)
class RunReport:
    """One finished run: what ran, how it ended, each controller's symbol after it."""

    program: str
    label: str  # the program's name, or the one action's text
    ending: str  # the program's outcome, or why the one action ended (settled, budget, ...)
    result: ProgramResult
    symbols: dict[str, str]
    time: float
    plant_status: str | None


class Live:
    def __init__(self, plant_kind: str = "mujoco", *, scene: str | None = None, seed: int = 0,
                 action_ticks: int = 3000, write: Callable[[str], None] = print):
        self.plant_kind, self.first_scene, self.seed = plant_kind, scene, seed
        self.action_ticks = action_ticks
        self.write = write
        self.plant: Any = None
        self.robot: Robot | None = None
        self.scene: str | None = None
        self.scene_seed = seed
        self.resets = 0
        self.memory: dict[str, Any] = {}
        self.learners: dict[str, tuple[ProgramDef, Any]] = {}
        self.learned_on: Path | None = None  # the robot the learners and the memory are of
        self.episodes: dict[str, int] = {}  # per learner, the runs (episodes) it learned from
        self.last: RunReport | None = None
        self.current: str | None = None  # the program run or whose policy was loaded last
        self.learning: str | None = None  # the program that learns run or loaded last
        self.record_target: str | None = None
        self.recorder: Any = None

    # --- the plant --------------------------------------------------------------------------

    def plant_for(self, robot: Robot) -> Any:
        """The session's plant for ``robot``, made and reset into the first scene if needed."""
        if not self._same(robot):
            if self.first_scene is not None:
                _check_scene(robot, self.first_scene, "--scene: ")
            self._make(robot)
            self._reset(self.first_scene, None)
        return self.plant

    def check_start_scene(self, robot: Robot | None) -> None:
        """``--scene`` against the robot of the file named on the command line, at once."""
        if robot is not None:
            from cbl.plants import plant_problem

            problem = plant_problem(self.plant_kind, robot)
            if problem:
                raise CblUsageError(problem)
        if robot is not None and self.first_scene is not None:
            _check_scene(robot, self.first_scene, "--scene: ")

    def reset(self, robot: Robot, scene: str | None, seed: int | None = None) -> str:
        """Reset the plant into ``scene``; the seed defaults to a new one per reset."""
        if scene is not None:
            _check_scene(robot, scene)
        if not self._same(robot):
            self._make(robot)
        return self._reset(scene, seed)

    def _same(self, robot: Robot) -> bool:
        return self.plant is not None and self.robot is not None and self.robot.path == robot.path

    def _make(self, robot: Robot) -> None:
        from cbl.plants import make_plant

        if self.plant is not None:  # another robot: the recording of this one ends
            saved = self.close_recording()
            if saved:
                self.write(f"recording saved: {saved} (the robot changed)")
        self.plant, self.robot = None, None  # a plant that fails to build leaves none behind
        self.plant, self.robot = make_plant(self.plant_kind, robot), robot
        if self.learned_on != robot.path:  # (a policy loaded for this robot before is kept)
            self._forget(robot)
        self.resets = 0

    def _forget(self, robot: Robot) -> None:
        """Drop what was learned: it was of another robot."""
        self.memory.clear()
        self.learners.clear()
        self.episodes.clear()
        self.learned_on = robot.path

    def _reset(self, scene: str | None, seed: int | None) -> str:
        seed = self.seed + self.resets if seed is None else seed
        self.plant.reset(scene, seed)
        self.scene, self.scene_seed = scene, seed
        self.last = None
        if self.recorder is not None:
            self.recorder.on_episode_start(self.resets, scene, seed)
        self.resets += 1
        return f"{self.plant_kind} plant, scene {scene or '(default)'}, seed {seed}"

    # --- runs -------------------------------------------------------------------------------

    def run(self, checked: CheckedProgram, program: str, *, action: bool = False) -> RunReport:
        """Run ``program`` of ``checked`` from where the plant is; ``action``: it is a
        one-action program, so its own lines stay out of the printout."""
        if checked.robot is None:
            raise CblUsageError("no robot to run on: :load a file, or declare `robot NAME`")
        plant = self.plant_for(checked.robot)
        from cbl.learn.learner import interpreter_for

        observers: list[Any] = [RunPrinter(self.write, quiet=(program,) if action else ())]
        recorder = self._recorder(checked, program)
        if recorder is not None:
            if action:
                recorder.actions[program] = checked.programs[program].actions[0].text
            observers.append(recorder)
        from cbl.plants import run_params

        params = (run_params(self.plant_kind, checked.robot, action_ticks=self.action_ticks)
                  if action else run_params(self.plant_kind, checked.robot))
        learner = self._learner(checked, program)
        if recorder is not None:  # this run's learner is the one the recording reads
            from cbl.record.learning import learner_views

            recorder.read_learner(**learner_views(learner))
        interp = interpreter_for(checked, plant, learner, params=params, observers=tuple(observers))
        with _stop_on_interrupt(interp):
            result = interp.run_program(program)
        interp.end_episode()  # what psi learns from this run is recorded at its end
        if learner.procedural is not None:
            learner.procedural.fit()
        if program in self.learners:
            self.episodes[program] = self.episodes.get(program, 0) + 1
            self.learning = program
        if recorder is not None:
            recorder.on_learned(program)
            recorder.flush()
        label, ending = program, result.outcome
        if action:
            label = checked.programs[program].actions[0].text
            if result.transitions and result.outcome != "stopped":
                ending = result.transitions[-1].reason
        if not action:
            self.current = program
        self.last = RunReport(program, label, ending, result, interp.symbols(), float(plant.time),
                              plant.status())
        return self.last

    def _learner(self, checked: CheckedProgram, program: str) -> Any:
        from cbl.learn.learner import new_learner

        prog = checked.programs[program]
        kept = self.learners.get(program)
        if kept is not None and kept[0] == prog:
            return kept[1]
        rng = np.random.default_rng([self.seed, len(self.learners)])
        learner = new_learner(checked, program, rng)
        learner.memory = self.memory  # sampled references carry over between runs
        if prog.learns:
            self.learners[program] = (prog, learner)
        return learner

    # --- policies ---------------------------------------------------------------------------

    def learned(self, checked: CheckedProgram, program: str) -> Any:
        """The session's learner of ``program`` as declared now, or None."""
        kept = self.learners.get(program)
        return kept[1] if kept and kept[0] == checked.programs.get(program) else None

    def save_policy(self, checked: CheckedProgram, program: str, path: Path) -> str:
        """Save what ``program`` has learned in this session to ``path``, as ``cbl run
        --save-policy`` does (so ``cbl run --policy`` and ``cbl query`` read it)."""
        from cbl.learn.store import save_policy, source_hash

        prog = checked.programs[program]
        if not prog.learns:
            raise CblUsageError(f"program '{program}' does not learn (no `learn`, no `procedural`): "
                                "it has no policy to save")
        learner = self.learned(checked, program)
        if learner is None:
            raise CblUsageError(f"program '{program}' has learned nothing in this session yet: "
                                f":run {program} first, or :policy load a policy of it")
        from cbl.learn.plan import Plan

        episodes = self.episodes.get(program, 0)
        plan = Plan(program=program, stages=(), seed=self.seed,
                    file_hash=source_hash(dict(checked.sources).get(prog.span.file, "")))
        robot = {"robot": checked.robot.name} if checked.robot is not None else {}
        doc = learner.to_policy(plan, episodes, saved_by="cbl repl", **robot)  # (checked on load)
        save_policy(path, doc)
        return (f"saved the policy of {program} to {path}: {_learned_text(learner, self.memory)}, "
                f"from {episodes} run(s)")

    def load_policy(self, checked: CheckedProgram, path: Path) -> str:
        """Make a saved policy the session's learner of its program: later runs of it start
        from it and learn on. Its sampled references become the session's."""
        from cbl.learn.store import load_policy
        from cbl.learn.learner import learner_from_policy

        if checked.robot is None:
            raise CblUsageError("no robot: :load the file of the program the policy is for")
        doc = load_policy(path)
        rng = np.random.default_rng([self.seed, len(self.learners)])
        try:
            learner = learner_from_policy(checked, doc, rng)
        except CblDataError as e:
            raise CblDataError(f"{path}: {e.message}") from None
        program = learner.program.name
        if self.learned_on != checked.robot.path:
            self._forget(checked.robot)
        replaced = program in self.learners
        self.memory.clear()
        self.memory.update(learner.memory)
        learner.memory = self.memory  # one memory for the session's learners, as before
        self.learners[program] = (checked.programs[program], learner)
        self.episodes[program] = doc["meta"]["episodes"]
        self.current = self.learning = program
        return (f"loaded the policy of {program} from {path}: {_learned_text(learner, self.memory)}, "
                f"from {doc['meta']['episodes']} episode(s)"
                + ("; it replaces what it had learned in this session" if replaced else ""))

    # --- recording --------------------------------------------------------------------------

    def record(self, target: str) -> None:
        """Record the runs from now on to ``target`` (opened at the next run)."""
        self.close_recording()
        self.record_target = target

    def _recorder(self, checked: CheckedProgram, program: str) -> Any:
        if self.record_target is None or self.recorder is not None:
            return self.recorder
        from cbl.record import Recorder

        try:
            self.recorder = Recorder(self.record_target, checked=checked, program=program,
                                     plant=self.plant, every=RECORD_EVERY, app_id="cbl-repl")
        except CblUsageError:
            self.record_target = None
            raise
        if self.resets:  # opened after a :scene: that episode is the one recorded now
            self.recorder.on_episode_start(self.resets - 1, self.scene, self.scene_seed)
        return self.recorder

    def close_recording(self) -> str | None:
        """Finish the recording; returns where it went, if anywhere."""
        rec = self.recorder
        self.record_target, self.recorder = None, None
        if rec is not None:
            rec.close()
            return str(rec.target)
        return None

    # --- state ------------------------------------------------------------------------------

    def state_lines(self, checked: CheckedProgram) -> list[str]:
        if self.plant is None:
            return ["no plant yet: :scene NAME or :run makes one"]
        plant, robot = self.plant, self.robot
        out = [f"{self.plant_kind} plant of robot {robot.name}, scene {self.scene or '(default)'} "
               f"(seed {self.scene_seed}), t = {float(plant.time):.2f} s"]
        status = plant.status()
        if status:
            out.append(f"plant: {status} (:scene resets it)")
        out += self._run_lines(checked)
        out.append("sensors:")
        width = max((len(n) for n in robot.sensors), default=0)
        for name in robot.sensors:
            value = plant.signal(name)
            out.append(f"  {name:<{width}}  {_vector(value) if value is not None else '-  (no target)'}")
        context = plant.context()
        if context:
            out.append("context:")
            for k, v in context.items():
                shown = v if isinstance(v, str) else "-  (not perceived)" if v is None else _vector(v)
                out.append(f"  {k} = {shown}")
        return out

    def _run_lines(self, checked: CheckedProgram) -> list[str]:
        last = self.last
        if last is None:
            return ["predicates: none yet (nothing has run since the reset)"]
        out = [f"predicates after {last.label} ({last.ending}):"]
        width = max((len(k) for k in last.symbols), default=0)
        out += [f"  {k:<{width}}  {s}" for k, s in last.symbols.items()]
        prog = checked.programs.get(last.program)
        top = [t for t in last.result.transitions if t.depth == 0]
        if prog is not None and prog.state and top:
            names = ", ".join(i.name for i in prog.state)
            out.append(f"state of {prog.name}: ({names}) = ({', '.join(top[-1].next_state)})")
        return out


def action_symbols(report: RunReport, checked: CheckedProgram) -> list[tuple[str, str]]:
    """The last action's controllers and their symbols, for a one-action run."""
    from cbl.runtime.binding import controller_key

    top = [t for t in report.result.transitions if t.depth == 0]
    prog = checked.programs[report.program]
    action = prog.actions[0]
    if not top or not isinstance(action, ControllerAction):
        return []
    keys = [controller_key(p.potential, s, e) for p, (s, e) in zip(action.primitives, top[-1].binding)]
    return [(k, report.symbols.get(k, "X")) for k in keys]


def _learned_text(learner: Any, memory: dict[str, Any]) -> str:
    """'a Q-table of 7 state(s), trees for reach(x, arm), sampled references of head'."""
    parts = []
    if learner.table is not None:
        parts.append(f"a Q-table of {len(learner.table.states())} state(s)")
    models = list(getattr(learner.procedural, "models", {}) or {})
    if learner.procedural is not None:
        parts.append(f"trees for {', '.join(map(str, models))}" if models else "no trees yet")
    if memory:
        parts.append(f"sampled references of {', '.join(sorted(memory))}")
    return ", ".join(parts) or "nothing"


def _check_scene(robot: Robot, scene: str, prefix: str = "") -> None:
    if scene not in robot.scenes:
        from cbl.errors import did_you_mean

        raise CblUsageError(f"{prefix}robot {robot.name} has no scene '{scene}'"
                            f"{did_you_mean(scene, list(robot.scenes))}")


def _vector(v: Any) -> str:
    a = np.ravel(np.asarray(v, dtype=float))
    if a.size == 1:
        return f"{a[0]:.4g}"
    return "[" + ", ".join(f"{x:.4g}" for x in a) + "]"


@contextmanager
def _stop_on_interrupt(interp: Any) -> Iterator[None]:
    """Ctrl-C stops the run at the next tick; a second Ctrl-C interrupts at once. A second
    signal within ``DEBOUNCE_S`` of the first is the same press (a terminal or a bouncing key
    sending it twice): raised then, the interrupt could land in the middle of Python's own
    clean-up and print a traceback."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    last: float | None = None  # when the last press was taken

    def handler(signum: int, frame: object) -> None:
        nonlocal last
        now = time.monotonic()
        if last is not None and now - last <= DEBOUNCE_S:
            return  # the same press, sent twice (the first or the second one)
        first, last = last is None, now
        if first:
            interp.stop()
        else:
            raise KeyboardInterrupt

    old = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
