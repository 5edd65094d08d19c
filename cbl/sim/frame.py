"""The robot frame of a description versus MuJoCo's world frame.

MuJoCo's world is right-handed. Dexter's description uses the paper's frame (x ahead, z up, the
robot's left toward -y), which is MuJoCo's world mirrored in y. A frame is a sign per axis, so
it is its own inverse and maps positions, velocities and Jacobian rows alike.
"""

from __future__ import annotations

import numpy as np

from cbl.errors import CblResourceError

FRAMES = {"world": (1.0, 1.0, 1.0), "mirror_y": (1.0, -1.0, 1.0)}


def frame_signs(name: str, where: str) -> np.ndarray:
    """The sign vector (3,) of frame ``name``: robot = signs * world, world = signs * robot."""
    if name not in FRAMES:
        raise CblResourceError(f"{where}: unknown frame '{name}'; frames: {', '.join(FRAMES)}")
    return np.array(FRAMES[name])
