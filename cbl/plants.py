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
from cbl.robot import PLANT_KINDS, Robot
from cbl.runtime.params import RunParams
from cbl.runtime.plant import Plant

PLANTS = PLANT_KINDS  # (cbl.robot: a description's plant tables are named by them)
# each plant's rates when none is given (MujocoPlant's, cbl.sim.plant): a plan names a rate only
# when it is another, so that a rate written out at its default is the default run
DEFAULT_RATES: dict[str, dict[str, float]] = {"mujoco": {"physics_hz": 500.0, "control_hz": 100.0}}


def plain_plant(plant: dict[str, Any]) -> dict[str, Any]:
    """A plan's plant (``{"kind": ..., options}``) without the options at their defaults (a
    plan saved before they were left out named ``physics_hz: 500.0``)."""
    defaults = DEFAULT_RATES.get(plant.get("kind"), {}) if isinstance(plant, dict) else {}
    if not defaults:
        return plant
    return {k: v for k, v in plant.items() if not (k in defaults and v == defaults[k])}


def plant_problem(kind: str, robot: Robot) -> str | None:
    """Why plant ``kind`` cannot drive ``robot`` at all, said before anything runs: MuJoCo and
    the planar plant read their own table of the description, and without it they cannot."""
    if kind in ("mujoco", "planar") and not isinstance(robot.plant.get(kind), dict):
        can = [k for k in PLANTS if isinstance(robot.plant.get(k), dict)]
        return (f"--plant {kind} cannot drive robot '{robot.name}': its description has no "
                f"[{kind}] table" + (f" (it has {', '.join(f'[{k}]' for k in can)})" if can else ""))
    if kind == "kinematic":  # (a model of Dexter: it needs Dexter's resources and features)
        from cbl.kinematic.plant import check_robot

        try:
            check_robot(robot)
        except CblResourceError as e:
            return f"--plant kinematic cannot drive robot '{robot.name}': {e.message}"
    return None


def make_plant(kind: str, robot: Robot, **options: Any) -> Plant:
    """A new plant of ``kind`` for ``robot``; options go to the plant's constructor."""
    problem = plant_problem(kind, robot)
    if problem:
        raise CblUsageError(problem)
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


def rate_options(kind: str, physics_hz: float | None = None,
                 control_hz: float | None = None) -> tuple[tuple[str, float], ...]:
    """The rate flags (``--physics-hz``, ``--control-hz``) as plant options for ``kind``,
    checked before anything runs: they are MuJoCo's rates, positive and finite, and the
    physics runs a whole number of steps per control tick. A bad one is a usage error naming
    the flag. A rate given at its default is left out: such a run is the default run."""
    given = [(flag, v) for flag, v in (("physics-hz", physics_hz), ("control-hz", control_hz))
             if v is not None]
    if not given:
        return ()
    if kind != "mujoco":
        flag = given[0][0]
        raise CblUsageError(f"--{flag} is MuJoCo's {flag.split('-')[0]} rate; --plant {kind} has none")
    from cbl.errors import CblPlantError
    from cbl.sim.plant import substeps

    defaults = DEFAULT_RATES["mujoco"]
    try:
        substeps(defaults["physics_hz"] if physics_hz is None else physics_hz,
                 defaults["control_hz"] if control_hz is None else control_hz)
    except CblPlantError as e:
        flags = " ".join(f"--{flag} {v:g}" for flag, v in given)
        raise CblUsageError(f"{flags}: {e.message}") from None
    # a rate given as its default is no option: the run is the default run, and resumes it
    options = [(flag.replace("-", "_"), float(v)) for flag, v in given]
    return tuple((k, v) for k, v in options if v != defaults[k])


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
