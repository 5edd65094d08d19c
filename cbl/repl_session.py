"""What a REPL session has declared: the loaded file and the declarations typed in, checked
together as one program.

The session's text is ``import "FILE"`` (when a file is loaded) followed by every accepted
declaration, and goes through :func:`cbl.lang.load.check_text` whole, with imports relative to
the file's folder. A declaration of a name the session already declared replaces the old one.
Errors are mapped back from the composed text to the input they came from (``<repl:3>:1:14``),
so their carets point at what the user typed.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Sequence

from cbl.errors import CblError, CblSyntaxError, ErrorList, Span
from cbl.lang import ast
from cbl.lang.checked import CheckedProgram
from cbl.lang.load import check_text, load_program
from cbl.lang.parse import parse
from cbl.repl_lexer import CLOSERS, COMMENT, OPENERS, PUNCT, bracket_depth, tokens

ROOT = "<repl>"  # the composed text's name while checking; users never see it
_AT = re.compile(re.escape(ROOT) + r":(\d+):(\d+)")
# One action as a program of its own: no state, so it runs once until its primitives settle.
_ACTION_HEAD = "program %s { actions {"
_ACTION_TAIL = "} state () policy { () => "
_ACTION_END = " } limit 1 }"


@dataclass(frozen=True)
class Entry:
    """Declarations from one input, as whole lines of it."""

    keys: tuple[str, ...]  # what they declare: a name, "robot", or "import PATH"
    names: tuple[str, ...]  # for people: "program p", "robot planar", "import x.cbl"
    text: str
    label: str  # "<repl:3>": the input they came from
    source: str  # that whole input, for carets
    first_line: int  # line of ``text`` within ``source``

    @property
    def n_lines(self) -> int:
        return self.text.count("\n") + 1


@dataclass(frozen=True)
class Declared:
    """What one accepted input did."""

    added: tuple[str, ...]  # "program p", ...
    replaced: tuple[str, ...]


class Session:
    """The loaded file and the typed declarations; ``checked`` is always their checked program."""

    def __init__(self, base_dir: str | os.PathLike | None = None):
        self.base_dir = Path(base_dir) if base_dir is not None else Path.cwd()
        self.file: Path | None = None
        self.failed: str | os.PathLike | None = None  # a file that did not load, for :check
        self.entries: list[Entry] = []
        self.checked: CheckedProgram = check_text("", ROOT, self.base_dir)
        self.inputs = 0

    def next_label(self) -> str:
        """A name for the next input: ``<repl:1>``, ``<repl:2>``, ..."""
        self.inputs += 1
        return f"<repl:{self.inputs}>"

    @property
    def folder(self) -> Path:
        return self.file.parent if self.file is not None else self.base_dir

    # --- declarations -----------------------------------------------------------------------

    def declare(self, text: str, label: str) -> Declared:
        """Check ``text`` with everything declared so far; on success it joins the session.
        Raises :class:`ErrorList` with carets into the inputs."""
        module = parse(text, label)
        new = _entries(module.decls, text, label)
        if not new:
            return Declared((), ())
        keys = {k for e in new for k in e.keys}
        kept = [k for e in self.entries if (k := _without(e, keys)) is not None]
        old = {k for e in self.entries for k in e.keys}
        self.checked = self._check(self.file, kept + new)
        self.entries = kept + new
        names = [(k, d) for e in new for k, d in zip(e.keys, e.names)]
        return Declared(tuple(d for k, d in names if k not in old),
                        tuple(d for k, d in names if k in old))

    def load(self, path: str | os.PathLike) -> list[str]:
        """Load ``path`` in place of the loaded file. The typed declarations that the check's
        errors are in are dropped, until the rest check with it, and their names returned. A
        file that fails is remembered: :check tries it again."""
        try:
            load_program(path)  # the file's own errors, under the name the user gave
        except ErrorList:
            if self.file is None:
                self.failed = path
            raise
        self.failed = None
        file = Path(path).resolve()
        try:
            self.checked = self._check(file, self.entries)
            dropped: list[str] = []
        except ErrorList as first:
            kept, dropped = list(self.entries), []
            errors: ErrorList | None = first
            while errors is not None:  # drop the entries the errors are in, until it checks
                bad = {err.span.file for err in errors.errors if err.span is not None}
                going = [e for e in kept if e.label in bad] or kept  # (none named: all go)
                dropped += [n for e in going for n in e.names]
                kept = [e for e in kept if e not in going]
                try:
                    self.checked = self._check(file, kept)
                    errors = None
                except ErrorList as e:
                    errors = e
            self.entries = kept
        self.file = file
        return dropped

    def check(self) -> CheckedProgram:
        """Check it all again (the file is read anew; one that failed to load is tried again)."""
        if self.file is None and self.failed is not None:
            self.load(self.failed)
            return self.checked
        self.checked = self._check(self.file, self.entries)
        return self.checked

    def with_action(self, action: str, label: str, line: str, column: int, name: str
                    ) -> CheckedProgram:
        """The session plus program ``name`` running ``action`` once; ``action`` was typed at
        ``column`` (1-based) of input ``line``, where errors point."""
        _check_action_text(action, label, line, column)
        tail = _ACTION_TAIL
        # each copy of the action ends its line, so that a comment typed after it ends there
        extra = f"{_ACTION_HEAD % name}\n{action}\n{tail}{action}\n{_ACTION_END}"

        def place(err: CblError, local_line: int) -> CblError | None:
            err = _without_name(err, name)
            col = err.span.column if err.span else 1
            if local_line == 2 or (local_line == 3 and col > len(tail)):
                col -= len(tail) if local_line == 3 else 0
                # (the '}' that could come next is the wrapper's, not the user's to type)
                message = err.message.replace(" or '}'", "").replace(", '}'", "")
                return _moved(err, Span(label, 1, col + column - 1), line, message)
            if local_line > 2:  # past the action: it is incomplete (the wrapper's brace came next)
                message = err.message.replace("unexpected '}'", "the action ends too soon", 1)
                end = len(_code_of(action)) + 1
                return _moved(err, Span(label, 1, end + column - 1), line, message)
            return _moved(err, Span(label, 1, column), line)

        return self._check(self.file, self.entries, extra, place)

    # --- internals ----------------------------------------------------------------------------

    def _check(self, file: Path | None, entries: Sequence[Entry], extra: str = "",
               place_extra: Callable[[CblError, int], CblError | None] | None = None
               ) -> CheckedProgram:
        lines: list[str] = []
        if file is not None:
            lines.append(f'import "{_quoted(file.name)}"')
        starts: list[tuple[int, Entry]] = []
        for e in entries:
            starts.append((len(lines) + 1, e))
            lines.extend(e.text.split("\n"))
        extra_start = len(lines) + 1
        if extra:
            lines.extend(extra.split("\n"))
        base = file.parent if file is not None else self.base_dir
        try:
            return check_text("\n".join(lines) + "\n", ROOT, base)
        except ErrorList as errors:
            mapper = _Mapper(starts, extra_start, place_extra)
            raise ErrorList(_dedupe(mapper.map(e) for e in errors.errors)) from None


class _Mapper:
    """Moves errors in the composed text back to the inputs they came from."""

    def __init__(self, starts: list[tuple[int, Entry]], extra_start: int,
                 place_extra: Callable[[CblError, int], CblError | None] | None):
        self.starts, self.extra_start, self.place_extra = starts, extra_start, place_extra

    def map(self, err: CblError) -> CblError | None:
        err = _moved(err, err.span, err.source, _AT.sub(self._at, err.message))
        span = err.span
        if span is None or span.file != ROOT:
            return err
        if span.line >= self.extra_start and self.place_extra is not None:
            return self.place_extra(err, span.line - self.extra_start + 1)
        found = self._entry(span.line)
        if found is None:  # the import line: the file itself is at fault (gone, unreadable)
            return _moved(err, None, None)
        start, e = found
        line = span.line - start + e.first_line
        end = span.end_line - start + e.first_line if span.end_line else 0
        return _moved(err, Span(e.label, line, span.column, end, span.end_column), e.source)

    def _entry(self, line: int) -> tuple[int, Entry] | None:
        for start, e in self.starts:
            if start <= line < start + e.n_lines:
                return start, e
        return None

    def _at(self, m: re.Match[str]) -> str:
        found = self._entry(int(m.group(1)))
        if found is None:
            return "this session"
        start, e = found
        return f"{e.label}:{int(m.group(1)) - start + e.first_line}:{m.group(2)}"


def _entries(decls: Sequence[ast.Decl], text: str, label: str) -> list[Entry]:
    """The declarations of one input, grouped where they share a line."""
    lines = text.split("\n")
    groups: list[list[ast.Decl]] = []
    for d in sorted(decls, key=lambda d: (d.span.line, d.span.column)):
        if groups and d.span.line <= _end_line(groups[-1][-1]):
            groups[-1].append(d)
        else:
            groups.append([d])
    out = []
    for g in groups:
        first, last = g[0].span.line, max(_end_line(d) for d in g)
        out.append(Entry(tuple(_key(d) for d in g), tuple(_name(d) for d in g),
                         "\n".join(lines[first - 1:last]), label, text, first))
    return out


def _without(entry: Entry, keys: set[str]) -> Entry | None:
    """``entry`` without its declarations of ``keys`` (their text blanked, so that the lines
    and columns of the others stay where they were typed); None when nothing is left."""
    if not keys & set(entry.keys):
        return entry
    lines = entry.text.split("\n")
    for d in parse(entry.text, entry.label).decls:
        if _key(d) not in keys:
            continue
        sp = d.span
        for n in range(sp.line, max(sp.end_line, sp.line) + 1):
            line = lines[n - 1]
            lo = sp.column - 1 if n == sp.line else 0
            hi = sp.end_column - 1 if n == sp.end_line else len(line)
            lines[n - 1] = line[:lo] + " " * (hi - lo) + line[hi:]
    rest = [(k, name) for k, name in zip(entry.keys, entry.names) if k not in keys]
    if not rest:
        return None
    return replace(entry, keys=tuple(k for k, _ in rest), names=tuple(n for _, n in rest),
                   text="\n".join(lines))


def _end_line(d: ast.Decl) -> int:
    return max(d.span.end_line, d.span.line)


def _key(d: ast.Decl) -> str:
    if isinstance(d, ast.RobotDecl):
        return "robot"
    if isinstance(d, ast.ImportDecl):
        return f"import {d.path.value}"
    return d.name.text  # type: ignore[attr-defined]


def _name(d: ast.Decl) -> str:
    if isinstance(d, ast.ImportDecl):
        return f"import {d.path.value}"
    kind = {ast.RobotDecl: "robot", ast.PotentialDecl: "potential",
            ast.ProgramDecl: "program"}.get(type(d), "experiment")
    return f"{kind} {d.name.text}"  # type: ignore[union-attr]


def _without_name(err: CblError, name: str) -> CblError:
    """``err`` without the one-action program's own name among the names it lists."""
    message = re.sub(rf"(, )?\b{re.escape(name)}\b(, )?", lambda m: ", " if m.group(1) and m.group(2)
                     else "", err.message)
    return err if message == err.message else _moved(err, err.span, err.source, message)


