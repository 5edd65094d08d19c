"""The static checker (LANGUAGE.md s.7): one pass over a whole program, a file and its
imports, before anything runs. Every rule adds its errors to one list; a clean program comes
out as a :class:`CheckedProgram` of plain resolved values.

The rules live beside this file: potentials.py (kinds, parameters), slots.py (CIT/COT,
coupling), actions.py (calls, ``<|``), policy.py (rule actions), patterns.py (state, patterns),
models.py (learn, procedural), cycles.py, experiments.py.
"""

from __future__ import annotations

from typing import Sequence

from cbl.errors import CblError
from cbl.lang import ast
from cbl.lang.checked import CheckedProgram, ExperimentDef, PotentialDef, ProgramDef
from cbl.lang.cycles import check_cycles
from cbl.lang.experiments import check_experiment
from cbl.lang.potentials import check_potential
from cbl.lang.problems import Problems
from cbl.lang.programs import check_program
from cbl.lang.scope import Scope
from cbl.robot import Robot


def check_modules(modules: Sequence[ast.Module], robot: Robot | None, path: str,
                  robot_unknown: bool = False) -> tuple[CheckedProgram, list[CblError]]:
    """Check ``modules`` (imports first, the root last) as one program. The result is only
    meaningful when the error list is empty. ``robot_unknown``: the files name a robot that
    could not be had; what does not depend on its names is checked all the same."""
    problems = Problems()
    scope = Scope(robot, robot_unknown=robot_unknown)
    decls = [d for m in modules for d in m.decls]
    _declare(decls, scope, problems)
    programs: dict[str, ProgramDef] = {}
    for d in scope.programs.values():
        programs[d.name.text] = check_program(d, scope, problems)
    check_cycles(scope.programs, problems)
    experiments: dict[str, ExperimentDef] = {}
    for d in decls:
        if isinstance(d, ast.ExperimentDecl):
            if d.name.text in experiments:
                _duplicate("experiment", d.name, experiments[d.name.text].span, problems)
            else:
                experiments[d.name.text] = check_experiment(d, scope, problems)
    checked = CheckedProgram(path, robot, dict(scope.potentials), programs, experiments)
    return checked, problems.errors


def _declare(decls: list[ast.Decl], scope: Scope, problems: Problems) -> None:
    """Potentials and programs are global across the imported files; each name once."""
    features = set(scope.robot.features) if scope.robot else set()
    potentials: dict[str, PotentialDef] = {}
    for d in decls:
        if not isinstance(d, ast.PotentialDecl):
            continue
        if d.name.text in potentials:
            _duplicate("potential", d.name, potentials[d.name.text].span, problems)
            continue
        if d.name.text in features:
            problems.add(f"'{d.name.text}' is a feature of robot {scope.robot.name}; "  # type: ignore[union-attr]
                         f"name the potential otherwise", d.name.span)
        potentials[d.name.text] = check_potential(d, scope, problems)
    scope.potentials.update(potentials)
    for d in decls:
        if not isinstance(d, ast.ProgramDecl):
            continue
        name = d.name.text
        if name in scope.programs:
            _duplicate("program", d.name, scope.programs[name].span, problems)
        elif name in potentials:
            problems.add(f"'{name}' is already a potential (declared at "
                         f"{potentials[name].span})", d.name.span)
        else:
            if name in features:
                problems.add(f"'{name}' is a feature of robot {scope.robot.name}; "  # type: ignore[union-attr]
                             f"name the program otherwise", d.name.span)
            scope.programs[name] = d


def _duplicate(what: str, name: ast.Name, first, problems: Problems) -> None:
    problems.add(f"{what} '{name.text}' is already declared (at {first})", name.span)
