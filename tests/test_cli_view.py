"""`cbl view`: the viewer command line it builds and the address it tells the user to open
(served for real by scripts/webview_screenshot.py, which is outside the test suite)."""

from __future__ import annotations

import argparse
import socket
from pathlib import Path
from urllib.parse import parse_qs, urlsplit

import pytest

from cbl.commands import view
from cbl.record import viewer
from cbl.errors import CblUsageError


def _args(*argv: str) -> argparse.Namespace:
    p = argparse.ArgumentParser()
    view.add_arguments(p)
    return p.parse_args(list(argv))


@pytest.fixture
def rrd(tmp_path: Path) -> Path:
    import rerun as rr

    f = tmp_path / "demo.rrd"
    rec = rr.RecordingStream("cbl-test")
    rec.save(f)
    rec.log("log", rr.TextLog("hello"))
    rec.flush()
    rec.disconnect()
    return f


def test_web_command_sets_both_ports_and_binds_locally(rrd: Path):
    cmd = view.command(_args(str(rrd), "--web", "--port", "9191", "--grpc-port", "9877"))
    assert Path(cmd[0]).name == "rerun" and cmd[1] == str(rrd)
    opts = dict(zip(cmd, cmd[1:]))  # each option with the word after it
    assert opts["--web-viewer-port"] == "9191" and opts["--port"] == "9877"
    assert opts["--bind"] == "127.0.0.1"


def test_native_command_binds_its_data_stream_locally_and_has_no_web_options(rrd: Path):
    """The native viewer serves gRPC too, and Rerun's default bind is 0.0.0.0."""
    cmd = view.command(_args(str(rrd)))
    assert cmd[:2] == [str(view.viewer_binary()), str(rrd)]
    opts = dict(zip(cmd, cmd[1:]))
    assert opts["--bind"] == "127.0.0.1" and opts["--port"] == "9876"
    assert "--web-viewer" not in cmd
    assert dict(zip(c := view.command(_args(str(rrd), "--bind", "0.0.0.0")), c[1:]))["--bind"] == "0.0.0.0"


def test_a_spawned_viewer_listens_on_this_machine_only():
    cmd = viewer.spawn_command()
    assert Path(cmd[0]).name == "rerun"
    assert dict(zip(cmd, cmd[1:]))["--bind"] == "127.0.0.1"


def test_spawn_reuses_a_viewer_already_listening():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert viewer.spawn(port) == f"rerun+http://127.0.0.1:{port}/proxy"


def test_web_url_names_the_data_stream():
    url = view.web_url(9191, 9877)
    parts = urlsplit(url)
    assert parts.netloc == "127.0.0.1:9191"
    assert parse_qs(parts.query)["url"] == ["rerun+http://127.0.0.1:9877/proxy"]


def test_web_url_for_wildcard_and_ipv6_binds():
    assert urlsplit(view.web_url(1, 2, "0.0.0.0")).netloc == "127.0.0.1:1"
    assert urlsplit(view.web_url(1, 2, "::1")).netloc == "[::1]:1"
    assert parse_qs(urlsplit(view.web_url(1, 2, "::1")).query)["url"] == ["rerun+http://[::1]:2/proxy"]


def test_a_file_that_is_not_a_recording_or_bad_ports_are_usage_errors(tmp_path: Path, rrd: Path):
    junk = tmp_path / "junk.rrd"
    junk.write_bytes(bytes(range(256)))
    with pytest.raises(CblUsageError, match="is not a Rerun recording"):
        view.command(_args(str(junk), "--web"))
    for argv, words in ((("--port", "70000"), "--port 70000: a port is 1 to 65535"),
                        (("--port", "9876", "--grpc-port", "9876"), "need a port each")):
        with pytest.raises(CblUsageError, match=words):
            view.command(_args(str(rrd), "--web", *argv))


@pytest.mark.parametrize("name, words", [("missing.rrd", "no recording"), ("demo.txt", "not a .rrd")])
def test_bad_recording_is_a_usage_error(tmp_path: Path, name: str, words: str):
    if name.endswith(".txt"):
        (tmp_path / name).write_text("x")
    with pytest.raises(CblUsageError, match=words):
        view.command(_args(str(tmp_path / name), "--web"))


def test_a_killed_cbl_view_stops_the_viewer_it_started(rrd: Path):
    """SIGTERM to `cbl view --web` ends the Rerun server too (it outlived cbl, holding its
    ports, and the next `cbl view` then served the old recording at the address it printed)."""
    import signal
    import subprocess
    import sys
    import time

    ports = []
    for _ in range(2):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            ports.append(s.getsockname()[1])
    p = subprocess.Popen([sys.executable, "-m", "cbl.cli", "view", str(rrd), "--web", "--port",
                          str(ports[0]), "--grpc-port", str(ports[1])],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 30
    while time.time() < deadline and not viewer.listening("127.0.0.1", ports[1]):
        time.sleep(0.1)
    assert viewer.listening("127.0.0.1", ports[1])
    p.send_signal(signal.SIGTERM)
    assert p.wait(timeout=30) == 128 + signal.SIGTERM
    deadline = time.time() + 10
    while time.time() < deadline and viewer.listening("127.0.0.1", ports[1]):
        time.sleep(0.1)
    assert not viewer.listening("127.0.0.1", ports[1])


def test_a_port_in_use_or_a_bad_bind_is_said_before_the_viewer_starts(rrd: Path):
    """rerun said these in its own words after cbl had printed where it was serving."""
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        for argv, words in ((("--grpc-port", str(port)), f"--grpc-port {port} is in use on 127.0.0.1"),
                            (("--port", str(port)), f"--port {port} is in use on 127.0.0.1")):
            with pytest.raises(CblUsageError, match="pick another with"):
                view.command(_args(str(rrd), "--web", *argv))
            try:
                view.command(_args(str(rrd), "--web", *argv))
            except CblUsageError as e:
                assert e.message.startswith(words), e.message
    for bind, words in (("nosuchhost", "not an IP address"), ("192.0.2.1", "not an address of this machine")):
        with pytest.raises(CblUsageError, match=words):
            view.command(_args(str(rrd), "--web", "--bind", bind))
