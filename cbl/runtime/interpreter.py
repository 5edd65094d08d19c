"""The CBL interpreter: runs checked programs on a plant, hierarchically.

The loop is fixed (py_trees' ``tick()``): choose an action from the program's policy, run it
tick by tick until the program's state changes, all its primitives sit at ``1`` or ``-``, or
its tick budget ends (LANGUAGE.md s.8), report the transition, repeat until a goal, the limit
or a state no rule covers. A program used as an action runs its own policy to its end; the
outer program sees its predicate. Observers and learners attach through hooks and the policy
and binder protocols; none of them can change the loop. Which resources each step of an
abstract action runs with, and whether they made its transition (cycle-through), is
:class:`cbl.runtime.cycle.CycleThrough`'s.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Collection, Iterable, Mapping

import numpy as np

from cbl.control.compose import Composite
from cbl.control.primitive import Primitive
from cbl.control.sampled import SampleMemory
from cbl.errors import CblDataError, CblRuntimeError
from cbl.lang.checked import (
    CheckedProgram,
    ControllerAction,
    PrimitiveDef,
    ProgramAction,
    ProgramDef,
)
from cbl.runtime.binding import Binder, CyclingBinder, controller_key, primitive_pairs
from cbl.runtime.cycle import CycleThrough
from cbl.runtime.observer import Observer, Observers, PrimitiveSample, TickView
from cbl.runtime.params import RunParams
from cbl.runtime.plant import Plant
from cbl.runtime.policy import DeclarativePolicy, RulePolicy
from cbl.runtime.predicates import CONVERGED, UNDEFINED, UNKNOWN, Predicate
from cbl.runtime.reward import RewardFunction
from cbl.runtime.results import Binding, EpisodeResult, ProgramResult, State, Transition


class _Run:
    """One invocation of a program: its items' view of the predicates."""

    def __init__(self, interp: "Interpreter", program: ProgramDef, depth: int):
        self.interp = interp
        self.program = program
        self.depth = depth
        self.current: dict[str, str] = {}  # potential name -> controller key last bound here
        self.seen: set[int] = set()
        self.sub: dict[str, str] = {}  # sub-program name -> its last predicate
        self.alias_keys: dict[str, str] = {}
        self.has_features = any(item.kind == "feature" for item in program.state)
        self._items = [(i, item.kind, item.name) for i, item in enumerate(program.state)]
        for a in program.actions:
            if isinstance(a, ControllerAction):
                for p in a.primitives:
                    if p.alias and p.sensor.bound and p.effector.bound:
                        self.alias_keys[p.alias] = controller_key(
                            p.potential, p.sensor.candidates[0], p.effector.candidates[0])

    def state(self) -> State:
        preds = self.interp._predicates
        context = self.interp.plant.context() if self.has_features else None
        seen, current = self.seen, self.current
        out = []
        for i, kind, name in self._items:  # (every tick of every action: no lookup to spare)
            if kind == "feature":  # a value name, X while not perceived
                v = context.get(name)
                out.append(UNKNOWN if v is None else str(v))
            elif kind == "program":
                out.append(self.sub.get(name, UNKNOWN))
            elif i not in seen:
                out.append(UNKNOWN)
            else:
                key = self.alias_keys.get(name) if kind == "alias" else current.get(name)
                pred = preds.get(key) if key else None
                out.append(pred.symbol if pred else UNKNOWN)
        return tuple(out)

    def bind(self, action: ControllerAction, binding: Binding) -> None:
        """The action's primitives now run with ``binding``: its items show them."""
        keys = set()
        for p, (s, e) in zip(action.primitives, binding):
            key = controller_key(p.potential, s, e)
            self.current[p.potential] = key
            keys.add(key)
        for i, item in enumerate(self.program.state):
            if item.kind == "potential" and item.name in self.current and self.current[item.name] in keys:
                self.seen.add(i)
            elif item.kind == "alias" and self.alias_keys.get(item.name) in keys:
                self.seen.add(i)

    def finished_sub(self, name: str, predicate: str) -> None:
        self.sub[name] = predicate


