"""s.7.6: programs used as actions form no cycle (a program cannot run itself)."""

from __future__ import annotations

from cbl.lang import ast
from cbl.lang.problems import Problems


def check_cycles(programs: dict[str, ast.ProgramDecl], problems: Problems) -> None:
    """Depth-first search; each edge that closes a cycle is reported at the action that
    names the program, with the whole cycle spelled out."""
    state: dict[str, int] = {}  # 1: on the path, 2: done
    path: list[str] = []

    def visit(name: str) -> None:
        state[name] = 1
        path.append(name)
        for ref in _program_refs(programs[name], programs):
            target = ref.name.text
            if state.get(target) == 1:
                cycle = path[path.index(target):] + [target]
                problems.add(f"program '{target}' runs itself: {' -> '.join(cycle)}", ref.span)
            elif target not in state:
                visit(target)
        path.pop()
        state[name] = 2

    for name in programs:
        if name not in state:
            visit(name)


def _program_refs(decl: ast.ProgramDecl, programs) -> list[ast.Ref]:
    return [a for a in decl.actions if isinstance(a, ast.Ref) and a.name.text in programs]
