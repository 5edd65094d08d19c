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


def seed(text: str) -> int:
    """An argparse type: a seed (or trial number), a whole number 0 or more (numpy's seeds)."""
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, not {value}")
    return value
