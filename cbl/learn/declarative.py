"""The learned declarative policy of a program: a Q-table behind the interpreter's policy protocol."""

from __future__ import annotations

import numpy as np

from cbl.lang.checked import ProgramDef
from cbl.learn.qlearning import QTable
from cbl.runtime.policy import first_match
from cbl.runtime.results import State, Transition


def starting_policy(program: ProgramDef):
    """The program's own ``policy`` rules as a Q-table's starting policy (None without rules)."""
    return (lambda s: first_match(program, s)) if program.policy else None


def new_table(program: ProgramDef, rng: np.random.Generator) -> QTable:
    """An empty Q-table with the program's ``learn qlearning(...)`` constants; its own
    ``policy`` rules, if any, are the starting policy."""
    learn = program.learn
    if learn is None:
        raise ValueError(f"program '{program.name}' does not learn")
    return QTable(len(program.actions), learn.alpha, learn.gamma, learn.epsilon, rng,
                  start=starting_policy(program))


class QPolicy:
    """Chooses epsilon-greedily (``explore``) or greedily; learns from every transition of its
    program when ``learning``."""

    def __init__(self, table: QTable, *, explore: bool = True, learning: bool = True):
        self.table = table
        self.explore = explore
        self.learning = learning

    def choose(self, program: ProgramDef, state: State) -> int | None:
        return self.table.choose(state, explore=self.explore)

    def observe(self, t: Transition) -> None:
        if self.learning:
            self.table.update(t.state, t.action, t.reward, t.next_state, t.terminal)
