"""The few figures of a ``cbl learn`` run that a reader wants first, as a plain-text table.

One row per condition, from the run's ``summary.json`` (:func:`cbl.learn.report.write_report`):
the final mean and the plateau of the normalised reward per state transition, the episode at
which the condition first reached 90 % of its plateau, the share of the plateau's episodes that
reached the goal, and the greedy policies' mean after learning; then, for a staged condition,
how soon it was back within 10 % of its plateau after each switch.
"""

from __future__ import annotations

from typing import Any, Mapping

COLUMNS = ("condition", "trials", "episodes", "final", "plateau", "90% of plateau at",
           "goals at plateau", "greedy")


def results_table(summary: Mapping[str, Mapping[str, Any]], where: str = "summary.json") -> str:
    """The table, then a line per switch of a staged condition and one saying what the
    numbers are; ``where`` names the summary that holds the rest."""
    rows = [COLUMNS]
    for name, s in summary.items():
        greedy = (s.get("greedy") or {}).get("mean")
        rows.append((name, str(s["trials"]), str(s["episodes"]), _number(s.get("final_mean")),
                     _number(s.get("plateau")), _count(s.get("episodes_to_90_percent_of_plateau")),
                     _share(s.get("goal_share_at_plateau")), _number(greedy)))
    widths = [max(len(r[i]) for r in rows) for i in range(len(COLUMNS))]
    lines = ["  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths)))
             .rstrip() for r in rows]
    for name, s in summary.items():
        for sw in s.get("after_switch") or ():
            n = sw.get("episodes_to_within_10_percent_of_plateau")
            when = (f"{n} episodes after" if n is not None else "not back by the end of the run,")
            lines.append(f"{name}: within 10 % of its plateau {when} the switch at episode "
                         f"{sw['switch']}")
    lines.append("(normalised reward per state transition: 1 is the best episode of each scene; "
                 f"{where} has the rest)")
    return "\n".join(lines)


def _number(v: float | None) -> str:
    return "-" if v is None else f"{v:.2f}"


def _count(v: int | None) -> str:
    return "-" if v is None else str(v)


def _share(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.1f}%"
