"""The ``cbl`` subcommands, one module each (``add_arguments(parser)``, ``run(args) -> int``).

Shared helpers for them live here; nothing heavy is imported at this level.
"""

from __future__ import annotations

from pathlib import Path

from cbl.errors import CblUsageError


def existing_files(paths: list[str]) -> list[Path]:
    """The command line's files, each checked to exist (a usage error otherwise)."""
    out = []
    for p in paths:
        path = Path(p)
        if not path.exists():
            raise CblUsageError(f"no such file: {p}")
        if not path.is_file():
            raise CblUsageError(f"not a file: {p}")
        out.append(path)
    return out


def whole(least: int):
    """An argparse type: a whole number ``least`` or more (its errors are argparse's one line)."""
    import argparse

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"must be {least} or more, not {value}")
        return value

    return parse


seed = whole(0)  # a seed (or trial number): numpy's seeds are 0 or more
