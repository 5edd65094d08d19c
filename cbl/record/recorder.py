"""The Rerun recorder: an observer of the interpreter that writes what a run did.

It watches through the interpreter's hooks and reads the plant; it never takes part in the
control math. Everything is buffered and leaves in batches, since one ``rr.log`` or
``send_columns`` costs 0.1-0.3 ms whatever its size, more than a control tick: per-tick numbers
(phi, dphi/dt, predicates, body poses, contacts) in numpy rows, events (text lines, policy-graph
snapshots, learning points) in per-entity lists. At an action's or an episode's end they are
sent with ``send_columns`` once ``flush_rows`` rows have gathered or ``flush_seconds`` have
passed since the last send, and always on :meth:`Recorder.close`.

Entities: ``/world`` (scene), ``/controllers/<key>/{phi,dphi,predicate,symbol}``,
``/policy/<program>`` (graph), ``/log/...`` (text), ``/learning/...`` (curves, Q-values),
``/procedural/tree``, ``/program``. Timelines: ``sim_time``, ``tick`` (both continuous across
episodes) and ``episode``.
"""

from __future__ import annotations

import os
import time
from typing import Any, Mapping

import rerun as rr

from cbl.errors import CblUsageError, did_you_mean
from cbl.lang.checked import CheckedProgram
from cbl.record import paths as P
from cbl.record.blueprint import make_blueprint, possible_keys
from cbl.record.clock import Clock
from cbl.record.events import Events, Stamp
from cbl.record.graph import PolicyGraph, action_label, state_label
from cbl.record.learning import Learning, QValues, TreeText, q_text, reward_per_transition
from cbl.record.program_doc import document, programs_under
from cbl.record.scene import PlantScene
from cbl.record.signals import ControllerSignals
from cbl.record.target import kind_of, open_stream
from cbl.runtime.observer import Observer, TickView
from cbl.runtime.results import Binding, EpisodeResult, ProgramResult, State, Transition

FLUSH_ROWS = 4096  # buffered rows that make an action's or episode's end flush ...
FLUSH_SECONDS = 1.0  # ... or wall seconds since the last flush, so a live viewer keeps up
_LEVEL = {"goal": rr.TextLogLevel.INFO, "plant": rr.TextLogLevel.ERROR}


