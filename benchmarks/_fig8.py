"""The rule of the paper's Fig. 8 for Dexter's reach, as the benchmark scripts apply it.

A large object (volume above 0.004 m^3) takes both arms; one moving along y faster than 0.05
m/s the arm on the side it moves toward; any other the arm on its own side (y < 0: left).
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

LARGE_VOLUME = 0.004  # m^3: between Dexter's small (<= 2.7e-4) and large (>= 7.2e-3) balls
STILL_SPEED = 0.05  # m/s along y
COLUMNS = ("position_y", "velocity_y", "volume")  # the context columns Fig. 8 splits on


def rule_arm(context: Mapping[str, Any]) -> str | None:
    """The arm of Fig. 8's rule for a perceived context; None while it is not perceived."""
    position, velocity, volume = (context.get(k) for k in ("position", "velocity", "volume"))
    if position is None or volume is None:
        return None
    if float(np.ravel(volume)[0]) > LARGE_VOLUME:
        return "arm_both"
    vy = float(np.ravel(velocity)[1]) if velocity is not None else 0.0
    if vy < -STILL_SPEED:
        return "arm_left"
    if vy > STILL_SPEED:
        return "arm_right"
    return "arm_left" if float(np.ravel(position)[1]) < 0.0 else "arm_right"
