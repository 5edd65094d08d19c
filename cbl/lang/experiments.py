"""``experiment`` declarations (s.6) -> :class:`ExperimentDef`."""

from __future__ import annotations

from cbl.errors import CblResourceError, did_you_mean
from cbl.lang import ast
from cbl.lang.checked import ExperimentDef, StageDef
from cbl.lang.problems import Problems
from cbl.lang.scope import Scope


def check_experiment(decl: ast.ExperimentDecl, scope: Scope,
                     problems: Problems) -> ExperimentDef:
    name = decl.name.text
    program = ""
    if decl.program is None:
        problems.add(f"experiment '{name}' names no program (write: program NAME)",
                     decl.name.span)
    elif decl.program.text not in scope.programs:
        known = list(scope.programs)
        problems.add(f"unknown program '{decl.program.text}'"
                     f"{did_you_mean(decl.program.text, known)}", decl.program.span)
    else:
        program = decl.program.text
    trials = _count(decl.trials, "trials", problems) if decl.trials else 1
    if not decl.stages:
        problems.add(f"experiment '{name}' has no stage (write: stage N episodes {{ ... }})",
                     decl.name.span)
    stages = tuple(_stage(s, scope, problems) for s in decl.stages)
    return ExperimentDef(name, program, trials, stages, decl.span)


def _stage(stage: ast.Stage, scope: Scope, problems: Problems) -> StageDef:
    episodes = _count(stage.episodes, "episodes", problems)
    robot = scope.robot
    scenes = _names(stage.scenes, "scene", list(robot.scenes) if robot else None, problems)
    only: list[str] = []
    if robot is None:
        only = [n.text for n in stage.only]
    else:
        known = {**{r: (r,) for r in robot.resources}, **robot.classes}
        for r in _names(stage.only, "resource or class", list(known), problems):
            only += [m for m in known[r] if m not in only]
    return StageDef(episodes, tuple(scenes), tuple(only), stage.span)


def _names(names: tuple[ast.Name, ...], what: str, known: list[str] | None,
           problems: Problems) -> list[str]:
    out: list[str] = []
    for n in names:
        if n.text in out:
            problems.add(f"{what} '{n.text}' is listed twice", n.span)
        elif known is not None and n.text not in known:
            problems.add(f"unknown {what} '{n.text}'{did_you_mean(n.text, known)}", n.span,
                         CblResourceError)
        else:
            out.append(n.text)
    return out


MAX_COUNT = 2**53  # the whole numbers a float holds exactly


def _count(n: ast.Number, what: str, problems: Problems) -> int:
    if n.value < 1 or not float(n.value).is_integer() or n.value > MAX_COUNT:
        problems.add(f"{what} is a positive whole number (at most 2^53)", n.span)
        return 1
    return int(n.value)
