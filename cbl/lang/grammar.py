"""The CBL grammar as a lark LALR parser, built once per process (and cached on disk by lark)."""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

from lark import Lark

GRAMMAR_FILE = "cbl.lark"
KEYWORDS = frozenset(
    "robot import potential program actions state policy learn reward at goal procedural "
    "limit as experiment trials stage episodes scenes only".split()
)
DECLARATION_KEYWORDS = ("robot", "import", "potential", "program", "experiment")
CLAUSE_KEYWORDS = ("actions", "state", "policy", "learn", "reward", "goal", "limit", "procedural")


def grammar_text() -> str:
    """The grammar from the installed package ``cbl.grammar``, else from the repository."""
    try:
        return resources.files("cbl.grammar").joinpath(GRAMMAR_FILE).read_text(encoding="utf-8")
    except (ModuleNotFoundError, FileNotFoundError, NotADirectoryError):
        repo = Path(__file__).resolve().parents[2] / "grammar" / GRAMMAR_FILE
        return repo.read_text(encoding="utf-8")


@functools.lru_cache(maxsize=1)
def parser() -> Lark:
    return Lark(
        grammar_text(),
        parser="lalr",
        lexer="basic",
        propagate_positions=True,
        maybe_placeholders=False,
        cache=True,
    )
