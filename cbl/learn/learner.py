"""The learned parts of one program, new or rebuilt from a saved policy, and the interpreter
that runs them.

A learner holds the Q-table, the procedural model (psi), the saccade reference memory and the
Q-tables of the programs it runs as actions that learn. A saved policy is checked against the
program before anything is rebuilt from it: the same actions in order, only states the program
can be in, only effectors the robot has, only sub-programs that learn.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from cbl.control.sampled import SampleMemory
from cbl.errors import CblDataError
from cbl.lang.checked import CheckedProgram, ProgramAction, ProgramDef
from cbl.learn.binder import ProceduralBinder
from cbl.learn.declarative import QPolicy, new_table, starting_policy
from cbl.learn.plan import Plan
from cbl.learn.procedural import ProceduralPolicy
from cbl.learn.qlearning import QTable
from cbl.learn.store import make_policy, validate_policy
from cbl.runtime.binding import CyclingBinder
from cbl.runtime.interpreter import Interpreter
from cbl.runtime.observer import Observer
from cbl.runtime.params import RunParams
from cbl.runtime.plant import Plant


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
