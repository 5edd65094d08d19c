"""The stored layout: every controller a program can bind has its phi and predicate plotted."""

from __future__ import annotations

from pathlib import Path

from cbl.lang.load import load_program
from cbl.record.blueprint import make_blueprint, possible_keys
from cbl.record.readback import read_recording
from cbl.record.target import open_stream

PROGRAMS = Path(__file__).parent / "programs" / "planar.cbl"


def test_possible_keys_cover_every_binding():
    keys = possible_keys(load_program(PROGRAMS))
    assert "reach(x_sat, arm)" in keys and "track(q_sat, head)" in keys
    assert len(keys) == len(set(keys))


def test_blueprint_lists_each_controller(tmp_path: Path):
    bp = make_blueprint(["reach(x_sat, arm)"], ["reach_touch", "saccade_track"],
                        cameras=("left", "right"), eye=((2.0, -1.0, 1.5), (0.0, 0.0, 0.8)))
    rec = open_stream(tmp_path / "bp.rrd", bp)
    rec.disconnect()
    got = read_recording(tmp_path / "bp.rrd")
    views = got.blueprint_views
    assert ("Graph", "/policy/reach_touch") in views and ("Graph", "/policy/saccade_track") in views
    assert ("3D", "/world") in views
    assert ("2D", "/cameras/left") in views and ("2D", "/cameras/right") in views
    assert sum(1 for k, o in views if k == "TimeSeries" and o == "/controllers") == 3
