"""The CBL abstract syntax tree: frozen dataclasses, each node with its source span.

Spans take no part in equality, so ``parse(fmt(tree)) == tree`` compares structure only.
Composition ``a <| b <| c`` is flattened into one :class:`Compose` whose ``parts`` run from
the lowest priority (leftmost, ``a``) to the highest (rightmost, ``c``); parentheses only group.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from cbl.errors import NO_SPAN, Span


def _span() -> Span:
    return field(default=NO_SPAN, compare=False, repr=False)  # type: ignore[return-value]


@dataclass(frozen=True)
class Name:
    text: str
    span: Span = _span()


# --- values of arguments -------------------------------------------------------------------


@dataclass(frozen=True)
class Number:
    value: float
    span: Span = _span()


@dataclass(frozen=True)
class Vector:
    items: tuple[float, ...]
    span: Span = _span()


@dataclass(frozen=True)
class String:
    value: str
    span: Span = _span()


@dataclass(frozen=True)
class NameList:
    """``[position, velocity, volume]``: a list of names (features of a procedural model)."""

    items: tuple[Name, ...]
    span: Span = _span()


Value = Union[Number, Vector, String, Name, NameList]


@dataclass(frozen=True)
class Arg:
    """``NAME = VALUE`` inside a call such as ``quadratic(reference = 2.0)``."""

    name: Name
    value: Value
    span: Span = _span()


# --- declarations ---------------------------------------------------------------------------


@dataclass(frozen=True)
class RobotDecl:
    name: Name
    span: Span = _span()


@dataclass(frozen=True)
class ImportDecl:
    path: String
    span: Span = _span()


@dataclass(frozen=True)
class PotentialDecl:
    """``potential NAME : CIT -> COT = KIND(ARGS)``."""

    name: Name
    cit: Name
    cot: Name
    kind: Name
    args: tuple[Arg, ...] = ()
    span: Span = _span()


# --- actions --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Call:
    """A primitive controller or abstract action: ``reach(x_sat, arm_left) as reach_l``.

    ``args`` are the feedback-signal slot then the motor slot; each is a type (open),
    a class (open, restricted) or a resource (bound).
    """

    potential: Name
    args: tuple[Name, ...]
    alias: Name | None = None
    span: Span = _span()


@dataclass(frozen=True)
class Ref:
    """A bare name where an action is expected: a program, an ``as`` name or a potential."""

    name: Name
    span: Span = _span()


@dataclass(frozen=True)
class Compose:
    """``parts[0] <| parts[1] <| ...``: each part subject to the ones after it."""

    parts: tuple[Call | Ref, ...]
    span: Span = _span()


Action = Union[Call, Ref, Compose]


# --- programs -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Symbol:
    """One position of a pattern: ``X - 0 1 _`` or a discrete feature's value name."""

    text: str
    span: Span = _span()


@dataclass(frozen=True)
class Pattern:
    symbols: tuple[Symbol, ...]
    span: Span = _span()


@dataclass(frozen=True)
class Rule:
    pattern: Pattern
    action: Action
    span: Span = _span()


@dataclass(frozen=True)
class Reward:
    value: Number
    pattern: Pattern
    span: Span = _span()


@dataclass(frozen=True)
class ModelSpec:
    """``qlearning(alpha = 0.1, ...)`` after ``learn``, ``tree(features = [...])`` after
    ``procedural``."""

    kind: Name
    args: tuple[Arg, ...] = ()
    span: Span = _span()


@dataclass(frozen=True)
class ProgramDecl:
    name: Name
    actions: tuple[Action, ...] = ()
    state: tuple[Name, ...] = ()
    policy: tuple[Rule, ...] | None = None
    learn: ModelSpec | None = None
    rewards: tuple[Reward, ...] = ()
    goals: tuple[Pattern, ...] = ()
    limit: Number | None = None
    procedural: ModelSpec | None = None
    span: Span = _span()
    # Where each clause was written, (keyword, span) in source order: anchors for the
    # formatter's comments; no part of the program's meaning.
    clauses: tuple[tuple[str, Span], ...] = field(default=(), compare=False, repr=False)


# --- experiments ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Stage:
    episodes: Number
    scenes: tuple[Name, ...] = ()
    only: tuple[Name, ...] = ()
    span: Span = _span()


@dataclass(frozen=True)
class ExperimentDecl:
    name: Name
    program: Name | None = None
    trials: Number | None = None
    stages: tuple[Stage, ...] = ()
    span: Span = _span()


Decl = Union[RobotDecl, ImportDecl, PotentialDecl, ProgramDecl, ExperimentDecl]


@dataclass(frozen=True)
class Comment:
    """``# text`` on ``line``; kept by the formatter, ignored by everything else."""

    text: str
    span: Span = _span()


@dataclass(frozen=True)
class Module:
    """One ``.cbl`` file: its declarations in source order and its comments."""

    decls: tuple[Decl, ...]
    comments: tuple[Comment, ...] = field(default=(), compare=False)
    path: str = field(default="<string>", compare=False)
    span: Span = _span()
