"""The two arguments of a primitive, ``phi(s, e)``: a type (open slot), a class (open slot
restricted to it) or a resource (bound), with the CIT/COT rule (s.7.3) and the coupling rule
(s.7.7)."""

from __future__ import annotations

from dataclasses import replace

from cbl.errors import CblResourceError, did_you_mean
from cbl.lang import ast
from cbl.lang.checked import PotentialDef, Slot
from cbl.lang.problems import Problems
from cbl.lang.scope import Scope
from cbl.robot import Robot

ROLE_WORDS = {"sensor": "feedback signal (a sensor)", "effector": "motor resource (an effector)"}


def resolve_slot(name: ast.Name, role: str, pot: PotentialDef, scope: Scope,
                 problems: Problems) -> Slot | None:
    """``role`` is ``sensor`` (first argument, of the CIT) or ``effector`` (second, the COT)."""
    want = pot.cit if role == "sensor" else pot.cot
    slot = _lookup(name, role, pot, scope, problems)
    if slot is None:
        return None
    if want in scope.types and slot.type and slot.type != want:
        which = "CIT" if role == "sensor" else "COT"
        problems.add(f"{pot.name} takes a {ROLE_WORDS[role]} of type {want} (its {which}); "
                     f"'{name.text}' is of type {slot.type}", name.span)
        return None
    return slot


def _lookup(name: ast.Name, role: str, pot: PotentialDef, scope: Scope,
            problems: Problems) -> Slot | None:
    text, robot = name.text, scope.robot
    if text in scope.types:
        if robot is None:
            return Slot(text, "type", text, ())
        found = robot.sensors_of(text) if role == "sensor" else robot.effectors_of(text)
        if not found:
            problems.add(f"robot {robot.name} has no {role} of type {text}", name.span)
            return None
        return Slot(text, "type", text, found)
    if robot is None:  # resources and classes need a robot; leave the name unchecked
        return Slot(text, "resource", "", (text,))
    own = robot.sensors if role == "sensor" else robot.effectors
    if text in robot.classes:
        members = robot.classes[text]
        if not all(m in own for m in members):
            problems.add(f"class '{text}' is not a class of {role}s; the "
                         f"{_ordinal(role)} argument of {pot.name} is a {ROLE_WORDS[role]}",
                         name.span)
            return None
        return Slot(text, "class", robot.class_type(text), tuple(r for r in own if r in members))
    if text in own:
        return Slot(text, "resource", own[text].type, (text,))
    other = robot.effectors if role == "sensor" else robot.sensors
    if text in other:
        problems.add(f"'{text}' is {'an effector' if role == 'sensor' else 'a sensor'}; the "
                     f"{_ordinal(role)} argument of {pot.name} is a {ROLE_WORDS[role]}",
                     name.span)
        return None
    known = [*scope.types, *robot.classes, *own]
    problems.add(f"unknown {role}, class or type '{text}'{did_you_mean(text, known)}",
                 name.span, CblResourceError)
    return None


def couple(call: ast.Call, sensor: Slot, effector: Slot, robot: Robot | None,
           problems: Problems) -> tuple[Slot, Slot] | None:
    """Keep only the resources that can pair: a sensor coupled to an effector goes with that
    effector. A bound side pins the other slot to its partners."""
    if robot is None:
        return sensor, effector
    pairs = [(s, e) for s in sensor.candidates for e in effector.candidates
             if robot.sensors[s].coupled in (None, e)]
    if not pairs:
        s = sensor.candidates[0]
        owner = robot.sensors[s].coupled
        if sensor.bound:
            what = (f"'{effector.written}'" if effector.bound
                    else f"'{effector.written}' ({', '.join(effector.candidates)})")
            msg = f"'{s}' belongs to {owner}, so it cannot go with {what}"
        else:
            msg = (f"no {sensor.written} sensor goes with '{effector.written}': each belongs "
                   f"to another effector")
        problems.add(msg, call.args[0].span, CblResourceError)
        return None
    s_ok = tuple(s for s in sensor.candidates if any(p[0] == s for p in pairs))
    e_ok = tuple(e for e in effector.candidates if any(p[1] == e for p in pairs))
    return replace(sensor, candidates=s_ok), replace(effector, candidates=e_ok)


def _ordinal(role: str) -> str:
    return "first" if role == "sensor" else "second"
