"""Program text -> :class:`cbl.lang.ast.Module`, or an :class:`ErrorList` of syntax errors.

lark's LALR parser builds a tree; :class:`_ToAst` turns it into the frozen AST with spans.
Syntax errors are converted and recovered from in :mod:`cbl.lang.syntax`; no lark exception
leaves this module.
"""

from __future__ import annotations

import math
import re

from lark import Token, Transformer, v_args
from lark.exceptions import LarkError, VisitError

from cbl.errors import CblError, CblSyntaxError, ErrorList, Span
from cbl.lang import ast
from cbl.lang.syntax import COMMENT_OR_STRING as _COMMENT_OR_STRING, Broken, line_col, parse_tree
_ESCAPES = {"n": "\n", "t": "\t", '"': '"', "\\": "\\"}
_ESCAPE = re.compile(r"\\(.)")


def _deepest(text: str) -> tuple[int, int]:
    """Line and column of the first bracket that opens the deepest nesting (comments and
    strings are no brackets)."""
    code = _COMMENT_OR_STRING.sub(lambda m: " " * len(m.group(0)), text)
    depth = best = 0
    at = 0
    for i, ch in enumerate(code):
        if ch in "([{":
            depth += 1
            if depth > best:
                best, at = depth, i
        elif ch in ")]}":
            depth = max(0, depth - 1)
    return line_col(text, at)


def parse(text: str, path: str = "<string>") -> ast.Module:
    """Parse one file's text. Raises :class:`ErrorList` of :class:`CblSyntaxError`."""
    broken: Broken | None = None
    try:
        tree = parse_tree(text, path)
    except Broken as e:  # the declarations that parsed are built, to be checked for the rest
        tree, broken = e.tree, e
    builder = _ToAst(path)
    try:
        decls = builder.transform(tree)
    except RecursionError:
        line, col = _deepest(text)
        raise ErrorList([CblSyntaxError("brackets nested too deeply to read", Span(path, line, col),
                                        text)]) from None
    except VisitError as e:  # a bug in a transformer method, never the user's input
        raise CblSyntaxError(f"internal parser error: {e.orig_exc}") from e
    except LarkError as e:
        raise CblSyntaxError(f"internal parser error: {e}") from e
    module = ast.Module(decls, comments(text, path), path, Span(path, 1, 1))
    for err in builder.errors:
        err.source = text
    if broken is not None:
        raise Unchecked([*broken.errors, *builder.errors], module, tuple(broken.broken))
    if builder.errors:
        raise Unchecked(builder.errors, module)
    return module


class Unchecked(ErrorList):
    """Errors the parser found, with the declarations it could still build (a clause written
    twice: the first is kept; a broken declaration: left out), so that checking them can
    report the rest of the file's errors too (LANGUAGE.md s.7: all errors of a file).
    ``broken``: the names the declarations left out declared (None: a robot or import line,
    or a name that cannot be read)."""

    def __init__(self, errors, module: ast.Module, broken: tuple[str | None, ...] = ()):
        super().__init__(errors)
        self.module = module
        self.broken = broken


def comments(text: str, path: str = "<string>") -> tuple[ast.Comment, ...]:
    """Every ``# ...`` outside a string, its text without the ``#``."""
    out = []
    line, line_start, pos = 1, 0, 0
    for m in _COMMENT_OR_STRING.finditer(text):
        if not m.group().startswith("#"):
            continue
        line += text.count("\n", pos, m.start())
        pos = m.start()
        line_start = text.rfind("\n", 0, m.start()) + 1
        col = m.start() - line_start + 1
        out.append(ast.Comment(m.group()[1:].rstrip(),
                               Span(path, line, col, line, col + len(m.group()))))
    return tuple(out)


def unescape(quoted: str) -> str:
    return _ESCAPE.sub(lambda m: _ESCAPES.get(m.group(1), m.group(0)), quoted[1:-1])


