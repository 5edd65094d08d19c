"""cbl.lang.check and cbl.lang.load: the rules of s.7 (the error catalogue), the checked
program's values, imports and robots."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cbl.errors import CblError, ErrorList
from cbl.lang.checked import ProgramAction, StateItem
from cbl.lang.load import check_text, load_program
from error_catalogue import CATALOGUE, NO_PRELUDE, OK, PRELUDE, PRELUDE_LINES


def errors_of(text: str, base_dir=None) -> list[CblError]:
    with pytest.raises(ErrorList) as e:
        check_text(text, "t.cbl", base_dir)
    return e.value.errors


def test_prelude_and_ok_are_clean(tmp_path):
    check_text(PRELUDE + OK, "t.cbl", tmp_path)


@pytest.mark.parametrize("id_, snippet, line, column, words", CATALOGUE,
                         ids=[c[0] for c in CATALOGUE])
def test_error_catalogue(id_, snippet, line, column, words, tmp_path):
    text = snippet if id_ in NO_PRELUDE else PRELUDE + snippet
    offset = 0 if id_ in NO_PRELUDE else PRELUDE_LINES
    first = errors_of(text, tmp_path)[0]
    assert (first.span.line - offset, first.span.column) == (line, column), first.message
    for w in words:
        assert w in first.message
    rendered = first.render()
    assert rendered.startswith(f"t.cbl:{line + offset}:{column}: error: ")
    assert rendered.splitlines()[2].strip() == "^"


def test_a_bad_action_is_one_error_not_also_a_state_item_it_lacks(tmp_path):
    for bad in ("reach(x, armm)", "reach(q, arm)"):
        errs = errors_of(PRELUDE + OK.replace("reach(x, arm)", bad), tmp_path)
        assert len(errs) == 1 and "does not occur in actions" not in errs[0].message, errs


def test_an_unknown_name_lists_the_nearest_known_even_when_none_is_close(tmp_path):
    """LANGUAGE.md s.7.2: an unknown name lists the nearest known names."""
    errs = errors_of(PRELUDE + OK.replace("reach(x, arm)", "reach(x, zzzzzzzz)"), tmp_path)
    assert "unknown effector, class or type 'zzzzzzzz'; the nearest of" in errs[0].message
    assert errs[0].message.count(",") >= 2  # three names


def test_all_errors_reported(tmp_path):
    errs = errors_of(PRELUDE + "program p { actions { rech(x, arm) reach(q_sat, arm) }\n"
                     "  state (touch) learn qlearning(alpha = 3) limit 0 }", tmp_path)
    assert len(errs) == 5
    assert [e.span.line - PRELUDE_LINES for e in errs] == [1, 1, 2, 2, 2]


def test_a_robot_that_cannot_be_had_is_one_error_and_the_rest_is_still_checked(tmp_path):
    """LANGUAGE.md s.7: all errors of a file are reported. An unknown robot (or a second robot
    line) is one error; what does not depend on the robot's names is checked as well, and its
    names (types, features and their values) are not faulted for being unknown."""
    body = ("potential reach : x -> theta = quadratic()\n"
            "potential look : pixel -> theta = quadratic()\n"  # a type the robot may have
            "program p {\n    actions { reach(x, arm) }\n    state (reach, locale)\n"
            "    policy { (2, left) => reach }\n    limit 0\n}\n")
    errs = errors_of("robot dextr\n" + body, tmp_path)
    assert [(e.span.line, e.message.split(";")[0].split(":")[0]) for e in errs] == [
        (1, "unknown robot 'dextr'"), (7, "'2' cannot stand for a predicate"),
        (8, "limit is a positive whole number of action executions (at most 2^53)")]
    errs = errors_of("robot dexter\nrobot dexter\n" + body.replace("pixel", "x"), tmp_path)
    assert [e.message.split(":")[0] for e in errs] == [
        "a file names its robot once", "'2' cannot stand for a predicate",
        "limit is a positive whole number of action executions (at most 2^53)"]


def test_spec_examples_check_clean(spec_text, tmp_path):
    c = check_text(spec_text, "spec.cbl", tmp_path)
    assert list(c.programs) == ["saccade_track", "reach_touch", "actions_of_s4"]
    assert c.robot is not None and c.robot.name == "dexter"


# --- the checked values -------------------------------------------------------------------


@pytest.fixture(scope="module")
def spec(spec_text, tmp_path_factory):
    return check_text(spec_text, "spec.cbl", tmp_path_factory.mktemp("spec"))


def test_potentials(spec):
    assert spec.potentials["touch"].params == {"reference": 2.0}
    assert spec.potentials["track"].params == {"reference": "center"}
    assert spec.potentials["reach"].params == {}
    assert (spec.potentials["reach"].cit, spec.potentials["reach"].cot) == ("x", "theta")


def test_slots_list_candidates_in_robot_order(spec):
    rt = spec.programs["reach_touch"]
    assert rt.actions[0] == ProgramAction("saccade_track")
    touch, reach = rt.actions[3].primitives
    assert touch.sensor.kind == "type" and touch.sensor.candidates == (
        "f_hand_left", "f_hand_right", "f_hand_both")
    assert touch.effector.kind == "class" and touch.effector.candidates == (
        "hand_left", "hand_right", "hand_both")
    assert reach.sensor.candidates == ("x_sat",) and reach.effector.type == "theta"
    assert touch.abstract and not spec.programs["actions_of_s4"].actions[1].primitives[0].abstract


def test_bound_sensor_pins_coupled_slot(tmp_path):
    c = check_text(PRELUDE + "program p { actions { touch(f_hand_left, hand) touch(f, hand_right)"
                   " } learn qlearning() }", "t.cbl", tmp_path)
    a, b = (x.primitives[0] for x in c.programs["p"].actions)
    assert a.effector.candidates == ("hand_left",) and a.effector.kind == "class"
    assert b.sensor.candidates == ("f_hand_right",)


def test_state_items_and_rules(spec):
    st_ = spec.programs["saccade_track"]
    assert st_.state == (StateItem("potential", "saccade"), StateItem("potential", "track"))
    assert [(r.pattern.symbols, r.action) for r in st_.policy] == [
        (("X", "X"), 1), (("_", "-"), 0), (("_", "0"), 1)]
    assert st_.goals[0].symbols == ("_", "1") and st_.limit == 20
    s4 = spec.programs["actions_of_s4"]
    assert [i.kind for i in s4.state] == ["alias", "program", "feature"]
    assert s4.state[2].values == ("left", "right")


def test_rule_by_alias_and_in_full(tmp_path):
    c = check_text(PRELUDE + """program p {
        actions { reach(x_sat, arm_left) as rl  reach(x_sat, arm_right)
                  touch(f, hand) <| reach(x, arm) st }
        state (rl, st)
        policy { (X, _) => rl  (0, _) => reach(x_sat, arm_right)
                 (1, _) => touch(f, hand) <| reach(x, arm)  (-, _) => st } }""", "t.cbl",
                   tmp_path)
    assert [r.action for r in c.programs["p"].policy] == [0, 1, 2, 3]


def test_learn_defaults_and_experiment_defaults(tmp_path):
    c = check_text(PRELUDE + "program p { actions { st } learn qlearning(gamma = 0.5) }\n"
                   "experiment e { program p stage 5 episodes { only arm, x_sat } }",
                   "t.cbl", tmp_path)
    learn = c.programs["p"].learn
    assert (learn.kind, learn.alpha, learn.gamma, learn.epsilon) == ("qlearning", 0.1, 0.5, 0.2)
    e = c.experiments["e"]
    assert e.trials == 1 and e.program == "p"
    assert e.stages[0].scenes == () and e.stages[0].episodes == 5
    assert e.stages[0].only == ("arm_left", "arm_right", "arm_both", "x_sat")


def test_procedural(spec, tmp_path):
    proc = spec.programs["reach_touch"].procedural
    assert proc.kind == "tree" and proc.features == ("position", "velocity", "volume")
    text = PRELUDE + OK.replace("goal (_, 1)", "goal (_, 1) procedural tree(features = [volume], "
                                "min_samples_leaf = 4, ccp_alpha = 0.05)")
    params = check_text(text, "t.cbl", tmp_path).programs["p"].procedural.params
    assert params == {"min_samples_leaf": 4, "ccp_alpha": 0.05}
    assert type(params["ccp_alpha"]) is float and type(params["min_samples_leaf"]) is int


def test_without_robot_names_are_checked_as_far_as_they_can_be(tmp_path):
    text = PRELUDE.replace("robot dexter\n", "") + OK
    c = check_text(text, "t.cbl", tmp_path)
    assert c.robot is None
    reach = c.programs["p"].actions[0].primitives[0]
    assert reach.sensor.kind == "type" and reach.effector.written == "arm"
    errs = errors_of(PRELUDE.replace("robot dexter\n", "") + "program q { actions { rech(x, y) }"
                     " state (locale) learn qlearning() }", tmp_path)
    assert ["unknown potential" in e.message for e in errs] == [True, False]
    assert "no robot is declared" in errs[1].message


# --- files, imports, robots ---------------------------------------------------------------


def test_a_clause_written_twice_does_not_hide_the_files_other_errors(tmp_path):
    """LANGUAGE.md s.7: all errors of a file are reported; the parser keeps the first of two
    clauses and the checker goes on, also when an import holds the doubled clause."""
    errs = errors_of(PRELUDE + """potential reach : x -> theta = quadratic()
