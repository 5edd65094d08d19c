"""The REPL session: the file and typed declarations checked together, redefinition, errors
mapped back to the input they came from, and the one-action programs of :run."""

from __future__ import annotations

from pathlib import Path

import pytest

from cbl.errors import ErrorList
from cbl.repl_session import Session

PLANAR = Path(__file__).parent / "programs" / "planar.cbl"
FOO = "potential foo : x -> theta = quadratic()"
P_FOO = """program p {
    actions { foo(x, arm) }
    state (foo)
    policy { (_) => foo }
}"""


@pytest.fixture
def session() -> Session:
    s = Session()
    assert s.load(PLANAR) == []
    return s


def errors(fn, *args) -> list[str]:
    with pytest.raises(ErrorList) as e:
        fn(*args)
    return e.value.render().splitlines()


def test_declarations_join_the_session(session):
    done = session.declare(FOO, session.next_label())
    assert done.added == ("potential foo",) and done.replaced == ()
    session.declare(P_FOO, session.next_label())
    assert "foo" in session.checked.potentials and "p" in session.checked.programs
    assert "reach_touch" in session.checked.programs  # the file's stay


def test_an_error_points_into_the_input_and_changes_nothing(session):
    label = session.next_label()
    lines = errors(session.declare, "potential bar : x -> thta = quadratic()", label)
    assert lines == [f"{label}:1:22: error: unknown type 'thta'; did you mean theta?",
                     "    potential bar : x -> thta = quadratic()",
                     "                         ^"]
    assert "bar" not in session.checked.potentials and session.entries == []


def test_errors_on_later_lines_of_a_block(session):
    session.declare(FOO, session.next_label())
    label = session.next_label()
    lines = errors(session.declare, P_FOO.replace("foo(x, arm)", "foo(x, arn)"), label)
    assert lines[0].startswith(f"{label}:2:22: error: unknown effector, class or type 'arn'")
    assert lines[1] == "        actions { foo(x, arn) }"


def test_syntax_errors_are_located(session):
    label = session.next_label()
    lines = errors(session.declare, "potential : x -> theta", label)
    assert lines[0].startswith(f"{label}:1:")


def test_redefinition_replaces_and_is_checked_with_its_users(session):
    first = session.next_label()
    session.declare(FOO, first)
    session.declare(P_FOO, session.next_label())
    done = session.declare(FOO.replace("quadratic()", "quadratic(reference = 1.0)"), session.next_label())
    assert done.replaced == ("potential foo",)
    assert session.checked.potentials["foo"].params["reference"] == 1.0
    # a redefinition that breaks program p is refused, with the error in p's input
    lines = errors(session.declare, "potential foo : q -> theta = quadratic()", session.next_label())
    assert any(line.startswith("<repl:2>:2:19: error: foo takes a feedback signal") for line in lines)
    assert session.checked.potentials["foo"].cit == "x"


def test_redefinition_replaces_only_its_own_declaration_of_a_shared_line(session):
    session.declare(f"{FOO}   potential bar : x -> theta = quadratic()", session.next_label())
    done = session.declare("potential foo : x -> theta = quadratic(reference = 1.0)",
                           session.next_label())
    assert done.replaced == ("potential foo",)
    assert {"foo", "bar"} <= set(session.checked.potentials)
    session.declare(P_FOO.replace("foo", "bar"), session.next_label())  # bar is still there
    done = session.declare("potential bar : x -> theta = quadratic(reference = 2.0)",
                           session.next_label())
    assert done.replaced == ("potential bar",) and session.checked.potentials["foo"].params["reference"] == 1.0


def test_a_name_of_the_file_cannot_be_redeclared(session):
    lines = errors(session.declare, "potential reach : x -> theta = quadratic()", "<repl:1>")
    assert "already declared (at " in lines[0] and "planar.cbl:4:1" in lines[0]


def test_locations_in_messages_are_mapped_too(session):
    two = FOO + "\n" + FOO
    lines = errors(session.declare, two, "<repl:7>")
    assert lines[0] == "<repl:7>:2:11: error: potential 'foo' is already declared (at <repl:7>:1:1)"


def test_without_a_file(tmp_path):
    s = Session(base_dir=PLANAR.parent)
    assert s.checked.robot is None
    s.declare("robot planar", s.next_label())
    assert s.checked.robot.name == "planar"
    s.declare(FOO, s.next_label())
    assert list(s.checked.potentials) == ["foo"]


