"""The REPL through prompt_toolkit (pipe input, dummy output): the same session as on a pipe,
Ctrl-C clearing the line, Ctrl-D leaving, history in $CBL_HISTORY, highlighting, completion."""

from __future__ import annotations

import io
import threading
import time
from pathlib import Path

import pytest
from prompt_toolkit.document import Document
from prompt_toolkit.history import FileHistory, InMemoryHistory
from prompt_toolkit.input import create_pipe_input
from prompt_toolkit.output import DummyOutput

from cbl.repl import Repl, make_session, run_prompt
from cbl.repl_prompt import CblCompleter, CblLexer, history_file, open_history

PLANAR = Path(__file__).parent / "programs" / "planar.cbl"


def _send_later(inp, parts: list[str]) -> None:
    for part in parts:
        time.sleep(0.25)
        inp.send_text(part)


def interactive(text: str | list[str], history=None) -> tuple[int, str, str, Repl]:
    out, err = io.StringIO(), io.StringIO()
    repl = Repl(plant="planar", out=out, err=err)
    repl.start(str(PLANAR))
    with create_pipe_input() as inp:
        parts = [text] if isinstance(text, str) else text
        inp.send_text(parts[0])
        session = make_session(repl, history or InMemoryHistory(), input=inp, output=DummyOutput())
        later = threading.Thread(target=_send_later, args=(inp, parts[1:]))
        later.start()
        status = run_prompt(repl, session)
        later.join()
    return status, out.getvalue(), err.getvalue(), repl


def test_declarations_errors_and_a_run():
    status, out, err, _ = interactive(
        "potential bar : x -> thta = quadratic()\n"
        "potential bar : x -> theta = quadratic()\n"
        ":scene front\n"
        ":run reach(x_sat, arm)\n"
        ":quit\n")
    assert status == 0
    assert "<repl:1>:1:22: error: unknown type 'thta'" in err and "^" in err
    assert "defined potential bar" in out
    assert "reach(x_sat, arm): 0 -> 1" in out


def test_multi_line_block_at_the_prompt():
    status, out, err, repl = interactive(
        "program p {\n    actions { reach(x, arm) }\n    state (reach)\n"
        "    policy { (_) => reach }\n}\n:policy p\n\x04")
    assert err == "" and "defined program p" in out
    assert "  (_) => reach(x, arm)" in out


def test_ctrl_c_clears_an_unfinished_block_and_ctrl_d_leaves():
    status, out, err, repl = interactive("program p {\n    actions {\x03:help\n\x04")
    assert err == ""  # the half-typed program was dropped, not checked
    assert ":run PROGRAM|ACTION" in out
    assert "p" not in repl.session.checked.programs


def test_history_goes_to_cbl_history(tmp_path, monkeypatch):
    path = tmp_path / "hist"
    monkeypatch.setenv("CBL_HISTORY", str(path))
    assert history_file() == path
    history, why = open_history(path)
    assert isinstance(history, FileHistory) and why is None
    interactive(":help\n:check\n\x04", history)
    assert [line for line in path.read_text().splitlines() if line.startswith("+")] == ["+:help", "+:check"]


def test_unwritable_history_falls_back_to_memory(tmp_path):
    history, why = open_history(tmp_path / "no" / "such" / "folder" / "hist")
    assert isinstance(history, InMemoryHistory) and "cannot write" in why


@pytest.fixture
def repl() -> Repl:
    r = Repl(plant="planar", out=io.StringIO(), err=io.StringIO())
    r.start(str(PLANAR))
    return r


def test_lexer_styles_from_the_session(repl):
    lexer = CblLexer(lambda: repl.session.checked)
    line = lexer.lex_document(Document(":run touch(f_hand, hand) <| reach_touch  # hi"))(0)
    styles = {text: style for style, text in line}
    assert styles[":run"] == "class:cbl.command"
    assert styles["touch"] == "class:cbl.call"
    assert styles["f_hand"] == "class:cbl.resource"
    assert styles["reach_touch"] == "class:cbl.program"
    assert styles["<|"] == "class:cbl.operator"
    assert styles["# hi"] == "class:cbl.comment"


def test_completer_offers_session_names(repl):
    from cbl.repl_commands import COMMANDS

    comp = CblCompleter(lambda: repl.session.checked, {c: x.doc for c, x in COMMANDS.items()},
                        lambda: PLANAR.parent)

    def texts(before: str) -> list[str]:
        return [c.text for c in comp.get_completions(Document(before), None)]

    assert texts(":sc") == [":scene"]
    assert texts(":scene ") == ["front", "hidden", "moving", "far", "absent"]
    assert "reach(" in texts(":run rea") and "reach_touch" in texts(":run rea")
    assert texts("    actions { reach(x_s") == ["x_sat"]
    assert texts(":load pla") == ["planar.cbl"]


def test_a_declaration_over_several_lines_is_one_history_entry_recalled_whole(tmp_path):
    path = tmp_path / "hist"
    program = "program p {\n    actions { reach(x, arm) }\n    state (reach)\n    policy { (_) => reach }\n}"
    up = "\x1b[A"
    # (keys sent a moment apart: the prompt loads its history as it starts)
    status, out, err, repl = interactive([program + "\n:help\n", up, up, "\n", "\x04"],
                                         FileHistory(str(path)))
    assert err == "" and "defined program p" in out
    assert "redefined program p" in out  # Up, Up, Enter: the whole program again
    assert list(FileHistory(str(path)).load_history_strings()) == [program, ":help", program]
    # a block left unfinished by Ctrl-C is one entry too, to recall and finish
    path.unlink()
    interactive("program q {\n    actions { reach(x, arm) }\x03:check\n\x04", FileHistory(str(path)))
    assert list(FileHistory(str(path)).load_history_strings()) == [":check", "program q {"]
    # ... and recalled and finished, the whole declaration is the next entry (the prompt does
    # not store an input equal to the newest entry: the REPL holds what it accepted)
    path.unlink()
    rest = "    actions { reach(x, arm) }\n    state (reach)\n    policy { (_) => reach }\n}"
    _, out, err, _ = interactive(["program q {\n\x03", up, "\n", rest + "\n", "\x04"],
                                 FileHistory(str(path)))
    assert err == "" and "defined program q" in out
    assert list(FileHistory(str(path)).load_history_strings())[0] == "program q {\n" + rest
    # Ctrl-D in the middle of a block keeps what was typed
    path.unlink()
    interactive(["program r {\n    actions { reach(x, arm) }\n", "\x04"], FileHistory(str(path)))
    assert list(FileHistory(str(path)).load_history_strings()) == ["program r {\n    actions { reach(x, arm) }"]
