"""The running program as a text document in the recording: its state items, numbered actions
(the indices transitions and Q-values refer to), rules, rewards and goals, and those of every
program it runs as an action."""

from __future__ import annotations

from cbl.lang.checked import CheckedProgram, ProgramAction, ProgramDef


def programs_under(checked: CheckedProgram, name: str) -> list[str]:
    """``name`` and the programs it runs, directly or not, each once, outermost first."""
    order: list[str] = []
    todo = [name]
    while todo:
        n = todo.pop(0)
        if n in order or n not in checked.programs:
            continue
        order.append(n)
        todo += [a.program for a in checked.programs[n].actions if isinstance(a, ProgramAction)]
    return order


def describe(p: ProgramDef) -> str:
    lines = [f"program {p.name}", "  state (" + ", ".join(i.name for i in p.state) + ")",
             "  actions"]
    lines += [f"    {i}: {a.text}" for i, a in enumerate(p.actions)]
    if p.policy:
        lines.append("  policy")
        lines += [f"    {r.pattern.text} => {p.actions[r.action].text}" for r in p.policy]
    if p.learn:
        lines.append(f"  learn {p.learn.kind}(alpha = {p.learn.alpha}, gamma = {p.learn.gamma}, "
                     f"epsilon = {p.learn.epsilon})")
    lines += [f"  reward {r.value:g} at {r.pattern.text}" for r in p.rewards]
    lines += [f"  goal {g.text}" for g in p.goals]
    if p.limit:
        lines.append(f"  limit {p.limit}")
    if p.procedural:
        lines.append(f"  procedural {p.procedural.kind}(features = [{', '.join(p.procedural.features)}])")
    return "\n".join(lines)


def document(checked: CheckedProgram, name: str) -> str:
    return "\n\n".join(describe(checked.programs[n]) for n in programs_under(checked, name))
