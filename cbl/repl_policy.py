"""``:policy``: a program's rules, goals and budget, and what its learner has learned so far."""

from __future__ import annotations

from typing import Any

from cbl.lang.checked import ProgramDef
from cbl.repl_printer import state_text


def policy_lines(program: ProgramDef, learner: Any = None) -> list[str]:
    """The program's policy as text; ``learner`` (a :class:`cbl.learn.learner.Learner`) adds the
    greedy action of every state its Q-table has seen and its procedural trees."""
    actions = [a.text for a in program.actions]
    out = [f"program {program.name}: state ({', '.join(i.name for i in program.state)})"]
    if program.policy:
        out.append("policy (first match wins):")
        out += [f"  {r.pattern.text} => {actions[r.action]}" for r in program.policy]
    for r in program.rewards:
        out.append(f"reward {r.value:g} at {r.pattern.text}")
    out += [f"goal {g.text}" for g in program.goals]
    if program.limit is not None:
        out.append(f"limit {program.limit}")
    if program.learn is not None:
        ln = program.learn
        out.append(f"learns by {ln.kind}(alpha = {ln.alpha:g}, gamma = {ln.gamma:g}, "
                   f"epsilon = {ln.epsilon:g})" + (", starting from the rules above"
                                                   if program.policy else ""))
        out += _table_lines(learner, actions)
    if program.procedural is not None:
        proc = program.procedural
        params = "".join(f", {k} = {_param(v)}" for k, v in proc.params.items())
        out.append(f"procedural {proc.kind}(features = [{', '.join(proc.features)}]{params})")
        out += _tree_lines(learner)
    return out


def _param(v: Any) -> str:
    """A parameter's value as the program writes it (numbers as %g, lists in brackets)."""
    if isinstance(v, tuple):
        return "[" + ", ".join(_param(x) for x in v) + "]"
    return f"{v:g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def _table_lines(learner: Any, actions: list[str]) -> list[str]:
    table = getattr(learner, "table", None)
    states = table.states() if table is not None else []
    if not states:
        return ["  nothing learned yet: :run it to learn"]
    out = [f"  learned, {len(states)} state(s) seen (greedy action, Q):"]
    for s in states:
        best = table.greedy(s)
        out.append(f"  {state_text(s)} => {actions[best]}  ({table.value(s, best):.3f})")
    known = sorted(getattr(table, "known", ()))
    out.append("  transitions known (its bindings judged and cycled through): "
               + (", ".join(actions[i] for i in known) if known else
                  "none yet (an action is known once it has run with a single compatible binding)"))
    return out


def _tree_lines(learner: Any) -> list[str]:
    proc = getattr(learner, "procedural", None)
    models = list(getattr(proc, "models", {}) or {})
    if not models:
        return ["  no bindings learned yet"]
    return ["  " + line for k in models for line in proc.describe(k).splitlines()]
