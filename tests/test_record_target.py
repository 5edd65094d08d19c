"""Where a recording goes: files, a viewer at a gRPC URL, spawn; every failure one clean error."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest
import rerun.blueprint as rrb

import rerun_cli
from cbl.errors import CblDataError, CblUsageError
from cbl.record import paths as P
from cbl.record.readback import read_recording
from cbl.record.target import kind_of, open_stream

BP = rrb.Blueprint(rrb.TextLogView(origin="/log"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_kinds():
    assert kind_of("spawn") == "spawn"
    assert kind_of("rerun+http://127.0.0.1:9876/proxy") == "grpc"
    assert kind_of(Path("a/b.rrd")) == "file"


@pytest.mark.parametrize("name, words", [
    ("missing/dir/run.rrd", "does not exist"),
    ("run.txt", "not a .rrd file"),
    ("spwan", "not a .rrd file"),
    ("adir.rrd", "is a folder"),
])
def test_bad_file_targets(tmp_path: Path, name: str, words: str):
    (tmp_path / "adir.rrd").mkdir()
    with pytest.raises(CblUsageError, match=words) as e:
        open_stream(tmp_path / name, BP)
    assert "\n" not in str(e.value)


def test_a_url_of_another_scheme_is_told_the_viewers(tmp_path: Path):
    with pytest.raises(CblUsageError) as e:
        open_stream("http://127.0.0.1:9876/proxy", BP)
    assert "'http://127.0.0.1:9876/proxy'" in str(e.value) and "rerun+http://" in str(e.value)


def test_an_upper_case_extension_is_a_recording_file(tmp_path: Path):
    rec = open_stream(tmp_path / "RUN.RRD", BP)
    rec.flush()
    rec.disconnect()
    assert (tmp_path / "RUN.RRD").stat().st_size > 0


def test_file_target_writes_a_readable_recording(tmp_path: Path):
    import rerun as rr

    rec = open_stream(tmp_path / "ok.rrd", BP, recording_id="r1")
    rec.log("log", rr.TextLog("hello"))
    rec.flush()
    rec.disconnect()
    got = read_recording(tmp_path / "ok.rrd")
    assert "/log" in got.entities and ("TextLog", "/log") in got.blueprint_views


def test_dead_url_fails_fast():
    url = f"rerun+http://127.0.0.1:{_free_port()}/proxy"
    t0 = time.perf_counter()
    with pytest.raises(CblUsageError, match="no Rerun viewer listens"):
        open_stream(url, BP)
    assert time.perf_counter() - t0 < 3.0  # rerun alone would wait 5 s per attempt


def test_spawn_without_a_display(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(CblUsageError, match="cannot spawn a Rerun viewer: no display"):
        open_stream("spawn", BP)


@pytest.mark.filterwarnings("ignore:RRD file has no footer")
def test_grpc_target_reaches_a_real_rerun_server(tmp_path: Path):
    """The rerun CLI as a headless sink (``rerun --save``), as in the notes."""
    import rerun as rr

    exe = Path(rerun_cli.__file__).parent / "rerun"  # the binary itself, not the wrapper
    port = _free_port()
    out = tmp_path / "recv.rrd"
    env = {**os.environ, "HOME": str(tmp_path)}  # the CLI writes analytics under HOME
    proc = subprocess.Popen([str(exe), "--save", str(out), "--port", str(port)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(200):
            try:
                socket.create_connection(("127.0.0.1", port), 0.2).close()
                break
            except OSError:
                time.sleep(0.05)
        rec = open_stream(f"rerun+http://127.0.0.1:{port}/proxy", BP)
        rec.log("log", rr.TextLog("over the wire"))
        rec.flush()
        rec.disconnect()
        got = _wait_for(out, P.LOG)  # the server writes what it received in its own time
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(30)
        except subprocess.TimeoutExpired:  # what it received is on disk; only its exit is late
            proc.kill()
            proc.wait(10)
    assert got[P.LOG].values("TextLog:text") == [["over the wire"]]


def _wait_for(path: Path, entity: str, timeout: float = 10.0):
    deadline = time.monotonic() + timeout
    while True:
        try:
            got = read_recording(path)
            if entity in got.entities:
                return got
        except CblDataError:
            pass  # not written yet
        if time.monotonic() > deadline:
            raise AssertionError(f"{entity} never reached {path}")
        time.sleep(0.05)


def test_a_file_system_that_makes_no_files_is_said_when_the_target_is_checked():
    """As root, os.access says yes on /sys; the file system says no when a file is made. The
    check makes (and removes) the file, so the error comes at once, in one line."""
    import os
    from pathlib import Path

    import pytest

    from cbl.errors import CblUsageError
    from cbl.record.target import checked_file

    if not Path("/sys/kernel").is_dir() or os.access("/sys/x.rrd", os.F_OK):
        pytest.skip("needs Linux's /sys")
    with pytest.raises(CblUsageError, match=r"cannot record to '/sys/x.rrd': cannot make a file there"):
        checked_file("/sys/x.rrd")
