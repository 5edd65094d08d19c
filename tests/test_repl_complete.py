"""REPL completion as plain functions: commands, command arguments, names of the robot and the
program, paths with the right extension."""

from __future__ import annotations

from pathlib import Path

import pytest

from cbl.lang.load import load_program
from cbl.repl_commands import COMMANDS
from cbl.repl_complete import complete, lexer_kinds, names

PLANAR = Path(__file__).parent / "programs" / "planar.cbl"
DOCS = {c: cmd.doc for c, cmd in COMMANDS.items()}


@pytest.fixture(scope="module")
def checked():
    return load_program(PLANAR)


def texts(before, checked, cwd=None) -> list[str]:
    return [c.text for c in complete(before, checked, DOCS, cwd)]


def test_names_say_what_each_is(checked):
    n = names(checked)
    assert n["x_sat"] == "sensor x" and n["arm"] == "effector theta"
    assert n["reach"] == "potential x -> theta" and n["reach_touch"] == "program"
    assert n["front"] == "scene" and n["locale"] == "feature (discrete)"
    kinds = lexer_kinds(checked)
    assert kinds["x_sat"] == "resource" and kinds["reach"] == "potential" and kinds["outer"] == "program"


def test_commands(checked):
    assert texts(":", checked) == list(COMMANDS)
    assert texts("  :re", checked) == [":record"]
    assert texts(":help ru", checked) == ["run"]
    c = complete(":ru", checked, DOCS)[0]
    assert (c.text, c.length, c.meta) == (":run", 3, COMMANDS[":run"].doc)


def test_arguments(checked):
    assert texts(":scene f", checked) == ["front", "far"]
    assert texts(":policy ", checked)[:4] == ["save", "load", "saccade_track", "reach_only"]
    assert texts(":policy save p.json ", checked) == ["learn_reach_touch"]  # the one that learns
    run = texts(":run t", checked)
    assert "touch(" in run and "track(" in run and "theta" in run  # types too: reach(theta, ...)
    assert texts(":run reach(x_sat, ar", checked) == ["arm"]


def test_a_potentials_arguments_are_only_what_checks_there(checked):
    # reach : x -> theta; touch : f -> theta (LANGUAGE.md s.7.3: the sensor of the input type,
    # the effector of the output type, the type itself, or a class of those)
    assert texts(":run reach(", checked) == ["x", "x_sat"]
    assert texts(":run touch(f", checked) == ["f_hand"] and "f_hand" in names(checked)
    assert texts(":run reach(x_sat, ", checked) == ["theta", "arm", "hand", "head"]
    # coupling (s.7.7): a sensor that belongs to an effector goes with that one only
    assert texts(":run saccade(theta_head, h", checked) == ["head"]
    assert texts(":run touch(f_hand, ", checked) == ["theta", "hand"]
    assert texts(":run saccade(theta, h", checked) == ["head"]  # theta_head's or theta_arm's
    assert texts("    actions { touch(f, hand) <| reach(x", checked) == ["x_sat"]
    assert texts("    actions { reach(", checked) == []  # in a declaration, only once typed


def test_declarations_get_keywords_and_names(checked):
    assert texts("pro", checked) == ["procedural", "program"]
    assert texts("    actions { saccade_track  track(q_", checked) == ["q_sat"]
    assert texts("    goal (", checked) == []  # nothing typed, nothing offered


def test_paths(checked, tmp_path):
    (tmp_path / "a.cbl").write_text("")
    (tmp_path / "b.rrd").write_text("")
    (tmp_path / "c.json").write_text("")
    assert texts(":policy load ", checked, tmp_path) == ["c.json"]
    assert texts(":policy save c", checked, tmp_path) == ["c.json"]
    (tmp_path / "sub").mkdir()
    (tmp_path / ".hidden.cbl").write_text("")
    assert texts(":load ", checked, tmp_path) == ["a.cbl", "sub/"]
    assert texts(":record ", checked, tmp_path) == ["b.rrd", "sub/"]
    assert texts(":load sub/", checked, tmp_path) == []
    assert texts(f":load {tmp_path}/a", checked) == ["a.cbl"]
    assert texts(":load nowhere/x", checked, tmp_path) == []
