"""What names mean across a whole program (a file and its imports): the robot's types and
resources, and the declared potentials and programs."""

from __future__ import annotations

from dataclasses import dataclass, field

from cbl.lang import ast
from cbl.lang.checked import PotentialDef
from cbl.robot import Robot

# The types of LANGUAGE.md s.2; a robot description may add more. Without a robot, these are
# the only names a slot can be checked against.
STANDARD_TYPES = ("x", "f", "q", "theta")


@dataclass
class Scope:
    robot: Robot | None
    potentials: dict[str, PotentialDef] = field(default_factory=dict)
    # a robot was named that could not be had (unknown, unreadable): its names (types,
    # features) are not known, so nothing is faulted for not being one of them
    robot_unknown: bool = False
    programs: dict[str, ast.ProgramDecl] = field(default_factory=dict)

    @property
    def types(self) -> tuple[str, ...]:
        return tuple(self.robot.types) if self.robot else STANDARD_TYPES

    def type_dim(self, name: str) -> int | None:
        if self.robot and name in self.robot.types:
            return self.robot.types[name].dim
        return {"x": 3, "q": 2}.get(name) if self.robot is None and not self.robot_unknown else None

    def discrete_features(self) -> dict[str, tuple[str, ...]]:
        if self.robot is None:
            return {}
        return {n: f.values for n, f in self.robot.features.items() if f.kind == "discrete"}
