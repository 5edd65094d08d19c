"""Observers of a run: the recorder, progress bars, checkpointers attach here.

The interpreter owns the loop and calls these hooks with plain, immutable values; an observer
cannot change what it watches. Override the hooks you need. ``tick_every`` = 0 (the default)
means the observer wants no per-tick calls, so a run without tick observers builds no views.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

from cbl.runtime.results import Binding, EpisodeResult, ProgramResult, State, Transition


@dataclass(frozen=True)
class PrimitiveSample:
    """One running primitive at one tick."""

    key: str  # "reach(x_sat, arm_left)"
    potential: str
    phi: float
    dphi: float
    symbol: str


@dataclass(frozen=True)
class TickView:
    tick: int  # ticks since the episode began
    time: float  # plant time since the episode began (across restores of the scene)
    program: str  # the innermost running program
    state: State  # its state tuple
    action: str  # the running action's text
    primitives: tuple[PrimitiveSample, ...]


class Observer:
    tick_every: int = 0

    def on_episode_start(self, episode: int, scene: str | None, seed: int) -> None: ...

    def on_program_start(self, program: str, depth: int, state: State) -> None: ...

    def on_action_start(
        self, program: str, depth: int, state: State, action: str, binding: Binding
    ) -> None: ...

    def on_tick(self, view: TickView) -> None: ...

    def on_transition(self, t: Transition) -> None: ...

    def on_restore(self, reason: str, count: int) -> None:
        """The experimenter put the scene back after ``reason`` (the ``count``-th time this
        episode); the episode goes on from the robot's home pose (RunParams.restores)."""

    def on_program_end(self, result: ProgramResult, depth: int) -> None: ...

    def on_episode_end(self, result: EpisodeResult, context: Mapping[str, object]) -> None: ...


class Observers:
    """Fans the hooks out to several observers."""

    def __init__(self, observers: Iterable[Observer] = ()):
        self.all: list[Observer] = list(observers)
        self.tickers: list[Observer] = [o for o in self.all if o.tick_every > 0]

    def add(self, o: Observer) -> None:
        self.all.append(o)
        if o.tick_every > 0:
            self.tickers.append(o)

    def wants_tick(self, tick: int) -> Sequence[Observer]:
        return [o for o in self.tickers if tick % o.tick_every == 0]

    def __getattr__(self, hook: str):  # on_episode_start(...) etc. on every observer
        if not hook.startswith("on_"):
            raise AttributeError(hook)

        def call(*args: object, **kw: object) -> None:
            for o in self.all:
                getattr(o, hook)(*args, **kw)

        return call