def test_load_keeps_typed_declarations_that_still_check(session, tmp_path):
    session.declare(FOO, session.next_label())
    other = tmp_path / "other.cbl"
    other.write_text("robot planar\npotential foo : q -> theta = quadratic()\n")
    assert session.load(other) == ["potential foo"]  # foo clashes with the new file's foo
    assert session.entries == [] and session.checked.potentials["foo"].cit == "q"
    session.declare("potential bar : x -> theta = quadratic()", session.next_label())
    assert session.load(PLANAR) == []
    assert "bar" in session.checked.potentials


def test_load_reports_the_files_own_errors_under_its_name(session, tmp_path):
    bad = tmp_path / "bad.cbl"
    bad.write_text("robot planar\npotential foo : x -> thta = quadratic()\n")
    lines = errors(session.load, bad)
    assert lines[0].startswith(f"{bad}:2:")
    assert session.file == PLANAR.resolve()  # the old file stays


def test_check_rereads_the_file(tmp_path):
    f = tmp_path / "f.cbl"
    f.write_text(PLANAR.read_text())
    s = Session()
    s.load(f)
    f.write_text(PLANAR.read_text() + "\npotential late : x -> theta = quadratic()\n")
    assert "late" in s.check().potentials


def test_one_action_program(session):
    c = session.with_action("touch(f, hand) <| reach(x, arm)", "<repl:3>", ":run ...", 6, "_repl_3")
    prog = c.programs["_repl_3"]
    assert prog.state == () and prog.limit == 1 and prog.goals == ()
    assert prog.actions[0].text == "touch(f, hand) <| reach(x, arm)"
    assert "_repl_3" not in session.checked.programs  # it does not join the session


@pytest.mark.parametrize("action, column, words", [
    ("reach(x_sat, arn)", 19, "unknown effector, class or type 'arn'"),
    ("saccade_track <| reach(x, arm)", 6, "'<|' joins controllers only"),
    ("reach", 6, "'reach' is a potential"),
    ("reach(x, arm", 18, "unbalanced brackets"),
    ("reach(x, arm) }", 20, "an action has no braces"),
])
def test_one_action_errors_point_into_the_command(session, action, column, words):
    line = f":run {action}"
    lines = errors(session.with_action, action, "<repl:4>", line, 6, "_repl_4")
    assert len(lines) == 3  # one error: the policy's copy of the action is not reported twice
    assert lines[0].startswith(f"<repl:4>:1:{column}: error: ") and words in lines[0]
    assert lines[1] == "    " + line


def _with_lift_and_up() -> Session:
    """The planar file and two typed declarations: potential lift, and program up using it."""
    s = Session()
    s.load(PLANAR)
    s.declare("potential lift : x -> theta = quadratic()", "<repl:1>")
    s.declare("program up { actions { lift(x_sat, arm) } state (lift) policy { (_) => lift } }",
              "<repl:2>")
    return s


def test_a_load_keeps_each_typed_declaration_that_still_checks(tmp_path):
    """Only the declarations the new file breaks are dropped, not all of them."""
    s = _with_lift_and_up()
    other = tmp_path / "other.cbl"
    other.write_text(PLANAR.read_text().replace("program reach_only", "program up"))
    dropped = s.load(other)
    assert dropped == ["program up"] and "lift" in s.checked.potentials


def test_a_file_that_failed_to_load_is_tried_again_by_check(tmp_path):
    f = tmp_path / "p.cbl"
    f.write_text("robot planar\nprogram q { actions { frob } }\n")
    s = Session()
    with pytest.raises(ErrorList):
        s.load(f)
    f.write_text(PLANAR.read_text())
    assert "reach_only" in s.check().programs


def test_a_load_drops_only_the_declarations_its_errors_are_in(tmp_path):
    """Not those checked in the wrong order: `up` uses `lift`, which is redefined after it."""
    s = _with_lift_and_up()
    s.declare("potential lift : x -> theta = quadratic(reference = 1.0)", "<repl:3>")
    s.declare("program clash { actions { lift(x_sat, arm) } state (lift) policy { (_) => lift } }",
              "<repl:4>")
    other = tmp_path / "other.cbl"
    other.write_text(PLANAR.read_text() + "\nprogram clash { actions { reach(x_sat, arm) } "
                     "state (reach) policy { (_) => reach } }\n")
    assert s.load(other) == ["program clash"]
    assert "up" in s.checked.programs and "lift" in s.checked.potentials
