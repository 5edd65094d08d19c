"""The terminal side of the REPL: a prompt_toolkit session with CBL highlighting, completion
from the session's names, and a history file (``$CBL_HISTORY``, else ``~/.cbl_history``)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable, Iterable

from prompt_toolkit import PromptSession
from prompt_toolkit.completion import CompleteEvent, Completer, Completion
from prompt_toolkit.document import Document
from prompt_toolkit.history import FileHistory, History, InMemoryHistory
from prompt_toolkit.lexers import Lexer
from prompt_toolkit.styles import Style

from cbl.lang.checked import CheckedProgram
from cbl.repl_complete import complete, lexer_kinds
from cbl.repl_lexer import tokens

STYLE = Style.from_dict({
    "cbl.comment": "italic ansibrightblack",
    "cbl.string": "ansigreen",
    "cbl.number": "ansicyan",
    "cbl.keyword": "bold ansiblue",
    "cbl.symbol": "bold ansimagenta",
    "cbl.operator": "ansiyellow",
    "cbl.call": "ansibrightyellow",
    "cbl.command": "bold ansibrightblue",
    "cbl.resource": "ansibrightcyan",
    "cbl.potential": "ansibrightyellow",
    "cbl.program": "bold ansibrightgreen",
    "cbl.text": "ansired",
})

Checked = Callable[[], CheckedProgram]


class CblLexer(Lexer):
    """Highlights each line with :func:`cbl.repl_lexer.tokens`, names as the session knows them."""

    def __init__(self, checked: Checked):
        self.checked = checked
        self._kinds: tuple[int, dict[str, str]] = (0, {})

    def lex_document(self, document: Document) -> Callable[[int], list[tuple[str, str]]]:
        kinds = self._known()
        lines = document.lines

        def line(i: int) -> list[tuple[str, str]]:
            if i >= len(lines):
                return []
            return [(f"class:cbl.{kind}" if kind not in ("space", "punct", "name") else "", text)
                    for kind, text in tokens(lines[i], kinds)]

        return line

    def _known(self) -> dict[str, str]:
        c = self.checked()
        if self._kinds[0] != id(c):
            self._kinds = (id(c), lexer_kinds(c))
        return self._kinds[1]


class CblCompleter(Completer):
    def __init__(self, checked: Checked, commands: dict[str, str], cwd: Callable[[], Path]):
        self.checked, self.commands, self.cwd = checked, commands, cwd

    def get_completions(self, document: Document, complete_event: CompleteEvent
                        ) -> Iterable[Completion]:
        for c in complete(document.text_before_cursor, self.checked(), self.commands, self.cwd()):
            yield Completion(c.text, start_position=-c.length, display_meta=c.meta)


class BlockHistory(History):
    """The history with a declaration typed over several lines as one entry: the REPL hands
    each accepted input to :meth:`hold`, and the inputs held are stored together once it says
    the input is whole (:meth:`settle`), so Up recalls the whole declaration, which is fed
    line by line again. (The prompt's own ``append_string`` is not used: it skips an input
    equal to the newest entry, and a block recalled to be finished is just that.)"""

    def __init__(self, inner: History):
        super().__init__()
        self.inner = inner
        self.held: list[str] = []

    def load_history_strings(self) -> Iterable[str]:
        return self.inner.load_history_strings()

    def store_string(self, string: str) -> None:
        self.inner.store_string(string)

    def append_string(self, string: str) -> None:  # (the prompt's Buffer calls it on Enter)
        pass

    def hold(self, text: str) -> None:
        """An input the prompt accepted."""
        if text:
            self.held.append(text)

    def settle(self, pending: bool) -> None:
        """Store the lines held as one entry unless the input goes on (``pending``)."""
        if pending or not self.held:
            return
        text, self.held = "\n".join(self.held), []
        if not self.get_strings() or self.get_strings()[-1] != text:
            super().append_string(text)


def history_file() -> Path:
    return Path(os.environ.get("CBL_HISTORY") or Path.home() / ".cbl_history")


def open_history(path: Path) -> tuple[History, str | None]:
    """The history at ``path``, or one in memory (and why) when the file cannot be written."""
    try:
        with open(path, "a", encoding="utf-8"):
            pass
    except OSError as e:
        return InMemoryHistory(), f"history not saved: cannot write {path}: {e.strerror or e}"
    return FileHistory(os.fspath(path)), None


def prompt_session(checked: Checked, commands: dict[str, str], cwd: Callable[[], Path],
                   history: History | None = None, **kw: Any) -> PromptSession:
    """A session for the REPL; ``kw`` goes to PromptSession (``input``/``output`` in tests)."""
    return PromptSession(history=BlockHistory(history or InMemoryHistory()), lexer=CblLexer(checked),
                         completer=CblCompleter(checked, commands, cwd), style=STYLE,
                         complete_while_typing=False, **kw)
