"""A robot's scenes as robot.toml gives them: the ranges an episode's object is drawn from are
finite, ordered and of a real ball, or the description is refused naming the key; a robot with
no scene to draw from says so when an episode needs one."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from cbl.errors import CblDataError, CblResourceError
from cbl.robot import installed_robots, load_robot

SMALL_FRONT = "position = [[0.45, -0.20, 0.80], [0.55, -0.10, 0.80]]"


def robot_with(tmp_path: Path, old: str, new: str) -> Path:
    d = tmp_path / "dexter"
    shutil.copytree(installed_robots() / "dexter", d)
    toml = d / "robot.toml"
    text = toml.read_text()
    assert old in text
    toml.write_text(text.replace(old, new, 1))
    return d


@pytest.mark.parametrize("old, new, words", [
    (SMALL_FRONT, "position = [[nan, -0.20, 0.80], [nan, -0.10, 0.80]]", "must be finite numbers"),
    ("radius = [0.03, 0.04]", "radius = [0.03, inf]", "must be finite numbers"),
    ("radius = [0.03, 0.04]", "radius = [0, 0.04]", "must be above 0 m"),
    ("radius = [0.03, 0.04]", "radius = [0.04, 0.03]", "low above high"),
])
def test_a_bad_scene_range_is_refused_naming_its_key(tmp_path, old, new, words):
    with pytest.raises(CblResourceError) as e:
        load_robot(robot_with(tmp_path, old, new))
    assert "scenes.small_front." in e.value.message and words in e.value.message


def test_a_robot_without_scenes_says_so_when_an_episode_needs_one():
    from cbl.lang.load import load_program
    from cbl.learn.plan import plan_of
    from cbl.learn.trial import choose_scene

    checked = load_program(Path(__file__).parent / "programs" / "planar.cbl")
    plan = plan_of(checked.experiments["planar_staged"], seed=0, trial=0, episodes=1)
    stage = plan.stages[0].__class__(1, (), ())
    with pytest.raises(CblDataError, match=r"describes no scenes \(\[scenes.NAME\]"):
        choose_scene(plan, stage, 0, ())


@pytest.mark.parametrize("old, new, words", [
    ("velocity = [[0.0, 0.40, 0.0], [0.0, 0.60, 0.0]]", "velocty = [[0.0, 0.40, 0.0], [0.0, 0.60, 0.0]]",
     "key 'scenes.small_left_moving_right.velocty': unknown key; did you mean velocity?"),
    ('q = { dim = 2, doc', 'q = { dims = 2, doc', "key 'types.q.dims': unknown key; did you mean dim?"),
    ('position = { kind = "continuous"', 'position = { knd = "continuous"',
     "key 'features.position.knd': unknown key; did you mean kind?"),
    ('x_sat = { type = "x", doc', 'x_sat = { type = "x", mount = "head", doc',
     "key 'sensors.x_sat.mount': unknown key"),
    ('head = { type = "theta", doc', 'head = { type = "theta", coupled = "x_sat", doc',
     "key 'effectors.head.coupled': unknown key"),
    ("[scenes.small_front]", "[scene.small_front]", "key 'scene': unknown table; did you mean scenes"),
    ('head = { type = "theta", doc = "pan/tilt head", mujoco =', 'head = { type = "theta", doc = "pan/tilt head", mujoko =',
     "key 'effectors.head.mujoko': unknown key; did you mean mujoco?"),
])
def test_a_misspelt_key_is_an_error_not_silently_dropped(tmp_path, old, new, words):
    """A misspelt `velocity` used to give a still scene without a word."""
    with pytest.raises(CblResourceError) as e:
        load_robot(robot_with(tmp_path, old, new))
    assert words in e.value.message, e.value.message
