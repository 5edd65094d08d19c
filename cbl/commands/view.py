"""open a recording in the Rerun viewer shipped with rerun-sdk"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
from pathlib import Path
from urllib.parse import quote

from cbl.errors import CblUsageError
from cbl.record.viewer import viewer_binary


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("recording", help="a .rrd file written by cbl run")
    p.add_argument("--web", action="store_true",
                   help="serve the web viewer (http://127.0.0.1:PORT) instead of a native window")
    p.add_argument("--port", type=int, default=9090, help="the web viewer's port (default 9090)")
    p.add_argument("--grpc-port", type=int, default=9876,
                   help="the port the viewer's data stream is served on (default 9876)")
    p.add_argument("--bind", default="127.0.0.1",
                   help="address the viewer (its data stream, and the web viewer) listens on "
                        "(default 127.0.0.1, this machine only)")


def web_url(port: int, grpc_port: int, host: str = "127.0.0.1") -> str:
    """The address that opens the recording; the bare ``http://HOST:PORT`` shows Rerun's
    welcome page instead."""
    if host in ("0.0.0.0", "::"):  # listening everywhere: this machine is one of them
        host = "127.0.0.1"
    elif ":" in host:
        host = f"[{host}]"
    stream = quote(f"rerun+http://{host}:{grpc_port}/proxy", safe="")
    return f"http://{host}:{port}/?url={stream}"


def command(args: argparse.Namespace) -> list[str]:
    f = Path(args.recording)
    if not f.is_file():
        raise CblUsageError(f"no recording at {f}")
    if f.suffix.lower() != ".rrd":
        raise CblUsageError(f"{f} is not a .rrd recording")
    try:
        with f.open("rb") as fh:
            head = fh.read(4)
    except OSError as e:
        raise CblUsageError(f"cannot read {f}: {e.strerror or e}") from None
    if not (len(head) == 4 and head[:3] == b"RRF" and head[3:].isdigit()):
        raise CblUsageError(f"{f} is not a Rerun recording (it does not start as a .rrd file does)")
    for flag, port in (("--port", args.port), ("--grpc-port", args.grpc_port)):
        if not 1 <= port <= 65535:
            raise CblUsageError(f"{flag} {port}: a port is 1 to 65535")
    if args.web and args.port == args.grpc_port:
        raise CblUsageError(f"--port and --grpc-port are both {args.port}: the web viewer and its "
                            "data stream need a port each")
    _check_listen(args.bind, [("--grpc-port", args.grpc_port)]
                  + ([("--port", args.port)] if args.web else []))
    cmd = [str(viewer_binary()), str(f), "--port", str(args.grpc_port), "--bind", args.bind]
    if args.web:
        cmd += ["--web-viewer", "--web-viewer-port", str(args.port)]
    return cmd


def _check_listen(bind: str, ports: list[tuple[str, int]]) -> None:
    """The viewer's address and ports, tried before it starts (and before the address is
    printed): rerun said a port in use, or a bad --bind, in its own words after cbl had
    printed where it was serving."""
    import errno
    import ipaddress
    import socket

    try:
        family = socket.AF_INET6 if ipaddress.ip_address(bind).version == 6 else socket.AF_INET
    except ValueError:
        raise CblUsageError(f"--bind {bind}: not an IP address (127.0.0.1, this machine only; "
                            "0.0.0.0, every interface)") from None
    for flag, port in ports:
        with socket.socket(family, socket.SOCK_STREAM) as s:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # (as a server binds)
            try:
                s.bind((bind, port))
            except OSError as e:
                if e.errno == errno.EADDRINUSE:
                    raise CblUsageError(f"{flag} {port} is in use on {bind} (another viewer?): "
                                        f"pick another with {flag}") from None
                if e.errno == errno.EADDRNOTAVAIL:
                    raise CblUsageError(f"--bind {bind}: not an address of this machine") from None
                raise CblUsageError(f"{flag} {port}: cannot listen on {bind}: "
                                    f"{e.strerror or e}") from None


def run(args: argparse.Namespace) -> int:
    cmd = command(args)
    if not args.web and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise CblUsageError("no display for the native viewer here; use `cbl view --web "
                            f"{args.recording}` and open the address it prints")
    if args.web:
        print(f"serving {args.recording} at {web_url(args.port, args.grpc_port, args.bind)} "
              "(Ctrl-C stops)")
    child = subprocess.Popen(cmd)
    previous = signal.getsignal(signal.SIGTERM)

    def stop(signum, frame):  # a `kill` of cbl stops the viewer it started, not only cbl
        child.terminate()
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, stop)
    try:
        return child.wait()
    except KeyboardInterrupt:  # (Ctrl-C reaches the viewer too: it is in the same group)
        child.terminate()
        child.wait()
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
        if child.poll() is None:
            child.terminate()
            child.wait()