class Recorder(Observer):
    """Records a run to ``rec_target``: ``FILE.rrd``, a viewer URL (``rerun+http://...``) or
    ``"spawn"``. ``every``: record every N-th tick (``tick_every``). ``q_values(state)`` gives
    ``(action, value)`` pairs for states of the top ``program``; ``tree_text()`` the procedural
    tree; both are read at each episode's end. Use as a context manager or call :meth:`close`."""

    def __init__(
        self,
        rec_target: str | os.PathLike[str],
        *,
        checked: CheckedProgram,
        program: str,
        plant: Any = None,
        every: int = 1,
        app_id: str = "cbl",
        recording_id: str | None = None,
        q_values: QValues | None = None,
        tree_text: TreeText | None = None,
        camera_every: int = 0,
        flush_rows: int = FLUSH_ROWS,
        flush_seconds: float = FLUSH_SECONDS,
    ):
        if program not in checked.programs:
            raise CblUsageError(f"cannot record unknown program '{program}'"
                                + did_you_mean(program, list(checked.programs)))
        if not isinstance(every, int) or isinstance(every, bool) or every < 1:
            raise CblUsageError(f"record every N ticks needs N >= 1, not {every!r}")
        self.tick_every = every
        self.checked, self.program, self.plant = checked, program, plant
        # programs that stand for one action run on its own (the REPL's `:run ACTION`), by the
        # action's text: logged as that action, with no policy graph and no program end
        self.actions: dict[str, str] = {}
        self.target = os.fspath(rec_target)
        self.kind = kind_of(rec_target)
        self.flush_rows, self.flush_seconds = flush_rows, flush_seconds
        self._flushed = time.monotonic()
        self.scene = PlantScene(plant, camera_every)
        blueprint = make_blueprint(possible_keys(checked), programs_under(checked, program),
                                   self.scene.camera_names, self.scene.eye())
        self.rec = open_stream(rec_target, blueprint, app_id=app_id, recording_id=recording_id)
        self.clock = Clock(_dt(plant))
        self.signals = ControllerSignals()
        self.graphs: dict[str, PolicyGraph] = {}
        self.learning = Learning(q_values, tree_text)
        self.events = Events()
        self.closed = False
        self._drawn = False
        self._log_static()

    # --- hooks -----------------------------------------------------------------------------

    def on_episode_start(self, episode: int, scene: str | None, seed: int) -> None:
        self.clock.start_episode(episode)
        self._sync()
        self._draw()
        # the reset pose, so the robot stands where it is before the first tick is recorded
        self.scene.sample(self.clock.global_tick(), self.clock.global_time(), self.rec)
        self._text(f"{P.LOG}/episode", f"episode {episode} begins: scene {scene or '-'}, seed {seed}")

    def on_program_start(self, program: str, depth: int, state: State) -> None:
        self._sync()
        if not self._drawn:  # a run without episodes (the REPL)
            self._draw()
        if program in self.actions:
            return
        graph = self._graph(program)
        if graph.visit(state):
            self._log_graph(program)
        self._text(P.path(P.LOG, program), f"{'  ' * depth}{program} starts in {state_label(state)}")

    def on_action_start(self, program: str, depth: int, state: State, action: str,
                        binding: Binding) -> None:
        self._sync()
        bound = f"  [{', '.join(f'{s} -> {e}' for s, e in binding)}]" if binding else ""
        if program in self.actions:
            self._text(P.path(P.LOG, "actions"), f"{action}{bound} runs")
            return
        self._text(P.path(P.LOG, program), f"{'  ' * depth}{state_label(state)}: {action}{bound}")
        if depth == 0 and self.learning.q_values is not None:
            self._text(f"{P.LOG}/q", q_text(state, self.learning.q_values(state)))

    def on_tick(self, view: TickView) -> None:
        clock = self.clock
        clock.at(view.tick, view.time)
        tick, time = clock.global_tick(), clock.global_time()
        self.signals.add(tick, time, view.primitives, self.rec)
        self.scene.sample(tick, time, self.rec)
        if self.scene.images_due():
            clock.stamp(self.rec)
            self.scene.images(self.rec)

    def on_transition(self, t: Transition) -> None:
        self.clock.at_time(t.time)
        action = self.actions.get(t.program)
        if action is not None:
            self._text(P.path(P.LOG, "actions"), f"{action}: {t.reason} after {t.ticks} ticks")
            self._maybe_flush()
            return
        self._graph(t.program).transition(t)
        self._log_graph(t.program)
        reward = f" reward {t.reward:g}" if t.reward else ""
        self._text(P.path(P.LOG, t.program),
                   f"{'  ' * t.depth}{state_label(t.state)} --{t.action_text}--> "
                   f"{state_label(t.next_state)}{reward}  ({t.reason}, {t.ticks} ticks)")
        self._maybe_flush()

    def on_restore(self, reason: str, count: int) -> None:
        self._text(f"{P.LOG}/episode", f"the scene is put back ({count} this episode): {reason}",
                   rr.TextLogLevel.WARN)

    def on_program_end(self, result: ProgramResult, depth: int) -> None:
        if result.program in self.actions:
            return
        self._sync()
        own = sum(1 for t in result.transitions if t.depth == depth)
        nested = len(result.transitions) - own
        self._text(P.path(P.LOG, result.program),
                   f"{'  ' * depth}{result.program} ends: {result.outcome}, predicate "
                   f"{result.predicate}, {own} transitions"
                   + (f" (and {nested} of the programs it ran)" if nested else "")
                   + f", {result.ticks} ticks",
                   _LEVEL.get(result.outcome, rr.TextLogLevel.WARN))

    def on_episode_end(self, result: EpisodeResult, context: Mapping[str, object]) -> None:
        last = result.result.transitions[-1].time if result.result.transitions else 0.0
        time = float(self.plant.time) if self.plant is not None else last
        self.clock.end_episode(result.result.ticks, time)
        graph = self.graphs.get(self.program)
        self.learning.episode(self.rec, self.events, self._stamp(), result,
                              list(graph.states) if graph else [])
        self._log_tree()
        msg = (f"episode {result.episode} ends: {result.result.outcome}, reward {result.reward:g} "
               f"over {len(result.top_transitions)} transitions "
               f"({reward_per_transition(result):.3f} per transition)")
        if result.message:
            msg += f"; {result.message}"
        self._text(f"{P.LOG}/episode", msg, _LEVEL.get(result.result.outcome, rr.TextLogLevel.WARN))
        self._maybe_flush()

    def follow_on(self, episodes: list[tuple[int, int, float]]) -> None:
        """This recording goes on after ``episodes`` (number, ticks, plant time) recorded in another:
        the timelines of a resumed run's recording follow on from the stopped run's."""
        self.clock.follow_on(episodes)

    def read_learner(self, q_values: QValues | None, tree_text: TreeText | None) -> None:
        """Where the next runs' Q-values and trees come from (the REPL runs several programs
        that learn into one recording, each with its own learner)."""
        self.learning.q_values, self.learning.tree_text = q_values, tree_text

    def on_learned(self, program: str) -> None:
        """A run that learned outside an episode (the REPL's ``:run``) has ended: the Q-values
        of the states ``program`` has visited (under ``/learning/q/PROGRAM``: a session may
        run several programs that learn) and the procedural tree, at the time it ended."""
        graph = self.graphs.get(program)
        self.learning.values(self.events, self._stamp(), list(graph.states) if graph else [],
                             program)
        self._log_tree()
        self._maybe_flush()

    # --- output ----------------------------------------------------------------------------

    def flush(self) -> None:
        """Send the buffered per-tick rows and events now."""
        self.signals.flush(self.rec, self.clock.index)
        self.scene.flush(self.rec, self.clock.index)
        self.events.flush(self.rec)
        self._flushed = time.monotonic()

    def _maybe_flush(self) -> None:
        """Each send costs 0.1-0.3 ms whatever its size: send many rows at once, but not late."""
        pending = self.signals.pending + self.scene.pending + self.events.pending
        if pending >= self.flush_rows or time.monotonic() - self._flushed >= self.flush_seconds:
            self.flush()

    def close(self) -> None:
        """Flush and disconnect; the file is complete afterwards. Safe to call twice."""
        if self.closed:
            return
        self.closed = True
        try:
            self.flush()
            self.rec.flush()
        except RuntimeError as e:  # a viewer that went away: rerun reports it on flush
            raise CblUsageError(f"recording to '{self.target}' failed: {str(e).splitlines()[0]}") from None
        finally:
            self.rec.disconnect()

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- internals -------------------------------------------------------------------------

    def _sync(self) -> None:
        if self.plant is not None:
            self.clock.at_time(float(self.plant.time))

    def _graph(self, program: str) -> PolicyGraph:
        g = self.graphs.get(program)
        if g is None:
            p = self.checked.programs.get(program)
            g = self.graphs[program] = (PolicyGraph(p.goals, [action_label(a) for a in p.actions])
                                        if p else PolicyGraph())
        return g

    def _draw(self) -> None:
        self.clock.stamp(self.rec)
        self.scene.draw(self.rec)
        self._drawn = True

    def _stamp(self) -> Stamp:
        return self.clock.episode, self.clock.global_tick(), self.clock.global_time()

    def _log_tree(self) -> None:
        """The procedural tree now, when it changed (Learning.tree) and the run learns one."""
        if self.learning.tree_text is not None:
            self.clock.stamp(self.rec)
            self.learning.tree(self.rec)

    def _log_graph(self, program: str) -> None:
        self.events.graph(self._stamp(), P.path(P.POLICY, program), self._graph(program).snapshot())

    def _text(self, path: str, text: str, level: str = rr.TextLogLevel.INFO) -> None:
        self.events.text(self._stamp(), path, text, level)

    def _log_static(self) -> None:
        self.rec.log(P.WORLD, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self.rec.log(P.PROGRAM, rr.TextDocument(document(self.checked, self.program)), static=True)


def _dt(plant: Any) -> float | None:
    dt = getattr(plant, "control_dt", None)
    return float(dt) if isinstance(dt, (int, float)) and dt > 0 else None
