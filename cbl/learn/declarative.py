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
                  start=starting_policy(program), actions=[a.text for a in program.actions])


class QPolicy:
    """Chooses epsilon-greedily (``explore``) or greedily; learns from every transition of its
    program when ``learning``.

    Among actions of equal value the running one (the last this run of the program took) is
    kept while it makes progress: an action is continued until something tells it apart. So
    where the values do not yet distinguish ``touch`` from ``touch <| reach`` in (X, 0, 0), the
    ``touch <| reach`` that made the contact keeps running (the paper's Fig. 4), instead of a
    coin deciding. An action whose last step left the state as it was is not preferred but
    avoided among equals: repeating what did nothing (``touch`` with no contact in (1, 1, -))
    is what the table cannot yet rule out, so another action of equal value goes first."""

    def __init__(self, table: QTable, *, explore: bool = True, learning: bool = True):
        self.table = table
        self.explore = explore
        self.learning = learning
        self.running: int | None = None  # the last action, when it changed the state
        self.stalled: int | None = None  # the last action, when it did not

    def begin(self, program: ProgramDef) -> None:
        self.running = self.stalled = None

    def choose(self, program: ProgramDef, state: State) -> int | None:
        return self.table.choose(state, explore=self.explore, running=self.running,
                                 avoid=self.stalled)

    def judge(self, t: Transition, by_predicates: bool | None) -> bool | None:
        """The declared transition is the one toward value: a step that earned reward, or moved
        to a state the table values higher than the one it left, made it; one that moved to a
        state valued no higher (a reach converging short of contact, contact lost, nothing
        changed) did not; nor did one the plant ended (the ball fell). While the table values
        neither state (both still 0: nothing earned or paid from them yet), it cannot tell: no
        opinion. With a step cost the values are below 0 and the step toward the less negative
        one made it; there a 0 is a state not valued yet, not a better one: no opinion.

        And only for an action whose transition the learner knows (``table.known``): one it has
        run with a single compatible binding, so that what the step did was the action's own
        doing. A learner that has only ever seen an action run with resources psi chose cannot
        tell a poor declarative choice from a poor procedural one, and has no opinion (the
        paper's concurrent learner, who "can not 'cycle-through' options like the previous
        agent could"); the staged learner knows its actions from the first stage."""
        if t.action not in self.table.known:
            return None  # what this action should do was never seen apart from psi's choices
        if t.reward > 0.0:
            return True
        before = float(self.table.values(t.state).max())
        if t.terminal and t.reason == "plant":  # the episode ended short of the goal
            return None if before == 0.0 else False
        after = 0.0 if t.terminal else float(self.table.values(t.next_state).max())
        if before == 0.0 and after == 0.0:
            return None
        if not t.terminal and (before < 0.0 or after < 0.0) and (before == 0.0 or after == 0.0):
            return None  # (a terminal 0 is the goal's real value: reached, nothing more to pay)
        return after > before

    def observe(self, t: Transition) -> None:
        if not t.chosen and t.binding and self.learning:  # its own doing, no choice of resources
            self.table.known.add(t.action)
        moved = t.next_state != t.state
        self.running, self.stalled = (t.action, None) if moved else (None, t.action)
        if self.learning:
            self.table.update(t.state, t.action, t.reward, t.next_state, t.terminal)
