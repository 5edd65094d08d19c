"""The REPL's ``:commands``: a table of name -> handler, usage and one line of help.

Each handler takes the REPL, the argument text and where it was typed; it prints through
``repl.say`` and raises :class:`CblError` for anything wrong, which the REPL shows and goes on.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from cbl.errors import CblUsageError, did_you_mean
from cbl.repl_live import action_symbols
from cbl.repl_policy import policy_lines

if TYPE_CHECKING:
    from cbl.repl import Repl

Handler = Callable[["Repl", "Typed"], None]


@dataclass(frozen=True)
class Typed:
    """A command as typed: its argument, the whole line, and where the argument starts."""

    arg: str
    line: str
    column: int  # of ``arg`` in ``line``, from 1
    label: str  # the input's name for error locations: <repl:N>


@dataclass(frozen=True)
class Command:
    handler: Handler
    usage: str
    doc: str


def _load(repl: "Repl", t: Typed) -> None:
    path = _path(_needs(t, ":load FILE"))
    if not Path(path).is_file():
        raise CblUsageError(f"no such file: {path}")
    _loaded(repl, path)


def _loaded(repl: "Repl", path: str | os.PathLike) -> None:
    """Load ``path`` and say what it holds, and which typed declarations it made go."""
    dropped = repl.session.load(path)
    repl.say(f"loaded {path}: {_summary(repl.session.checked)}")
    if dropped:
        repl.say(f"dropped the typed declarations that no longer check: {', '.join(dropped)}")


def _check(repl: "Repl", t: Typed) -> None:
    _no_argument(t, ":check")
    if repl.session.file is None and repl.session.failed is not None:
        _loaded(repl, repl.session.failed)  # the file that failed at start, tried again
        return
    repl.say(f"ok: {_summary(repl.session.check())}")


def _scene(repl: "Repl", t: Typed) -> None:
    robot = _robot(repl)
    if not t.arg:
        width = max((len(n) for n in robot.scenes), default=0)
        repl.say(f"scenes of {robot.name}:")
        for name, sc in robot.scenes.items():
            repl.say(f"  {name:<{width}}  {sc.doc}".rstrip())
        return
    parts = t.arg.split()
    parts[0] = _path(parts[0]) if parts[0][:1] in "\"'" else parts[0]  # a quoted name, unquoted
    if len(parts) > 2 or (len(parts) == 2 and not re.fullmatch(r"[0-9]+", parts[1])):
        raise CblUsageError("usage: :scene NAME [SEED] (a seed is a whole number 0 or more)")
    seed = int(parts[1]) if len(parts) == 2 else None
    repl.say(repl.live.reset(robot, parts[0], seed))


def _run(repl: "Repl", t: Typed) -> None:
    what = _needs(t, ":run PROGRAM-OR-ACTION")
    _robot(repl)
    session = repl.session
    if what in session.checked.programs:
        report = repl.live.run(session.checked, what)
        checked = session.checked
    else:
        name = f"_repl_{session.inputs}"
        while name in session.checked.programs or name in session.checked.potentials:
            name += "_"  # a user's own program of that name
        checked = session.with_action(what, t.label, t.line, t.column, name)
        report = repl.live.run(checked, name, action=True)
        for key, symbol in action_symbols(report, checked):
            repl.say(f"{key}: {symbol}  ({report.ending}, {report.result.ticks} ticks, "
                     f"t = {report.time:.2f} s)")
    if report.result.outcome == "stopped":
        repl.say(f"stopped at t = {report.time:.2f} s")
    if report.plant_status:
        repl.say(f"plant: {report.plant_status} (:scene resets it)")


def _state(repl: "Repl", t: Typed) -> None:
    _no_argument(t, ":state")
    for line in repl.live.state_lines(repl.session.checked):
        repl.say(line)


def _policy(repl: "Repl", t: Typed) -> None:
    programs = repl.session.checked.programs
    words = _words(t.arg)
    if words and words[0] in ("save", "load") and (len(words) > 1 or words[0] not in programs):
        return _policy_file(repl, words)
    if len(words) > 1:
        raise CblUsageError(f"usage: {COMMANDS[':policy'].usage}")
    current = repl.live.current
    name = (words[0] if words else None) or (current if current in programs else None) \
        or (list(programs)[-1] if programs else None)
    if name is None:
        raise CblUsageError("no program declared yet")
    if name not in programs:
        raise CblUsageError(f"unknown program '{name}'{did_you_mean(name, list(programs))}")
    for line in policy_lines(programs[name], repl.live.learned(repl.session.checked, name)):
        repl.say(line)


def _policy_file(repl: "Repl", words: list[str]) -> None:
    """``:policy save FILE [PROGRAM]`` and ``:policy load FILE``."""
    checked = repl.session.checked
    verb, rest = words[0], words[1:]
    if verb == "load":
        if len(rest) != 1:
            raise CblUsageError("usage: :policy load FILE")
        path = Path(os.path.expanduser(rest[0]))
        if not path.is_file():
            raise CblUsageError(f"no such file: {path}")
        repl.say(repl.live.load_policy(checked, path))
        return
    if len(rest) not in (1, 2):
        raise CblUsageError("usage: :policy save FILE [PROGRAM]")
    path = Path(os.path.expanduser(rest[0]))
    learning = [n for n, p in checked.programs.items() if p.learns]
    last = repl.live.learning
    name = rest[1] if len(rest) == 2 else (last if last in learning else None)
    if name is None:
        raise CblUsageError("which program? :policy save FILE PROGRAM (no program that learns "
                            "has run yet)" if learning else
                            "no program that learns is declared: nothing to save")
    if name not in checked.programs:
        raise CblUsageError(f"unknown program '{name}'{did_you_mean(name, list(checked.programs))}")
    from cbl.outputs import policy_target_problem

    if any(os.path.realpath(f) == os.path.realpath(path) for f, _ in checked.sources):
        raise CblUsageError(f"{path} is a program file of this session: it is not replaced")
    recording = repl.live.record_target or (repl.live.recorder.target if repl.live.recorder else None)
    if recording is not None and os.path.realpath(str(recording)) == os.path.realpath(path):
        raise CblUsageError(f"{path} is the file this session records to: save the policy to "
                            "another")
    problem = policy_target_problem(path)
    if problem:
        raise CblUsageError(f"{path}: {problem}")
    repl.say(repl.live.save_policy(checked, name, path))


def _words(arg: str) -> list[str]:
    """An argument's words, as a shell splits them (quotes keep a path with spaces whole)."""
    import shlex

    try:
        return shlex.split(arg)
    except ValueError as e:  # an unclosed quote
        raise CblUsageError(f"cannot read '{arg}': {e}") from None


