"""Tokens of one REPL line, for highlighting and for counting open brackets.

CBL has no token that spans lines (comments and strings end with theirs), so each line lexes
alone. ``0`` and ``1`` are predicate symbols inside a pattern's parentheses and numbers
elsewhere; a pattern's ``(`` is one that does not follow a name (a call's does).
"""

from __future__ import annotations

import re
from typing import Mapping

from cbl.lang.grammar import KEYWORDS

COMMENT, STRING, NUMBER, KEYWORD, SYMBOL, OPERATOR, CALL, NAME, COMMAND, PUNCT, SPACE, TEXT = (
    "comment", "string", "number", "keyword", "symbol", "operator", "call", "name", "command",
    "punct", "space", "text")

_TOKEN = re.compile(r"""
    (?P<space>\s+)
  | (?P<comment>\#.*)
  | (?P<string>"(?:[^"\\]|\\.)*"?)
  | (?P<operator><\||=>|->|=)
  | (?P<number>-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![A-Za-z_]))
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<dash>-)
  | (?P<punct>[{}()\[\],:])
  | (?P<text>.)
""", re.VERBOSE)
_COMMAND = re.compile(r"(\s*)(:[A-Za-z_]*)")
_SYMBOL_NAMES = frozenset({"X", "_"})
OPENERS, CLOSERS = "({[", ")}]"

Token = tuple[str, str]


def tokens(line: str, known: Mapping[str, str] | None = None) -> list[Token]:
    """``(kind, text)`` pairs covering ``line`` exactly. ``known`` maps names to a kind of their
    own (``resource``, ``potential``, ``program``, ...) so they can be told apart."""
    out: list[Token] = []
    pos = 0
    m = _COMMAND.match(line)
    if m:
        if m.group(1):
            out.append((SPACE, m.group(1)))
        out.append((COMMAND, m.group(2)))
        pos = m.end()
    groups: list[bool] = []  # one per open "(": True for a pattern's, False for a call's
    for m in _TOKEN.finditer(line, pos):
        kind, text = m.lastgroup or TEXT, m.group()
        if kind == "name":
            kind = _name_kind(text, line, m.end(), known)
        elif kind == "dash":
            kind = SYMBOL
        elif kind == NUMBER and text in ("0", "1") and groups and groups[-1]:
            kind = SYMBOL
        elif kind == PUNCT and text == "(":
            groups.append(not (out and out[-1][0] == CALL))
        elif kind == PUNCT and text == ")" and groups:
            groups.pop()
        out.append((kind, text))
    return out


def _name_kind(text: str, line: str, end: int, known: Mapping[str, str] | None) -> str:
    if text in KEYWORDS:
        return KEYWORD
    if text in _SYMBOL_NAMES:
        return SYMBOL
    if end < len(line) and line[end] == "(":
        return CALL
    if known and text in known:
        return known[text]
    return NAME


def bracket_depth(line: str) -> int:
    """Opened minus closed brackets on ``line``, outside strings and comments."""
    depth = 0
    for kind, text in tokens(line):
        if kind == PUNCT and text in OPENERS:
            depth += 1
        elif kind == PUNCT and text in CLOSERS:
            depth -= 1
    return depth


def is_blank(line: str) -> bool:
    """Only white space and comments."""
    return all(kind in (SPACE, COMMENT) for kind, _ in tokens(line))
