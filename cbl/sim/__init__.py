"""The MuJoCo plant (the only part of CBL that imports mujoco).

``load(robot)`` is the one entry point: it compiles the robot's MJCF model, resolves its
description's names and returns a :class:`MujocoPlant` (cbl.runtime.plant.Plant).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from cbl.robot import Robot
    from cbl.sim.plant import MujocoPlant


def load(robot: "Robot | str", **options) -> "MujocoPlant":
    """A MuJoCo plant for ``robot`` (a description or a robot name); options as MujocoPlant."""
    from cbl.robot import robot_by_name
    from cbl.sim.plant import MujocoPlant

    if isinstance(robot, str):
        robot = robot_by_name(robot)
    return MujocoPlant(robot, **options)


__all__ = ["load"]