@v_args(meta=True)
class _ToAst(Transformer):
    """lark tree -> AST. Structural problems the grammar cannot see (a clause written twice,
    a list of numbers and names) are collected in ``errors``."""

    def __init__(self, path: str):
        super().__init__()
        self.path = path
        self.errors: list[CblError] = []

    # --- helpers ---------------------------------------------------------------------

    def span(self, meta) -> Span:
        if getattr(meta, "empty", True):
            return Span(self.path, 0, 0)
        return Span(self.path, meta.line, meta.column, meta.end_line, meta.end_column)

    def tspan(self, tok: Token) -> Span:
        return Span(self.path, tok.line or 0, tok.column or 0, tok.end_line or 0,
                    tok.end_column or 0)

    def name(self, tok: Token) -> ast.Name:
        return ast.Name(str(tok), self.tspan(tok))

    def number(self, meta, children) -> ast.Number:
        return self.num(children[0])

    def num(self, tok: Token) -> ast.Number:
        """A number literal; one too large for a float (1e400) is an error, not infinity."""
        value = float(tok)
        if not math.isfinite(value):
            self.fail(f"number {tok} is out of range (at most about 1.8e308)", self.tspan(tok))
            value = 0.0
        return ast.Number(value, self.tspan(tok))

    def fail(self, message: str, span: Span) -> None:
        self.errors.append(CblSyntaxError(message, span))

    # --- declarations ----------------------------------------------------------------

    def start(self, meta, children) -> tuple:
        return tuple(children)

    def robot_decl(self, meta, children) -> ast.RobotDecl:
        return ast.RobotDecl(self.name(children[0]), self.span(meta))

    def import_decl(self, meta, children) -> ast.ImportDecl:
        tok = children[0]
        return ast.ImportDecl(ast.String(unescape(str(tok)), self.tspan(tok)), self.span(meta))

    def potential_decl(self, meta, children) -> ast.PotentialDecl:
        name, cit, cot, kind, *args = children
        return ast.PotentialDecl(self.name(name), self.name(cit), self.name(cot),
                                 self.name(kind), tuple(args), self.span(meta))

    def arg(self, meta, children) -> ast.Arg:
        key, value = children
        if isinstance(value, Token):
            value = self.name(value)
        return ast.Arg(self.name(key), value, self.span(meta))

    def string(self, meta, children) -> ast.String:
        tok = children[0]
        return ast.String(unescape(str(tok)), self.tspan(tok))

    def list(self, meta, children) -> ast.Vector | ast.NameList:
        span = self.span(meta)
        numbers = [c for c in children if isinstance(c, ast.Number)]
        names = [self.name(c) for c in children if isinstance(c, Token)]
        if numbers and names:
            self.fail("a list holds numbers (a vector) or names, not both", span)
        if numbers and not names:
            return ast.Vector(tuple(n.value for n in numbers), span)
        return ast.NameList(tuple(names), span)

    # --- actions ---------------------------------------------------------------------

    def action(self, meta, children) -> ast.Action:
        parts: list = []
        for c in children:
            if isinstance(c, Token):  # the <| between operands
                continue
            parts.extend(c.parts if isinstance(c, ast.Compose) else [c])
        if len(parts) == 1:
            return parts[0]
        return ast.Compose(tuple(parts), self.span(meta))

    def group(self, meta, children) -> ast.Action:
        return children[0]

    def ref(self, meta, children) -> ast.Ref:
        name = self.name(children[0])
        return ast.Ref(name, name.span)

    def call(self, meta, children) -> ast.Call:
        head, *rest = children
        alias = rest.pop() if rest and isinstance(rest[-1], ast.Name) else None
        return ast.Call(self.name(head), tuple(self.name(t) for t in rest), alias,
                        self.span(meta))

    def alias(self, meta, children) -> ast.Name:
        return self.name(children[0])

    # --- programs --------------------------------------------------------------------

    def actions_clause(self, meta, children):
        return ("actions", children[0], tuple(children[1:]), self.span(meta))

    def state_clause(self, meta, children):
        return ("state", children[0], tuple(self.name(t) for t in children[1:]), self.span(meta))

    def policy_clause(self, meta, children):
        return ("policy", children[0], tuple(children[1:]), self.span(meta))

    def learn_clause(self, meta, children):
        return ("learn", children[0], children[1], self.span(meta))

    def procedural_clause(self, meta, children):
        return ("procedural", children[0], children[1], self.span(meta))

    def reward_clause(self, meta, children):
        kw, value, pattern = children
        span = self.span(meta)
        return ("reward", kw, ast.Reward(self.num(value), pattern,
                                         span), span)

    def goal_clause(self, meta, children):
        return ("goal", children[0], children[1], self.span(meta))

    def limit_clause(self, meta, children):
        tok = children[1]
        return ("limit", children[0], self.num(tok), self.span(meta))

    def rule(self, meta, children) -> ast.Rule:
        return ast.Rule(children[0], children[1], self.span(meta))

    def pattern(self, meta, children) -> ast.Pattern:
        return ast.Pattern(tuple(ast.Symbol(str(t), self.tspan(t)) for t in children),
                           self.span(meta))

    def model(self, meta, children) -> ast.ModelSpec:
        return ast.ModelSpec(self.name(children[0]), tuple(children[1:]), self.span(meta))

    def program_decl(self, meta, children) -> ast.ProgramDecl:
        name = self.name(children[0])
        fields: dict = {"rewards": [], "goals": []}
        seen: dict[str, Token] = {}
        clauses = []
        for kind, kw, payload, span in children[1:]:
            clauses.append((kind, span))
            if kind in ("reward", "goal"):
                fields[kind + "s"].append(payload)
                continue
            if kind in seen:
                first = seen[kind]
                self.fail(f"program '{name.text}' has two '{kind}' clauses (the first at line "
                          f"{first.line})", self.tspan(kw))
                continue
            seen[kind] = kw
            fields[kind] = payload
        fields["rewards"] = tuple(fields["rewards"])
        fields["goals"] = tuple(fields["goals"])
        return ast.ProgramDecl(name, span=self.span(meta), clauses=tuple(clauses), **fields)

    # --- experiments -----------------------------------------------------------------

    def exp_program(self, meta, children):
        return ("program", children[0], self.name(children[1]))

    def exp_trials(self, meta, children):
        tok = children[1]
        return ("trials", children[0], self.num(tok))

    def stage(self, meta, children):
        kw, episodes, *clauses = children
        fields = self.once(clauses, "stage")
        stage = ast.Stage(self.num(episodes),
                          span=self.span(meta), **fields)
        return ("stage", kw, stage)

    def scenes_clause(self, meta, children):
        return ("scenes", children[0], tuple(self.name(t) for t in children[1:]))

    def only_clause(self, meta, children):
        return ("only", children[0], tuple(self.name(t) for t in children[1:]))

    def experiment_decl(self, meta, children) -> ast.ExperimentDecl:
        name = self.name(children[0])
        stages = tuple(p for k, _, p in children[1:] if k == "stage")
        fields = self.once([c for c in children[1:] if c[0] != "stage"],
                           f"experiment '{name.text}'")
        return ast.ExperimentDecl(name, stages=stages, span=self.span(meta), **fields)

    def once(self, clauses, owner: str) -> dict:
        """Clauses that may be written once: keep the first, report the others."""
        fields: dict = {}
        lines: dict[str, int] = {}
        for kind, kw, payload in clauses:
            if kind in fields:
                self.fail(f"{owner} has two '{kind}' clauses (the first at line {lines[kind]})",
                          self.tspan(kw))
                continue
            fields[kind] = payload
            lines[kind] = kw.line
        return fields
