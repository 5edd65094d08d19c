"""The Rerun viewer that ships with rerun-sdk, started so that it listens on this machine only.

Every viewer hosts a gRPC server for the data streamed to it, and Rerun's own default binds it
to 0.0.0.0: a robot's live recording would be readable from the network. ``rr.spawn`` offers
no bind address, so a spawned viewer is started here, with ``--bind`` (127.0.0.1 unless the
user names another), and the recording connects to it.
"""

from __future__ import annotations

import importlib.util
import os
import socket
import subprocess
import time
from pathlib import Path

from cbl.errors import CblUsageError

LOCAL = "127.0.0.1"
GRPC_PORT = 9876  # Rerun's default data port, which rr.connect_grpc() and `rerun` both assume
START_TIMEOUT = 10.0  # s for a spawned viewer to listen


def viewer_binary() -> Path:
    """The ``rerun`` executable inside the installed rerun-sdk (not the Python wrapper, whose
    child would outlive it)."""
    spec = importlib.util.find_spec("rerun_cli")
    if spec is None or not spec.submodule_search_locations:
        raise CblUsageError("rerun-sdk is not installed: pip install rerun-sdk")
    exe = Path(next(iter(spec.submodule_search_locations))) / "rerun"
    if not exe.is_file():
        raise CblUsageError(f"the Rerun viewer is missing from rerun-sdk ({exe})")
    return exe


def spawn_command(port: int = GRPC_PORT, bind: str = LOCAL) -> list[str]:
    """The command line of a native viewer waiting for a stream on ``bind:port``."""
    return [str(viewer_binary()), "--port", str(port), "--bind", bind, "--expect-data-soon"]


def listening(host: str, port: int) -> bool:
    try:
        socket.create_connection((host, port), timeout=0.5).close()
        return True
    except OSError:
        return False


def spawn(port: int = GRPC_PORT, bind: str = LOCAL) -> str:
    """A native viewer listening on ``bind:port`` (one already there is reused, as ``rr.spawn``
    does); the URL a recording connects to."""
    host = LOCAL if bind in ("0.0.0.0", "::") else bind
    url = f"rerun+http://{f'[{host}]' if ':' in host else host}:{port}/proxy"
    if listening(host, port):
        return url
    try:
        child = subprocess.Popen(spawn_command(port, bind), stdin=subprocess.DEVNULL,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                 start_new_session=True, env={**os.environ, "RUST_LOG": "warn"})
    except OSError as e:
        raise CblUsageError(f"cannot start the Rerun viewer: {e.strerror or e}") from None
    deadline = time.monotonic() + START_TIMEOUT
    while time.monotonic() < deadline:
        if listening(host, port):
            return url
        if child.poll() is not None:
            raise CblUsageError(f"the Rerun viewer exited at start (status {child.returncode}); "
                                "record to FILE.rrd and open it with `cbl view FILE.rrd`")
        time.sleep(0.05)
    raise CblUsageError(f"the Rerun viewer did not listen on {host}:{port} within {START_TIMEOUT:g} s")
