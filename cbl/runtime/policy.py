"""Declarative policies: which action a program takes in a state.

A hand-written policy is the program's rules, first match. Learned policies (cbl.learn) fill
the same protocol; the interpreter reports each transition to the policy of its program.
"""

from __future__ import annotations

from typing import Protocol

from cbl.lang.checked import ProgramDef
from cbl.runtime.results import State, Transition


class DeclarativePolicy(Protocol):
    def begin(self, program: ProgramDef) -> None:
        """A run of ``program`` starts (its actions so far are forgotten)."""

    def choose(self, program: ProgramDef, state: State) -> int | None:
        """An action index, or ``None`` when the policy has nothing for this state."""

    def observe(self, t: Transition) -> None:
        """A transition of this policy's program happened (learning hook)."""

    def judge(self, t: Transition, by_predicates: bool | None) -> bool | None:
        """Did the binding of ``t``'s controller action make the transition this policy declared?
        ``by_predicates``: the predicates' answer (all at 1: yes; settled short of it: no;
        None: still in progress). None: no opinion, the binding stays."""


def first_match(program: ProgramDef, state: State) -> int | None:
    for rule in program.policy or ():
        if rule.pattern.matches(state):
            return rule.action
    return None


class RulePolicy:
    """The program's own ``policy { ... }``: first matching rule wins."""

    def begin(self, program: ProgramDef) -> None:
        pass

    def choose(self, program: ProgramDef, state: State) -> int | None:
        return first_match(program, state)

    def observe(self, t: Transition) -> None:
        pass

    def judge(self, t: Transition, by_predicates: bool | None) -> bool | None:
        """Written rules declare no values: the predicates decide."""
        return by_predicates
