"""Reading recordings back: rows of one entity gathered over chunks; bad files are CblDataError."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import rerun as rr

from cbl.errors import CblDataError
from cbl.record.readback import read_recording


def test_rows_over_several_chunks_come_back_sorted(tmp_path: Path):
    rec = rr.RecordingStream("t", recording_id="rb")
    rec.save(tmp_path / "c.rrd")
    for start in (50, 0, 100):  # three sends, out of order: three chunks
        t = np.arange(start, start + 50)
        rec.send_columns("s", indexes=[rr.TimeColumn("tick", sequence=t),
                                       rr.TimeColumn("sim_time", duration=t * 0.01)],
                         columns=rr.Scalars.columns(scalars=t * 2.0))
    rec.flush()
    rec.disconnect()
    e = read_recording(tmp_path / "c.rrd")["/s"]
    t, v = e.scalars("tick")
    assert list(t) == list(range(150)) and np.array_equal(v, 2.0 * t)
    secs, _ = e.scalars("sim_time")
    assert secs[-1] == pytest.approx(1.49)


@pytest.mark.parametrize("content", [None, b"not a recording"])
def test_bad_files(tmp_path: Path, content):
    p = tmp_path / "bad.rrd"
    if content is not None:
        p.write_bytes(content)
    with pytest.raises(CblDataError, match="cannot read recording"):
        read_recording(p)