def _code_of(action: str) -> str:
    """The action as typed without a trailing comment or blanks."""
    code = ""
    for kind, text in tokens(action):
        if kind == COMMENT:
            break
        code += text
    return code.rstrip()


def _check_action_text(action: str, label: str, line: str, column: int) -> None:
    """What would break out of the one-action program: braces and unbalanced brackets."""
    col = column
    for kind, text in tokens(action):
        if kind == PUNCT and text in "{}":
            raise ErrorList([CblSyntaxError(
                "an action has no braces: write it as in `actions`, e.g. reach(x_sat, arm_left)",
                Span(label, 1, col), line)])
        col += len(text)
    if not action.strip():
        raise ErrorList([CblSyntaxError("name a program or an action to run", Span(label, 1, column), line)])
    if bracket_depth(action) != 0 or any(c in action for c in "\n"):
        raise ErrorList([CblSyntaxError(
            f"unbalanced brackets in the action ({OPENERS} and {CLOSERS} must pair)",
            Span(label, 1, column + len(action.rstrip())), line)])
    head = "program _one { actions { "
    try:  # two actions side by side are an actions list, not one action
        (decl,) = parse(f"{head}{action}\n}}}}", label).decls
    except (CblError, ValueError):
        return  # (its own errors come from the check, pointed into the line)
    parts = getattr(decl, "actions", ())
    if len(parts) > 1:
        second = parts[1].span.column - len(head) + column - 1
        raise ErrorList([CblSyntaxError(
            f":run runs one action, and this is {len(parts)} (compose them with <|, or :run each)",
            Span(label, 1, second), line)])


def _moved(err: CblError, span: Span | None, source: str | None, message: str | None = None
           ) -> CblError:
    """A copy of ``err`` elsewhere (errors are exceptions: rebuilt rather than changed)."""
    return type(err)(err.message if message is None else message, span, source)


def _dedupe(errors) -> list[CblError]:
    """The one-action program states the action twice; its errors then show twice."""
    seen, out = set(), []
    for e in errors:
        if e is None:
            continue
        key = (e.message, str(e.span))
        if key not in seen:
            seen.add(key)
            out.append(e)
    return out


def _quoted(name: str) -> str:
    return name.replace("\\", "\\\\").replace('"', '\\"')
