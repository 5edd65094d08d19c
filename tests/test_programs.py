"""programs/: the paper's programs all check clean and say what the paper says."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from cbl.lang.checked import ControllerAction, ProgramAction
from cbl.lang.fmt import format_module
from cbl.lang.load import load_program
from cbl.lang.parse import parse

NAMES = ["saccade_track", "reach_touch", "reach_touch_by_hand", "flat_reach_touch",
         "experiments"]
RICH = ("large_center", "small_left", "small_right", "small_left_moving_right",
        "small_right_moving_left")


@pytest.fixture(scope="module")
def experiments(programs_dir):
    return load_program(programs_dir / "experiments.cbl")


@pytest.mark.parametrize("name", NAMES)
def test_checks_clean_and_formats_stably(programs_dir, name):
    path = programs_dir / f"{name}.cbl"
    load_program(path)
    text = path.read_text()
    once = format_module(parse(text))
    assert format_module(parse(once)) == once and parse(once) == parse(text)
    if name != "saccade_track":  # that one is kept exactly as LANGUAGE.md writes it
        assert once == text


def test_saccade_track_is_the_spec_text(programs_dir):
    spec = (Path(__file__).resolve().parents[2] / "shared" / "LANGUAGE.md")
    if not spec.is_file():
        pytest.skip("LANGUAGE.md not beside the repository")
    block = re.search(r"program saccade_track \{.*?\n\}", spec.read_text(), re.S).group()
    assert block in (programs_dir / "saccade_track.cbl").read_text()


def test_reach_touch_is_the_paper_program(experiments):
    rt = experiments.programs["reach_touch"]
    assert [a.text for a in rt.actions] == [
        "saccade_track", "reach(x, arm)", "touch(f, hand)", "touch(f, hand) <| reach(x, arm)",
        "reach(x, arm) <| touch(f, hand)"]
    assert [s.name for s in rt.state] == ["saccade_track", "reach", "touch"]
    assert (rt.learn.alpha, rt.learn.gamma, rt.learn.epsilon) == (0.1, 0.8, 0.2)
    assert rt.procedural.features == ("position", "velocity", "volume")
    assert rt.policy is None and rt.rewards[0].pattern.symbols == ("_", "_", "1")


def test_by_hand_policy_is_fig4(experiments):
    p = experiments.programs["reach_touch_by_hand"]
    assert p.learn is None and p.procedural is None
    rules = {r.pattern.symbols: p.actions[r.action].text for r in p.policy}
    both = "touch(f, hand) <| reach(x, arm)"
    for first in ("X", "1"):
        assert rules[(first, "0", "-")] == rules[(first, "0", "0")] == rules[(first, "1", "-")] \
            == both
        assert rules[(first, "-", "-")] == "saccade_track"
    assert rules[("X", "X", "X")] == both
    assert p.goals[0].symbols == ("_", "_", "1") and p.limit


def test_flat_is_concrete(experiments):
    p = experiments.programs["flat_reach_touch"]
    controllers = [a for a in p.actions if isinstance(a, ControllerAction)]
    assert len(controllers) == 12 and sum(isinstance(a, ProgramAction) for a in p.actions) == 1
    assert all(not prim.abstract for a in controllers for prim in a.primitives)
    composites = [a for a in controllers if len(a.primitives) == 2]
    for a in composites:  # same side: the arm and the hand share their suffix
        arm = next(x.effector.written for x in a.primitives if x.potential == "reach")
        hand = next(x.effector.written for x in a.primitives if x.potential == "touch")
        assert arm.split("_")[1] == hand.split("_")[1]
    assert [s.name for s in p.state][-3:] == ["locale", "scale", "motion"]
    assert p.procedural is None and p.learn is not None


def test_experiments_are_the_papers(experiments):
    e = experiments.experiments
    assert list(e) == ["staged", "concurrent", "flat", "on_robot"]
    staged = e["staged"]
    assert staged.program == "reach_touch" and staged.trials == 100
    first, second = staged.stages
    assert (first.episodes, first.scenes, first.only) == (
        30, ("small_front", "small_hidden"), ("arm_left", "hand_left"))
    assert (second.episodes, second.scenes, second.only) == (170, RICH, ())
    for name, program in (("concurrent", "reach_touch"), ("flat", "flat_reach_touch")):
        (stage,) = e[name].stages
        assert (e[name].program, e[name].trials, stage.episodes, stage.scenes) == (
            program, 100, 200, RICH)
    robot = e["on_robot"]  # Fig. 6: 25 episodes in reach of the left hand, 10 trials
    first, second = robot.stages
    assert (robot.trials, first.episodes, first.scenes, first.only) == (
        10, 25, ("small_front", "small_hidden"), ("arm_left", "hand_left"))
    assert (second.episodes, second.scenes) == (175, RICH)
