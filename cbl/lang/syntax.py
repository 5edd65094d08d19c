"""Syntax errors: lark's exceptions -> :class:`CblSyntaxError` with the expected tokens in words,
and recovery so that every broken declaration of a file is reported, not only the first.

Recovery: after an error, the declaration holding it (from the last line that starts a
declaration at column 1 up to the next one) is blanked out, keeping line breaks so positions
stay true, and the text is parsed again.
"""

from __future__ import annotations

import re

from lark import Token, Tree
from lark.exceptions import LarkError, UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from cbl.errors import CblError, CblSyntaxError, ErrorList, Span
from cbl.lang.grammar import CLAUSE_KEYWORDS, DECLARATION_KEYWORDS, KEYWORDS, parser

MAX_ERRORS = 20
# Where a declaration starts, to go on after an error: a declaration keyword at column 1, or
# indented (an experiment's own `program NAME` clause is told apart by the brace a program has)
_DECL_START = re.compile(r"^(?:" + "|".join(DECLARATION_KEYWORDS) + r")\b"
                         r"|^[ \t]+(?:" + "|".join(k for k in DECLARATION_KEYWORDS if k != "program")
                         + r")\b|^[ \t]+program[ \t]+[A-Za-z_][A-Za-z0-9_]*[ \t]*\{", re.M)
