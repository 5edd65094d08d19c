"""The REPL's live view of a run: one line per action chosen and per predicate change.

A tick observer that compares each running primitive's symbol with the one it printed last
and writes a line, stamped with plant time, only when it changed; program-level lines are left
out for ``quiet`` programs (the REPL's one-action programs, whose program is an artefact).
"""

from __future__ import annotations

from typing import Callable, Collection

from cbl.runtime.observer import Observer, TickView
from cbl.runtime.results import Binding, ProgramResult, State


def state_text(state: State) -> str:
    return "(" + ", ".join(state) + ")"


def binding_text(binding: Binding) -> str:
    return ", ".join(f"{s} -> {e}" for s, e in binding)


class RunPrinter(Observer):
    tick_every = 1  # a change is printed at the tick it happens

    def __init__(self, write: Callable[[str], None], quiet: Collection[str] = ()):
        self.write = write
        self.quiet = frozenset(quiet)
        self.symbols: dict[str, str] = {}
        self.depth = 0

    def on_program_start(self, program: str, depth: int, state: State) -> None:
        self.depth = depth
        if program not in self.quiet:
            self.write(f"{self._indent(depth)}{program} starts in {state_text(state)}")

    def on_action_start(self, program: str, depth: int, state: State, action: str,
                        binding: Binding) -> None:
        self.depth = depth
        bound = f"  [{binding_text(binding)}]" if binding and _open(action, binding) else ""
        if program in self.quiet:
            self.write(f"running {action}{bound}")
            return
        self.write(f"{self._indent(depth)}{state_text(state)} => {action}{bound}")

    def on_tick(self, view: TickView) -> None:
        for p in view.primitives:
            last = self.symbols.get(p.key, "X")
            if p.symbol != last:
                self.symbols[p.key] = p.symbol
                self.write(f"{self._indent(self.depth)}  t={view.time:7.2f}s  {p.key}: "
                           f"{last} -> {p.symbol}")

    def on_restore(self, reason: str, count: int) -> None:
        self.symbols.clear()  # every controller starts over from the home pose
        self.write(f"plant: {reason}; the scene is put back ({count} this episode)")

    def on_program_end(self, result: ProgramResult, depth: int) -> None:
        if result.program not in self.quiet:
            self.write(f"{self._indent(depth)}{result.program}: {result.outcome}, predicate "
                       f"{result.predicate} ({len(result.transitions)} transitions, "
                       f"{result.ticks} ticks)")

    @staticmethod
    def _indent(depth: int) -> str:
        return "  " * depth


def _open(action: str, binding: Binding) -> bool:
    """The binding says something the action's text does not (an open slot was bound)."""
    return any(f"{s}, {e}" not in action for s, e in binding)
