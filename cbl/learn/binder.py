"""The learned procedural policy behind the interpreter's Binder protocol."""

from __future__ import annotations

from typing import Collection, Mapping

from cbl.lang.checked import ControllerAction
from cbl.learn.procedural import ProceduralPolicy
from cbl.runtime.results import Binding


class ProceduralBinder:
    """Ranks bindings with psi's trees and records every outcome as training data.

    ``learning`` off keeps the model as it is (a loaded policy being used, not trained)."""

    def __init__(self, policy: ProceduralPolicy, *, learning: bool = True):
        self.policy = policy
        self.learning = learning
        self._registered: set[str] = set()

    def rank(self, action: ControllerAction, context: Mapping[str, object],
             only: Collection[str] | None) -> list[Binding]:
        self._register(action)
        return [to_pairs(action, b) for b in self.policy.rank(action.text, context, only)]

    def prefers(self, action: ControllerAction, context: Mapping[str, object], better: Binding,
                than: Binding) -> bool:
        """Does psi rate ``better`` strictly above ``than`` in ``context``?"""
        self._register(action)
        rate = self.policy.estimate
        return rate(action.text, context, to_slots(action, better)) > \
            rate(action.text, context, to_slots(action, than))

    def record(self, action: ControllerAction, context: Mapping[str, object], binding: Binding,
               success: bool) -> None:
        if self.learning:
            self._register(action)
            self.policy.record(action.text, context, to_slots(action, binding), success)

    def _register(self, action: ControllerAction) -> None:
        if action.text not in self._registered:
            self.policy.choices(action.text, action)
            self._registered.add(action.text)


def to_pairs(action: ControllerAction, slots: Mapping[str, str]) -> Binding:
    """``{"reach.effector": "arm_left", ...}`` -> ``(("x_sat", "arm_left"), ...)``."""
    out = []
    for p in action.primitives:
        s = p.sensor.candidates[0] if p.sensor.bound else slots[f"{p.potential}.sensor"]
        e = p.effector.candidates[0] if p.effector.bound else slots[f"{p.potential}.effector"]
        out.append((s, e))
    return tuple(out)


def to_slots(action: ControllerAction, binding: Binding) -> dict[str, str]:
    out = {}
    for p, (s, e) in zip(action.primitives, binding):
        if not p.sensor.bound:
            out[f"{p.potential}.sensor"] = s
        if not p.effector.bound:
            out[f"{p.potential}.effector"] = e
    return out
