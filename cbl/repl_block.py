"""Gathering a declaration typed over several lines: read on while brackets are open."""

from __future__ import annotations

from cbl.repl_lexer import bracket_depth


class BlockReader:
    """``feed`` lines; it returns the whole block once its brackets balance (or close too
    many, which the parser then reports), else ``None``."""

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
        self.clear()
        return text

    def clear(self) -> None:
        self.lines, self.depth = [], 0
