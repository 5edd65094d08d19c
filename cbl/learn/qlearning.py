"""Tabular Q-learning over a program's discrete state (paper s.2.2.3).

States are tuples of state-item values (``("X", "0", "-")``), actions are indices into the
program's action list. Unseen state-actions have value 0. The update is the paper's

    Q(s, a) <- Q(s, a) + alpha (r + gamma max_a' Q(s', a') - Q(s, a)),

with no bootstrap from a terminal s' (a goal, or a run that ended).

A program's hand-written ``policy`` is its *starting policy* (LANGUAGE.md s.5): pass it as
``start`` and it wins ties between equal values, so it is followed (with exploration) until the
learned values say otherwise; it changes no value.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

from cbl.errors import CblRuntimeError
from cbl.learn import jsoncheck as jc

State = tuple[str, ...]
StartPolicy = Callable[[State], "int | None"]
QTABLE_KIND = "qtable"


class QTable:
    """Q(s, a) for states seen so far, epsilon-greedy choice with seeded tie-breaks."""

    def __init__(self, n_actions: int, alpha: float, gamma: float, epsilon: float,
                 rng: np.random.Generator, *, start: StartPolicy | None = None,
                 actions: Sequence[str] | None = None):
        if not isinstance(n_actions, int) or isinstance(n_actions, bool) or n_actions < 1:
            raise CblRuntimeError(f"a Q-table needs at least one action, not {n_actions!r}")
        for name, v in (("alpha", alpha), ("gamma", gamma), ("epsilon", epsilon)):
            if not 0.0 <= v <= 1.0:
                raise CblRuntimeError(f"{name} = {v} is outside [0, 1]")
        self.n_actions = n_actions
        self.alpha, self.gamma, self.epsilon = float(alpha), float(gamma), float(epsilon)
        self.rng = rng
        self.start = start
        # what the columns are: the program's actions as text, in order (saved with the table,
        # so that a table is never read against another list of actions)
        self.actions = tuple(actions) if actions is not None else None
        if self.actions is not None and len(self.actions) != n_actions:
            raise CblRuntimeError(f"{len(self.actions)} action names for {n_actions} actions")
        self._q: dict[State, np.ndarray] = {}
        self._zeros = np.zeros(n_actions)  # the row of every unseen state; never written
        # the actions whose declared transition the learner knows: each has run with no choice
        # of resources (a single compatible binding), so what it did was the action's own doing
        # (:class:`cbl.learn.declarative.QPolicy` judges bindings only for these)
        self.known: set[int] = set()

    # --- reading ---------------------------------------------------------------------------

    def value(self, state: State, action: int) -> float:
        return float(self._row(state)[self._action(action)])

    def values(self, state: State) -> np.ndarray:
        """A copy of Q(state, .)."""
        return self._row(state).copy()

    def states(self) -> list[State]:
        """Every state with a stored row, in the order first updated."""
        return list(self._q)

    def greedy(self, state: State) -> int:
        """argmax_a Q(state, a), deterministic: ties go to the starting policy's action, then to
        the lowest index. For showing and extracting a policy; :meth:`choose` breaks ties by rng."""
        best = self._best(state)
        preferred = self._preferred(state, best)
        return preferred if preferred is not None else int(best[0])

    def choose(self, state: State, *, explore: bool = True, running: int | None = None,
               avoid: int | None = None) -> int:
        """Epsilon-greedy: with probability epsilon (when ``explore``) a uniformly random action,
        else a greedy one; ties go to the starting policy's action, then to the ``running``
        action, else to a seeded random one other than ``avoid`` (when another is tied)."""
        if explore and self.epsilon > 0.0 and self.rng.random() < self.epsilon:
            return int(self.rng.integers(self.n_actions))
        best = self._best(state)
        preferred = self._preferred(state, best)
        if preferred is not None:
            return preferred
        if running is not None and running in best:
            return int(running)
        if avoid is not None and len(best) > 1:
            best = best[best != avoid]
        return int(best[0]) if len(best) == 1 else int(self.rng.choice(best))

    def policy(self) -> dict[State, int]:
        """The greedy action of every stored state."""
        return {s: self.greedy(s) for s in self._q}

    # --- learning --------------------------------------------------------------------------

    def update(self, state: State, action: int, reward: float, next_state: State,
               terminal: bool) -> None:
        """One Q-learning backup for the transition ``state --action--> next_state``."""
        a = self._action(action)
        _state(next_state)
        target = float(reward)
        if not terminal:
            target += self.gamma * float(self._row(next_state).max())
        row = self._q.get(_state(state))
        if row is None:
            row = self._q[state] = np.zeros(self.n_actions)
        row[a] += self.alpha * (target - row[a])

    # --- data ------------------------------------------------------------------------------

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "kind": QTABLE_KIND,
            "n_actions": self.n_actions,
            "alpha": self.alpha,
            "gamma": self.gamma,
            "epsilon": self.epsilon,
        }
        if self.actions is not None:
            out["actions"] = list(self.actions)
        out["entries"] = [{"state": list(s), "values": row.tolist()} for s, row in self._q.items()]
        out["known"] = sorted(self.known)
        return out

    @classmethod
    def from_json(cls, d: Any, rng: np.random.Generator, *, start: StartPolicy | None = None,
                  where: str = "qtable") -> QTable:
        """Rebuild a table saved by :meth:`to_json`; a malformed one raises CblDataError."""
        d = validate_qtable(d, where)
        t = cls(d["n_actions"], d["alpha"], d["gamma"], d["epsilon"], rng, start=start,
                actions=d.get("actions"))
        for e in d["entries"]:
            t._q[tuple(e["state"])] = np.array(e["values"], dtype=float)
        # (a table saved before session 19 names none: its learner judged every action)
        t.known = set(d["known"]) if "known" in d else set(range(t.n_actions))
        return t

    # --- internals -------------------------------------------------------------------------

    def _row(self, state: State) -> np.ndarray:
        try:
            return self._q.get(state, self._zeros)
        except TypeError:  # an unhashable "state"
            raise CblRuntimeError(f"a state is a tuple of strings, not {state!r}") from None

    def _best(self, state: State) -> np.ndarray:
        row = self._row(state)
        return np.flatnonzero(row == row.max())

    def _preferred(self, state: State, best: np.ndarray) -> int | None:
        if self.start is None:
            return None
        a = self.start(state)
        return a if a is not None and a in best else None

    def _action(self, action: int) -> int:
        if not isinstance(action, (int, np.integer)) or not 0 <= action < self.n_actions:
            raise CblRuntimeError(f"action {action!r} is not in 0..{self.n_actions - 1}")
        return int(action)


def _state(state: State) -> State:
    if not isinstance(state, tuple) or not all(isinstance(v, str) for v in state):
        raise CblRuntimeError(f"a state is a tuple of strings, not {state!r}")
    return state


def validate_qtable(d: Any, where: str = "qtable") -> dict[str, Any]:
    """Check the shape of a saved Q-table; returns it with numbers as floats."""
    d = jc.obj(d, where)
    if jc.key(d, "kind", where) != QTABLE_KIND:
        raise jc.fail(f"{where}.kind", f"must be '{QTABLE_KIND}'")
    n = jc.integer(jc.key(d, "n_actions", where), f"{where}.n_actions", 1)
    out: dict[str, Any] = {"kind": QTABLE_KIND, "n_actions": n}
    for k in ("alpha", "gamma", "epsilon"):
        out[k] = jc.number(jc.key(d, k, where), f"{where}.{k}", 0.0, 1.0)
    if "actions" in d:  # the program's actions the columns are, in order (tables saved since
        out["actions"] = jc.strings(d["actions"], f"{where}.actions", n)  # session 18)
    entries, seen = [], set()
    for i, e in enumerate(jc.lst(jc.key(d, "entries", where), f"{where}.entries")):
        w = f"{where}.entries[{i}]"
        e = jc.obj(e, w)
        s = tuple(jc.strings(jc.key(e, "state", w), f"{w}.state"))
        if s in seen:
            raise jc.fail(f"{w}.state", f"state {s} appears twice")
        seen.add(s)
        entries.append({"state": s, "values": jc.numbers(jc.key(e, "values", w), f"{w}.values", n)})
    if len({len(e["state"]) for e in entries}) > 1:
        raise jc.fail(f"{where}.entries", "states of different lengths")
    out["entries"] = entries
    if "known" in d:  # the actions whose transition the learner knows (saved since session 19)
        known = [jc.integer(k, f"{where}.known[{i}]", 0, n - 1)
                 for i, k in enumerate(jc.lst(d["known"], f"{where}.known"))]
        if len(set(known)) != len(known):
            raise jc.fail(f"{where}.known", "an action appears twice")
        out["known"] = known
    return out
