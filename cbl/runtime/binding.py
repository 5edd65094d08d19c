"""Procedural binding: which resources fill the open slots of an abstract action.

A binding gives each primitive of a controller action its (sensor, effector). The compatible
bindings obey the slot types and classes, the robot's couplings (a sensor coupled to an
effector goes with it), mounts (a hand mounted on an arm goes with that arm in one action) and
a stage's ``only`` restriction: a slot whose candidates include resources named in ``only``
may use only those; slots with no named candidate are unrestricted.

A :class:`Binder` ranks the compatible bindings for a context, best first, and learns from
outcomes; the interpreter cycles through the ranking when a binding fails (the paper's
"cycle-through"). :class:`CyclingBinder` is the binder without a procedural model.
"""

from __future__ import annotations

import itertools
from typing import Collection, Mapping, Protocol

from cbl.lang.checked import ControllerAction, PrimitiveDef
from cbl.robot import Robot
from cbl.runtime.results import Binding

Context = Mapping[str, object]


def controller_key(potential: str, sensor: str, effector: str) -> str:
    """The name of the controller a primitive makes with these resources: ``reach(x_sat, arm_left)``."""
    return f"{potential}({sensor}, {effector})"


def keys_of(action: ControllerAction, binding: Binding) -> set[str]:
    """The controllers ``binding`` makes of ``action``'s primitives."""
    return {controller_key(p.potential, s, e) for p, (s, e) in zip(action.primitives, binding)}


def primitive_pairs(p: PrimitiveDef, robot: Robot | None, only: Collection[str] | None) -> list[tuple[str, str]]:
    sensors = _restrict(p.sensor.candidates, only)
    effectors = _restrict(p.effector.candidates, only)
    out = []
    for e in effectors:
        for s in sensors:
            coupled = robot.sensors[s].coupled if robot and s in robot.sensors else None
            if coupled is not None and coupled != e:
                continue
            out.append((s, e))
    return out


def compatible_bindings(
    action: ControllerAction, robot: Robot | None, only: Collection[str] | None = None
) -> list[Binding]:
    """Every compatible binding of ``action``'s slots, in the robot description's order."""
    per = [primitive_pairs(p, robot, only) for p in action.primitives]
    out = []
    for combo in itertools.product(*per):
        if mounts_agree(combo, robot):
            out.append(tuple(combo))
    return out


def _restrict(candidates: tuple[str, ...], only: Collection[str] | None) -> tuple[str, ...]:
    if not only:
        return candidates
    named = tuple(c for c in candidates if c in only)
    return named if named else candidates


def mounts_agree(combo: tuple[tuple[str, str], ...], robot: Robot | None) -> bool:
    """An effector mounted on M, bound with an effector of a class containing M, needs M."""
    if robot is None:
        return True
    effectors = [e for _, e in combo]
    for e in effectors:
        mount = robot.effectors[e].mount if e in robot.effectors else None
        if mount is None:
            continue
        family = {m for members in robot.classes.values() if mount in members for m in members}
        for other in effectors:
            if other != e and other in family and other != mount:
                return False
    return True


class Binder(Protocol):
    """Ranks and learns. A binder with a model of the context may also have ``prefers(action,
    context, better, than) -> bool``, whether it rates ``better`` strictly above ``than``
    there: the interpreter asks it when a choice made before a context feature was perceived
    may be made again (:class:`cbl.learn.binder.ProceduralBinder` has it; a binder without it
    never changes a choice so)."""

    def rank(self, action: ControllerAction, context: Context, only: Collection[str] | None) -> list[Binding]:
        """Compatible bindings for this context, best first."""

    def record(self, action: ControllerAction, context: Context, binding: Binding, success: bool) -> None:
        """The outcome of one binding of ``action`` (training data for a procedural model)."""


class CyclingBinder:
    """No procedural model: the robot's order, the binding that last succeeded first."""

    def __init__(self, robot: Robot | None):
        self.robot = robot
        self.last_success: dict[str, Binding] = {}

    def rank(self, action: ControllerAction, context: Context, only: Collection[str] | None) -> list[Binding]:
        out = compatible_bindings(action, self.robot, only)
        best = self.last_success.get(action.text)
        if best in out:
            out.remove(best)
            out.insert(0, best)
        return out

    def record(self, action: ControllerAction, context: Context, binding: Binding, success: bool) -> None:
        if success:
            self.last_success[action.text] = binding
