"""``learn KIND(...)`` and ``procedural KIND(...)``: the known learners and procedural models
with their parameters (s.5; docs/language.md lists them)."""

from __future__ import annotations

from cbl.errors import did_you_mean
from cbl.lang import ast
from cbl.lang.checked import LearnDef, ParamValue, ProceduralDef
from cbl.lang.problems import Problems, words
from cbl.lang.scope import Scope

LEARNERS = {"qlearning": ("alpha", "gamma", "epsilon")}
PROCEDURAL = {"tree": ("features", "max_depth", "min_samples_leaf", "ccp_alpha")}
FRACTIONS = frozenset({"ccp_alpha"})  # numbers >= 0; the other parameters are whole numbers >= 1


def check_learn(spec: ast.ModelSpec, problems: Problems) -> LearnDef | None:
    kind = spec.kind.text
    if kind not in LEARNERS:
        problems.add(f"unknown learner '{kind}'{did_you_mean(kind, list(LEARNERS))}",
                     spec.kind.span)
        return None
    values: dict[str, float] = {}
    for arg in _args(spec, LEARNERS[kind], problems):
        v = arg.value
        if not isinstance(v, ast.Number) or not 0.0 <= v.value <= 1.0:
            problems.add(f"{arg.name.text} is a number from 0 to 1", v.span)
        else:
            values[arg.name.text] = v.value
    return LearnDef(kind, span=spec.span, **values)


def check_procedural(spec: ast.ModelSpec, scope: Scope, problems: Problems
                     ) -> ProceduralDef | None:
    kind = spec.kind.text
    if kind not in PROCEDURAL:
        problems.add(f"unknown procedural model '{kind}'{did_you_mean(kind, list(PROCEDURAL))}",
                     spec.kind.span)
        return None
    features: tuple[str, ...] = ()
    params: dict[str, ParamValue] = {}
    for arg in _args(spec, PROCEDURAL[kind], problems):
        if arg.name.text == "features":
            features = _features(arg, scope, problems)
        elif arg.name.text in FRACTIONS:
            if isinstance(arg.value, ast.Number) and arg.value.value >= 0:
                params[arg.name.text] = float(arg.value.value)
            else:
                problems.add(f"{arg.name.text} is a number >= 0", arg.value.span)
        elif _positive_int(arg.value):
            params[arg.name.text] = int(arg.value.value)  # type: ignore[union-attr]
        else:
            problems.add(f"{arg.name.text} is a positive whole number", arg.value.span)
    if not any(a.name.text == "features" for a in spec.args):
        problems.add(f"{kind}() needs features = [...], the context features it learns from",
                     spec.span)
    return ProceduralDef(kind, features, params, spec.span)


def _features(arg: ast.Arg, scope: Scope, problems: Problems) -> tuple[str, ...]:
    v = arg.value
    if not isinstance(v, ast.NameList) or not v.items:
        problems.add("features is a list of feature names, such as [position, volume]", v.span)
        return ()
    out: list[str] = []
    for n in v.items:
        if n.text in out:
            problems.add(f"feature '{n.text}' is listed twice", n.span)
        elif scope.robot is not None and n.text not in scope.robot.features:
            problems.add(f"unknown feature '{n.text}'"
                         f"{did_you_mean(n.text, list(scope.robot.features))}", n.span)
        else:
            out.append(n.text)
    return tuple(out)


def _args(spec: ast.ModelSpec, known: tuple[str, ...], problems: Problems) -> list[ast.Arg]:
    """The arguments that are known and given once."""
    out: list[ast.Arg] = []
    for arg in spec.args:
        if arg.name.text not in known:
            problems.add(f"{spec.kind.text}() takes {words(known)}, not '{arg.name.text}'",
                         arg.name.span)
        elif any(a.name.text == arg.name.text for a in out):
            problems.add(f"'{arg.name.text}' is given twice", arg.name.span)
        else:
            out.append(arg)
    return out


def _positive_int(v: ast.Value) -> bool:
    return isinstance(v, ast.Number) and v.value >= 1 and float(v.value).is_integer()
