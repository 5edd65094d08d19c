"""cbl.lang.fmt: canonical form, parse(fmt(ast)) == ast, idempotent, comments kept."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cbl.lang import ast
from cbl.lang.fmt import format_module
from cbl.lang.grammar import KEYWORDS
from cbl.lang.parse import parse

# --- generated ASTs ----------------------------------------------------------------------

ident = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,6}", fullmatch=True).filter(
    lambda s: s not in KEYWORDS)
names = ident.map(ast.Name)
floats = st.floats(allow_nan=False, allow_infinity=False)
numbers = floats.map(ast.Number)
text = st.text(st.characters(blacklist_categories=("Cs",)), max_size=12)
values = st.one_of(
    numbers,
    st.lists(floats, min_size=1, max_size=4).map(lambda xs: ast.Vector(tuple(xs))),
    text.map(ast.String),
    names,
    st.lists(names, max_size=4).map(lambda xs: ast.NameList(tuple(xs))),
)
args = st.lists(st.builds(ast.Arg, names, values), max_size=3).map(tuple)
symbols = st.one_of(st.sampled_from(["X", "-", "0", "1", "_"]), ident).map(ast.Symbol)
patterns = st.lists(symbols, max_size=4).map(lambda xs: ast.Pattern(tuple(xs)))
calls = st.builds(ast.Call, names, st.lists(names, max_size=3).map(tuple),
                  st.none() | names)
refs = names.map(ast.Ref)
composes = st.lists(calls | refs, min_size=2, max_size=4).map(lambda xs: ast.Compose(tuple(xs)))
actions = st.one_of(calls, refs, composes)
models = st.builds(ast.ModelSpec, names, args)
programs = st.builds(
    ast.ProgramDecl, names,
    actions=st.lists(actions, max_size=4).map(tuple),
    state=st.lists(names, max_size=4).map(tuple),
    policy=st.none() | st.lists(st.builds(ast.Rule, patterns, actions), max_size=3).map(tuple),
    learn=st.none() | models,
    rewards=st.lists(st.builds(ast.Reward, numbers, patterns), max_size=2).map(tuple),
    goals=st.lists(patterns, max_size=2).map(tuple),
    limit=st.none() | numbers,
    procedural=st.none() | models,
)
stages = st.builds(ast.Stage, numbers, st.lists(names, max_size=3).map(tuple),
                   st.lists(names, max_size=3).map(tuple))
experiments = st.builds(ast.ExperimentDecl, names, st.none() | names, st.none() | numbers,
                        st.lists(stages, max_size=3).map(tuple))
decls = st.one_of(
    st.builds(ast.RobotDecl, names),
    st.builds(ast.ImportDecl, text.map(ast.String)),
    st.builds(ast.PotentialDecl, names, names, names, names, args),
    programs,
    experiments,
)
modules = st.lists(decls, max_size=6).map(lambda ds: ast.Module(tuple(ds)))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(modules)
def test_parse_of_format_is_the_ast(module):
    out = format_module(module)
    assert parse(out) == module
    assert format_module(parse(out)) == out


@pytest.mark.slow
@settings(max_examples=3000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(modules)
def test_parse_of_format_is_the_ast_many(module):
    assert parse(format_module(module)) == module


# --- the canonical form ------------------------------------------------------------------

MESSY = """\
# header comment
robot dexter   # the robot
import "a.cbl"
potential reach : x->theta=quadratic()
potential saccade:theta -> theta = quadratic(reference=sampled)  # sampled


program p{actions{reach (x_sat, arm_left)}
  policy{   # rules
    (X,X)=>reach
      # own line inside
    (_ ,-)  =>  reach
    # before the brace
  }
  learn qlearning(alpha=0.5)   state (reach)
}
# at the end
"""


def test_canonical_layout():
    # The spaced call in MESSY is an error; fix it to see the layout.
    out = format_module(parse(MESSY.replace("reach (x_sat", "reach(x_sat")))
    assert out == """\
# header comment
robot dexter  # the robot
import "a.cbl"

potential reach   : x -> theta     = quadratic()
potential saccade : theta -> theta = quadratic(reference = sampled)  # sampled

