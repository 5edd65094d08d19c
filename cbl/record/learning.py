"""Learning in the recording: the curve of Fig. 5 (reward per state transition, one point per
episode), Q-values of the states the top program visited (``/learning/q/STATE``: one line per
action, named by it), and the procedural tree as text."""

from __future__ import annotations

from typing import Any, Callable, Iterable

import rerun as rr

from cbl.record import paths as P
from cbl.record.events import Events, Stamp
from cbl.record.graph import state_label
from cbl.runtime.results import EpisodeResult, State

QValues = Callable[[State], Iterable[tuple[str, float]]]
TreeText = Callable[[], "str | None"]

CURVE = f"{P.LEARNING}/reward_per_transition"
EPISODE_REWARD = f"{P.LEARNING}/episode_reward"
GOAL = f"{P.LEARNING}/goal"
TRANSITIONS = f"{P.LEARNING}/transitions"
Q = f"{P.LEARNING}/q"
TREE = f"{P.PROCEDURAL}/tree"
_STYLE = {
    CURVE: rr.SeriesLines(names=["reward per transition"], widths=[2.0]),
    EPISODE_REWARD: rr.SeriesPoints(names=["episode reward"]),
    GOAL: rr.SeriesPoints(names=["goal reached"]),
    TRANSITIONS: rr.SeriesPoints(names=["transitions"]),
}


def reward_per_transition(ep: EpisodeResult) -> float:
    """The episode's reward over its top-level transitions (0 for an empty episode)."""
    n = len(ep.top_transitions)
    return ep.reward / n if n else 0.0


def learner_views(learner: Any) -> dict[str, Any]:
    """What a recording reads of a learner (``cbl.learn.learner.Learner``): its Q-values per
    state, named by action, and its procedural trees as text; None where it has neither."""
    views: dict[str, Any] = {"q_values": None, "tree_text": None}
    if getattr(learner, "table", None) is not None:
        actions = [a.text for a in learner.program.actions]
        views["q_values"] = lambda s: list(zip(actions, learner.table.values(s).tolist()))
    if getattr(learner, "procedural", None) is not None:
        views["tree_text"] = lambda: "\n\n".join(
            learner.procedural.describe(k) for k in learner.procedural.models)
    return views


def q_text(state: State, values: Iterable[tuple[str, float]]) -> str:
    return f"Q{state_label(state)}: " + ", ".join(f"{a} = {v:.3f}" for a, v in values)


class Learning:
    def __init__(self, q_values: QValues | None = None, tree_text: TreeText | None = None):
        self.q_values = q_values
        self.tree_text = tree_text
        self._tree: str | None = None
        self._styled = False

    def episode(self, rec: rr.RecordingStream, events: Events, stamp: Stamp, ep: EpisodeResult,
                states: Iterable[State]) -> None:
        """One episode ended: its point of each curve, and the Q-values of ``states``."""
        if not self._styled:
            for path, style in _STYLE.items():
                rec.log(path, style, static=True)
            self._styled = True
        events.scalar(stamp, CURVE, reward_per_transition(ep))
        events.scalar(stamp, EPISODE_REWARD, ep.reward)
        events.scalar(stamp, GOAL, 1.0 if ep.goal else 0.0)
        events.scalar(stamp, TRANSITIONS, float(len(ep.top_transitions)))
        self.values(events, stamp, states)

    def values(self, events: Events, stamp: Stamp, states: Iterable[State],
               program: str | None = None) -> None:
        """The Q-values of ``states`` now: one entity per state, a series per action; under
        ``/learning/q/PROGRAM/`` when a recording holds several programs' tables (the REPL)."""
        if self.q_values is not None:
            base = Q if program is None else P.path(Q, program)
            for s in states:
                pairs = list(self.q_values(s))
                events.series(stamp, P.path(base, state_label(s)), [a for a, _ in pairs],
                              [v for _, v in pairs])

    def tree(self, rec: rr.RecordingStream) -> None:
        """Log the procedural tree when its text changed (the caller has stamped the time)."""
        if self.tree_text is None:
            return
        text = self.tree_text()
        if text and text != self._tree:
            rec.log(TREE, rr.TextDocument(text))
            self._tree = text
