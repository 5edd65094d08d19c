"""The REPL's run printer: a line per action and per predicate change, none for a steady symbol."""

from __future__ import annotations

from cbl.repl_printer import RunPrinter, binding_text, state_text
from cbl.runtime.observer import PrimitiveSample, TickView
from cbl.runtime.results import ProgramResult


def test_printer_prints_changes_only():
    lines: list[str] = []
    pr = RunPrinter(lines.append)

    def tick(t: float, symbol: str) -> None:
        pr.on_tick(TickView(0, t, "p", (), "reach(x, arm)",
                            (PrimitiveSample("reach(x_sat, arm)", "reach", 1.0, 0.0, symbol),)))

    for t, s in [(0.01, "0"), (0.02, "0"), (0.03, "1"), (0.04, "1")]:
        tick(t, s)
    assert [line.split("s  ", 1)[1] for line in lines] == ["reach(x_sat, arm): X -> 0",
                                                          "reach(x_sat, arm): 0 -> 1"]


def test_program_lines_indent_by_depth_and_quiet_programs_hide():
    lines: list[str] = []
    pr = RunPrinter(lines.append, quiet=("_repl_1",))
    pr.on_program_start("outer", 0, ("X", "X"))
    pr.on_action_start("outer", 0, ("X", "X"), "short_search", ())
    pr.on_program_start("short_search", 1, ("X", "X"))
    pr.on_action_start("short_search", 1, ("X", "X"), "track(q, head)", (("q_sat", "head"),))
    pr.on_program_end(ProgramResult("short_search", "1", "goal", (), 19), 1)
    pr.on_program_start("_repl_1", 0, ())
    pr.on_action_start("_repl_1", 0, (), "reach(x_sat, arm)", (("x_sat", "arm"),))
    pr.on_program_end(ProgramResult("_repl_1", "-", "limit", (), 35), 0)
    assert lines == [
        "outer starts in (X, X)",
        "(X, X) => short_search",
        "  short_search starts in (X, X)",
        "  (X, X) => track(q, head)  [q_sat -> head]",
        "  short_search: goal, predicate 1 (0 transitions, 19 ticks)",
        "running reach(x_sat, arm)",  # bound as written: no binding shown
    ]
    assert state_text(()) == "()" and binding_text((("a", "b"), ("c", "d"))) == "a -> b, c -> d"