program p {
    actions {
        reach(x_sat, arm_left)
    }
    state (reach)
    policy {  # rules
        (X, X) => reach
        # own line inside
        (_, -) => reach
        # before the brace
    }
    learn qlearning(alpha = 0.5)
}
# at the end
"""


def test_idempotent_with_comments(spec_text, programs_dir):
    texts = [spec_text, MESSY.replace("reach (x_sat", "reach(x_sat")]
    texts += [p.read_text() for p in sorted(programs_dir.glob("*.cbl"))]
    for t in texts:
        once = format_module(parse(t))
        assert format_module(parse(once)) == once
        assert parse(once) == parse(t)
        assert [c.text for c in parse(once).comments] == [c.text for c in parse(t).comments]



def test_the_shipped_programs_are_in_canonical_form(programs_dir):
    """What a newcomer reads is what the formatter writes, but for saccade_track.cbl: that
    one is LANGUAGE.md's text verbatim (test_programs.py), and the spec's layout is not the
    formatter's (one line of actions, comments aligned by hand)."""
    for p in sorted(programs_dir.glob("*.cbl")):
        if p.name == "saccade_track.cbl":
            continue
        text = p.read_text()
        assert format_module(parse(text)) == text, f"{p.name} is not in canonical form"

def test_numbers():
    out = format_module(parse("program p { limit 20 reward 1 at () learn q(a = 2, b = 0.1, "
                              "c = [1, 2.5]) procedural tree(max_depth = 3) }"))
    assert "limit 20" in out and "reward 1 at ()" in out
    assert "q(a = 2.0, b = 0.1, c = [1.0, 2.5])" in out and "tree(max_depth = 3)" in out


def test_empty_blocks_and_module():
    assert format_module(parse("")) == ""
    out = format_module(parse("program p { policy { } }  experiment e { stage 2 episodes { } }"))
    assert out == "program p {\n    policy {}\n}\n\nexperiment e {\n    stage 2 episodes {}\n}\n"


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_comments_anywhere_are_kept_and_stable(spec_text, data):
    """Comments put at random line ends and on their own lines survive, in order, and the
    result is a fixed point."""
    lines = spec_text[:spec_text.index("program actions_of_s4")].split("\n")
    out = []
    for i, line in enumerate(lines):
        if data.draw(st.booleans()):
            out.append(f"  # own {i}")
        out.append(line + (f"  # end {i}" if line.strip() and "#" not in line
                           and data.draw(st.booleans()) else ""))
    text = "\n".join(out)
    once = format_module(parse(text))
    assert format_module(parse(once)) == once
    assert parse(once) == parse(text)
    assert [c.text for c in parse(once).comments] == [c.text for c in parse(text).comments]


def test_a_comment_inside_a_construct_formatted_on_one_line_stays_with_it():
    """A potential's arguments, a state list, a composition, a rule, a scenes list written
    over several lines, and an empty block: each becomes one line, and its comments end it
    (before, they went to the next declaration or clause)."""
    src = ("potential reach : x -> theta = quadratic(  # opening\n"
           "    reference = 2.0)   # the two\n"
           "potential touch : f -> theta = quadratic()\n\n"
           "program p {\n    # nothing yet\n}\n\n"
           "program q {\n    actions {\n        touch(f, hand)\n            <| reach(x, arm)  # higher\n"
           "        reach(x, arm)\n    }\n    state (\n        reach,  # first\n        touch\n    )\n"
           "    policy {\n        (X, X)\n            => reach  # split rule\n    }\n}\n\n"
           "experiment e {\n    program q\n    stage 3 episodes {\n        scenes a,\n"
           "               b  # second line\n    }\n}\n")
    out = format_module(parse(src))
    lines = out.splitlines()
    assert lines[0] == "potential reach : x -> theta = quadratic(reference = 2.0)  # opening # the two"
    assert "program p {}  # nothing yet" in lines
    for line in ("touch(f, hand) <| reach(x, arm)  # higher", "state (reach, touch)  # first",
                 "(X, X) => reach  # split rule", "scenes a, b  # second line"):
        assert any(x.strip() == line for x in lines), line
    assert format_module(parse(out)) == out