def _record(repl: "Repl", t: Typed) -> None:
    if not t.arg:
        target = repl.live.record_target
        repl.say(f"recording to {target}" if target else "not recording (:record FILE.rrd)")
        return
    if t.arg == "off":
        pending = repl.live.record_target
        done = repl.live.close_recording()
        repl.say(f"recording saved: {done}" if done else
                 f"no longer recording to {pending} (nothing ran: no file written)" if pending
                 else "not recording")
        return
    target = _path(t.arg)
    if not target.strip():
        raise CblUsageError("usage: :record [FILE.rrd|URL|spawn|off]")
    _check_target(target)
    current = repl.live.record_target or (repl.live.recorder.target if repl.live.recorder else None)
    if current is not None and os.path.realpath(str(current)) == os.path.realpath(target):
        repl.say(f"already recording to {target}")  # (opening it again would start it over)
        return
    done = repl.live.close_recording()
    if done:
        repl.say(f"recording saved: {done}")
    repl.live.record(target)
    repl.say(f"recording the next runs to {target}")


def _nearest_command(name: str) -> str:
    """'; did you mean :quit?' for a mistyped command, matched without the colon (which every
    name shares) and shown with it."""
    import difflib

    close = difflib.get_close_matches(name.lstrip(":"), [c[1:] for c in COMMANDS], n=3, cutoff=0.5)
    if close:
        return "; did you mean " + ", ".join(":" + c for c in close) + "?"
    return did_you_mean(name, list(COMMANDS))


