"""Synthetic contexts from a robot's scenes, and the paper's handedness rule as an oracle.

For tests and benchmarks of the learners without a simulator: ``scene_context`` draws an
object from a scene's ranges (robot description) and returns the context features a perfect
perception would report; ``paper_effector`` is the rule the paper's Fig. 8 tree recovers
(large -> both arms; moving toward -y -> left; toward +y -> right; still -> the object's side).
"""

from __future__ import annotations

import math

import numpy as np

from cbl.errors import CblResourceError, did_you_mean
from cbl.robot import Range, Robot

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


def _draw(r: Range, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(np.array(r.low), np.array(r.high))
