"""What the REPL can complete: commands, and the names the loaded robot and program declare.

Plain functions of the text before the cursor and the session's checked program, so they are
tested without a terminal; :mod:`cbl.repl_prompt` hands them to prompt_toolkit.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

from cbl.lang.checked import CheckedProgram
from cbl.lang.grammar import KEYWORDS

_WORD = re.compile(r"[A-Za-z0-9_]*$")
_COMMAND = re.compile(r"^\s*(:[A-Za-z_]*)$")
_ARGUMENT = re.compile(r"^\s*(:[A-Za-z_]+)\s+(.*)$")
_CALL = re.compile(r"(?<![A-Za-z0-9_])([A-Za-z_][A-Za-z0-9_]*)\(\s*([A-Za-z0-9_]+\s*,\s*)?([A-Za-z0-9_]*)$")
PATH_EXTENSIONS = {":load": (".cbl",), ":record": (".rrd",)}
POLICY_VERBS = {"save": "save what a program learned to a policy file",
                "load": "go on from a policy file"}


@dataclass(frozen=True)
class Completion:
    text: str  # replaces the last ``length`` characters before the cursor
    length: int
    meta: str = ""


def names(checked: CheckedProgram) -> dict[str, str]:
    """Every name the session knows -> what it is (``sensor x``, ``potential x -> theta``...)."""
    out: dict[str, str] = {}
    robot = checked.robot
    if robot is not None:
        out.update({n: "type" for n in robot.types})
        out.update({n: f"sensor {s.type}" for n, s in robot.sensors.items()})
        out.update({n: f"effector {e.type}" for n, e in robot.effectors.items()})
        out.update({n: "class {" + ", ".join(m) + "}" for n, m in robot.classes.items()})
        out.update({n: f"feature ({f.kind})" for n, f in robot.features.items()})
        out.update({n: "scene" for n in robot.scenes})
    out.update({n: f"potential {p.cit} -> {p.cot}" for n, p in checked.potentials.items()})
    out.update({n: "program" for n in checked.programs})
    out.update({n: "experiment" for n in checked.experiments})
    return out


def slot_names(checked: CheckedProgram, potential: str, position: int,
               sensor: str | None = None) -> dict[str, str]:
    """What may stand in argument ``position`` of ``potential(s, e)`` (LANGUAGE.md s.7.3): the
    type itself (an open slot), the sensors (0) or effectors (1) of its input or output type,
    and the classes of those. ``sensor``: the first argument as written, when the second is
    completed: a sensor coupled to an effector goes with that one only (s.7.7)."""
    robot, pot = checked.robot, checked.potentials[potential]
    if robot is None:
        return {}
    type_, kind = (pot.cit, "sensor") if position == 0 else (pot.cot, "effector")
    pool = robot.sensors if position == 0 else robot.effectors
    # the sensors the first argument may be: a sensor, the sensors of a type, a class's
    sensors = ([sensor] if sensor in robot.sensors else robot.sensors_of(sensor)
               if sensor in robot.types else list(robot.classes.get(sensor or "", ())))
    owners = {robot.sensors[x].coupled for x in sensors if x in robot.sensors}

    def pairs(effector: str) -> bool:
        return position == 0 or not owners or None in owners or effector in owners

    out = {type_: "type"} if type_ in robot.types else {}
    out.update({n: f"{kind} {type_}" for n, r in pool.items() if r.type == type_ and pairs(n)})
    out.update({n: "class {" + ", ".join(m) + "}" for n, m in robot.classes.items()
                if m and all(x in pool and pool[x].type == type_ for x in m)
                and any(pairs(x) for x in m)})
    return out


def lexer_kinds(checked: CheckedProgram) -> dict[str, str]:
    """Names -> the highlighting kind of :func:`cbl.repl_lexer.tokens`."""
    return {n: meta.split()[0] if meta.split()[0] in ("potential", "program") else "resource"
            for n, meta in names(checked).items()}


def complete(before: str, checked: CheckedProgram, commands: Mapping[str, str],
             cwd: str | os.PathLike | None = None) -> list[Completion]:
    """Completions of the text before the cursor."""
    m = _COMMAND.match(before)
    if m:
        typed = m.group(1)
        return [Completion(c, len(typed), doc) for c, doc in commands.items() if c.startswith(typed)]
    m = _ARGUMENT.match(before)
    if m and m.group(1) == ":policy":
        found = _policy_file(m.group(2), checked, cwd)
        if found is not None:
            return found
    if m and m.group(1) in PATH_EXTENSIONS:
        return _paths(m.group(2), PATH_EXTENSIONS[m.group(1)], cwd)
    word = _WORD.search(before).group()  # type: ignore[union-attr]
    if m and m.group(1) == ":help":
        return [Completion(c[1:], len(word), d) for c, d in commands.items() if c[1:].startswith(word)]
    call = _CALL.search(before)
    if call and call.group(1) in checked.potentials and checked.robot is not None and \
            (word or (m and m.group(1) == ":run")):
        first = call.group(2).split(",")[0].strip() if call.group(2) else None
        slot = slot_names(checked, call.group(1), 1 if first else 0, first)
        return [Completion(n, len(word), d) for n, d in slot.items() if n.startswith(word) and n != word]
    known = names(checked)
    if m and m.group(1) == ":scene":
        pool = {n: d for n, d in known.items() if d == "scene"}
    elif m and m.group(1) == ":policy":
        pool = {**POLICY_VERBS, **{n: d for n, d in known.items() if d == "program"}}
    elif m and m.group(1) == ":run":
        pool = {n: d for n, d in known.items() if not d.startswith(("scene", "experiment", "feature"))}
    else:
        pool = {**{k: "keyword" for k in sorted(KEYWORDS)}, **known}
    if not word and not (m and m.group(1) in (":scene", ":policy", ":run")):
        return []
    return [Completion(n + ("(" if d.startswith("potential") and m else ""), len(word), d)
            for n, d in pool.items() if n.startswith(word) and n != word]


def _policy_file(typed: str, checked: CheckedProgram, cwd: str | os.PathLike | None
                 ) -> list[Completion] | None:
    """``:policy save|load FILE``: policy files; ``:policy save FILE PROGRAM``: the programs
    that learn. None when the argument is not one of these."""
    m = re.match(r"(save|load)\s+(\S*)$", typed)
    if m:
        return _paths(m.group(2), (".json",), cwd)
    m = re.match(r"save\s+\S+\s+([A-Za-z0-9_]*)$", typed)
    if m:
        return [Completion(n, len(m.group(1)), "program") for n, p in checked.programs.items()
                if p.learns and n.startswith(m.group(1))
                and n != m.group(1)]
    return None


def _paths(typed: str, extensions: tuple[str, ...], cwd: str | os.PathLike | None) -> list[Completion]:
    """Folders and files with the right extension under what was typed."""
    base = Path(cwd) if cwd is not None else Path.cwd()
    head, _, tail = typed.rpartition("/")
    folder = (base / head) if head else base
    if typed.startswith("/"):
        folder = Path(head or "/")
    try:
        entries = sorted(os.scandir(folder), key=lambda e: e.name)
    except OSError:
        return []
    out = []
    for e in entries:
        if not e.name.startswith(tail) or (e.name.startswith(".") and not tail.startswith(".")):
            continue
        if e.is_dir():
            out.append(Completion(e.name + "/", len(tail), "folder"))
        elif e.name.endswith(extensions):
            out.append(Completion(e.name, len(tail), "file"))
    return out
