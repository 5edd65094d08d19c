"""cbl.lang.parse: text -> AST with spans; lexical rules of s.1; syntax errors in words."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cbl.errors import CblError, CblSyntaxError, ErrorList
from cbl.lang import ast
from cbl.lang.fmt import format_module
from cbl.lang.parse import parse


def program(text: str) -> ast.ProgramDecl:
    (decl,) = parse(text).decls
    assert isinstance(decl, ast.ProgramDecl)
    return decl


def syntax_errors(text: str) -> list[CblError]:
    with pytest.raises(ErrorList) as e:
        parse(text, "t.cbl")
    assert all(isinstance(x, CblSyntaxError) for x in e.value.errors)
    return e.value.errors


# --- the tree ---------------------------------------------------------------------------


def test_spec_examples_parse(spec_text):
    m = parse(spec_text, "spec.cbl")
    kinds = [type(d).__name__ for d in m.decls]
    assert kinds == ["RobotDecl"] + ["PotentialDecl"] * 4 + ["ProgramDecl"] * 3 + ["ExperimentDecl"]
    touch = m.decls[2]
    assert touch.args == (ast.Arg(ast.Name("reference"), ast.Number(2.0)),)
    assert m.decls[3].args[0].value == ast.Name("center")


def test_compose_flattens_lowest_priority_first():
    p = program("program p { actions { a(x, y) <| b(x, y) <| c(x, y) } }")
    (c,) = p.actions
    assert isinstance(c, ast.Compose)
    assert [x.potential.text for x in c.parts] == ["a", "b", "c"]


def test_parentheses_only_group():
    flat = program("program p { actions { a(x, y) <| b(x, y) <| c(x, y) } }").actions
    for text in ("(a(x, y) <| b(x, y)) <| c(x, y)", "a(x, y) <| (b(x, y) <| c(x, y))",
                 "((a(x, y)) <| ((b(x, y) <| c(x, y))))"):
        assert program(f"program p {{ actions {{ {text} }} }}").actions == flat


def test_call_alias_and_ref():
    p = program("program p { actions { st reach(x_sat, arm_left) as reach_l } }")
    assert p.actions[0] == ast.Ref(ast.Name("st"))
    assert p.actions[1] == ast.Call(ast.Name("reach"), (ast.Name("x_sat"), ast.Name("arm_left")),
                                    ast.Name("reach_l"))


def test_rules_follow_one_another_without_separator():
    p = program("program p { policy {\n (X, X) => track\n (_, -) => saccade } }")
    assert [r.action for r in p.policy] == [ast.Ref(ast.Name("track")),
                                            ast.Ref(ast.Name("saccade"))]
    # on one line too: a name, white space, then '(' starts a new item
    same = program("program p { policy { (X, X) => track (_, -) => saccade } }")
    assert same.policy == p.policy


def test_commas_are_optional():
    a = program("program p { actions { a(x, y), b(x, y) } state (a, b) goal (X, -) }")
    b = program("program p { actions { a(x y) b(x y) } state (a b) goal (X -) }")
    assert a == b


def test_pattern_symbols_and_numbers():
    p = program("program p { reward -3.5e-2 at (X, -, 0, 1, _, left) limit 20 }")
    assert [s.text for s in p.rewards[0].pattern.symbols] == ["X", "-", "0", "1", "_", "left"]
    assert p.rewards[0].value.value == pytest.approx(-0.035)
    assert p.limit == ast.Number(20)


def test_values():
    (d,) = parse('potential p : x -> theta = k(a = [1, -2.5e3, 0.1], b = "s\\"q", c = [u, v],'
                 ' d = [])').decls
    values = [a.value for a in d.args]
    assert values == [ast.Vector((1.0, -2500.0, 0.1)), ast.String('s"q'),
                      ast.NameList((ast.Name("u"), ast.Name("v"))), ast.NameList(())]


def test_keyword_call_needs_no_space():
    assert program("program p { state(a, b) goal(X, 1) }").state == (ast.Name("a"), ast.Name("b"))


def test_experiment():
    (e,) = parse("experiment e { program p trials 3 stage 2 episodes { scenes a, b only c } "
                 "stage 1 episodes { } }").decls
    assert e.program == ast.Name("p") and e.trials == ast.Number(3)
    assert e.stages[0] == ast.Stage(ast.Number(2), (ast.Name("a"), ast.Name("b")),
                                    (ast.Name("c"),))
    assert e.stages[1] == ast.Stage(ast.Number(1))


def test_spans():
    m = parse("robot dexter\nprogram p {\n  actions { reach(x_sat, arm_left) }\n}\n", "f.cbl")
    p = m.decls[1]
    call = p.actions[0]
    assert (call.span.file, call.span.line, call.span.column) == ("f.cbl", 3, 13)
    assert (call.args[1].span.line, call.args[1].span.column) == (3, 26)
    assert (p.span.line, p.span.end_line) == (2, 4)
    assert [k for k, _ in p.clauses] == ["actions"]


def test_comments_collected_not_in_strings():
    m = parse('# top\nimport "a#b.cbl"  # end\nrobot r # x\n')
    assert [(c.text, c.span.line, c.span.column) for c in m.comments] == [
        (" top", 1, 1), (" end", 2, 19), (" x", 3, 9)]
    assert m.decls[0].path.value == "a#b.cbl"


# --- errors -----------------------------------------------------------------------------


def test_error_names_expected_in_words():
    (e,) = syntax_errors("program p { policy { (_) => } }")
    assert "expected an action" in e.message
    assert "RBRACE" not in e.message and "CALLNAME" not in e.message
    (e,) = syntax_errors("program p {\n  policy { X => a }\n}")
    assert (e.span.line, e.span.column) == (2, 12)
    assert "expected a pattern or '}'" in e.message


def test_expected_names_only_what_can_come_next():
    # the LALR state after a rule's pattern is merged with the one after a goal's pattern, whose
    # lookahead names every clause and '}': none of them can follow a rule's pattern
    (e,) = syntax_errors("program p {\n  policy { (X) reach }\n}")
    assert e.message == "unexpected name 'reach'; expected '=>'"
    (e,) = syntax_errors("program p { goal (X) reach }")
    assert "expected a clause" in e.message and "'}'" in e.message


def test_a_hexadecimal_literal_is_said_to_be_no_number():
    (e,) = syntax_errors("program p {\n    limit 0x10\n}")
    assert "'0x10' is not a number: numbers are decimal" in e.message
    (e,) = syntax_errors("program p {\n    limit 16 frob\n}")
    assert "is not a number" not in e.message


def test_spaced_call_is_explained():
    (e,) = syntax_errors("program p { actions { reach (x, arm) } }")
    assert "'reach' is followed by a space" in e.message and "reach(...)" in e.message
    assert e.span.column == 23


def test_every_broken_declaration_is_reported():
    errors = syntax_errors("program a { limit }\nprogram b { }\nprogram c { goal ( }\n"
                           "potential d : x -> = q()\n")
    assert [e.span.line for e in errors] == [1, 3, 4]


def test_an_indented_declaration_after_an_error_is_parsed_for_its_own():
    errors = syntax_errors("program a {\n  polcy { }\n}\n  program b {\n    polcy { }\n  }\n"
                           "experiment e {\n    program b\n    limit\n}\n")
    assert [e.span.line for e in errors] == [2, 5, 9]


def test_errors_render_with_caret():
    with pytest.raises(ErrorList) as e:
        parse("program p {\n  limit x\n}", "f.cbl")
    text = e.value.render()
    assert text.splitlines() == ["f.cbl:2:9: error: unexpected name 'x'; expected a number",
                                 "      limit x", "            ^"]


def test_duplicate_clause_is_a_syntax_error():
    (e,) = syntax_errors("program p {\n limit 1\n limit 2 }")
    assert "two 'limit' clauses" in e.message and e.span.line == 3


# --- never anything but CblError ---------------------------------------------------------

TOKENS = ["program", "p", "{", "}", "(", ")", "actions", "state", "policy", "=>", "<|", "as",
          "X", "-", "0", "1", "_", "reach(", "x", ",", "potential", ":", "->", "=", "q(",
          "learn", "[", "]", "2.5", '"s"', "experiment", "stage", "episodes", "#c\n", "\n",
          " ", "goal", "reward", "at", "limit", "import", "robot", "@", '"']


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(TOKENS), max_size=40).map(" ".join))
def test_token_soup_raises_only_cbl_errors(text):
    try:
        parse(text)
    except CblError:
        pass


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=80))
def test_random_text_raises_only_cbl_errors(text):
    try:
        parse(text)
    except CblError:
        pass


@pytest.mark.slow
@settings(max_examples=5000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(TOKENS), max_size=80).map(" ".join))
def test_token_soup_raises_only_cbl_errors_many(text):
    try:
        parse(text)
    except CblError:
        pass


def test_a_comma_may_separate_any_list_items_and_end_a_list():
    """LANGUAGE.md s.1: a comma may also separate list items: policy rules, scenes and `only`
    names too, with one after the last as in the other lists."""
    text = ("robot dexter\npotential reach : x -> theta = quadratic()\n"
            "program p { actions { reach(x, arm), } state (reach,)\n"
            "  policy { (X,) => reach, (_) => reach, } goal (1) }\n"
            "experiment e { program p stage 3 episodes { scenes small_front, small_left, "
            "only arm_left, } }\n")
    with_commas = parse(text, "t.cbl")
    without = parse(text.replace(",", " "), "t.cbl")
    assert [len(d.policy) for d in with_commas.decls if hasattr(d, "policy")] == [2]
    assert format_module(with_commas) == format_module(without)
