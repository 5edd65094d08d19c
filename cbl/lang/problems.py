"""The checker's error collector: every rule adds to one list, so a file reports all its errors."""

from __future__ import annotations

from cbl.errors import CblError, CblTypeError, Span


class Problems:
    """Errors found so far, in the order found (ErrorList sorts them by position)."""

    def __init__(self) -> None:
        self.errors: list[CblError] = []

    def add(self, message: str, span: Span, kind: type[CblError] = CblTypeError) -> None:
        self.errors.append(kind(message, span))

    def __len__(self) -> int:
        return len(self.errors)


def words(names, conj: str = "or") -> str:
    """``a, b or c``."""
    names = list(names)
    if not names:
        return "nothing"
    if len(names) == 1:
        return names[0]
    return ", ".join(names[:-1]) + f" {conj} " + names[-1]