def _help(repl: "Repl", t: Typed) -> None:
    if t.arg:
        name = ":" + t.arg.lstrip(":")
        cmd = COMMANDS.get(ALIASES.get(name, name))
        if cmd is None:
            raise CblUsageError(f"no command {name}{_nearest_command(name)}; :help lists them")
        also = [a for a, c in ALIASES.items() if COMMANDS[c] is cmd]
        repl.say(f"{cmd.usage}\n    {cmd.doc}" + (f"\n    (also {', '.join(also)})" if also else ""))
        return
    repl.say("Type declarations (potential ..., program name { ... }) to add them; they are "
             "checked at once.\nCommands:")
    width = max(len(c.usage) for c in COMMANDS.values())
    for c in COMMANDS.values():
        repl.say(f"  {c.usage:<{width}}  {c.doc}")
    repl.say("Aliases: " + ", ".join(f"{a} for {c}" for a, c in ALIASES.items()) + ".")
    repl.say("Ctrl-C stops a run; Ctrl-D or :quit leaves.")


def _quit(repl: "Repl", t: Typed) -> None:
    _no_argument(t, ":quit")
    repl.done = True


COMMANDS: dict[str, Command] = {
    ":load": Command(_load, ":load FILE", "load a .cbl file in place of the loaded one"),
    ":check": Command(_check, ":check", "check the file and the typed declarations again"),
    ":scene": Command(_scene, ":scene [NAME [SEED]]", "reset the plant into a scene (no name: list them)"),
    ":run": Command(_run, ":run PROGRAM|ACTION",
                    "run a program, or one action such as reach(x_sat, arm_left), on the plant"),
    ":state": Command(_state, ":state", "the predicates, sensors and context now"),
    ":policy": Command(_policy, ":policy [PROGRAM] | save FILE [PROGRAM] | load FILE",
                       "a program's rules and what it has learned; save it to a policy file, "
                       "or go on from one"),
    ":record": Command(_record, ":record [FILE.rrd|URL|spawn|off]", "record the next runs to Rerun"),
    ":help": Command(_help, ":help [COMMAND]", "this help"),
    ":quit": Command(_quit, ":quit", "leave (Ctrl-D too)"),
}
ALIASES = {":q": ":quit", ":exit": ":quit", ":h": ":help", ":?": ":help"}


def find(name: str) -> Command:
    cmd = COMMANDS.get(ALIASES.get(name, name))
    if cmd is None:
        raise CblUsageError(f"unknown command {name}{_nearest_command(name)}; "
                            ":help lists them")
    return cmd


def _needs(t: Typed, usage: str) -> str:
    if not t.arg:
        raise CblUsageError(f"usage: {usage}")
    return t.arg


def _no_argument(t: Typed, usage: str) -> None:
    if t.arg:
        raise CblUsageError(f"usage: {usage} (it takes no argument)")


def _path(arg: str) -> str:
    """A path as typed: quotes around it dropped, ``~`` expanded."""
    if len(arg) >= 2 and arg[0] == arg[-1] and arg[0] in "\"'":
        arg = arg[1:-1]
    return os.path.expanduser(arg)


def _robot(repl: "Repl"):
    robot = repl.session.checked.robot
    if robot is None:
        raise CblUsageError("no robot: :load a file, or declare `robot NAME`")
    return robot


def _summary(c) -> str:
    robot = f"robot {c.robot.name}" if c.robot else "no robot"
    return (f"{robot}; {len(c.potentials)} potential(s), {len(c.programs)} program(s), "
            f"{len(c.experiments)} experiment(s)")


def check_record_target(arg: str) -> None:
    """``--record`` at start, checked as ``--scene`` is: a usage error before the session."""
    _check_target(_path(arg))


def _check_target(target: str) -> None:
    """A file target's problems now, not at the next run (URLs and spawn are tried then)."""
    from cbl.record.target import checked_file, kind_of

    if kind_of(target) == "file":
        checked_file(target)
