"""What a run produces: plain, immutable values handed to observers and callers."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

State = tuple[str, ...]
Binding = tuple[tuple[str, str], ...]  # (sensor, effector) per primitive of a controller action


@dataclass(frozen=True)
class Transition:
    """One action execution of one program: the unit of learning (LANGUAGE.md s.8)."""

    program: str
    depth: int  # 0: the top program; 1: a program it runs as an action; ...
    state: State
    action: int  # index into the program's actions
    action_text: str
    binding: Binding
    next_state: State
    reward: float
    ticks: int
    time: float  # plant time since the episode began at the end of the step (across restores)
    terminal: bool
    reason: str  # why the step ended: "state", "settled", "budget", "program", "plant"
    # its resources were one choice of several compatible bindings (psi's, or cycle-through's)
    chosen: bool = False


@dataclass(frozen=True)
class ProgramResult:
    """One run of a program to its goal, its limit or a state no rule covers."""

    program: str
    predicate: str  # "1" at a goal, "-" otherwise
    outcome: str  # "goal", "limit", "no-match", "plant"
    transitions: tuple[Transition, ...]
    ticks: int


@dataclass(frozen=True)
class EpisodeResult:
    episode: int
    scene: str | None
    seed: int
    result: ProgramResult
    reward: float
    context: Mapping[str, object] = field(default_factory=dict)
    message: str = ""  # the plant's reason when it ended the episode
    restores: tuple[str, ...] = ()  # the plant's reasons each time the scene was put back

    @property
    def goal(self) -> bool:
        return self.result.outcome == "goal"

    @property
    def top_transitions(self) -> tuple[Transition, ...]:
        return tuple(t for t in self.result.transitions if t.depth == 0)
