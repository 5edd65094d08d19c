"""Recording the MuJoCo Dexter under the interpreter: the scene and the signals of a real run.

Skipped only while the MuJoCo plant or Dexter's model are not in the tree.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cbl.lang.load import load_program
from cbl.record import Recorder
from cbl.record import paths as P
from cbl.record.readback import read_recording
from cbl.plants import run_params
from cbl.runtime.interpreter import Interpreter

REPO = Path(__file__).resolve().parents[1]
PROGRAM = REPO / "programs" / "reach_touch.cbl"
if not (REPO / "robots" / "dexter" / "dexter.xml").exists() or not PROGRAM.exists():
    pytest.skip("the MuJoCo Dexter is not in this tree", allow_module_level=True)
sim = pytest.importorskip("cbl.sim.plant")


def test_saccade_track_on_dexter(tmp_path: Path):
    from cbl.sim import load

    checked = load_program(PROGRAM)
    plant = load(checked.robot)
    path = tmp_path / "dexter.rrd"
    with Recorder(path, checked=checked, program="saccade_track", plant=plant, every=2) as r:
        params = run_params("mujoco", checked.robot)
        ep = Interpreter(checked, plant, observers=[r], params=params).run_episode(
            "saccade_track", scene="small_front", seed=1)
    assert ep.goal
    rec = read_recording(path)
    world = rec.under(P.WORLD)
    assert any("Capsules3D:lengths" in e.components() for e in world.values())  # Dexter's links
    moving = [e for e in world.values() if "Transform3D:translation" in e.components()
              and len(e.rows("Transform3D:translation")[0]) > 1]
    assert len(moving) > 10  # arms, hands, head
    key = P.controller("track(q_sat, head)", "predicate")
    _, pred = rec[key].scalars()
    assert pred[-1] == 1.0
    _, phi = rec[P.controller("track(q_sat, head)", "phi")].scalars()
    finite = phi[np.isfinite(phi)]
    assert finite[-1] < finite.max()
    assert ("Graph", "/policy/saccade_track") in rec.blueprint_views
