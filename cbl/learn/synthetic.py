"""Synthetic contexts from a robot's scenes, and the paper's handedness rule as an oracle.

For tests and benchmarks of the learners without a simulator: ``scene_context`` draws an
object from a scene's ranges (robot description) and returns the context features a perfect
perception would report; ``paper_effector`` is the rule the paper's Fig. 8 tree recovers
(large -> both arms; moving toward -y -> left; toward +y -> right; still -> the object's side);
``train_by_cycling`` teaches a procedural policy that rule the way the interpreter would, by
cycle-through.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable, Mapping, Sequence

import numpy as np

from cbl.errors import CblResourceError, did_you_mean
from cbl.robot import Range, Robot

if TYPE_CHECKING:
    from cbl.learn.procedural import ProceduralPolicy

LARGE_RADIUS = 0.08  # m: between Dexter's small (<= 0.04) and large (>= 0.12) objects
STILL_SPEED = 0.05  # m/s along y


def scene_context(robot: Robot, scene: str, rng: np.random.Generator) -> dict[str, object]:
    """One object drawn from ``scene``: position, velocity, volume, locale, scale, motion."""
    if scene not in robot.scenes:
        raise CblResourceError(f"unknown scene '{scene}'{did_you_mean(scene, list(robot.scenes))}")
    s = robot.scenes[scene]
    radius = float(_draw(s.radius, rng)[0])
    position, velocity = _draw(s.position, rng), _draw(s.velocity, rng)
    vy = float(velocity[1])
    return {
        "position": position,
        "velocity": velocity,
        "volume": np.array([4.0 / 3.0 * math.pi * radius**3]),
        "locale": "left" if position[1] < 0 else "right",
        "scale": "large" if radius > LARGE_RADIUS else "small",
        "motion": "left" if vy < -STILL_SPEED else "right" if vy > STILL_SPEED else "still",
    }


def paper_effector(context: dict[str, object]) -> str:
    """The arm the paper's REACHTOUCH tree picks for a context from :func:`scene_context`."""
    if context["scale"] == "large":
        return "arm_both"
    if context["motion"] != "still":
        return f"arm_{context['motion']}"
    return f"arm_{context['locale']}"


def paper_binding_ok(context: dict[str, object], binding: Mapping[str, str]) -> bool:
    """Does ``binding`` (``{"reach.effector": "arm_left", "touch.effector": "hand_left", ...}``)
    follow the paper's rule: its arm :func:`paper_effector`'s, its hand (if any) on that arm?"""
    arm = paper_effector(context)
    for slot, resource in binding.items():
        if slot == "reach.effector" and resource != arm:
            return False
        if slot == "touch.effector" and resource != arm.replace("arm", "hand"):
            return False
    return True


def train_by_cycling(policy: ProceduralPolicy, action_key: str, robot: Robot, episodes: int,
                     rng: np.random.Generator,
                     ok: Callable[[dict[str, object], Mapping[str, str]], bool] = paper_binding_ok,
                     scenes: Sequence[str] | None = None) -> list[int]:
    """Cycle-through episodes on contexts drawn from ``scenes`` (default: all the robot's):
    try ``policy``'s bindings for ``action_key`` in rank order, recording each outcome, until one
    is ``ok``; refit once per episode. Returns the number of tries per episode."""
    names = list(scenes or robot.scenes)
    tries = []
    for _ in range(episodes):
        c = scene_context(robot, names[int(rng.integers(len(names)))], rng)
        k = 0
        for k, b in enumerate(policy.rank(action_key, c), 1):
            good = ok(c, b)
            policy.record(action_key, c, b, good)
            if good:
                break
        tries.append(k)
        policy.fit()
    return tries


def _draw(r: Range, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(np.array(r.low), np.array(r.high))
