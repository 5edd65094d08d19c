"""The compatible bindings of an abstract controller action (paper s.3.2, the omegas of Eq. 9).

A binding maps each open slot of each primitive to one resource. Slots are keyed
``POTENTIAL.sensor`` and ``POTENTIAL.effector`` (a potential occurs at most once in a composite,
LANGUAGE.md s.7.4): ``touch(f, hand) <| reach(x, arm)`` has the slots ``touch.sensor``,
``touch.effector``, ``reach.sensor`` and ``reach.effector``. Typing comes from the checker (each
slot lists its candidates); couplings hold within each primitive: a sensor coupled to an effector
goes only with that effector, so ``touch(f, hand)`` with ``hand_left`` binds ``f_hand_left``.
Mounts relate primitives: a hand mounted on an arm goes with that arm in one action
(``mount`` in the robot description), so ``touch(f, hand) <| reach(x, arm)`` has the 3
bindings left/left, right/right, both/both. The enumeration is the interpreter's
(:func:`cbl.runtime.binding.compatible_bindings`), so both agree on what can be bound.

Stage restriction (``only``, LANGUAGE.md s.6): a slot whose candidates include some resource
named by ``only`` must be bound to one of those; a slot ``only`` names none of is free. So
``only arm_left, hand_left`` keeps ``x_sat`` for ``reach(x, arm)`` and, by the coupling,
``f_hand_left`` for ``touch(f, hand)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Collection, Mapping, Sequence, Union

from cbl.errors import CblRuntimeError
from cbl.lang.checked import ControllerAction, PrimitiveDef
from cbl.robot import Robot
from cbl.runtime.binding import compatible_bindings

Binding = dict[str, str]
ActionLike = Union[ControllerAction, Sequence[PrimitiveDef]]


@dataclass(frozen=True)
class OpenSlot:
    key: str
    candidates: tuple[str, ...]


@dataclass(frozen=True)
class ActionChoices:
    """The open slots of one action and its compatible bindings (values in slot order)."""

    slots: tuple[OpenSlot, ...]
    values: tuple[tuple[str, ...], ...]
    labels: tuple[str, ...]  # each binding written as a concrete action

    @classmethod
    def of(cls, action: ActionLike, robot: Robot) -> ActionChoices:
        prims = tuple(action.primitives if isinstance(action, ControllerAction) else action)
        if not prims or not all(isinstance(p, PrimitiveDef) for p in prims):
            raise CblRuntimeError("procedural choices need a controller action (its primitives)")
        slots = tuple(s for p in prims for s in _open_slots(p))
        values, labels = [], []
        for pairs in compatible_bindings(ControllerAction(prims), robot):
            values.append(tuple(r for p, pair in zip(prims, pairs)
                                for r, slot in zip(pair, (p.sensor, p.effector)) if not slot.bound))
            labels.append(" <| ".join(f"{p.potential}({s}, {e})" for p, (s, e) in zip(prims, pairs)))
        return cls(slots, tuple(values), tuple(labels))

    def __len__(self) -> int:
        return len(self.values)

    def binding(self, i: int) -> Binding:
        return {s.key: v for s, v in zip(self.slots, self.values[i])}

    def bindings(self) -> list[Binding]:
        return [self.binding(i) for i in range(len(self))]

    def index(self, binding: Mapping[str, str]) -> int:
        keys = [s.key for s in self.slots]
        if not isinstance(binding, Mapping) or sorted(binding) != sorted(keys):
            raise CblRuntimeError(f"a binding of this action maps exactly "
                                  f"{', '.join(keys) or 'no slot'}; got {binding!r}")
        want = tuple(binding[k] for k in keys)
        try:
            return self.values.index(want)
        except ValueError:
            raise CblRuntimeError(f"{dict(binding)} is not a compatible binding") from None

    def allowed(self, i: int, only: Collection[str] | None) -> bool:
        """Whether binding ``i`` respects the stage restriction ``only``."""
        if only is None:
            return True
        return all(v in only for s, v in zip(self.slots, self.values[i])
                   if any(c in only for c in s.candidates))


def _open_slots(p: PrimitiveDef) -> list[OpenSlot]:
    return [OpenSlot(f"{p.potential}.{role}", slot.candidates)
            for role, slot in (("sensor", p.sensor), ("effector", p.effector)) if not slot.bound]
