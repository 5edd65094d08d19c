"""Run parameters from a robot description's ``[KIND.control]`` table: bad ones are one line."""

from __future__ import annotations

import re

import dataclasses

import pytest

from cbl.errors import CblResourceError
from cbl.plants import run_params
from cbl.runtime.params import RunParams
from cbl.testing.planar import load_planar


def with_control(**control):
    robot = load_planar()
    return dataclasses.replace(robot, plant={**robot.plant, "planar": {"control": control}})


def test_the_table_sets_the_parameters_and_overrides_win():
    p = run_params("planar", with_control(restores=2, gain=0.3), gain=0.5)
    assert (p.restores, p.gain) == (2, 0.5)
    assert RunParams().restores == 0  # no experimenter unless the description says so


@pytest.mark.parametrize("bad", [-1, 1.5, "two", True])
def test_a_bad_count_is_a_one_line_resource_error(bad):
    with pytest.raises(CblResourceError, match=r"robot\.toml: \[planar\.control\]: restores must be a "
                                                r"whole number >= 0") as e:
        run_params("planar", with_control(restores=bad))
    assert "\n" not in str(e.value)


def test_an_unknown_key_names_the_parameters():
    with pytest.raises(CblResourceError, match=r"key 'planar\.control\.restore': not a run parameter"):
        run_params("planar", with_control(restore=2))


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), "fast", True])
def test_a_bad_gain_is_a_one_line_resource_error(bad):
    """A non-finite or non-numeric gain would otherwise reach the control law (and the trial
    file, which holds only finite numbers)."""
    with pytest.raises(CblResourceError, match=r"\[planar\.control\]: gain must be a finite number") as e:
        run_params("planar", with_control(gain=bad))
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("options, words", [
    ({"gain": 0.0}, "gain must be > 0"),
    ({"gain": -1.0}, "gain must be > 0"),
    ({"law": "foo"}, "law must be one of pinv, transpose"),
    ({"action_ticks": 0}, "action_ticks must be a whole number >= 1"),
    ({"undefined_after": 0}, "undefined_after must be a whole number >= 1"),
    ({"max_step": -1.0}, "max_step must be > 0"),
    ({"predicate": {"bogus": 1}}, "predicate: unknown option 'bogus'"),
    ({"predicate": {"epsilon": "x"}}, "predicate.epsilon must be a finite number"),
    ({"predicate": {"noise_cap": float("inf")}}, "predicate.noise_cap must be a finite number"),
    ({"predicate": {"lag": 0}}, "lag must be an integer >= 1"),
])
def test_run_parameters_that_cannot_run_are_refused_when_read(options, words):
    """Each is refused where the robot description is read, naming it, not at the first
    controller (or never: a gain of 0 ran every episode to its limit without moving)."""
    with pytest.raises(ValueError, match=re.escape(words)):
        RunParams(**options)


def test_a_rate_given_at_its_default_is_the_default_run():
    """`--physics-hz 500` is the run without the flag (its trials resume each other); another
    rate is an option of the plant, and a bad one a usage error."""
    pytest.importorskip("mujoco")
    from cbl.errors import CblUsageError
    from cbl.plants import rate_options

    assert rate_options("mujoco") == ()
    assert rate_options("mujoco", 500.0) == () == rate_options("mujoco", 500.0, 100.0)
    assert rate_options("mujoco", 200.0) == (("physics_hz", 200.0),)
    with pytest.raises(CblUsageError, match="--physics-hz 250"):
        rate_options("mujoco", 250.0)


def test_a_plant_that_cannot_drive_the_robot_says_so_before_anything_runs(tmp_path):
    """MuJoCo and the planar plant read their own table of the description: without it the
    error names the plant and the tables there are, not a key deep inside it."""
    from cbl.errors import CblUsageError
    from cbl.plants import make_plant, plant_problem
    from cbl.robot import installed_robots, load_robot

    dexter, planar = load_robot(installed_robots() / "dexter"), load_planar()
    assert plant_problem("mujoco", dexter) is None and plant_problem("planar", planar) is None
    with pytest.raises(CblUsageError, match=r"--plant mujoco cannot drive robot 'planar': its "
                                            r"description has no \[mujoco\] table \(it has \[planar\]\)"):
        make_plant("mujoco", planar)
    assert "no [planar] table (it has [mujoco])" in plant_problem("planar", dexter)
    assert "the kinematic plant models Dexter" in plant_problem("kinematic", planar)
    assert plant_problem("kinematic", dexter) is None
