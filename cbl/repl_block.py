"""Gathering a declaration typed over several lines: read on while brackets are open, or while
the lines so far are a declaration that has not ended (``potential reach`` on a line of its own:
LANGUAGE.md s.1, a newline is white space); there, a blank line ends it as it is."""

from __future__ import annotations

from cbl.lang.syntax import ends_too_soon
from cbl.repl_lexer import bracket_depth, is_blank


class BlockReader:
    """``feed`` lines; it returns the whole block once its brackets balance (or close too
    many, which the parser then reports) and it does not stop mid-declaration, else ``None``."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.depth = 0

    @property
    def pending(self) -> bool:
        return bool(self.lines)

    def feed(self, line: str) -> str | None:
        self.lines.append(line)
        self.depth += bracket_depth(line)
        if self.depth > 0:
            return None
        text = "\n".join(self.lines)
        if not is_blank(line) and ends_too_soon(text):
            return None
        while len(self.lines) > 1 and is_blank(self.lines[-1]):  # an error at the end points at it
            self.lines.pop()
        text = "\n".join(self.lines)
        self.clear()
        return text

    def clear(self) -> None:
        self.lines, self.depth = [], 0