program p { actions { reach(x, arm) } state (reach) goal (1) limit 3 limit 4 learn qlearning() }
program q { actions { reach(x, arm) } state (reach) learn qlearning(alpha = 2) }
experiment e { program p trials 2 trials 3 stage 3 episodes { } }
experiment f { trials 2 stage 3 episodes { } }
""", tmp_path)
    text = [e.message for e in errs]
    assert any("potential 'reach' is already declared" in t for t in text), text
    assert any("two 'limit' clauses" in t for t in text) and any("two 'trials' clauses" in t for t in text)
    assert any("alpha is a number from 0 to 1" in t for t in text), text
    assert any("names no program" in t for t in text), text


def write(folder, name, text):
    (folder / name).write_text(text)
    return folder / name


def test_imports_each_file_once(tmp_path):
    write(tmp_path, "base.cbl", "robot dexter\npotential reach : x -> theta = quadratic()\n")
    write(tmp_path, "a.cbl", 'import "base.cbl"\nprogram a { actions { reach(x, arm) } '
          'learn qlearning() }\n')
    (tmp_path / "sub").mkdir()
    write(tmp_path / "sub", "b.cbl", 'import "../base.cbl"\nprogram b { actions { reach(x, arm)'
          ' } learn qlearning() }\n')
    main = write(tmp_path, "main.cbl", 'import "a.cbl"\nimport "sub/b.cbl"\nimport "base.cbl"\n'
                 'program m { actions { a b } learn qlearning() }\n')
    c = load_program(main)
    assert list(c.programs) == ["a", "b", "m"] and list(c.potentials) == ["reach"]
    assert c.robot.name == "dexter" and c.path == str(main)


def test_import_cycle_is_located_at_the_import(tmp_path):
    write(tmp_path, "a.cbl", 'import "b.cbl"\n')
    write(tmp_path, "b.cbl", '\n  import "a.cbl"\n')
    with pytest.raises(ErrorList) as e:
        load_program(tmp_path / "a.cbl")
    (err,) = e.value.errors
    assert "import cycle: a.cbl -> b.cbl -> a.cbl" in err.message
    assert err.span.file.endswith("b.cbl") and (err.span.line, err.span.column) == (2, 10)
    assert 'import "a.cbl"' in err.render()


def test_errors_in_imported_files_render_with_their_source(tmp_path):
    write(tmp_path, "lib.cbl", "robot dexter\npotential reach : x -> theta = quadratic()\n"
          "program l { actions { reach(x, arm_middle) } learn qlearning() }\n")
    main = write(tmp_path, "main.cbl", 'import "lib.cbl"\npotential reach : x -> theta = '
                 "quadratic()\n")
    with pytest.raises(ErrorList) as e:
        load_program(main)
    files = sorted({err.span.file.rsplit("/", 1)[-1] for err in e.value.errors})
    assert files == ["lib.cbl", "main.cbl"]
    assert "arm_middle" in e.value.render() and "^" in e.value.render()


def test_one_robot(tmp_path):
    (tmp_path / "robots" / "other").mkdir(parents=True)
    from cbl.robot import installed_robots

    toml = (installed_robots() / "dexter" / "robot.toml").read_text()
    (tmp_path / "robots" / "other" / "robot.toml").write_text(
        toml.replace('name = "dexter"', 'name = "other"'))
    write(tmp_path, "lib.cbl", "robot other\n")
    errs = errors_of('robot dexter\nimport "lib.cbl"\n', tmp_path)
    assert len(errs) == 1 and "differs from robot 'dexter'" in errs[0].message
    # a robot beside the program is found before the installed ones
    assert check_text("robot other", "t.cbl", tmp_path).robot.name == "other"


def test_a_robot_folder_beside_the_program_is_not_passed_over(tmp_path):
    """robots/NAME beside a program is that robot: without its robot.toml, or with one that
    names another robot, it is an error, not the installed robot of that name in its place."""
    from cbl.robot import installed_robots

    (tmp_path / "robots" / "dexter" / "robot.toml").mkdir(parents=True)
    errs = errors_of("robot dexter\n", tmp_path)
    assert len(errs) == 1 and "robot.toml: no such file" in errs[0].message
    (tmp_path / "robots" / "dexter" / "robot.toml").rmdir()
    toml = (installed_robots() / "dexter" / "robot.toml").read_text()
    (tmp_path / "robots" / "dexter" / "robot.toml").write_text(
        toml.replace('name = "dexter"', 'name = "other"'))
    errs = errors_of("robot dexter\n", tmp_path)
    assert len(errs) == 1 and "key 'name': is 'other'" in errs[0].message


def test_unreadable_file(tmp_path):
    with pytest.raises(ErrorList):
        load_program(tmp_path / "missing.cbl")
    (tmp_path / "bin.cbl").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ErrorList) as e:
        load_program(tmp_path / "bin.cbl")
    assert "UTF-8" in e.value.render()


# --- mutated programs never raise anything but CblError -----------------------------------


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                   HealthCheck.data_too_large])
@given(st.data())
def test_mutated_programs_raise_only_cbl_errors(spec_text, tmp_path_factory, data):
    text = spec_text
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 12)))
        insert = data.draw(st.sampled_from(["", "(", ")", "{", "}", "x", "reach", "<|", "1",
                                            "-", ",", " ", "\n", "as y", "arm", "#"]))
        text = text[:i] + insert + text[j:]
    try:
        check_text(text, "m.cbl", tmp_path_factory.getbasetemp())
    except CblError:
        pass


def test_a_syntax_error_does_not_hide_the_other_declarations_errors(tmp_path):
    """LANGUAGE.md s.7: all errors of a file are reported. The declarations that parsed are
    checked beside the broken one; what only follows from the broken one is left out."""
    text = ("robot dexter\n"
            "potential lift : x -> theta = quadratic(\n"  # broken: runs into the next one
            "potential press : f -> theta = quadratic(reference = 2.0)\n"
            "program p {\n    actions { press(f, hand) lift(x, arm) }\n    state (press)\n"
            "    policy { (_) => press }\n    limit 0\n}\n"
            "program q {\n    actions { prss(f, hand) }\n    state (\n}\n")  # broken
    errs = errors_of(text, tmp_path)
    got = [(e.span.line, e.message.split(";")[0]) for e in errs]
    assert got == [(3, "unexpected keyword 'potential'"),
                   (8, "limit is a positive whole number of action executions (at most 2^53)"),
                   (13, "unexpected '}'")], got  # not "unknown potential 'lift'" in p
    assert all(e.render().startswith(f"t.cbl:{e.span.line}:{e.span.column}: error: ") for e in errs)
    # a broken robot or import line: only the syntax errors (the rest would mislead)
    errs = errors_of("robot\n" + text.split("\n", 1)[1].replace("quadratic(\n", "quadratic()\n", 1),
                     tmp_path)
    assert [e.span.line for e in errs] == [2, 13]



def test_only_the_unknown_name_errors_of_a_broken_declaration_are_left_out(tmp_path):
    """A broken program q: the experiment's "unknown program 'q'" follows from it and is left
    out; the experiment's own mistake, which quotes the same name, is reported (it was left
    out too while every error quoting 'q' was)."""
    text = ("robot dexter\npotential press : f -> theta = quadratic(reference = 2.0)\n"
            "program q {\n    actions { press(f, hand) }\n    state (\n}\n"
            "experiment q {\n    program q\n    trials 3\n}\n")
    got = [(e.span.line, e.message.split(";")[0]) for e in errors_of(text, tmp_path)]
    assert got == [(6, "unexpected '}'"),
                   (7, "experiment 'q' has no stage (write: stage N episodes { ... })")], got
    staged = text.replace("trials 3\n", "trials 3\n    stage 5 episodes { scenes small_front }\n")
    got = [e.message for e in errors_of(staged, tmp_path)]
    assert not any("unknown program" in m for m in got) and len(got) == 1, got


def test_a_rule_action_of_a_program_that_lists_none_names_no_empty_list(tmp_path):
    errs = errors_of(PRELUDE + "program p { actions { } state (reach) policy { (_) => reach(x, arm) } limit 5 }",
                     tmp_path)
    said = [e.message for e in errs if "is not in actions" in e.message]
    assert said == ["action 'reach(x, arm)' is not in actions"], [e.message for e in errs]
