"""The CBL REPL: type declarations and commands, run actions and programs live on a plant.

A line that starts with ``:`` is a command (:mod:`cbl.repl_commands`); anything else is CBL,
read on while brackets are open, checked at once with everything loaded, and added to the
session (:mod:`cbl.repl_session`) when it is clean. Errors print with their carets and the
session goes on. From a terminal it reads through prompt_toolkit (:mod:`cbl.repl_prompt`);
from a pipe it reads the same lines one by one, so it can be scripted.
"""

from __future__ import annotations

import sys
import traceback
from typing import Any, Iterable, TextIO

from cbl.errors import CblError
from cbl.repl_block import BlockReader
from cbl.repl_commands import ALIASES, COMMANDS, Typed, find
from cbl.repl_lexer import is_blank
from cbl.repl_live import Live
from cbl.repl_session import Session

PROMPT, MORE = "cbl> ", "...> "
BANNER = "CBL REPL: declarations are checked as you type them; :help lists the commands."


class Repl:
    """One session: feed it lines; ``done`` once :quit was typed; ``errors`` counts failures."""

    def __init__(self, *, plant: str = "mujoco", scene: str | None = None, seed: int = 0,
                 action_ticks: int = 3000, out: TextIO | None = None, err: TextIO | None = None,
                 debug: bool = False):
        self.out, self.err = out or sys.stdout, err or sys.stderr
        self.debug = debug
        self.session = Session()
        self.live = Live(plant, scene=scene, seed=seed, action_ticks=action_ticks, write=self.say)
        self.block = BlockReader()
        self.done = False
        self.errors = 0

    @property
    def prompt(self) -> str:
        return MORE if self.block.pending else PROMPT

    def say(self, text: str) -> None:
        self.out.write(text + "\n")
        self.out.flush()

    def note(self, text: str) -> None:
        """A word on stderr that is no error (the exit status stays)."""
        self.out.flush()
        self.err.write(text + "\n")
        self.err.flush()

    def fail(self, text: str) -> None:
        self.errors += 1
        self.out.flush()
        self.err.write(text + "\n")
        self.err.flush()

    # --- input ------------------------------------------------------------------------------

    def start(self, file: str | None = None, record: str | None = None) -> None:
        """What the command line asked for before the first line."""
        if file is not None:
            self.command(f":load {file}", typed=False)
            self.live.check_start_scene(self.session.checked.robot)
        if record is not None:
            from cbl.repl_commands import check_record_target

            check_record_target(record)  # (a bad --record ends the session at once, exit 2)
            self.command(f":record {record}", typed=False)

    def feed(self, line: str) -> None:
        """One line of input. Inside an unfinished declaration a line is part of it, even one
        that begins with ':' (``potential p`` then ``: x -> theta``): a command's name there
        gets a note, since it is not run."""
        if not self.block.pending:
            if is_blank(line):
                return
            if line.lstrip().startswith(":"):
                self.command(line)
                return
        elif _names_a_command(line):
            self.note(f"note: '{line.strip()}' is read as part of the unfinished declaration "
                      "(finish it, or Ctrl-C to drop it, to give commands)")
        text = self.block.feed(line)
        if text is not None:
            self._guard(self._declare, text)

    def command(self, line: str, typed: bool = True) -> None:
        """One command; ``typed``: it counts as an input (``<repl:N>``)."""
        self._guard(self._command, line, typed)

    def interrupt(self) -> None:
        """Ctrl-C at the prompt: forget the lines of an unfinished block."""
        self.block.clear()

    def finish(self) -> None:
        """End of input: an unfinished block is checked (and fails); the recording is saved."""
        if self.block.pending:
            text = "\n".join(self.block.lines)
            self.block.clear()
            self._guard(self._declare, text)
        self._guard(self._close)

    # --- internals ----------------------------------------------------------------------------

    def _command(self, line: str, typed: bool) -> None:
        stripped = line.strip()
        name, _, rest = stripped.partition(" ")
        arg = rest.strip()
        after = line.index(name) + len(name)  # the argument, not a letter of the command's name
        column = line.index(arg, after) + 1 if arg else len(line) + 1
        label = self.session.next_label() if typed else "<command line>"
        find(name).handler(self, Typed(arg, line, column, label))

    def _declare(self, text: str) -> None:
        done = self.session.declare(text, self.session.next_label())
        for d in done.added:
            self.say(d.replace("import ", "imported ", 1) if d.startswith(("import ", "robot "))
                     else f"defined {d}")
        for d in done.replaced:
            self.say(f"redefined {d}")

    def _close(self) -> None:
        saved = self.live.close_recording()
        if saved:
            self.say(f"recording saved: {saved}")

    def _guard(self, fn: Any, *args: Any) -> None:
        """Run one input; whatever goes wrong is shown, and the session goes on."""
        try:
            fn(*args)
        except CblError as e:
            self.fail(e.render())
        except KeyboardInterrupt:
            self.fail("interrupted")
        except Exception as e:  # a bug in CBL: say so, keep the session
            if self.debug:
                traceback.print_exc(file=self.err)
            self.fail(f"internal error: {type(e).__name__}: {e}"
                      + ("" if self.debug else " (start with --debug for the traceback)"))


