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
        self._shape: tuple | None = None  # the drawing less the current state, while unchanged

    def visit(self, state: State) -> bool:
        """``state`` is now current; True when the picture changed."""
        changed = state != self.current or state not in self.states
        self._add_state(state)
        self.current = state
        return changed

    def transition(self, t: Transition) -> None:
        self._add_state(t.state)
        self._add_state(t.next_state)
        label = self.labels[t.action] if 0 <= t.action < len(self.labels) else t.action_text
        if (t.state, t.action) not in self.actions:
            self.actions[(t.state, t.action)] = label
            self._shape = None
        a = _action_id(t.state, t.action)
        for edge in ((_state_id(t.state), a), (a, _state_id(t.next_state))):
            if edge not in self.edges:
                self.edges[edge] = None
                self._shape = None
        self.current = t.next_state

    def snapshot(self) -> GraphSnapshot:
        if self._shape is None:
            ids, labels, colors, radii = [], [], [], []
            for st in self.states:
                ids.append(_state_id(st))
                labels.append(state_label(st))
                colors.append(GOAL if self._goal(st) else VISITED)
                radii.append(RADIUS["state"])
            for (st, a), text in self.actions.items():
                ids.append(_action_id(st, a))
                labels.append(text)
                colors.append(ACTION)
                radii.append(RADIUS["action"])
            index = {st: i for i, st in enumerate(self.states)}
            self._shape = (tuple(ids), tuple(labels), colors, radii, tuple(self.edges), index)
        ids, labels, colors, radii, edges, index = self._shape
        i = index.get(self.current) if self.current is not None else None
        if i is not None:
            colors, radii = list(colors), list(radii)
            colors[i], radii[i] = CURRENT, RADIUS["current"]
        return GraphSnapshot(ids, labels, tuple(colors), tuple(radii), edges)

    def _add_state(self, state: State) -> None:
        if state not in self.states:
            self.states[state] = None
            self._shape = None

    def _goal(self, s: State) -> bool:
        return any(g.matches(s) for g in self.goals)


def _state_id(s: State) -> str:
    return "s:" + ",".join(s)


def _action_id(s: State, action: int) -> str:
    return f"a:{','.join(s)}|{action}"
