"""Where a recording goes: a ``.rrd`` file, a viewer at a gRPC URL, or a spawned viewer (which
listens on 127.0.0.1 only: :mod:`cbl.record.viewer`).

Every way this can fail becomes one clear :class:`CblUsageError` before the run starts: a
missing folder, a path that is not ``.rrd``, nothing listening at the URL, no display to spawn
a viewer on. Rerun itself would hang for seconds or print a Rust log instead.
"""

from __future__ import annotations

import os
import socket
from pathlib import Path
from urllib.parse import urlparse

import rerun as rr
import rerun.blueprint as rrb

from cbl.errors import CblUsageError
from cbl.outputs import output_problem
from cbl.record import viewer

URL_SCHEMES = ("rerun://", "rerun+http://", "rerun+https://")
SPAWN = "spawn"
_HELP = "a recording goes to FILE.rrd, a viewer URL (rerun+http://HOST:PORT/proxy) or 'spawn'"


def kind_of(target: str | os.PathLike[str]) -> str:
    """``file``, ``grpc`` or ``spawn``."""
    text = os.fspath(target)
    if text == SPAWN:
        return "spawn"
    if text.startswith(URL_SCHEMES):
        return "grpc"
    return "file"


def open_stream(
    target: str | os.PathLike[str],
    blueprint: rrb.Blueprint,
    *,
    app_id: str = "cbl",
    recording_id: str | None = None,
) -> rr.RecordingStream:
    """A recording stream writing to ``target``, the blueprint stored as its default."""
    kind = kind_of(target)
    text = os.fspath(target)
    if kind == "file" and "://" in text:
        raise CblUsageError(f"cannot record to '{text}': a viewer's address starts with "
                            f"rerun+http:// (as in rerun+http://127.0.0.1:9876/proxy)")
    rec = rr.RecordingStream(app_id, recording_id=recording_id)
    try:
        if kind == "file":
            rec.save(checked_file(os.fspath(target)), default_blueprint=blueprint)
        elif kind == "grpc":
            url = os.fspath(target)
            _check_listening(url)
            rec.connect_grpc(url, default_blueprint=blueprint)
        else:
            _check_display()
            rec.connect_grpc(viewer.spawn(), default_blueprint=blueprint)
    except RuntimeError as e:  # rerun reports sink failures as RuntimeError
        raise CblUsageError(f"cannot record to '{os.fspath(target)}': {_first_line(e)}") from None
    return rec


def checked_file(p: Path | str) -> Path:
    """``p`` if a recording can be written there; else the usage error that says why, naming
    it as it was given (a Path would show ``http://x`` as ``http:/x``)."""
    shown, p = str(p), Path(p)
    if p.suffix.lower() != ".rrd":
        raise CblUsageError(f"cannot record to '{shown}': not a .rrd file ({_HELP})")
    problem = output_problem(p)
    if problem:
        raise CblUsageError(f"cannot record to '{shown}': {problem}")
    return p


def _check_listening(url: str) -> None:
    """Rerun would wait 5 s per try on a dead URL; a plain TCP connect answers at once."""
    u = urlparse(url.replace("rerun+", "", 1).replace("rerun://", "https://", 1))
    port = u.port or (443 if u.scheme == "https" else 80)
    if not u.hostname:
        raise CblUsageError(f"cannot record to '{url}': no host in the URL ({_HELP})")
    try:
        socket.create_connection((u.hostname, port), timeout=2.0).close()
    except OSError as e:
        raise CblUsageError(
            f"cannot record to '{url}': no Rerun viewer listens at {u.hostname}:{port} "
            f"({e.strerror or e}); start one with `rerun --port {port} --bind 127.0.0.1`") from None


def _check_display() -> None:
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise CblUsageError(
            "cannot spawn a Rerun viewer: no display (DISPLAY and WAYLAND_DISPLAY are unset); "
            "record to FILE.rrd and open it later with `cbl view FILE.rrd`")


def _first_line(e: BaseException) -> str:
    text = str(e).strip()
    return text.splitlines()[0] if text else type(e).__name__
