"""What the recorder finds in a plant: a MuJoCo model, scene points, camera images, or nothing."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cbl.lang.checked import CheckedProgram, ProgramDef
from cbl.record import Recorder
from cbl.record.readback import read_recording
from cbl.record.scene import PlantScene
from cbl.runtime.observer import TickView

CHECKED = CheckedProgram("t.cbl", None, {}, {"p": ProgramDef("p", (), ())}, {})


class Cameras:
    """A plant with two cameras and nothing else to show."""

    control_dt = 0.01
    camera_names = ("left", "right")

    def __init__(self) -> None:
        self.renders = 0
        self.t = 0.0

    @property
    def time(self) -> float:
        return self.t

    def camera_images(self):
        self.renders += 1
        img = np.full((24, 32, 3), self.renders, dtype=np.uint8)
        return {"left": img, "right": img[:, ::-1]}


def test_a_bare_plant_offers_nothing():
    s = PlantScene(object())
    assert s.mujoco is None and s.points is None and s.cameras is None and s.eye() is None


def test_camera_images_every_n_recorded_ticks(tmp_path: Path):
    plant = Cameras()
    path = tmp_path / "cams.rrd"
    with Recorder(path, checked=CHECKED, program="p", plant=plant, camera_every=3) as r:
        r.on_episode_start(0, None, 0)
        for k in range(1, 10):
            plant.t = k * plant.control_dt
            r.on_tick(TickView(k, plant.t, "p", (), "", ()))
    assert plant.renders == 3  # ticks 1, 4, 7
    rec = read_recording(path)
    ticks, images = rec["/cameras/left"].rows("Image:buffer")
    assert list(ticks) == [1, 4, 7] and len(images) == 3
    assert ("2D", "/cameras/left") in rec.blueprint_views


def test_cameras_are_off_by_default(tmp_path: Path):
    plant = Cameras()
    with Recorder(tmp_path / "c.rrd", checked=CHECKED, program="p", plant=plant) as r:
        r.on_tick(TickView(1, 0.01, "p", (), "", ()))
    assert plant.renders == 0
