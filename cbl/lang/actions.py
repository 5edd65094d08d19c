"""Actions (s.4): calls to primitives, compositions with ``<|`` (s.7.4) and programs used as
actions, resolved to :class:`ControllerAction` / :class:`ProgramAction`."""

from __future__ import annotations

from cbl.errors import did_you_mean
from cbl.lang import ast
from cbl.lang.checked import ActionDef, ControllerAction, PrimitiveDef, ProgramAction
from cbl.lang.problems import Problems
from cbl.lang.scope import Scope
from cbl.lang.slots import couple, resolve_slot

# A primitive's identity for matching and for `as` names: potential and written arguments.
PrimitiveKey = tuple[str, str, str]


def primitive_key(p: PrimitiveDef) -> PrimitiveKey:
    return (p.potential, p.sensor.written, p.effector.written)


def action_key(a: ActionDef) -> tuple:
    if isinstance(a, ProgramAction):
        return ("program", a.program)
    return tuple(primitive_key(p) for p in a.primitives)


def resolve_call(call: ast.Call, scope: Scope, problems: Problems) -> PrimitiveDef | None:
    name = call.potential.text
    pot = scope.potentials.get(name)
    if pot is None:
        if name in scope.programs:
            problems.add(f"'{name}' is a program; use it as an action by its name alone, "
                         f"without arguments", call.potential.span)
        else:
            problems.add(f"unknown potential '{name}'{did_you_mean(name, list(scope.potentials))}",
                         call.potential.span)
        return None
    if len(call.args) != 2:
        problems.add(f"{name} takes 2 arguments, a feedback signal and a motor resource, "
                     f"not {len(call.args)}", call.span)
        return None
    sensor = resolve_slot(call.args[0], "sensor", pot, scope, problems)
    effector = resolve_slot(call.args[1], "effector", pot, scope, problems)
    if sensor is None or effector is None:
        return None
    paired = couple(call, sensor, effector, scope.robot, problems)
    if paired is None:
        return None
    alias = call.alias.text if call.alias else None
    return PrimitiveDef(name, paired[0], paired[1], alias, call.span)


def resolve_action(action: ast.Action, scope: Scope, problems: Problems) -> ActionDef | None:
    """One item of ``actions``: a call, a composition, or a program's name."""
    if isinstance(action, ast.Call):
        prim = resolve_call(action, scope, problems)
        return ControllerAction((prim,), action.span) if prim else None
    if isinstance(action, ast.Ref):
        return _program_ref(action, scope, problems)
    return resolve_compose(action, scope, problems)


def resolve_compose(action: ast.Compose, scope: Scope, problems: Problems) -> ActionDef | None:
    prims: list[PrimitiveDef] = []
    seen: set[str] = set()
    ok = True
    for part in action.parts:
        if isinstance(part, ast.Ref):
            compose_ref_error(part, scope, problems)
            ok = False
            continue
        if part.potential.text in seen:
            problems.add(f"potential '{part.potential.text}' occurs twice in one composite",
                         part.potential.span)
            ok = False
        seen.add(part.potential.text)
        prim = resolve_call(part, scope, problems)
        if prim is None:
            ok = False
        else:
            prims.append(prim)
    return ControllerAction(tuple(prims), action.span) if ok else None


def compose_ref_error(part: ast.Ref, scope: Scope, problems: Problems) -> None:
    name = part.name.text
    if name in scope.programs:
        problems.add(f"'<|' joins controllers only; '{name}' is a program", part.span)
    elif name in scope.potentials:
        problems.add(f"inside '<|' write each controller as a call, e.g. {name}(SENSOR, "
                     f"EFFECTOR)", part.span)
    else:
        problems.add(f"'<|' joins controllers only, written as calls such as reach(x, arm); "
                     f"'{name}' is not one", part.span)


def _program_ref(ref: ast.Ref, scope: Scope, problems: Problems) -> ActionDef | None:
    name = ref.name.text
    if name in scope.programs:
        return ProgramAction(name, ref.span)
    if name in scope.potentials:
        pot = scope.potentials[name]
        problems.add(f"'{name}' is a potential; list it as a call such as {name}({pot.cit}, "
                     f"{pot.cot}), with no space before '('", ref.span)
    else:
        problems.add(f"unknown program '{name}'{did_you_mean(name, list(scope.programs))}",
                     ref.span)
    return None
