"""Eyes that render: the cameras' images, segmented for highly saturated pixels, as blobs.

The option behind ``MujocoPlant(render=True)``: each percept renders both head cameras
(MuJoCo's OpenGL renderer; headless it needs ``MUJOCO_GL=egl`` or ``osmesa`` set before
``mujoco`` is first imported), keeps the pixels whose saturation (max - min) / max and value
are high, and reports their centroid and the radius of a disc of their area. Occlusion and
partial views come out of the image itself. Shadows and reflections are off (7x faster on a
CPU renderer, and a shadow on the ball is not what a saturation detector looks at).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from cbl.errors import CblPlantError
from cbl.sim.binding import Vision
from cbl.sim.vision import Blob

SATURATION = 0.6  # (max - min) / max of a target pixel
VALUE = 0.08  # max channel / 255 of a target pixel (its shaded side too)
MIN_PIXELS = 4  # fewer saturated pixels than this is no target


class Eyes:
    def __init__(self, m: mujoco.MjModel, vision: Vision):
        c = vision.cameras[0]
        try:
            self.renderer = mujoco.Renderer(m, c.height, c.width)
        except Exception as e:  # MuJoCo raises FatalError/RuntimeError without a GL context
            raise CblPlantError(f"render=True needs an OpenGL context ({e}); headless, set "
                                "MUJOCO_GL=egl (or osmesa) before cbl.sim is imported") from None
        flags = self.renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        self.vision = vision
        h, w = c.height, c.width
        self._rows, self._cols = np.mgrid[0:h, 0:w]

    def image(self, d: mujoco.MjData, camera: int) -> np.ndarray:
        self.renderer.update_scene(d, camera=camera)
        return self.renderer.render()

    def blobs(self, d: mujoco.MjData) -> tuple[Blob | None, Blob | None]:
        return tuple(segment(self.image(d, c.id), self._rows, self._cols)  # type: ignore
                     for c in self.vision.cameras)

    def close(self) -> None:
        self.renderer.close()


def saturated(img: np.ndarray) -> np.ndarray:
    """The mask of highly saturated, bright pixels of an RGB image (H x W x 3, uint8)."""
    hi = img.max(axis=2).astype(np.int16)
    lo = img.min(axis=2).astype(np.int16)
    return (hi > VALUE * 255) & ((hi - lo) > SATURATION * hi)


def segment(img: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> Blob | None:
    """The saturated region's centroid (pixel centres at +0.5) and equal-area radius."""
    mask = saturated(img)
    n = int(mask.sum())
    if n < MIN_PIXELS:
        return None
    u = float(cols[mask].mean()) + 0.5
    v = float(rows[mask].mean()) + 0.5
    return Blob(u, v, math.sqrt(n / math.pi))
