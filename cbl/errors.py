"""The CBL error tree, source spans and caret rendering.

Every error a user can see is a :class:`CblError`; each phase has its own subclass.
Errors that point into a program carry a :class:`Span` and render as::

    FILE:LINE:COL: error: MESSAGE
        source line
        ^
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Iterable, Sequence


@dataclass(frozen=True)
class Span:
    """A region of a source file; lines and columns count from 1."""

    file: str
    line: int
    column: int
    end_line: int = 0
    end_column: int = 0

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


NO_SPAN = Span("<none>", 0, 0)


class CblError(Exception):
    """Root of every error CBL reports to a user."""

    phase = "error"

    def __init__(self, message: str, span: Span | None = None, source: str | None = None):
        super().__init__(message)
        self.message = message
        self.span = span
        self.source = source

    def render(self) -> str:
        """The user-facing text: location, message and, when known, the line with a caret."""
        if self.span is None or self.span.line <= 0:
            return f"error: {self.message}"
        head = f"{self.span}: error: {self.message}"
        line = _source_line(self.source, self.span.line)
        if line is None:
            return head
        caret = " " * (self.span.column - 1) + "^"
        return f"{head}\n    {line}\n    {caret}"

    def __str__(self) -> str:
        return self.render()


class CblSyntaxError(CblError):
    phase = "syntax"


class CblTypeError(CblError):
    phase = "type"


class CblResourceError(CblError):
    """Unknown or ill-formed robot resources, and bad robot descriptions."""

    phase = "resource"


class CblRuntimeError(CblError):
    phase = "runtime"


class CblPlantError(CblRuntimeError):
    """The plant failed: a bad model, a diverging simulation."""

    phase = "plant"


class CblUsageError(CblError):
    """Bad flags or arguments on the command line (exit status 2)."""

    phase = "usage"


class CblDataError(CblError):
    """A saved artifact (policy, progress, summary) that does not validate."""

    phase = "data"


class ErrorList(CblError):
    """Several errors found in one pass; renders each in source order."""

    def __init__(self, errors: Iterable[CblError]):
        self.errors = sorted_errors(errors)
        first = self.errors[0] if self.errors else None
        super().__init__(f"{len(self.errors)} error(s)", first.span if first else None)

    def render(self) -> str:
        return "\n".join(e.render() for e in sorted_errors(self.errors))

    def __str__(self) -> str:
        return self.render()


def sorted_errors(errors: Iterable[CblError]) -> list[CblError]:
    def key(e: CblError) -> tuple[str, int, int]:
        s = e.span or NO_SPAN
        return (s.file, s.line, s.column)

    return sorted(errors, key=key)


def did_you_mean(name: str, known: Sequence[str], n: int = 3) -> str:
    """`; did you mean a, b?` for the nearest known names, or a list of the valid ones (all of
    them when they are few, else the nearest)."""
    close = difflib.get_close_matches(name, list(known), n=n, cutoff=0.5)
    if close:
        return "; did you mean " + ", ".join(close) + "?"
    if known and len(known) <= 8:
        return "; known: " + ", ".join(sorted(known))
    if known:  # many, none close: the nearest still (LANGUAGE.md s.7.2)
        nearest = difflib.get_close_matches(name, list(known), n=n, cutoff=0.0)
        return f"; the nearest of {len(set(known))} known: " + ", ".join(nearest)
    return ""


def _source_line(source: str | None, line: int) -> str | None:
    if source is None:
        return None
    lines = [x.rstrip("\r") for x in source.split("\n")]  # the parser's lines: not U+2028's
    if 1 <= line <= len(lines):
        return lines[line - 1].replace("\t", " ")
    return None
