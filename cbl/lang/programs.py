"""One ``program`` declaration -> :class:`ProgramDef` (s.5, s.7.2-5, s.7.8)."""

from __future__ import annotations

from cbl.lang import ast
from cbl.lang.actions import resolve_action
from cbl.lang.checked import ActionDef, ProgramDef, RewardDef, RuleDef
from cbl.lang.experiments import MAX_COUNT
from cbl.lang.models import check_learn, check_procedural
from cbl.lang.patterns import check_pattern, state_items
from cbl.lang.policy import ActionIndex, CallKey, call_key, written_key
from cbl.lang.problems import Problems
from cbl.lang.scope import Scope
from cbl.lang.fmt import format_action


def check_program(decl: ast.ProgramDecl, scope: Scope, problems: Problems) -> ProgramDef:
    name = decl.name.text
    actions = _actions(decl, scope, problems)
    aliases = _aliases(decl, scope, problems)
    items = state_items(decl.state, actions, aliases, scope, problems, _written(decl))
    index = ActionIndex(decl.actions, aliases)
    policy = None
    if decl.policy is not None:
        policy = tuple(_rule(r, items, index, name, scope, problems) for r in decl.policy)
        policy = tuple(r for r in policy if r is not None)
    rewards = tuple(RewardDef(r.value.value, check_pattern(r.pattern, items, name, problems),
                              r.span) for r in decl.rewards)
    goals = tuple(check_pattern(g, items, name, problems) for g in decl.goals)
    learn = check_learn(decl.learn, problems) if decl.learn else None
    procedural = check_procedural(decl.procedural, scope, problems) if decl.procedural else None
    if decl.policy is None and decl.learn is None:
        problems.add(f"program '{name}' needs a 'policy' or a 'learn' clause", decl.name.span)
    if decl.learn is not None and not decl.actions:
        problems.add(f"program '{name}' learns, but its 'actions' list none to choose from",
                     decl.name.span)
    return ProgramDef(name, actions, items, policy, learn, rewards, goals,
                      _limit(decl.limit, problems), procedural, decl.span)


def _written(decl: ast.ProgramDecl) -> set[str]:
    """The potentials and names written in ``actions``, whether or not they resolved (an
    action with a bad argument is reported once, not again as a state item it lacks)."""
    out: set[str] = set()
    for a in decl.actions:
        for c in (a.parts if isinstance(a, ast.Compose) else (a,)):
            out.add(c.potential.text if isinstance(c, ast.Call) else c.name.text)
    return out


def _actions(decl: ast.ProgramDecl, scope: Scope, problems: Problems) -> tuple[ActionDef, ...]:
    out: list[ActionDef] = []
    seen: dict[tuple, int] = {}
    for a in decl.actions:
        key = written_key(a)
        if key in seen:
            problems.add(f"action '{format_action(a)}' is listed twice", a.span)
        seen.setdefault(key, len(out))
        resolved = resolve_action(a, scope, problems)
        if resolved is not None:
            out.append(resolved)
    return tuple(out)


def _aliases(decl: ast.ProgramDecl, scope: Scope, problems: Problems) -> dict[str, CallKey]:
    """``as`` names of this program -> the controller each names."""
    out: dict[str, CallKey] = {}
    taken = {**{n: "a potential" for n in scope.potentials},
             **{n: "a program" for n in scope.programs}}
    if scope.robot:
        taken.update({n: f"a feature of robot {scope.robot.name}" for n in scope.robot.features})
    for a in decl.actions:
        parts = a.parts if isinstance(a, ast.Compose) else (a,)
        for c in parts:
            if not isinstance(c, ast.Call) or c.alias is None:
                continue
            alias = c.alias.text
            if alias in taken:
                problems.add(f"'as {alias}': '{alias}' is already {taken[alias]}", c.alias.span)
            elif alias in out and out[alias] != call_key(c):
                problems.add(f"'as {alias}' already names another controller in this program",
                             c.alias.span)
            else:
                out[alias] = call_key(c)
    return out


def _rule(r: ast.Rule, items, index: ActionIndex, program: str, scope: Scope,
          problems: Problems) -> RuleDef | None:
    pattern = check_pattern(r.pattern, items, program, problems)
    action = index.find(r.action, scope, problems)
    return None if action is None else RuleDef(pattern, action, r.span)


def _limit(limit: ast.Number | None, problems: Problems) -> int | None:
    if limit is None:
        return None
    if limit.value < 1 or not float(limit.value).is_integer() or limit.value > MAX_COUNT:
        problems.add("limit is a positive whole number of action executions (at most 2^53)",
                     limit.span)
        return None
    return int(limit.value)
