"""The REPL's line lexer: every character covered, kinds as a reader would say, brackets counted
outside strings and comments; and the block reader that keeps reading while brackets are open."""

from __future__ import annotations

from hypothesis import given, strategies as st

from cbl.repl_block import BlockReader
from cbl.repl_lexer import bracket_depth, is_blank, tokens


def kinds(line: str, known=None) -> list[tuple[str, str]]:
    return [(k, t) for k, t in tokens(line, known) if k != "space"]


def test_declaration_line():
    assert kinds("potential touch : f -> theta = quadratic(reference = 2.0)  # soft") == [
        ("keyword", "potential"), ("name", "touch"), ("punct", ":"), ("name", "f"),
        ("operator", "->"), ("name", "theta"), ("operator", "="), ("call", "quadratic"),
        ("punct", "("), ("name", "reference"), ("operator", "="), ("number", "2.0"),
        ("punct", ")"), ("comment", "# soft")]


def test_pattern_symbols_and_numbers_apart():
    got = kinds("reward 1 at (_, X, -, 0, 1) => touch(f, hand) <| reach(x, arm)")
    assert got[:3] == [("keyword", "reward"), ("number", "1"), ("keyword", "at")]
    assert [t for k, t in got if k == "symbol"] == ["_", "X", "-", "0", "1"]
    assert ("operator", "=>") in got and ("operator", "<|") in got
    assert [t for k, t in got if k == "call"] == ["touch", "reach"]


def test_numbers_in_calls_and_vectors_stay_numbers():
    got = kinds("quadratic(reference = [1, 0, -3.5e-2])")
    assert [t for k, t in got if k == "number"] == ["1", "0", "-3.5e-2"]


def test_command_strings_and_known_names():
    got = kinds(':load "my file.cbl"')
    assert got == [("command", ":load"), ("string", '"my file.cbl"')]
    got = kinds(":run reach(x_sat, arm_left)", {"x_sat": "resource", "arm_left": "resource"})
    assert got[0] == ("command", ":run")
    assert ("resource", "x_sat") in got and ("resource", "arm_left") in got


def test_a_space_before_the_paren_is_no_call():
    assert ("name", "reach") in kinds("reach (x, arm)")


@given(st.text(alphabet=st.characters(blacklist_categories=("Cs",), blacklist_characters="\n\r"), max_size=60))
def test_tokens_cover_the_line_exactly(line):
    assert "".join(t for _, t in tokens(line)) == line


def test_brackets_in_strings_and_comments_do_not_count():
    assert bracket_depth('program p {  # a { in a comment') == 1
    assert bracket_depth('import "a{b(.cbl"') == 0
    assert bracket_depth("} }") == -2
    assert is_blank("   # only a comment") and is_blank("") and not is_blank("robot x")


def test_block_reader_reads_on_while_braces_are_open():
    b = BlockReader()
    assert b.feed("program p {") is None and b.pending
    assert b.feed("  actions { reach(x,") is None
    assert b.feed("    arm) }") is None
    assert b.feed("}") == "program p {\n  actions { reach(x,\n    arm) }\n}"
    assert not b.pending
    assert b.feed("potential a : x -> theta = quadratic()") == "potential a : x -> theta = quadratic()"
    assert b.feed("}") == "}"  # too many closers: handed on, for the parser to report
    b.feed("program q {")
    b.clear()
    assert not b.pending and b.depth == 0
