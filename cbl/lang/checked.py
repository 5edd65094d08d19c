"""A checked program: the plain values the checker hands to the runtime and to learning.

Everything here is resolved: names point at robot resources or at other definitions, every
open slot lists the resources it may be bound to, policy rules point at action indices.
The runtime and learning never look at the AST.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Union

from cbl.errors import NO_SPAN, Span
from cbl.robot import Robot

ANY = "_"
PREDICATE_VALUES = ("X", "-", "0", "1")


def _span() -> Span:
    return field(default=NO_SPAN, compare=False, repr=False)  # type: ignore[return-value]


ParamValue = Union[float, tuple[float, ...], str, tuple[str, ...]]


@dataclass(frozen=True)
class PotentialDef:
    """``potential NAME : CIT -> COT = KIND(PARAMS)``; ``params['reference']`` is a float, a
    tuple of floats, a runtime name (``center``, ``sampled``) or absent (the default)."""

    name: str
    cit: str
    cot: str
    kind: str
    params: Mapping[str, ParamValue] = field(default_factory=dict)
    span: Span = _span()


@dataclass(frozen=True)
class Slot:
    """One argument of a primitive. ``written`` is the name in the source; ``kind`` is
    ``type`` or ``class`` (open) or ``resource`` (bound); ``candidates`` are the compatible
    resources in the robot description's order (one, for a bound slot)."""

    written: str
    kind: str
    type: str
    candidates: tuple[str, ...]

    @property
    def bound(self) -> bool:
        return self.kind == "resource"


@dataclass(frozen=True)
class PrimitiveDef:
    """One controller c(phi, sigma, tau) or abstract action a(phi, t_in, t_out)."""

    potential: str
    sensor: Slot
    effector: Slot
    alias: str | None = None
    span: Span = _span()

    @property
    def abstract(self) -> bool:
        return not (self.sensor.bound and self.effector.bound)

    @property
    def text(self) -> str:
        a = f" as {self.alias}" if self.alias else ""
        return f"{self.potential}({self.sensor.written}, {self.effector.written}){a}"


@dataclass(frozen=True)
class ControllerAction:
    """A primitive or a composite ``p0 <| p1 <| ...``: ``primitives[0]`` has the lowest
    priority, ``primitives[-1]`` the highest."""

    primitives: tuple[PrimitiveDef, ...]
    span: Span = _span()

    @property
    def text(self) -> str:
        return " <| ".join(p.text for p in self.primitives)


@dataclass(frozen=True)
class ProgramAction:
    """A program used as one action."""

    program: str
    span: Span = _span()

    @property
    def text(self) -> str:
        return self.program


ActionDef = Union[ControllerAction, ProgramAction]


@dataclass(frozen=True)
class StateItem:
    """One position of a program's state tuple.

    ``kind``: ``potential`` (that abstract action's predicate, whatever its resources),
    ``alias`` (an ``as`` name: one concrete controller), ``program`` (a sub-program's own
    predicate) or ``feature`` (a discrete context feature's value); ``unknown`` only in a
    program whose robot could not be had (checked for its other errors, never run)."""

    kind: str
    name: str
    values: tuple[str, ...] = PREDICATE_VALUES


@dataclass(frozen=True)
class PatternDef:
    """One symbol per state item; ``_`` matches anything."""

    symbols: tuple[str, ...]
    span: Span = _span()

    def matches(self, state: tuple[str, ...]) -> bool:
        return all(s == ANY or s == v for s, v in zip(self.symbols, state))

    @property
    def text(self) -> str:
        return "(" + ", ".join(self.symbols) + ")"


@dataclass(frozen=True)
class RuleDef:
    pattern: PatternDef
    action: int  # index into ProgramDef.actions
    span: Span = _span()


@dataclass(frozen=True)
class LearnDef:
    kind: str  # "qlearning"
    alpha: float = 0.1
    gamma: float = 0.8
    epsilon: float = 0.2
    span: Span = _span()


@dataclass(frozen=True)
class ProceduralDef:
    kind: str  # "tree"
    features: tuple[str, ...] = ()
    params: Mapping[str, ParamValue] = field(default_factory=dict)
    span: Span = _span()


@dataclass(frozen=True)
class RewardDef:
    value: float
    pattern: PatternDef
    span: Span = _span()


@dataclass(frozen=True)
class ProgramDef:
    name: str
    actions: tuple[ActionDef, ...]
    state: tuple[StateItem, ...]
    policy: tuple[RuleDef, ...] | None = None
    learn: LearnDef | None = None
    rewards: tuple[RewardDef, ...] = ()
    goals: tuple[PatternDef, ...] = ()
    limit: int | None = None
    procedural: ProceduralDef | None = None
    span: Span = _span()

    @property
    def learns(self) -> bool:
        """Whether it learns anything: a declarative policy (``learn``) or a procedural one."""
        return self.learn is not None or self.procedural is not None


@dataclass(frozen=True)
class StageDef:
    episodes: int
    scenes: tuple[str, ...] = ()  # empty: every scene of the robot
    only: tuple[str, ...] = ()  # empty: no restriction
    span: Span = _span()


@dataclass(frozen=True)
class ExperimentDef:
    name: str
    program: str
    trials: int = 1
    stages: tuple[StageDef, ...] = ()
    span: Span = _span()


@dataclass(frozen=True)
class CheckedProgram:
    """Everything a file and its imports declare, checked. Dicts keep declaration order
    (imports first)."""

    path: str
    robot: Robot | None
    potentials: Mapping[str, PotentialDef]
    programs: Mapping[str, ProgramDef]
    experiments: Mapping[str, ExperimentDef]
    # the text of every file read, (name, text), the root first, then its imports as they
    # were loaded: what a saved trial compares to resume only the program it was learned for
    sources: tuple[tuple[str, str], ...] = ()
