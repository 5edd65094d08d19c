"""Run parameters of the interpreter: tick budgets, the control law, predicate settings."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping


@dataclass(frozen=True)
class RunParams:
    """Settings of one run. Times are in control ticks of the plant (``plant.control_dt``).

    ``action_ticks``: the tick budget of one action execution (LANGUAGE.md s.8: an action runs
    until the state changes, all its primitives sit at ``1`` or ``-``, or this budget ends).
    ``min_ticks``: an action runs at least this long before "all primitives at 1 or -" may end
    it, so re-running a converged controller is a real attempt, not an empty step.
    ``episode_ticks``: a safety budget over a whole episode (0: none).
    ``law``, ``gain``, ``max_step``, ``damping``: passed to the composite controller.
    ``predicate``: keyword options of the convergence estimator.
    ``undefined_after``: ticks a reference must be missing before a predicate turns ``-``.
    ``restores``: how often in one episode the experimenter puts the scene back when the plant
    reports a problem it can mend (:meth:`~cbl.runtime.plant.Plant.status` with
    ``restorable()`` true: the object fell out of play). The scene is the episode's own draw
    again, the robot at home, the predicates start over, and the episode goes on: the bindings
    that failed in it stay failed, so cycle-through tries the next one (the paper's s.4.3).
    0: such a report ends the episode, like any other.
    """

    action_ticks: int = 600
    min_ticks: int = 25
    episode_ticks: int = 0
    default_limit: int = 50
    law: str = "pinv"
    gain: float = 1.0
    max_step: float | None = None
    damping: float | None = None
    predicate: Mapping[str, Any] = field(default_factory=dict)
    undefined_after: int = 5
    restores: int = 0

    def __post_init__(self) -> None:
        for name, least in (("action_ticks", 1), ("min_ticks", 0), ("episode_ticks", 0),
                            ("default_limit", 1), ("undefined_after", 1), ("restores", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < least:
                raise ValueError(f"{name} must be a whole number >= {least}, not {v!r}")
        for name in ("gain", "max_step", "damping"):
            v = getattr(self, name)
            if v is None and name != "gain":
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{name} must be a finite number, not {v!r}")
        # (a gain of 0 never moves the robot: every run would end at its limits)
        for name, ok, why in (("gain", self.gain > 0, "> 0"),
                              ("max_step", self.max_step is None or self.max_step > 0, "> 0"),
                              ("damping", self.damping is None or self.damping >= 0, ">= 0")):
            if not ok:
                raise ValueError(f"{name} must be {why}, not {getattr(self, name)!r}")
        from cbl.control.compose import LAWS

        if self.law not in LAWS:
            raise ValueError(f"law must be one of {', '.join(LAWS)}, not {self.law!r}")
        if not isinstance(self.predicate, Mapping):
            raise ValueError(f"predicate must be a table of options, not {self.predicate!r}")
        _check_predicate(self.predicate)

    def composite_options(self) -> dict[str, Any]:
        opts: dict[str, Any] = {"law": self.law, "gain": self.gain}
        if self.max_step is not None:
            opts["max_step"] = self.max_step
        if self.damping is not None:
            opts["damping"] = self.damping
        return opts


def _check_predicate(options: Mapping[str, Any]) -> None:
    """The convergence estimator's options, as it takes them: known names, finite numbers
    (epsilon_abs may be none), in the ranges it accepts."""
    import inspect

    from cbl.control.predicate import ConvergenceEstimator
    from cbl.errors import CblError

    known = [p for p in inspect.signature(ConvergenceEstimator.__init__).parameters if p != "self"]
    for k, v in options.items():
        if k not in known:
            raise ValueError(f"predicate: unknown option '{k}' (known: {', '.join(known)})")
        if v is None and k == "epsilon_abs":  # (its default: the relative test)
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"predicate.{k} must be a finite number, not {v!r}")
    try:
        ConvergenceEstimator(**options)
    except CblError as e:
        raise ValueError(f"predicate: {e.message}") from None
