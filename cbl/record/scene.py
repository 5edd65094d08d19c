"""What a plant lets the recording show of the world, found once from what the plant offers:

- ``plant.model`` and ``plant.data`` (the MuJoCo plant): geoms, body poses, contacts, forces;
- ``plant.scene_points()`` -> {name: (N, 3)}: points of a plant without a model (and extra
  points, such as the sensed target, of one with);
- ``plant.camera_images()`` -> {name: (H, W, 3) uint8}: camera views, every ``camera_every``
  recorded ticks (rendering costs milliseconds), named ahead by ``plant.camera_names``.

The recorder only reads: it never calls ``plant.signal`` (a plant may draw sensor noise there,
and an observer must not change what it watches).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import rerun as rr

from cbl.errors import CblPlantError
from cbl.record import paths as P
from cbl.record.points import ScenePoints


class PlantScene:
    def __init__(self, plant: Any, camera_every: int = 0):
        self.plant = plant
        self.mujoco: Any = None
        if plant is not None and hasattr(plant, "model") and hasattr(plant, "data"):
            from cbl.record.mujoco_scene import MujocoScene  # imports mujoco: only for its plant

            self.mujoco = MujocoScene(plant.model, plant.data)
        source = getattr(plant, "scene_points", None)
        self.points = ScenePoints(_checked(source)) if callable(source) else None
        self.cameras = getattr(plant, "camera_images", None) if camera_every > 0 else None
        self.camera_every = camera_every
        self.camera_names: tuple[str, ...] = tuple(getattr(plant, "camera_names", ()) or ())
        self._samples = 0

    @property
    def pending(self) -> int:
        return max(self.mujoco.pending if self.mujoco else 0, self.points.pending if self.points else 0)

    def eye(self) -> tuple[tuple[float, float, float], tuple[float, float, float]] | None:
        """Where the 3-D view should look from and at; None: Rerun's own choice."""
        return self.mujoco.eye() if self.mujoco is not None else None

    def draw(self, rec: rr.RecordingStream) -> None:
        """At an episode's start (the reset may have changed the scene)."""
        if self.mujoco is not None:
            self.mujoco.draw(rec)

    def sample(self, tick: int, time: float, rec: rr.RecordingStream) -> None:
        if self.mujoco is not None:
            self.mujoco.sample(tick, time)
        if self.points is not None:
            self.points.sample(tick, time, rec)

    def images_due(self) -> bool:
        """Whether this recorded tick renders the cameras (counts the ticks it is asked)."""
        due = self.cameras is not None and self._samples % self.camera_every == 0
        self._samples += 1
        return due

    def images(self, rec: rr.RecordingStream) -> None:
        """Render and log the camera views (the caller has stamped the time)."""
        for name, image in self.cameras().items():  # type: ignore[misc]
            rec.log(P.path(P.CAMERAS, str(name)), rr.Image(np.asarray(image)))

    def flush(self, rec: rr.RecordingStream, index: P.Indexer = P.index) -> None:
        if self.mujoco is not None:
            self.mujoco.flush(rec, index)
        if self.points is not None:
            self.points.flush(rec, index)


def _checked(source: Any) -> Any:
    """``scene_points`` with its values checked: a plant bug is a CblPlantError, not numpy's."""

    def points() -> dict[str, np.ndarray]:
        out = {}
        for name, value in source().items():
            a = np.asarray(value, dtype=float)
            if a.ndim not in (1, 2) or a.shape[-1] != 3:
                raise CblPlantError(
                    f"scene_points()['{name}'] has shape {a.shape}; expected (N, 3) or (3,)")
            out[str(name)] = a.reshape(-1, 3)
        return out

    return points
