"""Files -> a checked program: follows imports (relative to each file, each file once, cycles
an error at the import), finds the one robot they name, and runs the checker.

Both entry points raise :class:`ErrorList` holding every error found, each with its span and
its file's text, so it renders with a caret.
"""

from __future__ import annotations

import os
import re
from dataclasses import replace
from pathlib import Path

from cbl.errors import CblError, CblResourceError, CblSyntaxError, CblTypeError, ErrorList, Span
from cbl.lang import ast
from cbl.lang.check import check_modules
from cbl.lang.checked import CheckedProgram
from cbl.lang.parse import Unchecked, parse
from cbl.robot import Robot, robot_by_name


def load_program(path: str | os.PathLike) -> CheckedProgram:
    """Load, import and check the program in ``path``."""
    loader = _Loader()
    display = os.fspath(path)
    p = Path(path)
    try:
        text = read_source(p, display)
    except OSError as e:
        raise ErrorList([CblSyntaxError(f"{display}: cannot read: {_why(e)}")]) from None
    loader.add(text, display, p.resolve().parent, p.resolve())
    return loader.finish(display)


def check_text(text: str, path: str = "<string>", base_dir: str | os.PathLike | None = None
               ) -> CheckedProgram:
    """Check program text (the REPL's door); imports are relative to ``base_dir`` (default:
    the current folder)."""
    loader = _Loader()
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    loader.add(text, path, base.resolve(), None)
    return loader.finish(path)


class _Loader:
    def __init__(self) -> None:
        self.modules: list[tuple[ast.Module, Path]] = []  # imports first, with their folders
        self.sources: dict[str, str] = {}
        self.errors: list[CblError] = []
        self.done: set[Path] = set()
        self.stack: list[Path] = []
        self.recovered = 0  # errors the checker may be run beside (the files' other errors)
        self.hidden: set[str] = set()  # names whose declarations did not parse
        self.unsure = False  # a robot or import line did not parse: the rest is not checked

    def add(self, text: str, display: str, folder: Path, real: Path | None) -> None:
        self.sources[display] = text
        try:
            module = parse(text, display)
        except Unchecked as e:  # what parsed is checked for the other errors
            self.errors += e.errors
            self.recovered += len(e.errors)
            module = e.module
            self.unsure = self.unsure or None in e.broken  # (a robot or import line, ...)
            self.hidden.update(n for n in e.broken if n is not None)
        except ErrorList as e:
            self.errors += e.errors
            return
        if real is not None:
            self.stack.append(real)
        for d in module.decls:
            if isinstance(d, ast.ImportDecl):
                self._import(d, display, folder)
        if real is not None:
            self.stack.pop()
            self.done.add(real)
        self.modules.append((module, folder))

    def _import(self, d: ast.ImportDecl, parent: str, folder: Path) -> None:
        target = (folder / d.path.value).resolve()
        display = _display(parent, d.path.value, target)
        if target in self.stack:
            chain = [_short(p) for p in self.stack[self.stack.index(target):]] + [_short(target)]
            self.errors.append(CblTypeError(f"import cycle: {' -> '.join(chain)}", d.path.span))
        elif target in self.done:
            return
        elif not target.is_file():
            self.errors.append(CblTypeError(f"cannot import \"{d.path.value}\": no such file "
                                            f"({target})", d.path.span))
        else:
            try:
                text = read_source(target, display)
            except OSError as e:
                self.errors.append(CblTypeError(f"cannot import \"{d.path.value}\": {_why(e)}",
                                                d.path.span))
                return
            except ErrorList as e:
                self.errors += e.errors
                return
            self.add(text, display, target.parent, target)

    def finish(self, root: str) -> CheckedProgram:
        if len(self.errors) == self.recovered and not self.unsure:  # every import was found
            # (a robot that cannot be had is one error; the rest is checked as if the files named
            # none: whatever does not depend on the robot's names is still reported)
            errors_before = len(self.errors)
            robot = self._robot()
            unknown = robot is None and len(self.errors) > errors_before
            checked, errors = check_modules([m for m, _ in self.modules], robot, root, unknown)
            seen = {e.span for e in self.errors}  # (a number the parser refused, then 0)
            # "unknown ... 'NAME'" of a declaration that did not parse is that one's consequence;
            # another error that quotes the name is not ("experiment 'q' has no stage")
            consequence = re.compile("unknown [^']*'(?:" + "|".join(map(re.escape, self.hidden))
                                     + ")'") if self.hidden else None
            self.errors += [e for e in errors if e.span not in seen
                            and not (consequence and consequence.search(e.message))]
        if self.errors:
            for e in self.errors:
                if e.source is None and e.span is not None:
                    e.source = self.sources.get(e.span.file)
            raise ErrorList(self.errors)
        return replace(checked, sources=tuple(self.sources.items()))

    def _robot(self) -> Robot | None:
        """The one robot the files name; the root's name wins when they disagree."""
        decls: list[tuple[ast.RobotDecl, Path]] = []
        for module, folder in self.modules:
            mine = [d for d in module.decls if isinstance(d, ast.RobotDecl)]
            for extra in mine[1:]:
                self.errors.append(CblTypeError("a file names its robot once", extra.span))
            decls += [(d, folder) for d in mine[:1]]
        if not decls:
            return None
        chosen, folder = decls[-1]  # the root is loaded last
        for d, _ in decls:
            if d.name.text != chosen.name.text:
                self.errors.append(CblResourceError(
                    f"robot '{d.name.text}' differs from robot '{chosen.name.text}' named at "
                    f"{chosen.span}; a program and its imports name one robot", d.name.span))
        try:
            return robot_by_name(chosen.name.text, near=folder)
        except CblResourceError as e:
            self.errors.append(CblResourceError(e.message, chosen.name.span))
            return None


def _display(parent: str, written: str, target: Path) -> str:
    if parent.startswith("<"):
        return os.fspath(target)
    return os.path.normpath(os.path.join(os.path.dirname(parent), written))


def _short(p: Path) -> str:
    return p.name


_LONE_CR = re.compile(r"\r(?!\n)")


def read_source(path: Path, display: str) -> str:
    """A program file's text (UTF-8; a byte-order mark is not text). A byte that is not UTF-8
    is an error at its line and column, shown as the replacement character."""
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        start = e.start
        line = raw.count(b"\n", 0, start) + 1
        line_start = raw.rfind(b"\n", 0, start) + 1
        shown = raw.decode("utf-8-sig", errors="replace")
        col = len(raw[line_start:start].decode("utf-8", errors="replace")) + 1
        raise ErrorList([CblSyntaxError(f"not UTF-8 text: byte 0x{raw[start]:02x} (a .cbl file is "
                                        "UTF-8)", Span(display, line, col), shown)]) from None
    # a lone CR (old Mac line ends) ends a line, as CRLF and LF do: else a comment would run on
    # to the end of the file, taking the code after it
    return _LONE_CR.sub("\n", text) if "\r" in text else text


def _why(e: OSError) -> str:
    return e.strerror or str(e)


__all__ = ["load_program", "check_text", "Span"]
