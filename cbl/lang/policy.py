"""Matching a policy rule's action to a listed action (s.5): written out in full, or by a name
that denotes exactly one listed action (a program, an ``as`` name, or the potential of a
listed single-primitive action)."""

from __future__ import annotations

from cbl.errors import did_you_mean
from cbl.lang import ast
from cbl.lang.actions import compose_ref_error
from cbl.lang.fmt import format_action
from cbl.lang.problems import Problems, words
from cbl.lang.scope import Scope

CallKey = tuple[str, tuple[str, ...]]


def call_key(c: ast.Call) -> CallKey:
    return (c.potential.text, tuple(a.text for a in c.args))


def written_key(a: ast.Action) -> tuple:
    """An action's identity as written: potentials and argument names, in priority order."""
    if isinstance(a, ast.Ref):
        return (("ref", a.name.text),)
    if isinstance(a, ast.Call):
        return (call_key(a),)
    return tuple(call_key(p) if isinstance(p, ast.Call) else ("ref", p.name.text)
                 for p in a.parts)


class ActionIndex:
    """The listed actions of one program, for finding a rule's action."""

    def __init__(self, listed: tuple[ast.Action, ...], aliases: dict[str, CallKey]):
        self.listed = listed
        self.aliases = aliases
        self.by_key: dict[tuple, int] = {}
        for i, a in enumerate(listed):
            self.by_key.setdefault(written_key(a), i)

    def find(self, action: ast.Action, scope: Scope, problems: Problems) -> int | None:
        if isinstance(action, ast.Ref):
            return self._by_name(action, scope, problems)
        if isinstance(action, ast.Compose):
            refs = [p for p in action.parts if isinstance(p, ast.Ref)]
            for r in refs:
                compose_ref_error(r, scope, problems)
            if refs:
                return None
        index = self.by_key.get(written_key(action))
        if index is None:
            written = format_action(action)
            problems.add(f"action '{written}' is not in actions{self._nearest(written)}", action.span)
            return None
        self._check_aliases(action, problems)
        return index

    def _nearest(self, written: str) -> str:
        """'; did you mean touch(f, hand)?' for a rule's action one slip away from a listed
        one (whole actions are long: near means closer than the names' 0.5), else the list."""
        import difflib

        listed = [format_action(a) for a in self.listed]
        close = difflib.get_close_matches(written, listed, n=2, cutoff=0.8)
        if close:
            return "; did you mean " + ", ".join(close) + "?"
        return "; listed: " + ", ".join(listed) if 0 < len(listed) <= 8 else ""

    def _check_aliases(self, action: ast.Action, problems: Problems) -> None:
        calls = [action] if isinstance(action, ast.Call) else [
            p for p in getattr(action, "parts", ()) if isinstance(p, ast.Call)]
        for c in calls:
            if c.alias and self.aliases.get(c.alias.text) != call_key(c):
                problems.add(f"'as {c.alias.text}' is not given to this controller in actions; "
                             f"'as' names are given in actions", c.alias.span)

    def _by_name(self, ref: ast.Ref, scope: Scope, problems: Problems) -> int | None:
        name = ref.name.text
        hits = [i for i, a in enumerate(self.listed) if self._denotes(a, name)]
        if len(hits) == 1:
            return hits[0]
        if hits:
            options = words([f"'{format_action(self.listed[i])}'" for i in hits])
            problems.add(f"'{name}' is ambiguous: it could be {options}; write the action in "
                         f"full or name it with 'as'", ref.span)
        elif name in scope.programs or name in scope.potentials or name in self.aliases:
            what = "program" if name in scope.programs else (
                "'as' name" if name in self.aliases else "potential")
            problems.add(f"{what} '{name}' does not denote a listed action (a single controller "
                         f"or a program in actions)", ref.span)
        else:
            known = sorted({n for a in self.listed for n in self._names(a)})
            problems.add(f"unknown action '{name}'{did_you_mean(name, known)}", ref.span)
        return None

    def _denotes(self, a: ast.Action, name: str) -> bool:
        if isinstance(a, ast.Ref):
            return a.name.text == name
        if isinstance(a, ast.Call):
            return a.potential.text == name or self.aliases.get(name) == call_key(a)
        return False

    def _names(self, a: ast.Action) -> list[str]:
        if isinstance(a, ast.Ref):
            return [a.name.text]
        if isinstance(a, ast.Call):
            return [a.potential.text, *(n for n, k in self.aliases.items() if k == call_key(a))]
        return []