class Interpreter:
    """Runs the programs of one checked file on one plant."""

    def __init__(
        self,
        checked: CheckedProgram,
        plant: Plant,
        *,
        params: RunParams | None = None,
        policies: Mapping[str, DeclarativePolicy] | None = None,
        binder: Binder | None = None,
        memory: dict[str, SampleMemory] | None = None,
        observers: Iterable[Observer] = (),
        seed: int = 0,
        remember: bool = True,
    ):
        self.checked = checked
        self.plant = plant
        self.params = params or RunParams()
        self.policies: dict[str, DeclarativePolicy] = dict(policies or {})
        self.memory: dict[str, SampleMemory] = memory if memory is not None else {}
        # whether converged tracking adds to the sample memory (not in a run that learns nothing)
        self.remember = remember
        self.observers = Observers(observers)
        self.rng = np.random.default_rng(seed)
        self.only: frozenset[str] | None = None
        self._predicates: dict[str, Predicate] = {}
        self.cycle = CycleThrough(checked.robot, binder or CyclingBinder(checked.robot), plant,
                                  self._predicates)
        self._primitives: dict[str, Primitive] = {}
        self._composites: dict[tuple[str, Binding], Composite] = {}
        self._candidates: dict[tuple[str, str, frozenset[str] | None], list[tuple[str, str]]] = {}
        self._ran: tuple[str, ...] = ()  # the controllers that ran on the last tick
        self._rewards: dict[str, RewardFunction] = {}
        self._stack: list[_Run] = []
        self._transitions: list[Transition] = []
        self.ticks = 0
        self._stop = False
        self._episode: tuple[str | None, int] | None = None
        self._restored: list[str] = []
        self._time0 = 0.0

    # --- episodes --------------------------------------------------------------------------

    def run_episode(
        self,
        program: str,
        *,
        episode: int = 0,
        scene: str | None = None,
        seed: int = 0,
        only: Collection[str] | None = None,
    ) -> EpisodeResult:
        """Reset the plant into ``scene`` and run ``program`` once to its end (putting the
        scene back up to ``params.restores`` times when the plant reports a mendable problem)."""
        self.plant.reset(scene, seed)
        self.begin_episode(only)
        self._episode = (scene, seed)
        self.observers.on_episode_start(episode, scene, seed)
        try:
            result = self.run_program(program)
        finally:
            self._episode = None
        self.end_episode()
        reward = sum(t.reward for t in result.transitions if t.depth == 0)
        context = dict(self.plant.context())
        message = self.plant.status() or ""
        ep = EpisodeResult(episode, scene, seed, result, reward, _plain(context), message,
                           tuple(self._restored))
        self.observers.on_episode_end(ep, ep.context)
        return ep

    def begin_episode(self, only: Collection[str] | None = None) -> None:
        """Forget the predicates and cycle-through state of the last episode."""
        self.only = frozenset(only) if only else None
        self._forget_controllers()
        self.cycle.begin_episode(self.only)
        self._transitions = []
        self.ticks = 0
        self._stop = False
        self._episode = None  # (scene, seed) inside run_episode: what a restore puts back
        self._restored = []  # the plant's reasons, one per restore
        self._time0 = 0.0  # plant time before the last restore

    def _forget_controllers(self) -> None:
        """Start every predicate over from ``X``: none has a reference, none was driven."""
        self._predicates.clear()
        self.cycle.forget()
        self._ran = ()

    @property
    def binder(self) -> Binder:
        """Ranks the bindings of the actions with a choice and learns their outcomes (psi)."""
        return self.cycle.binder

    @property
    def time(self) -> float:
        """Plant time since the episode began, across restores of the scene."""
        return self._time0 + float(self.plant.time)

    def stop(self) -> None:
        """Ask the running action to end at the next tick (Ctrl-C in the REPL)."""
        self._stop = True

    def symbols(self) -> dict[str, str]:
        """Each controller evaluated this episode -> its predicate symbol now (the REPL's :state)."""
        return {k: p.symbol for k, p in self._predicates.items()}

    # --- programs --------------------------------------------------------------------------

    def program(self, name: str) -> ProgramDef:
        try:
            return self.checked.programs[name]
        except KeyError:
            raise CblRuntimeError(f"unknown program '{name}'") from None

    def policy_of(self, program: ProgramDef) -> DeclarativePolicy:
        pol = self.policies.get(program.name)
        if pol is None:
            if program.policy is None:
                raise CblRuntimeError(
                    f"program '{program.name}' learns its policy and none was given: "
                    "run it with `cbl learn`, or load a learned policy with --policy")
            pol = self.policies[program.name] = RulePolicy()
        return pol

    def run_program(self, name: str, depth: int = 0) -> ProgramResult:
        program = self.program(name)
        policy = self.policy_of(program)
        run = _Run(self, program, depth)
        self._stack.append(run)
        start_index = len(self._transitions)
        start_ticks = self.ticks
        limit = program.limit or self.params.default_limit
        state = run.state()
        policy.begin(program)
        self.observers.on_program_start(name, depth, state)
        outcome = "limit"
        try:
            for executed in range(limit + 1):
                if any(g.matches(state) for g in program.goals):
                    outcome = "goal"
                    break
                if self.plant.status() or self._stop:
                    outcome = "plant" if self.plant.status() else "stopped"
                    break
                if executed == limit:
                    break
                action = policy.choose(program, state)
                if action is None:
                    outcome = "no-match"
                    break
                t = self._step(run, action, state, policy)
                policy.observe(t)
                state = t.next_state
        finally:
            self._stack.pop()
        result = ProgramResult(
            name, CONVERGED if outcome == "goal" else UNDEFINED, outcome,
            tuple(self._transitions[start_index:]), self.ticks - start_ticks)
        self.observers.on_program_end(result, depth)
        return result

    def _step(self, run: _Run, index: int, state: State, policy: DeclarativePolicy) -> Transition:
        program = run.program
        action = program.actions[index]
        t0 = self.ticks
        binding: Binding = ()
        if isinstance(action, ProgramAction):
            self.observers.on_action_start(program.name, run.depth, state, action.text, ())
            sub = self.run_program(action.program, run.depth + 1)
            run.finished_sub(action.program, sub.predicate)
            reason = "program" if not self.plant.status() else "plant"
        else:
            binding = self.cycle.bind(action, run.current)
            run.bind(action, binding)
            self.observers.on_action_start(program.name, run.depth, state, action.text, binding)
            reason = self._run_controller(run, action, binding, state)
        next_state = run.state()
        reward = self._reward_of(program)(state, next_state)
        goal = any(g.matches(next_state) for g in program.goals)
        terminal = goal or reason == "plant"
        if reward > 0.0 or goal:
            self.cycle.earn(run.current.values())
        chosen = isinstance(action, ControllerAction) and self.cycle.chooses(action)
        t = Transition(program.name, run.depth, state, index, action.text, binding, next_state,
                       float(reward), self.ticks - t0, self.time, terminal, reason, chosen)
        if isinstance(action, ControllerAction):
            self.cycle.judge(action, binding, reason, lambda by_predicates: policy.judge(t, by_predicates))
        why = None if goal or run.depth else self._mendable()
        if why is not None:  # the experimenter puts the scene back: the step led to its start
            self._restore(run, why)
            t = replace(t, next_state=run.state(), terminal=False)
        self._transitions.append(t)
        self.observers.on_transition(t)
        if why is not None:
            self.observers.on_restore(why, len(self._restored))
        return t

    # --- controllers -----------------------------------------------------------------------

    def _run_controller(self, run: _Run, action: ControllerAction, binding: Binding, start: State) -> str:
        plant, params = self.plant, self.params
        keys = [controller_key(p.potential, s, e) for p, (s, e) in zip(action.primitives, binding)]
        prims = [self._primitive(p, s, e, k) for p, (s, e), k in zip(action.primitives, binding, keys)]
        preds = [self._predicate(k) for k in keys]
        comp = self._composite(action, binding, prims)
        for k, pred in zip(keys, preds):
            if k not in self._ran:  # one that ran on the tick before keeps running: its estimate too
                pred.activate()
        for p, prim in zip(action.primitives, prims):
            if self._sampled(p):
                prim.resample()
        idle = [(pred, self._sensor_of(k)) for k, pred in self._predicates.items()
                if k not in keys and pred.symbol != UNKNOWN]
        follow = self._followers(run, action)
        dt = plant.control_dt
        running = list(zip(prims, preds))
        tickers = self.observers.tickers  # (the list itself: an observer added joins it)
        min_ticks, action_ticks, episode_ticks = params.min_ticks, params.action_ticks, params.episode_ticks
        settled = (CONVERGED, UNDEFINED)
        # the state changes only where a predicate's symbol does, an item turns (follow) or a
        # feature is read; on the first tick it is the bound state's, which may differ from start
        features = run.has_features
        ticks = 0
        reason = "budget"
        while True:  # the control tick: no allocation it can avoid, no lookup it can hoist
            comp.tick(plant)
            plant.step()
            self.ticks += 1
            ticks += 1
            changed = features or ticks == 1
            for prim, pred in running:
                if pred.running(prim.phi, prim.defined, dt, prim.scale):
                    changed = True
            for pred, sensor in idle:
                if pred.idle(plant.signal(sensor) is not None):
                    changed = True
            for potential, candidates in follow:
                if self._follow(run, potential, candidates, idle):
                    changed = True
            if tickers:
                self._tick_view(run, action, prims, preds, keys)
            if plant.status():
                reason = "plant"
                break
            if self._stop:
                reason = "stopped"
                break
            if changed and run.state() != start:
                reason = "state"
                break
            if ticks >= min_ticks:
                for pred in preds:
                    if pred.symbol not in settled:
                        break
                else:
                    reason = "settled"
                    break
            if ticks >= action_ticks:
                break
            if episode_ticks and self.ticks >= episode_ticks:
                break
        if self.observers.tickers and not self.observers.wants_tick(self.ticks):
            # the tick that ended the action is always shown, whatever the decimation
            self._tick_view(run, action, prims, preds, keys, every=True)
        self.cycle.drove(keys, preds)
        self._ran = tuple(keys)
        self._remember(run, action, binding, preds)
        return reason

    def _followers(self, run: _Run, action: ControllerAction) -> list[tuple[str, list[tuple[str, str]]]]:
        """The state items of ``run`` that name a potential outside ``action`` and have been
        bound: each with the (key, sensor) of every controller that potential's abstract
        actions may bind here (the program's primitives of it, within ``only``)."""
        running = {p.potential for p in action.primitives}
        out = []
        for item in run.program.state:
            if item.kind != "potential" or item.name in running or item.name not in run.current:
                continue
            k = (run.program.name, item.name, self.only)
            cands = self._candidates.get(k)
            if cands is None:
                cands = []
                for a in run.program.actions:
                    if not isinstance(a, ControllerAction):
                        continue
                    for p in a.primitives:
                        if p.potential != item.name:
                            continue
                        for s, e in primitive_pairs(p, self.checked.robot, self.only):
                            pair = (controller_key(p.potential, s, e), s)
                            if pair not in cands:
                                cands.append(pair)
                self._candidates[k] = cands
            if len({s for _, s in cands}) > 1:  # all on one sensor (reach's x_sat): they share
                out.append((item.name, cands))  # one reference, there is nothing to follow
        return out

    def _follow(self, run: _Run, potential: str, candidates: list[tuple[str, str]],
                idle: list[tuple[Predicate, str]]) -> bool:
        """The item of an abstract action whose bound controller has no reference turns ``0``
        when a reference appears for another controller it may bind, and shows that one from
        then on (LANGUAGE.md s.8: "whichever resources are bound"; a reference appears where
        it had none). So a one-arm reach whose hand strikes the ball shows the touch item at
        ``0``, although the touch last bound was the other hand's: the state says there is
        something to touch, and the touch that follows binds the hand that has it. True when
        the item turned."""
        current = self._predicates.get(run.current[potential])
        if current is None or current.symbol != UNDEFINED:
            return False
        signal = self.plant.signal
        for key, sensor in candidates:
            if key != current.key and signal(sensor) is not None:
                pred = self._predicate(key)
                pred.appeared()
                run.current[potential] = key
                if all(p is not pred for p, _ in idle):
                    idle.append((pred, sensor))
                return True
        return False

    def _primitive(self, p: PrimitiveDef, sensor: str, effector: str, key: str) -> Primitive:
        prim = self._primitives.get(key)
        if prim is None:
            memory = None
            if self._sampled(p):
                memory = self.memory.setdefault(effector, SampleMemory(effector=effector))
                n = len(self.plant.motor_indices(effector))
                if memory.dim is not None and memory.dim != n:
                    raise CblDataError(
                        f"the sample memory of {effector} (a policy's references.{effector}) holds "
                        f"configurations of {memory.dim} values; {effector} has {n} motor "
                        "variables here (a policy learned on another robot or plant?)")
            pot = self.checked.potentials[p.potential]
            prim = Primitive(pot, sensor, effector, self.plant, memory=memory, rng=self.rng)
            self._primitives[key] = prim
        return prim

    def _predicate(self, key: str) -> Predicate:
        pred = self._predicates.get(key)
        if pred is None:
            pred = self._predicates[key] = Predicate(key, self.params.predicate,
                                                     self.params.undefined_after)
        return pred

    def _composite(self, action: ControllerAction, binding: Binding, prims: list[Primitive]) -> Composite:
        k = (action.text, binding)
        comp = self._composites.get(k)
        if comp is None:
            comp = self._composites[k] = Composite(prims, **self.params.composite_options())
        return comp

    def _reward_of(self, program: ProgramDef) -> RewardFunction:
        fn = self._rewards.get(program.name)
        if fn is None:
            fn = self._rewards[program.name] = RewardFunction.of(program)
        return fn

    def _sampled(self, p: PrimitiveDef) -> bool:
        return self.checked.potentials[p.potential].params.get("reference") == "sampled"

    def _sensor_of(self, key: str) -> str:
        return key[key.index("(") + 1: key.index(",")]

    def _remember(self, run: _Run, action: ControllerAction, binding: Binding, preds: list[Predicate]) -> None:
        """A converged controller on an effector that a ``sampled`` potential of this program
        also moves: keep the configuration, as saccade's theta_ref ~ P(theta | q = q0)."""
        if not self.remember:
            return
        for p, (s, e), pred in zip(action.primitives, binding, preds):
            if pred.symbol != CONVERGED or self._sampled(p):
                continue
            for other in self._sampled_on(run.program, e):
                value = self.plant.signal(other)
                if value is not None:
                    self.memory.setdefault(e, SampleMemory()).add(np.array(value, dtype=float))

    def _sampled_on(self, program: ProgramDef, effector: str) -> list[str]:
        """Sensors of the ``sampled`` primitives of ``program`` that act on ``effector``."""
        out = []
        for a in program.actions:
            if isinstance(a, ControllerAction):
                for p in a.primitives:
                    if self._sampled(p) and effector in p.effector.candidates:
                        out.extend(p.sensor.candidates[:1])
        return out

    def _tick_view(self, run: _Run, action: ControllerAction, prims: list[Primitive],
                   preds: list[Predicate], keys: list[str], every: bool = False) -> None:
        observers = self.observers.tickers if every else self.observers.wants_tick(self.ticks)
        if not observers:
            return
        samples = tuple(
            PrimitiveSample(k, p.potential, float(prim.phi) if prim.defined else float("nan"),
                            float(pred.estimator.dphi), pred.symbol)
            for k, p, prim, pred in zip(keys, action.primitives, prims, preds))
        view = TickView(self.ticks, self.time, run.program.name, run.state(),
                        action.text, samples)
        for o in observers:
            o.on_tick(view)

    # --- the experimenter ---------------------------------------------------------------------

    def _mendable(self) -> str | None:
        """The plant's problem now, if the experimenter may mend it by putting the scene back
        (``params.restores`` not used up, within ``run_episode``, the plant says it can be)."""
        if self._episode is None or len(self._restored) >= self.params.restores:
            return None
        why = self.plant.status()
        restorable = getattr(self.plant, "restorable", None)
        if why is None or restorable is None or not restorable():
            return None
        return why

    def _restore(self, run: _Run, why: str) -> None:
        """Put the episode's scene back, the robot at home, and start the predicates over.

        What the episode learned stays: a binding in progress, or let go since the last restore
        without having earned a reward, failed (the object fell while it ran, or after it made
        its step), is recorded as such and is not tried again this episode until every option
        has failed (cycle-through). One whose controllers were engaged when the program earned
        a reward is the success it was, as at the end of an episode (:meth:`end_episode`)."""
        self.cycle.restore()
        self._restored.append(why)
        self._time0 += float(self.plant.time)
        scene, seed = self._episode
        self.plant.reset(scene, seed)
        self._forget_controllers()
        run.current.clear()
        run.sub.clear()
        run.seen.clear()

    def end_episode(self) -> None:
        """The end of an episode (``run_episode`` calls it; a caller of ``run_program`` does):
        a binding still in progress is a success when its controllers were engaged at a
        reward or the goal (the goal came while the reach of ``touch <| reach`` still moved),
        else judged by its predicates; every success not failed since is recorded."""
        self.cycle.end_episode()


def _plain(context: Mapping[str, object]) -> dict[str, object]:
    """Context features as JSON-ready values."""
    out: dict[str, object] = {}
    for k, v in context.items():
        if isinstance(v, np.ndarray):
            out[k] = [float(x) for x in np.ravel(v)]
        elif isinstance(v, (np.floating, np.integer)):
            out[k] = float(v)
        else:
            out[k] = v
    return out
