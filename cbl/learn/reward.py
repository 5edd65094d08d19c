"""The paper's figure of merit (the reward rule itself is the runtime's:
:class:`cbl.runtime.reward.RewardFunction`, re-exported here).

Figure of merit (paper s.4.3.1, Fig. 5): the average reward per state transition of an episode,
``reward_per_transition(total, transitions)``, normalised by the optimal policy's value for the
same program and scene, ``normalised(rpt, optimum)``. The optimal policy earns the goal reward
once in the fewest transitions n_min, so its value is ``R_goal / n_min``
(``optimal_reward_per_transition``). n_min is either given by the program's author or measured:
after learning, run the greedy policy (``QTable.choose(state, explore=False)``, procedural
choices by rank) a few times per scene and keep the best value per scene (:class:`Optimum`).
Normalising each episode by its own scene's optimum keeps scene mixes comparable (a hidden
object costs a SACCADETRACK first); an epsilon-greedy learner (epsilon = 0.2) then tops out
near 0.8, as in the paper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable

from cbl.errors import CblDataError
from cbl.learn import jsoncheck as jc
from cbl.runtime.reward import RewardFunction

__all__ = ["RewardFunction", "reward_per_transition", "optimal_reward_per_transition",
           "normalised", "Optimum", "best_per_scene"]


def reward_per_transition(total_reward: float, transitions: int) -> float:
    """An episode's average reward per state transition (0 for an episode with none)."""
    if transitions < 0:
        raise CblDataError(f"an episode cannot have {transitions} transitions")
    return float(total_reward) / transitions if transitions else 0.0


def optimal_reward_per_transition(goal_reward: float, min_transitions: int) -> float:
    """The optimal policy's value: the goal reward earned once in ``min_transitions``."""
    if min_transitions < 1:
        raise CblDataError(f"an optimal policy needs at least 1 transition, not {min_transitions}")
    return float(goal_reward) / min_transitions


def normalised(reward_per_transition: float, optimum: float) -> float:
    """``reward_per_transition / optimum``: 1 for an optimal episode (not clipped, so a
    mis-measured optimum shows as values above 1)."""
    if not math.isfinite(optimum) or optimum <= 0.0:
        raise CblDataError(f"the optimum reward per transition must be positive, not {optimum}")
    return float(reward_per_transition) / optimum


@dataclass
class Optimum:
    """The best reward per transition seen per scene in greedy (no-exploration) runs."""

    best: dict[str, float] = field(default_factory=dict)

    def observe(self, scene: str, total_reward: float, transitions: int) -> None:
        v = reward_per_transition(total_reward, transitions)
        if v > self.best.get(scene, 0.0):
            self.best[scene] = v

    def of(self, scene: str) -> float:
        """The optimum of ``scene``; CblDataError if no greedy run there reached a reward."""
        if scene not in self.best:
            known = ", ".join(sorted(self.best)) or "none"
            raise CblDataError(f"no optimum measured for scene '{scene}' (measured: {known})")
        return self.best[scene]

    def normalise(self, scene: str, total_reward: float, transitions: int) -> float:
        return normalised(reward_per_transition(total_reward, transitions), self.of(scene))

    def to_json(self) -> dict[str, Any]:
        return {"best": dict(self.best)}

    @classmethod
    def from_json(cls, d: Any, where: str = "optimum") -> Optimum:
        best = jc.obj(jc.key(jc.obj(d, where), "best", where), f"{where}.best")
        return cls({jc.string(k, f"{where}.best"): jc.number(v, f"{where}.best.{k}", 0.0)
                    for k, v in best.items()})


def best_per_scene(runs: Iterable[tuple[str, float, int]]) -> Optimum:
    """The :class:`Optimum` of greedy runs given as ``(scene, total_reward, transitions)``."""
    o = Optimum()
    for scene, total, n in runs:
        o.observe(scene, total, n)
    return o
