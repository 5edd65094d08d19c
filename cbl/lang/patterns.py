"""``state (...)`` items and the patterns over them (s.5, s.7.5)."""

from __future__ import annotations

from cbl.errors import did_you_mean
from cbl.lang import ast
from cbl.lang.checked import (ANY, PREDICATE_VALUES, ActionDef, ControllerAction, PatternDef,
                              ProgramAction, StateItem)
from cbl.lang.problems import Problems, words
from cbl.lang.scope import Scope


def state_items(names: tuple[ast.Name, ...], actions: tuple[ActionDef, ...],
                aliases: dict[str, object], scope: Scope, problems: Problems,
                written: set[str] = frozenset()) -> tuple[StateItem, ...]:
    """Each name is an ``as`` name, a listed program, a potential occurring in a listed
    action, or a discrete feature of the robot. ``written``: names written in the actions,
    including those of actions that did not check (their errors are said there)."""
    potentials = {p.potential for a in actions if isinstance(a, ControllerAction)
                  for p in a.primitives}
    programs = {a.program for a in actions if isinstance(a, ProgramAction)}
    features = scope.discrete_features()
    items: list[StateItem] = []
    seen: set[str] = set()
    for n in names:
        text = n.text
        if text in seen:
            problems.add(f"'{text}' is twice in the state", n.span)
        seen.add(text)
        item = _item(n, potentials, programs, aliases, features, scope,
                     problems if text not in written else Problems())
        # Keep the position even when it is wrong, so patterns still line up.
        items.append(item or StateItem("potential", text))
    return tuple(items)


def _item(n: ast.Name, potentials, programs, aliases, features, scope: Scope,
          problems: Problems) -> StateItem | None:
    text = n.text
    if text in aliases:
        return StateItem("alias", text)
    if text in programs:
        return StateItem("program", text)
    if text in potentials:
        return StateItem("potential", text)
    if text in features:
        return StateItem("feature", text, features[text])
    if text in scope.potentials or text in scope.programs:
        problems.add(f"state item '{text}' does not occur in actions", n.span)
    elif scope.robot_unknown:  # a feature of the robot, perhaps: its values are not known
        return StateItem("unknown", text, ())
    elif scope.robot and text in scope.robot.features:
        problems.add(f"'{text}' is a continuous feature; state takes discrete features "
                     f"({words(sorted(features))})", n.span)
    else:
        known = sorted({*aliases, *programs, *potentials, *features})
        extra = "" if scope.robot else " (no robot is declared, so there are no features)"
        problems.add(f"unknown state item '{text}'{did_you_mean(text, known)}{extra}", n.span)
    return None


def check_pattern(p: ast.Pattern, items: tuple[StateItem, ...], program: str,
                  problems: Problems) -> PatternDef:
    symbols = tuple(s.text for s in p.symbols)
    if len(symbols) != len(items):
        if not items:
            problems.add(f"pattern has {len(symbols)} positions but program '{program}' "
                         f"declares no state", p.span)
        else:
            problems.add(f"pattern has {len(symbols)} positions; the state "
                         f"({', '.join(i.name for i in items)}) has {len(items)}", p.span)
        return PatternDef(symbols, p.span)
    for sym, item in zip(p.symbols, items):
        if item.kind == "unknown":
            continue
        allowed = (*item.values, ANY)
        if sym.text not in allowed:
            what = "a predicate" if item.kind != "feature" else f"feature {item.name}"
            problems.add(f"'{sym.text}' cannot stand for {what}: position '{item.name}' takes "
                         f"{words(allowed)}", sym.span)
    return PatternDef(symbols, p.span)


__all__ = ["state_items", "check_pattern", "PREDICATE_VALUES"]
