"""Declarative policies: which action a program takes in a state.

A hand-written policy is the program's rules, first match. Learned policies (cbl.learn) fill
the same protocol; the interpreter reports each transition to the policy of its program.
"""

from __future__ import annotations

from typing import Protocol

from cbl.lang.checked import ProgramDef
from cbl.runtime.results import State, Transition


class DeclarativePolicy(Protocol):
    def choose(self, program: ProgramDef, state: State) -> int | None:
        """An action index, or ``None`` when the policy has nothing for this state."""

    def observe(self, t: Transition) -> None:
        """A transition of this policy's program happened (learning hook)."""


def first_match(program: ProgramDef, state: State) -> int | None:
    for rule in program.policy or ():
        if rule.pattern.matches(state):
            return rule.action
    return None


class RulePolicy:
    """The program's own ``policy { ... }``: first matching rule wins."""

    def choose(self, program: ProgramDef, state: State) -> int | None:
        return first_match(program, state)

    def observe(self, t: Transition) -> None:
        pass
