"""The plants CBL can run a robot on, by name; each imported only when asked for.

``mujoco``: full physics (cbl.sim), the reference. ``kinematic``: the light kinematic Dexter
(cbl.kinematic), documented in docs/kinematic.md, for fast experiments. ``planar``: the test
double of the test suite (cbl.testing.planar, robot ``planar``). The registry is code,
never data: a robot description cannot name Python to run.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from cbl.errors import CblResourceError, CblUsageError
from cbl.robot import Robot
from cbl.runtime.params import RunParams
from cbl.runtime.plant import Plant

PLANTS = ("mujoco", "kinematic", "planar")


def make_plant(kind: str, robot: Robot, **options: Any) -> Plant:
    """A new plant of ``kind`` for ``robot``; options go to the plant's constructor."""
    if kind == "mujoco":
        from cbl.sim import load

        return load(robot, **options)
    if kind == "kinematic":
        from cbl.kinematic import load as load_kinematic

        return load_kinematic(robot, **options)
    if kind == "planar":
        from cbl.testing.planar import PlanarPlant

        return PlanarPlant(robot, **options)
    raise CblUsageError(f"unknown plant '{kind}'; known: {', '.join(PLANTS)}")


def run_params(kind: str, robot: Robot, **overrides: Any) -> RunParams:
    """The run parameters for ``robot`` on plant ``kind``: the description's
    ``[KIND.control]`` table (e.g. ``[mujoco.control] gain = 0.2``), then ``overrides``."""
    table = robot.plant.get(kind, {})
    control = table.get("control", {}) if isinstance(table, dict) else {}
    names = {f.name for f in dataclasses.fields(RunParams)}
    for k in control:
        if k not in names:
            raise CblResourceError(f"{robot.path / 'robot.toml'}: key '{kind}.control.{k}': "
                                   f"not a run parameter ({', '.join(sorted(names))})")
    try:
        return RunParams(**{**control, **overrides})
    except (TypeError, ValueError) as e:
        raise CblResourceError(f"{robot.path / 'robot.toml'}: [{kind}.control]: {e}") from None
