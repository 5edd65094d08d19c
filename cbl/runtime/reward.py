"""Rewards and goals of a program (LANGUAGE.md s.5).

``reward R at PATTERN`` pays R on each transition into a state that matches, wherever it came
from: a step cost (``reward -0.1 at (_, _, _)``) is paid on every transition, and a positive
reward outside the goals is paid each time it is entered or stayed in (the author's to weigh).
Reaching a goal ends the run, so a reward at a goal is paid once, as the paper's "+1 on
entering a goal state". Several lines add up. A program with no ``reward`` line gets 1 on
reaching any of its goals (else Q-learning would learn nothing). The interpreter puts the reward on every transition it
reports; learners read it there.
"""

from __future__ import annotations

from dataclasses import dataclass

from cbl.lang.checked import PatternDef, ProgramDef

State = tuple[str, ...]


@dataclass(frozen=True)
class RewardFunction:
    """R(s, s') and the goal test of one program."""

    rewards: tuple[tuple[float, PatternDef], ...]
    goals: tuple[PatternDef, ...]

    @classmethod
    def of(cls, program: ProgramDef) -> RewardFunction:
        if program.rewards:
            rewards = tuple((float(r.value), r.pattern) for r in program.rewards)
        else:
            rewards = tuple((1.0, g) for g in program.goals)
        return cls(rewards, tuple(program.goals))

    def __call__(self, state: State, next_state: State) -> float:
        """The reward of the transition ``state -> next_state``."""
        return sum((r for r, p in self.rewards if p.matches(next_state)), 0.0)

    def is_goal(self, state: State) -> bool:
        return any(g.matches(state) for g in self.goals)
