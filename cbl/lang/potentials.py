"""``potential NAME : CIT -> COT = KIND(ARGS)`` -> :class:`PotentialDef`.

Known kinds and their parameters live in :data:`KINDS`; the runtime implements each.
"""

from __future__ import annotations

from cbl.errors import did_you_mean
from cbl.lang import ast
from cbl.lang.checked import ParamValue, PotentialDef
from cbl.lang.problems import Problems, words
from cbl.lang.scope import Scope

REFERENCE_NAMES = ("center", "sampled")
# kind -> parameter -> what it takes (documented in docs/language.md)
KINDS: dict[str, dict[str, str]] = {
    "quadratic": {"reference": "a number, a vector [a, b, ...], center or sampled"},
}


def check_potential(decl: ast.PotentialDecl, scope: Scope, problems: Problems) -> PotentialDef:
    """Always returns a definition, so later uses of the name do not cascade into errors."""
    for t in (decl.cit, decl.cot):
        if t.text not in scope.types and not scope.robot_unknown:
            problems.add(f"unknown type '{t.text}'{did_you_mean(t.text, scope.types)}", t.span)
    kind = decl.kind.text
    params: dict[str, ParamValue] = {}
    if kind not in KINDS:
        problems.add(f"unknown potential kind '{kind}'{did_you_mean(kind, list(KINDS))}",
                     decl.kind.span)
    else:
        params = _params(decl, KINDS[kind], scope, problems)
    return PotentialDef(decl.name.text, decl.cit.text, decl.cot.text, kind, params, decl.span)


def _params(decl: ast.PotentialDecl, known: dict[str, str], scope: Scope,
            problems: Problems) -> dict[str, ParamValue]:
    out: dict[str, ParamValue] = {}
    for arg in decl.args:
        key = arg.name.text
        if key not in known:
            problems.add(f"{decl.kind.text}() takes {words(list(known))}, not '{key}'",
                         arg.name.span)
        elif key in out:
            problems.add(f"'{key}' is given twice", arg.name.span)
        else:
            value = _reference(arg, decl, scope, problems)
            if value is not None:
                out[key] = value
    return out


def _reference(arg: ast.Arg, decl: ast.PotentialDecl, scope: Scope,
               problems: Problems) -> ParamValue | None:
    v = arg.value
    if isinstance(v, ast.Number):
        return v.value
    if isinstance(v, ast.Vector):
        dim = scope.type_dim(decl.cit.text)
        if dim is not None and len(v.items) != dim:
            problems.add(f"reference has {len(v.items)} components; type {decl.cit.text} has "
                         f"{dim}", v.span)
        if not v.items:
            problems.add("reference is an empty vector", v.span)
        return v.items
    if isinstance(v, ast.Name) and v.text in REFERENCE_NAMES:
        cit, cot = decl.cit.text, decl.cot.text
        if v.text == "sampled" and cit != cot:
            problems.add(f"reference = sampled draws configurations of the motor resource "
                         f"(type {cot}): the CIT must be {cot}, not {cit}", v.span)
        elif v.text != "sampled" and scope.robot is not None and cit in scope.robot.types:
            has = scope.robot.types[cit].references
            if v.text not in has:
                problems.add(f"type {cit} has no reference '{v.text}' on robot "
                             f"{scope.robot.name}" + (f" (its references: {', '.join(has)})"
                                                      if has else ""), v.span)
        return v.text
    shown = f"'{v.text}'" if isinstance(v, ast.Name) else "this"
    hint = did_you_mean(v.text, REFERENCE_NAMES) if isinstance(v, ast.Name) else ""
    problems.add(f"reference takes {KINDS['quadratic']['reference']}; not {shown}{hint}",
                 v.span)
    return None
