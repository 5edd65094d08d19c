"""Cycle-through: which resources run an abstract action, and whether they made its transition.

The interpreter asks :class:`CycleThrough` for the binding of each step of a controller action
(:meth:`CycleThrough.bind`) and tells it how the step went (:meth:`CycleThrough.judge`). Per
action and episode it keeps the binding under test, those that failed, and the context the
outcome is recorded in; it records every outcome with the binder (psi's training data). The
rules are those of docs/language.md, "Running and learning": an engaged controller is kept, a
failed binding is not tried again in the episode until every compatible one has failed (the
paper's "cycle-through"), a choice made before a context feature was perceived is made again
once it is, and a binding fails by its predicates, by the learned values, or at its
``LOSSES_TO_FAIL``-th loss of a reference it had. It reads the predicates and the plant's
signals and context; it runs nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping

from cbl.errors import CblRuntimeError
from cbl.lang.checked import ControllerAction
from cbl.robot import Robot
from cbl.runtime.binding import Binder, compatible_bindings, controller_key, keys_of
from cbl.runtime.plant import Plant
from cbl.runtime.predicates import CONVERGED, MOVING, UNDEFINED, UNKNOWN, Predicate
from cbl.runtime.results import Binding


LOSSES_TO_FAIL = 3  # a binding that loses a reference it had this often in an episode has failed


@dataclass
class _Cycle:
    """Cycle-through state of one abstract action within one episode."""

    action: ControllerAction
    current: Binding | None = None
    failed: set[Binding] = field(default_factory=set)
    pending: bool = False
    succeeded: bool = False
    context: dict[str, object] | None = None  # the context the current binding is judged in
    losses: int = 0  # times the current binding lost a reference it had


class CycleThrough:
    """The bindings of one interpreter's controller actions, episode by episode.

    ``predicates`` is the interpreter's own dict (controller key -> predicate), read as it
    changes."""

    def __init__(self, robot: Robot | None, binder: Binder, plant: Plant,
                 predicates: Mapping[str, Predicate]):
        self.robot = robot
        self.binder = binder
        self.plant = plant
        self.only: frozenset[str] | None = None
        self._predicates = predicates
        self._cycles: dict[str, _Cycle] = {}
        self._compatible: dict[tuple[str, frozenset[str] | None], list[Binding]] = {}
        self._had_reference: set[str] = set()  # controllers that have had a reference since their last loss this episode
        self._driven: set[str] = set()  # controllers that ended a step they ran at 0 or 1
        # controllers psi chose while context features were unknown -> those features
        self._provisional: dict[str, frozenset[str]] = {}
        self._earned: set[str] = set()  # controllers engaged at a rewarded or goal transition
        self._wins: list[tuple[ControllerAction, dict[str, object], Binding]] = []

    # --- the episode -----------------------------------------------------------------------

    def begin_episode(self, only: frozenset[str] | None) -> None:
        """No action has a binding under test or a failed one; ``only`` restricts them."""
        self.only = only
        self._cycles.clear()
        self._earned.clear()
        self._wins.clear()
        self.forget()

    def forget(self) -> None:
        """The predicates start over (a new episode, a restored scene): no controller has had
        a reference, been driven, or been chosen provisionally."""
        self._had_reference.clear()
        self._driven.clear()
        self._provisional.clear()

    def compatible(self, action: ControllerAction) -> list[Binding]:
        """The bindings ``action`` may run with (within ``only``), in the robot's order."""
        compatible = self._compatible.get((action.text, self.only))
        if compatible is None:
            compatible = compatible_bindings(action, self.robot, self.only)
            self._compatible[(action.text, self.only)] = compatible
        if not compatible:
            raise CblRuntimeError(f"no resources can be bound to '{action.text}'"
                                  + (f" within only {sorted(self.only)}" if self.only else ""))
        return compatible

    def chooses(self, action: ControllerAction) -> bool:
        """Has ``action`` (bound at least once within this ``only``) more than one binding?"""
        return len(self._compatible.get((action.text, self.only), ())) > 1

    def drove(self, keys: Iterable[str], preds: Iterable[Predicate]) -> None:
        """A step ran these controllers; those at ``0`` or ``1`` at its end are engaged."""
        self._driven.update(k for k, pred in zip(keys, preds) if pred.symbol in (MOVING, CONVERGED))

    def earn(self, keys: Iterable[str]) -> None:
        """The program earned a reward or reached its goal with these controllers bound: those
        engaged (``0`` or ``1``) earned it."""
        preds = self._predicates
        self._earned.update(k for k in keys if k in preds and preds[k].symbol in (MOVING, CONVERGED))

    # --- choosing --------------------------------------------------------------------------

    def bind(self, action: ControllerAction, engaged: Mapping[str, str]) -> Binding:
        """The resources for ``action`` now. ``engaged``: each potential of the program's state
        -> the controller its item shows (the one last bound for it).

        A controller the program's state shows engaged (its predicate ``0`` or ``1``: it has a
        reference) is kept: in state (X, 0, 0) reached by ``touch <| reach`` with the right
        hand, ``touch`` means that touch, the one whose predicate the state reports, not a
        touch with another hand. Within that, a binding under test keeps running; one that
        failed is not tried again this episode until every option has failed (the paper's
        cycle-through); otherwise the binder's ranking (psi) decides. A choice psi made while
        a context feature was unknown (a moving ball's velocity at its first sight) is made
        again at the first step that begins with it perceived (:meth:`_choose_again`)."""
        compatible = self.compatible(action)
        if len(compatible) == 1:
            return compatible[0]
        cyc = self._cycles.setdefault(action.text, _Cycle(action))
        if cyc.current is not None and (cyc.pending or cyc.succeeded) \
                and self._keeps_engaged(engaged, action, cyc.current):
            if self._provisional:
                context = self.plant.context()
                if self._informed(action, cyc.current, context):
                    self._choose_again(action, cyc, compatible, context)
            return cyc.current
        self._settle(cyc)
        context = self.plant.context()
        ranking = [b for b in self.binder.rank(action, context, self.only) if b in compatible]
        ranking = ranking or compatible
        fresh = [b for b in ranking if b not in cyc.failed]
        keeping: list[Binding] = []
        if not fresh:  # every option failed this episode: cycle again from the best
            cyc.failed.clear()
            fresh = ranking
        else:
            keeping = [b for b in fresh if self._keeps_engaged(engaged, action, b)]
            if keeping and self._informed(action, keeping[0], context) and \
                    self._prefers(action, context, fresh[0], keeping[0]):
                keeping = []  # the engaged controllers were chosen before the context was known
        cyc.current = self._with_references(keeping or fresh)
        cyc.pending = False
        cyc.succeeded = False
        cyc.losses = 0
        self._note_unknown(action, cyc.current, context)
        return cyc.current

    def _note_unknown(self, action: ControllerAction, binding: Binding,
                      context: Mapping[str, object]) -> None:
        """Remember which context features were unknown when psi chose ``binding`` (a moving
        ball's velocity at its first sight): that choice is made again once they are known
        (:meth:`_informed`). A controller kept because it is engaged keeps what it was
        chosen with."""
        unknown = frozenset(k for k, v in context.items() if v is None)
        for key in keys_of(action, binding):
            if key in self._driven:
                continue  # engaged before this choice: not chosen now
            if unknown:
                self._provisional[key] = unknown
            else:
                self._provisional.pop(key, None)

    def _informed(self, action: ControllerAction, binding: Binding,
                  context: Mapping[str, object]) -> bool:
        """Was one of ``binding``'s controllers chosen while a context feature was unknown
        that is known in ``context``? Asked once: such a controller is no longer provisional."""
        informed = False
        for key in keys_of(action, binding):
            unknown = self._provisional.get(key)
            if unknown and any(context.get(k) is not None for k in unknown):
                del self._provisional[key]
                informed = True
        return informed

    def _prefers(self, action: ControllerAction, context: Mapping[str, object],
                 better: Binding, than: Binding) -> bool:
        """Does the binder's model rate ``better`` strictly above ``than`` in ``context``? A
        binder without one (no procedural model) never does."""
        prefers = getattr(self.binder, "prefers", None)
        return better != than and prefers is not None and bool(prefers(action, context, better, than))

    def _choose_again(self, action: ControllerAction, cyc: _Cycle, compatible: list[Binding],
                      context: Mapping[str, object]) -> None:
        """psi chose ``cyc.current`` before the context was known, and now it is: the choice
        is made again with what is perceived now. A better-rated binding replaces the current
        one, which is let go unjudged (it answered a question asked without the facts); the
        outcome of whichever binding runs on is recorded with the context of this choice."""
        ranking = [b for b in self.binder.rank(action, context, self.only)
                   if b in compatible and b not in cyc.failed]
        if cyc.context is not None:
            cyc.context = dict(context)
        if not ranking:
            return
        best = self._with_references(ranking)
        if self._prefers(action, context, best, cyc.current):
            cyc.current, cyc.pending, cyc.succeeded, cyc.losses = best, False, False, 0
            cyc.context = None

    def _with_references(self, ranked: list[Binding]) -> Binding:
        """The best-ranked binding among those whose feedback signals are defined now for the
        most primitives. A controller without a reference cannot run (its predicate is ``-``
        at once): with the right hand on the ball, ``touch`` binds the right hand, not a left
        one that would end the step in (1, 0, -) having done nothing. Where the signals do not
        tell the options apart (no hand touches yet; every arm sees the same target), psi's
        ranking decides."""
        if len(ranked) == 1:
            return ranked[0]
        signal = self.plant.signal
        counts = [sum(signal(s) is not None for s, _ in b) for b in ranked]
        return ranked[counts.index(max(counts))]

    def _keeps_engaged(self, engaged: Mapping[str, str], action: ControllerAction,
                       binding: Binding) -> bool:
        """Does ``binding`` bind every primitive whose potential the state shows engaged (its
        current controller at ``0`` or ``1``, and that controller has ended a step it ran at
        ``0`` or ``1`` this episode) to that same controller? A controller let go for want of
        a reference is not engaged when the reference appears later (the head found the ball):
        the choice made before the object was perceived is not kept, psi ranks again with what
        is seen."""
        for p, (s, e) in zip(action.primitives, binding):
            key = engaged.get(p.potential)
            if key is None or key == controller_key(p.potential, s, e) or key not in self._driven:
                continue
            pred = self._predicates.get(key)
            if pred is not None and pred.symbol in (MOVING, CONVERGED):
                return False
        return True

    # --- judging ---------------------------------------------------------------------------

    def judge(self, action: ControllerAction, binding: Binding, reason: str,
               verdict: Callable[[bool | None], bool | None] | None = None) -> None:
        """After a step of ``action``: did its binding make the declared transition?

        By the predicates: yes when all its primitives are at ``1``; no when they settle (or
        the budget ends) short of that. The program's policy has the last word (``verdict``): a
        learned one judges by its values whether the step went where it should, and has no
        opinion while its values cannot tell (the paper's concurrent learner, who "does not
        know if this is due to having a poor declarative or poor procedural policy"), which
        leaves the binding in place. The values fault a binding only where its controllers
        stopped short, or ran out of time: not while one of them still moves (a converged
        reach moving again as the touch presses: the state went back, the hand is still at
        work), and not when all of them converged on the way to another state (psi's question
        is Pr(p = 1), paper Eq. 10: a reach converging from (1, 0, 0) to (1, 1, 0) made its
        transition, whatever the values make of that state). Such a binding stays under test.
        A step that left the state as it was is put to the values even with every controller
        at ``1``: re-running the right arm, converged short of a ball on the left, does nothing,
        and failing it is what moves cycle-through on to the other arms. A step that lost a
        reference the binding had is not put to the policy: the binding fails at its
        ``LOSSES_TO_FAIL``-th loss of a reference it had (contact made, then lost: the hand
        pushed the object away), not at a first bounce; a controller's failure fails every
        binding in progress that uses that controller.

        The outcome is recorded with the context seen when the action's first binding of the
        episode had a reference (the object as it was when the choice was put to the test,
        not where a wrong choice may have pushed it): every option tried in that episode is
        an answer to the same question. A binding that has had no reference at all is not
        judged: it is let go, so the next choice is ranked again with what is perceived by
        then."""
        keys = [controller_key(p.potential, s, e) for p, (s, e) in zip(action.primitives, binding)]
        symbols = [self._predicates[k].symbol for k in keys]
        # a loss is a reference had since the last loss, now gone: a step that begins and ends
        # without it (the ball is still out of view) loses nothing more
        lost = {k for k, x in zip(keys, symbols) if x == UNDEFINED and k in self._had_reference}
        self._had_reference -= lost
        self._had_reference.update(k for k, p in self._predicates.items()
                                   if p.symbol in (MOVING, CONVERGED))
        if lost:
            self._fail_using(lost, losses=LOSSES_TO_FAIL)
        cyc = self._cycles.get(action.text)
        if cyc is None or cyc.current != binding or binding in cyc.failed:
            return
        if cyc.context is None:
            if all(x in (UNDEFINED, UNKNOWN) for x in symbols) and reason != "budget":
                cyc.current, cyc.pending = None, False
                return
            cyc.context = dict(self.plant.context())
        if all(x == CONVERGED for x in symbols):
            by_predicates: bool | None = True
        elif reason in ("settled", "budget"):
            by_predicates = False
        else:
            by_predicates = None
        if verdict is None or (lost and by_predicates is None):
            # a step that lost a reference the binding had (contact bounced off) is left to
            # the count of losses: the values would call it a failure at the first bounce
            ok = by_predicates
        else:
            ok = verdict(by_predicates)
            if ok is False and (by_predicates is None and MOVING in symbols
                                or by_predicates is True and reason == "state"):
                ok = None  # not stopped short: the values cannot fault these resources
        if ok is True and not cyc.succeeded:
            cyc.succeeded, cyc.pending = True, False  # recorded when it is let go (_settle)
        elif ok is False:
            cyc.succeeded = False
            self._fail(cyc)
            if by_predicates is False:
                self._fail_using({k for k, x in zip(keys, symbols) if x != CONVERGED})
        elif ok is None and not cyc.succeeded:
            cyc.pending = True

    def _settle(self, cyc: _Cycle) -> None:
        """A binding that made its declared transition and is let go without having failed
        since (another binding is chosen, or the episode ends) is kept for the episode's end.
        Not recorded at once: a one-handed reach that makes contact with the large ball
        succeeds at that step and fails when the ball rolls away; that is one failure, not a
        success and a failure."""
        if cyc.succeeded and cyc.current is not None and cyc.current not in cyc.failed:
            self._wins.append((cyc.action, cyc.context or {}, cyc.current))
        cyc.succeeded = False

    def _record_wins(self) -> list[tuple[ControllerAction, Binding]]:
        """At the end of an episode (or at a restore), each binding kept by :meth:`_settle` is
        recorded: a success when its controllers were engaged when the program earned a reward
        or reached its goal, a failure otherwise (a right arm that converged short of a ball on
        the left made the step it was judged by, but the touch came from the left hand, or not
        at all). Returns the failures."""
        failed = []
        for action, context, binding in self._wins:
            earned = keys_of(action, binding) <= self._earned
            self.binder.record(action, context, binding, earned)
            if not earned:
                failed.append((action, binding))
        self._wins.clear()
        return failed

    def _fail(self, cyc: _Cycle) -> None:
        cyc.failed.add(cyc.current)
        cyc.pending = False
        context = cyc.context if cyc.context is not None else dict(self.plant.context())
        self.binder.record(cyc.action, context, cyc.current, False)

    def _fail_using(self, failed: set[str], *, losses: int = 0) -> None:
        """Every binding in progress this episode that runs one of the ``failed`` controllers
        has failed: touch with the right hand failing fails ``touch <| reach`` with the right arm
        and hand and ``touch`` with the right hand, wherever they are in progress. With
        ``losses``, a binding fails only at its ``losses``-th loss of a reference (contact
        that bounces once is not a failure; contact lost again and again is)."""
        for cyc in self._cycles.values():
            if cyc.current is None or cyc.current in cyc.failed:
                continue
            if keys_of(cyc.action, cyc.current) & failed:
                cyc.losses += 1
                if cyc.losses >= losses:
                    cyc.succeeded = False
                    self._fail(cyc)

    # --- the experimenter and the end ------------------------------------------------------

    def restore(self) -> None:
        """The scene is put back: a binding in progress, or let go since the last restore
        without having earned a reward, failed (the object fell while it ran, or after it made
        its step), is recorded as such and is not tried again this episode until every option
        has failed. One whose controllers were engaged when the program earned a reward is the
        success it was, as at the end of an episode. No binding is under test after it."""
        for cyc in self._cycles.values():
            if cyc.current is None or cyc.current in cyc.failed:
                continue
            if keys_of(cyc.action, cyc.current) <= self._earned:
                cyc.succeeded, cyc.pending = True, False
                self._settle(cyc)  # kept for the record below, and let go
                cyc.current = None
            elif cyc.pending:
                self.judge(cyc.action, cyc.current, "budget")
        for action, binding in self._record_wins():  # let go after their step, no reward since
            cyc = self._cycles.get(action.text)
            if cyc is not None:
                cyc.failed.add(binding)
        self._earned.clear()
        for cyc in self._cycles.values():
            if cyc.current is not None and cyc.current not in cyc.failed:
                self._fail(cyc)
            cyc.current, cyc.pending, cyc.succeeded, cyc.losses = None, False, False, 0

    def end_episode(self) -> None:
        """A binding still in progress is a success when its controllers were engaged at a
        reward or the goal (the goal came while the reach of ``touch <| reach`` still moved),
        else judged by its predicates; every success not failed since is recorded."""
        for cyc in self._cycles.values():
            if cyc.pending and cyc.current is not None:
                if keys_of(cyc.action, cyc.current) <= self._earned:
                    cyc.succeeded, cyc.pending = True, False
                else:
                    self.judge(cyc.action, cyc.current, "budget")
        for cyc in self._cycles.values():
            self._settle(cyc)
        self._record_wins()
