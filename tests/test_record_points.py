"""Scene points of a plant without a MuJoCo model, through the recorder and back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cbl.errors import CblPlantError
from cbl.lang.checked import CheckedProgram, ProgramDef
from cbl.record import Recorder
from cbl.record.readback import read_recording
from cbl.runtime.observer import TickView

CHECKED = CheckedProgram("t.cbl", None, {}, {"p": ProgramDef("p", (), ())}, {})


class Scripted:
    """A plant whose scene points follow a script, one entry per tick."""

    control_dt = 0.1

    def __init__(self, script):
        self.script = script
        self.k = 0

    @property
    def time(self) -> float:
        return self.k * self.control_dt

    def scene_points(self):
        return self.script[self.k]


def _record(path: Path, script) -> None:
    plant = Scripted(script)
    with Recorder(path, checked=CHECKED, program="p", plant=plant) as r:
        r.on_episode_start(0, None, 0)
        for k in range(1, len(script)):  # script[0]: the reset, seen at the episode's start
            plant.k = k
            r.on_tick(TickView(k, plant.time, "p", (), "", ()))


def test_points_appear_and_disappear(tmp_path: Path):
    script = [
        {"hand": [0, 0, 1]},
        {"hand": [0, 0, 2], "target": [[1, 0, 0], [1, 1, 0]]},
        {"hand": np.array([0, 0, 3])},
    ]
    _record(tmp_path / "p.rrd", script)  # script[0] is read at the episode's start
    rec = read_recording(tmp_path / "p.rrd")
    _, hand = rec["/world/points/hand"].rows("Points3D:positions")
    assert [h[0][2] for h in hand] == [1, 2, 3]
    _, target = rec["/world/points/target"].rows("Points3D:positions")
    assert [len(t) for t in target] == [0, 2, 0]  # nothing before it appeared, nothing after
    assert rec["/world/points/target"].static("Points3D:labels") == [["target"]]


def test_a_bad_shape_is_a_plant_error(tmp_path: Path):
    with pytest.raises(CblPlantError, match=r"scene_points\(\)\['hand'\] has shape \(2,\)"):
        _record(tmp_path / "bad.rrd", [{"hand": [1.0, 2.0]}])