def run_lines(repl: Repl, lines: Iterable[str]) -> int:
    """Feed ``lines`` (a pipe, a script) to ``repl``; 1 if any input failed, else 0; 130 when
    interrupted between lines (the recording is saved all the same)."""
    try:
        for line in lines:
            repl.feed(line.rstrip("\r\n"))
            if repl.done:
                break
    except KeyboardInterrupt:
        repl.block.clear()
        repl.finish()
        return 130
    repl.finish()
    return 1 if repl.errors else 0


def run_prompt(repl: Repl, session: Any = None) -> int:
    """Read from a terminal through prompt_toolkit until :quit or Ctrl-D."""
    from cbl.repl_prompt import history_file, open_history

    if session is None:
        history, why = open_history(history_file())
        if why:
            repl.say(why)
        session = make_session(repl, history)
    while not repl.done:
        history = getattr(session, "history", None)
        settle = history.settle if hasattr(history, "settle") else (lambda pending: None)
        try:
            text = session.prompt(repl.prompt)
        except KeyboardInterrupt:  # Ctrl-C clears the line (and an unfinished block)
            settle(False)  # (the block's lines so far are one entry, to recall and finish)
            repl.interrupt()
            continue
        except EOFError:
            settle(False)
            break
        if hasattr(history, "hold"):
            history.hold(text)
        for line in text.split("\n"):  # a declaration recalled whole from the history
            repl.feed(line)
            if repl.done:
                break
        settle(repl.block.pending)
    repl.finish()
    return 0


def make_session(repl: Repl, history: Any = None, **kw: Any) -> Any:
    """The prompt_toolkit session for ``repl`` (``kw``: ``input``, ``output`` in tests)."""
    from pathlib import Path

    from cbl.repl_prompt import prompt_session

    return prompt_session(lambda: repl.session.checked, {c: cmd.doc for c, cmd in COMMANDS.items()},
                          Path.cwd, history, **kw)


def main(file: str | None = None, *, plant: str = "mujoco", scene: str | None = None,
         seed: int = 0, record: str | None = None, action_ticks: int = 3000,
         debug: bool = False, stdin: TextIO | None = None) -> int:
    """``cbl repl``: interactive on a terminal, line by line from a pipe."""
    stdin = stdin or sys.stdin
    repl = Repl(plant=plant, scene=scene, seed=seed, action_ticks=action_ticks, debug=debug)
    interactive = stdin.isatty()
    if interactive:
        repl.say(BANNER)
    repl.start(file, record)
    if interactive:
        return run_prompt(repl)
    return run_lines(repl, stdin)


__all__ = ["Repl", "main", "run_lines", "run_prompt", "make_session"]


def _names_a_command(line: str) -> bool:
    """Whether ``line`` is ``:NAME ...`` with NAME a command or alias (``:quit``, not ``: x``)."""
    word = line.strip().split(maxsplit=1)[0] if line.strip() else ""
    return word in COMMANDS or word in ALIASES

