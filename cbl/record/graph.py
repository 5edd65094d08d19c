"""The policy graph of one program as the run discovers it (paper Fig. 1 and Fig. 4).

States are nodes, added when first visited. Rerun's graph edges carry no labels, so each action
taken in a state is a small node labelled with the action, between the state and every state
it led to: ``(X--) -> [saccade_track] -> (X0-)``. The current state is drawn larger and in
orange, goal states in green.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from cbl.lang.checked import ActionDef, ControllerAction, PatternDef
from cbl.runtime.results import State, Transition

CURRENT = (255, 140, 0)
VISITED = (70, 130, 180)
GOAL = (60, 170, 75)
ACTION = (150, 150, 150)
RADIUS = {"current": 14.0, "state": 9.0, "action": 4.0}


def state_label(state: State) -> str:
    """Paper style ``(X0-)`` for predicate states, ``(X, left, 0)`` once a feature appears."""
    if all(len(s) == 1 for s in state):
        return "(" + "".join(state) + ")"
    return "(" + ", ".join(state) + ")"


@dataclass(frozen=True)
class GraphSnapshot:
    """The graph as drawn at one moment: node ids, labels, colours, radii, and edges."""

    ids: tuple[str, ...]
    labels: tuple[str, ...]
    colors: tuple[tuple[int, int, int], ...]
    radii: tuple[float, ...]
    edges: tuple[tuple[str, str], ...]


def action_label(action: ActionDef) -> str:
    """Fig. 4's short names: ``touch <| reach``, a program's name, an ``as`` name if given."""
    if isinstance(action, ControllerAction):
        return " <| ".join(p.alias or p.potential for p in action.primitives)
    return action.text


class PolicyGraph:
    def __init__(self, goals: Sequence[PatternDef] = (), labels: Sequence[str] = ()):
        self.goals = tuple(goals)
        self.labels = tuple(labels)  # per action index; the action's text where missing
        self.states: dict[State, None] = {}
        self.actions: dict[tuple[State, int], str] = {}  # (state, action) -> action text
        self.edges: dict[tuple[str, str], None] = {}
        self.current: State | None = None

    def visit(self, state: State) -> bool:
        """``state`` is now current; True when the picture changed."""
        changed = state != self.current or state not in self.states
        self.states.setdefault(state, None)
        self.current = state
        return changed

    def transition(self, t: Transition) -> None:
        self.states.setdefault(t.state, None)
        self.states.setdefault(t.next_state, None)
        label = self.labels[t.action] if 0 <= t.action < len(self.labels) else t.action_text
        self.actions.setdefault((t.state, t.action), label)
        a = _action_id(t.state, t.action)
        self.edges.setdefault((_state_id(t.state), a), None)
        self.edges.setdefault((a, _state_id(t.next_state)), None)
        self.current = t.next_state

    def snapshot(self) -> GraphSnapshot:
        ids, labels, colors, radii = [], [], [], []
        for st in self.states:
            ids.append(_state_id(st))
            labels.append(state_label(st))
            current = st == self.current
            colors.append(CURRENT if current else GOAL if self._goal(st) else VISITED)
            radii.append(RADIUS["current" if current else "state"])
        for (st, a), text in self.actions.items():
            ids.append(_action_id(st, a))
            labels.append(text)
            colors.append(ACTION)
            radii.append(RADIUS["action"])
        return GraphSnapshot(tuple(ids), tuple(labels), tuple(colors), tuple(radii),
                             tuple(self.edges))

    def _goal(self, s: State) -> bool:
        return any(g.matches(s) for g in self.goals)


def _state_id(s: State) -> str:
    return "s:" + ",".join(s)


def _action_id(s: State, action: int) -> str:
    return f"a:{','.join(s)}|{action}"