_SPACED_CALL = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)[ \t]+\(")
_WORDS = {
    "NAME": "a name",
    "CALLNAME": "a call name(...), with no space before '('",
    "NUMBER": "a number",
    "STRING": 'a string in double quotes',
    "$END": "the end of the file",
}


class Broken(ErrorList):
    """Syntax errors, with the tree of the declarations that parsed (the broken ones blanked
    out) and the names the broken ones declared, None for one that declares no name (a
    ``robot`` or ``import`` line) or whose name cannot be read (LANGUAGE.md s.7: the others
    are checked for the file's other errors)."""

    def __init__(self, errors: list[CblError], tree: Tree, broken: list[str | None]):
        super().__init__(errors)
        self.tree, self.broken = tree, broken


def parse_tree(text: str, path: str) -> Tree:
    """Parse ``text``; raise :class:`Broken` holding a located error per broken declaration
    (or :class:`ErrorList` when no declaration could be kept apart)."""
    errors: list[CblError] = []
    broken: list[str | None] = []
    work = text
    while True:
        try:
            tree = parser().parse(work)
            break
        except UnexpectedInput as e:
            pos = _position(e, work)
            errors.append(_convert(e, text, path, pos))
            if len(errors) >= MAX_ERRORS:
                raise ErrorList(errors) from None
            start, end = _declaration_at(work, pos)
            broken += _declared_in(work, start, end)
            work = work[:start] + re.sub(r"[^\n]", " ", work[start:end]) + work[end:]
        except LarkError as e:  # defensive: any other lark failure is still a syntax error
            errors.append(CblSyntaxError(f"cannot parse: {e}", Span(path, 1, 1), text))
            raise ErrorList(errors) from None
    if errors:
        raise Broken(errors, tree, broken)
    return tree


_DECLARED = re.compile(r"[ \t]*(" + "|".join(DECLARATION_KEYWORDS) + r")\b(?:[ \t]+([A-Za-z_][A-Za-z0-9_]*))?")


def _declared_in(text: str, start: int, end: int) -> list[str | None]:
    """The names the declarations beginning in ``text[start:end]`` declare: None for a
    ``robot`` or ``import`` line, for one whose name is not there, and for text before any
    declaration."""
    out: list[str | None] = []
    starts = [m.start() for m in _DECL_START.finditer(text, start, end)]
    if not starts or starts[0] > start and text[start:starts[0]].strip():
        out.append(None)
    for s in starts:
        m = _DECLARED.match(text, s)
        named = m is not None and m.group(1) in ("potential", "program", "experiment")
        out.append(m.group(2) if named else None)  # type: ignore[union-attr]
    return out


def ends_too_soon(text: str) -> bool:
    """Whether ``text`` is the beginning of declarations that go on: its parse fails at the end
    of the text and nowhere before (what a REPL reads on for)."""
    try:
        parser().parse(text)
    except UnexpectedToken as e:
        return e.token.type == "$END"
    except LarkError:
        return False
    return False


def _position(e: UnexpectedInput, text: str) -> int:
    pos = getattr(e, "pos_in_stream", None)
    if isinstance(e, UnexpectedToken) and e.token.type == "$END":
        return _end_of_code(text)
    return len(text) if pos is None else min(pos, len(text))


def _end_of_code(text: str) -> int:
    """Just after the last token (comments and white space are none): where the file ended too
    soon, on a line the error can show with a caret under it."""
    end = 0
    try:
        for tok in parser().lex(text):
            end = tok.end_pos
    except LarkError:  # (the parser read to the end: so does the lexer)
        return len(text)
    return end


def _declaration_at(text: str, pos: int) -> tuple[int, int]:
    """The span of the declaration the error at ``pos`` is in, to blank it out."""
    starts = [m.start() for m in _DECL_START.finditer(text)]
    here = max((s for s in starts if s <= pos), default=None)
    if here is not None and not text[here:pos].strip():  # the error is where one begins: the
        before = max((s for s in starts if s < here), default=0)  # one before ran into it
        if before < here and text[before:here].strip():
            return before, here
    start = max((s for s in starts if s < pos), default=0)
    end = min((s for s in starts if s > pos), default=len(text))
    if start == end:
        end = len(text)
    return start, end


def line_col(text: str, pos: int) -> tuple[int, int]:
    """Line and column (from 1) of position ``pos`` in ``text``."""
    line = text.count("\n", 0, pos) + 1
    col = pos - (text.rfind("\n", 0, pos) + 1) + 1
    return line, col


def _convert(e: UnexpectedInput, text: str, path: str, pos: int) -> CblSyntaxError:
    hint = _spaced_call_hint(text, pos, path)
    if hint is not None:
        return hint
    line, col = line_col(text, pos)
    span = Span(path, line, col, line, col + 1)
    if isinstance(e, UnexpectedCharacters):
        ch = text[pos] if pos < len(text) else ""
        if ch == '"':
            return CblSyntaxError("unterminated string: a string ends with '\"' on its line",
                                  span, text)
        if ch in "<|":
            return CblSyntaxError(f"unexpected character '{ch}'; '<|' composes controllers",
                                  span, text)
        hint = ""
        if ch == "." and text[pos + 1:pos + 2].isdigit():
            hint = f" (a number begins with a digit: 0{text[pos:pos + 2]}...)"
        return CblSyntaxError(f"unexpected character {ch!r}{_expected_here(text, pos)}{hint}",
                              span, text)
    assert isinstance(e, UnexpectedToken)
    tok = e.token
    if tok.type != "$END":
        span = Span(path, tok.line, tok.column, tok.end_line or tok.line,
                    tok.end_column or tok.column + 1)
    expected = _expected(e)  # (the parser tries each terminal: once per error)
    message = f"unexpected {_token_words(tok)}; expected {_expected_words(e, set(expected))}"
    radix = _radix_literal(text, pos)
    if radix:
        message += f" ('{radix}' is not a number: numbers are decimal, as 16 or 1.5e-3)"
    if str(tok) == "as" and tok.type != "NAME":
        message += " ('as' names a primitive controller, as in reach(x_sat, arm_left) as reach_l)"
    elif tok.type != "$END" and str(tok) in KEYWORDS and "NAME" in expected:
        message += f" ('{tok}' is a keyword and cannot be a name)"
    return CblSyntaxError(message, span, text)


COMMENT_OR_STRING = re.compile(r'"(?:[^"\\\n]|\\.)*"|#[^\n]*')  # (neither is code)
_RADIX = re.compile(r"(?<![\w.])0[xXbBoO][0-9A-Fa-f_]+")


def _radix_literal(text: str, pos: int) -> str | None:
    """A hexadecimal, binary or octal literal on the error's line, at or before the error:
    the lexer reads ``0x10`` as the number 0 and the name ``x10``."""
    start = text.rfind("\n", 0, pos) + 1
    end = text.find("\n", pos)
    line = text[start: len(text) if end < 0 else end]
    line = COMMENT_OR_STRING.sub(lambda m: " " * len(m.group(0)), line)
    for m in _RADIX.finditer(line):
        if start + m.start() <= pos:
            return m.group(0)
    return None


def _spaced_call_hint(text: str, pos: int, path: str) -> CblSyntaxError | None:
    """``reach (x, arm)``: the space makes ``reach`` a bare name and ``(`` a new item. Blame it
    when the error lies inside that parenthesis or right after it."""
    best = None
    for m in _SPACED_CALL.finditer(text, 0, pos + 1):
        name, paren = m.group(1), m.end() - 1
        if name in KEYWORDS or paren > pos or _in_comment(text, m.start()):
            continue
        close = _matching_paren(text, paren)
        if close is None or pos <= _next_token(text, close + 1):
            best = m
    if best is None:
        return None
    name = best.group(1)
    line, col = line_col(text, best.start())
    span = Span(path, line, col, line, col + len(name))
    return CblSyntaxError(
        f"'{name}' is followed by a space, so '(' starts a new item; a call's '(' follows "
        f"its name with no space: write {name}(...)", span, text)


def _in_comment(text: str, pos: int) -> bool:
    start = text.rfind("\n", 0, pos) + 1
    return "#" in text[start:pos]


def _matching_paren(text: str, open_pos: int) -> int | None:
    depth = 0
    for i in range(open_pos, len(text)):
        c = text[i]
        if c == "(":
            depth += 1
        elif c == ")":
            depth -= 1
            if depth == 0:
                return i
        elif c in "{}":
            return None
    return None


def _next_token(text: str, pos: int) -> int:
    """Position of the first character after ``pos`` that is not white space or a comment."""
    while pos < len(text):
        c = text[pos]
        if c == "#":
            nl = text.find("\n", pos)
            pos = len(text) if nl < 0 else nl
        elif c.isspace():
            pos += 1
        else:
            return pos
    return pos


def _token_words(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    if tok.type == "NAME":
        return f"name '{tok}'"
    if tok.type == "CALLNAME":
        return f"call '{tok}('"
    if tok.type == "NUMBER":
        return f"number {tok}"
    if tok.type == "STRING":
        return f"string {tok}"
    if str(tok) in KEYWORDS:
        return f"keyword '{tok}'"
    return f"'{tok}'"


def _expected_words(e: UnexpectedToken, expected: set[str]) -> str:
    """The expected terminals (a set it may change) as a short phrase: 'an action, a pattern or '}''."""
    lead: list[str] = []
    if {"NAME", "CALLNAME"} <= expected:
        lead.append("an action")
        expected -= {"NAME", "CALLNAME", "LPAR"}
    if "LPAR" in expected and _opens_pattern(e):
        lead.append("a pattern")
        expected.discard("LPAR")
    if {"NAME", "DASH", "NUMBER"} <= expected:
        lead.append("a pattern symbol (X - 0 1 _ or a feature's value)")
        expected -= {"NAME", "DASH", "NUMBER"}
    clause_terms = {k.upper() for k in CLAUSE_KEYWORDS}
    if clause_terms <= expected:
        lead.append("a clause (" + ", ".join(CLAUSE_KEYWORDS) + ")")
        expected -= clause_terms
    decl_terms = {k.upper() for k in DECLARATION_KEYWORDS}
    if decl_terms <= expected:
        lead.append("a declaration (" + ", ".join(DECLARATION_KEYWORDS) + ")")
        expected -= decl_terms
    if len(expected) > 1 or lead:
        expected.discard("COMMA")  # commas are optional separators; never the point
    rest = sorted((_terminal_words(t) for t in expected), key=_rank)
    words = lead + rest
    if not words:
        return "something else"
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]


def _expected_here(text: str, pos: int) -> str:
    """'; expected ...' for a character no token begins with: what the parser, fed the tokens
    before it, can take next (LANGUAGE.md s.7.1: the expected tokens named)."""
    start = max((m.start() for m in _DECL_START.finditer(text, 0, pos)), default=0)
    try:  # (from the declaration it is in: one before may be broken)
        ip = parser().parse_interactive(text[start:pos])
        ip.exhaust_lexer()
        probe = UnexpectedToken(Token("$END", ""), set(), interactive_parser=ip)
    except LarkError:  # (the text before it does not parse: nothing sure to say)
        return ""
    expected = _expected(probe)
    return f"; expected {_expected_words(probe, expected)}" if expected else ""


def _expected(e: UnexpectedToken) -> set[str]:
    """The terminals that can come next. ``e.expected`` is the LALR state's lookahead set, which
    merged states widen: after ``policy { (X)`` it names the clauses and '}' that may follow a
    goal's pattern. The interactive parser tries each one and keeps those it can shift."""
    ip = getattr(e, "interactive_parser", None)
    if ip is not None:
        try:
            accepted = set(ip.accepts())
        except (LarkError, KeyError, AttributeError):
            accepted = set()
        if accepted:
            return accepted
    return set(e.expected or ())


def _rank(words: str) -> tuple[int, str]:
    if words.startswith("'") and words[1:-1] in KEYWORDS:
        return (0, words)
    if words == "the end of the file":
        return (3, words)
    if words in ("'}'", "')'", "']'"):
        return (2, words)
    return (1, words)


def _terminal_words(name: str) -> str:
    if name in _WORDS:
        return _WORDS[name]
    try:
        pattern = parser().get_terminal(name).pattern
    except (KeyError, LarkError):
        return name.lower()
    return f"'{pattern.value}'" if pattern.type == "str" else name.lower()


def _opens_pattern(e: UnexpectedToken) -> bool:
    """Whether a '(' here would open a pattern (rather than group actions or a state list)."""
    ip = getattr(e, "interactive_parser", None)
    if ip is None:
        return False
    try:
        probe = ip.copy()
        probe.feed_token(Token("LPAR", "("))
        return "DASH" in probe.accepts()
    except (LarkError, KeyError, AttributeError):
        return False
