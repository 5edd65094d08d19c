"""End-to-end check of the web viewer: serve a recording with ``cbl view --web``, open it in
headless Chromium, wait until the viewer has drawn, and save a screenshot.

    python scripts/webview_screenshot.py FILE.rrd [--out webview.png] [--size 1600x900]

Needs Chromium (``apt-get install chromium``) and the ``websockets`` package
(``pip install '.[e2e]'``); neither is a dependency of CBL itself. Everything listens on
127.0.0.1 and Chromium resolves no other host, so the check runs offline. Exit 0 when the
screenshot shows a drawn viewer, 1 when it does not, 2 when a tool is missing or a process
fails to start. Every wait is bounded (the whole check ends within about --timeout plus two
minutes); both processes are stopped, whole process groups, even on Ctrl-C or SIGTERM.

A plain ``chromium --screenshot`` fires before the viewer's WASM has booted, so this drives
Chromium over its DevTools protocol and polls screenshots until two in a row show a full,
settled window.
"""

from __future__ import annotations

import argparse
import base64
import io
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable
from urllib.parse import urlsplit

try:
    from cbl.commands.view import web_url
except ImportError:
    sys.exit("webview check: CBL is not installed in this Python (pip install -e '.[e2e]')")

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
CHROMIUM_FLAGS = (
    "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--no-first-run", "--no-default-browser-check", "--disable-quic",
    # the page reaches for Google Fonts, GitHub, Rerun's telemetry and its examples list: fail
    # those at once; nothing leaves this machine
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
)
ANSI = re.compile(r"\x1b\[[0-9;]*m")  # the viewer's log colours
MIN_PNG_BYTES = 50_000
MIN_COLOURS = 300      # distinct colours in a 160x90 thumbnail; Rerun's welcome page has ~235
MIN_STREAMED = 1_000   # bytes the page must receive from the viewer's gRPC port (the data)
MAX_CHANGE = 2.0       # mean absolute grey-level change (0-255) between two polls once settled
POLL_SECONDS = 5.0     # between screenshots (each one itself takes seconds while the viewer loads)


class CheckError(Exception):
    """A tool is missing or a process did not start: exit 2 with this message."""


@dataclass(frozen=True)
class Judgement:
    """What one screenshot shows."""

    size: int
    colours: int
    thumb: bytes  # 160x90 grey levels, to compare successive polls

    def drawn(self) -> bool:
        return self.size > MIN_PNG_BYTES and self.colours >= MIN_COLOURS

    def change_from(self, before: "Judgement") -> float:
        return sum(abs(a - b) for a, b in zip(self.thumb, before.thumb)) / len(self.thumb)


@dataclass(frozen=True)
class Capture:
    png: bytes
    judgement: Judgement
    settled: bool  # drawn, and alike the poll before
    seconds: float  # since the page was opened

    def ok(self) -> bool:
        return self.settled and self.judgement.drawn()


def judge(png: bytes) -> Judgement:
    from PIL import Image  # matplotlib's dependency, so always here with CBL

    img = Image.open(io.BytesIO(png)).convert("RGB").resize((160, 90))
    return Judgement(len(png), len(set(img.get_flattened_data())), img.convert("L").tobytes())


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def find_chromium(given: str | None) -> str:
    for name in (given,) if given else CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    raise CheckError("Chromium is missing: install it (Debian/Ubuntu: apt-get install chromium) "
                     "or pass --chromium PATH")


def wait_for(what: str, ready: Callable[[], Any], proc: subprocess.Popen, limit: float) -> Any:
    """Poll ``ready()`` until it returns a value, ``proc`` dies or ``limit`` seconds pass."""
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise CheckError(f"{what}: the process exited with status {proc.returncode}")
        try:
            value = ready()
        except (OSError, urllib.error.URLError, ValueError):
            value = None
        if value is not None:
            return value
        time.sleep(0.25)
    raise CheckError(f"{what}: not ready after {limit:.0f} s")


def http_json(url: str) -> Any:
    with urllib.request.urlopen(url, timeout=2) as r:
        return json.loads(r.read())


def http_ok(url: str) -> bool | None:
    with urllib.request.urlopen(url, timeout=2) as r:
        return True if r.status == 200 else None


def start(cmd: list[str], log: Path, env: dict[str, str] | None = None) -> subprocess.Popen:
    """Start ``cmd`` in its own process group, output to ``log``."""
    with log.open("wb") as out:
        return subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True, env=env)


def stop(proc: subprocess.Popen | None) -> None:
    """Stop ``proc``'s whole process group: TERM, KILL after 5 s, then wait (at most 5 s more)
    until no member is left, so nothing outlives the check."""
    if proc is None:
        return
    for sig, grace in ((signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
        if not _signal_group(proc.pid, sig):
            break
        try:
            proc.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            continue
        _signal_group(proc.pid, signal.SIGKILL)  # the leader is gone; its children go too
        break
    deadline = time.monotonic() + 5.0
    while _signal_group(proc.pid, 0) and time.monotonic() < deadline:
        time.sleep(0.1)  # orphaned children are reaped by init; wait for that


def _signal_group(pgid: int, sig: int) -> bool:
    """Send ``sig`` to the group; False when the group has no member left."""
    try:
        os.killpg(pgid, sig)
    except ProcessLookupError:
        return False
    return True


class DevTools:
    """A minimal Chrome DevTools Protocol session on one page target."""

    def __init__(self, ws: Any) -> None:
        self._ws = ws  # a websockets.sync ClientConnection, owned by the caller
        self._next = 0
        self.errors: list[str] = []
        self.failed: dict[str, str] = {}  # URL -> why its request failed
        self.received: dict[str, int] = {}  # origin (scheme://host:port) -> bytes the page got
        self._requests: dict[str, str] = {}

    def call(self, method: str, timeout: float = 20.0, **params: Any) -> dict[str, Any]:
        self._next += 1
        self._ws.send(json.dumps({"id": self._next, "method": method, "params": params}))
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            try:
                msg = json.loads(self._ws.recv(timeout=max(0.1, left)))
            except TimeoutError:
                raise CheckError(f"DevTools {method}: no answer in {timeout:.0f} s") from None
            if msg.get("id") == self._next:
                if "error" in msg:
                    raise CheckError(f"DevTools {method}: {msg['error'].get('message')}")
                return msg.get("result", {})
            self._note(msg)

    def _note(self, msg: dict[str, Any]) -> None:
        # page exceptions and console errors explain a blank viewer
        method, params = msg.get("method"), msg.get("params", {})
        if method == "Network.requestWillBeSent":
            self._requests[params["requestId"]] = params["request"]["url"]
        elif method == "Network.dataReceived":
            origin = _origin(self._requests.get(params["requestId"], "?"))
            self.received[origin] = self.received.get(origin, 0) + int(params["dataLength"])
        elif method == "Network.loadingFailed":
            url = self._requests.get(params["requestId"], "?")
            self.failed[url] = params.get("errorText", "?")
        elif method == "Runtime.exceptionThrown":
            d = params["exceptionDetails"]
            self.errors.append(d.get("exception", {}).get("description") or d.get("text", "?"))
        elif method == "Runtime.consoleAPICalled" and params["type"] == "error":
            self.errors.append(" ".join(str(a.get("value", a.get("description", "")))
                                        for a in params["args"]))

    def screenshot(self) -> bytes:
        # software WebGL on few cores: a frame can take many seconds while the viewer loads
        return base64.b64decode(self.call("Page.captureScreenshot", timeout=90.0,
                                          format="png")["data"])


def _origin(url: str) -> str:
    parts = urlsplit(url)
    return f"{parts.scheme}://{parts.netloc}"


def serve(recording: Path, web: int, grpc: int, log: Path) -> subprocess.Popen:
    # BROWSER=true: the rerun CLI would otherwise launch a browser of its own
    env = dict(os.environ, BROWSER="true")
    cmd = [sys.executable, "-m", "cbl.cli", "view", str(recording), "--web", "--port", str(web),
           "--grpc-port", str(grpc)]
    proc = start(cmd, log, env)
    wait_for("cbl view --web", lambda: http_ok(f"http://127.0.0.1:{web}/"), proc, 30)
    return proc


def open_browser(chromium: str, profile: Path, port: int, size: tuple[int, int],
                 log: Path) -> tuple[subprocess.Popen, str]:
    """Start headless Chromium; returns it and its page's DevTools websocket URL."""
    cmd = [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
           f"--remote-debugging-port={port}", f"--window-size={size[0]},{size[1]}", "about:blank"]
    proc = start(cmd, log)
    pages = wait_for("Chromium DevTools", lambda: [t for t in http_json(
        f"http://127.0.0.1:{port}/json/list") if t.get("type") == "page"] or None, proc, 30)
    return proc, str(pages[0]["webSocketDebuggerUrl"])


def capture(tools: DevTools, url: str, size: tuple[int, int], min_wait: float,
            limit: float) -> Capture:
    """Load ``url``; after ``min_wait`` s poll screenshots until two in a row are drawn and
    alike (the viewer has loaded all data and laid out its views), or ``limit`` s pass."""
    tools.call("Runtime.enable")
    tools.call("Page.enable")
    tools.call("Network.enable")
    tools.call("Emulation.setDeviceMetricsOverride", width=size[0], height=size[1],
               deviceScaleFactor=1, mobile=False)
    t0 = time.monotonic()
    tools.call("Page.navigate", url=url)
    print(f"  loading; first screenshot after {min_wait:.0f} s")
    time.sleep(min_wait)
    before: Judgement | None = None
    while True:
        png = tools.screenshot()
        now, elapsed = judge(png), time.monotonic() - t0
        change = now.change_from(before) if before else float("inf")
        settled = now.drawn() and before is not None and before.drawn() and change <= MAX_CHANGE
        print(f"  {elapsed:5.1f} s: {now.size / 1000:.0f} KB, {now.colours} colours, "
              f"change {change:.2f}")
        if settled or elapsed + POLL_SECONDS >= limit:
            return Capture(png, now, settled, elapsed)
        before = now
        time.sleep(POLL_SECONDS)


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise CheckError(f"--size takes WIDTHxHEIGHT, e.g. 1600x900 (got {text!r})") from None
    if not (320 <= w <= 7680 and 240 <= h <= 4320):
        raise CheckError(f"--size {text} is out of range (320x240 .. 7680x4320)")
    return w, h


def _print_logs(logs: Path) -> None:
    for name in ("viewer.log", "chromium.log"):
        if (logs / name).is_file():
            text = ANSI.sub("", (logs / name).read_text(errors="replace"))
            tail = text.splitlines()[-8:]
            print(f"--- {name} (last lines)\n" + "\n".join(tail), file=sys.stderr)


def check(args: argparse.Namespace) -> int:
    recording = Path(args.recording)
    if not recording.is_file():
        raise CheckError(f"no recording at {recording}")
    chromium = find_chromium(args.chromium)
    try:
        from websockets.exceptions import WebSocketException
        from websockets.sync.client import connect
    except ImportError:
        raise CheckError("the websockets package is missing: pip install websockets "
                         "(or pip install '.[e2e]')") from None
    size = parse_size(args.size)
    web, grpc, devtools = args.port or free_port(), args.grpc_port or free_port(), free_port()
    viewer = browser = None
    with tempfile.TemporaryDirectory(prefix="cbl-webview-") as tmp:
        logs = Path(tmp)
        try:
            viewer = serve(recording, web, grpc, logs / "viewer.log")
            browser, ws_url = open_browser(chromium, logs / "profile", devtools, size,
                                           logs / "chromium.log")
            url = web_url(web, grpc)
            print(f"viewer {url}; Chromium DevTools on 127.0.0.1:{devtools}")
            # no keepalive pings: a busy software-rendering Chromium may not answer them in time
            with connect(ws_url, max_size=None, open_timeout=10, ping_interval=None) as ws:
                tools = DevTools(ws)
                shot = capture(tools, url, size, args.min_wait, args.timeout)
        except (CheckError, OSError, WebSocketException) as e:
            _print_logs(logs)
            raise CheckError(str(e)) from None
        finally:
            stop(browser)
            stop(viewer)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_bytes(shot.png)
    return 0 if report(tools, shot, tools.received.get(f"http://127.0.0.1:{grpc}", 0),
                       args.out) else 1


def report(tools: DevTools, shot: Capture, streamed: int, out: str) -> bool:
    """Print what the page did and the verdict; True when the check passed."""
    for url, why in tools.failed.items():
        print(f"  blocked or failed request: {url[:100]} ({why})")
    for e in dict.fromkeys(tools.errors):
        print(f"  page error: {e.splitlines()[0][:200]}")
    ok = shot.ok() and streamed >= MIN_STREAMED
    j = shot.judgement
    print(f"{'ok' if ok else 'FAILED'}: {out} after {shot.seconds:.1f} s; the page streamed "
          f"{streamed / 1000:.0f} KB of the recording (needs >= {MIN_STREAMED // 1000} KB); "
          f"{j.size / 1000:.0f} KB PNG, {j.colours} colours in a 160x90 thumbnail (needs > "
          f"{MIN_PNG_BYTES // 1000} KB and >= {MIN_COLOURS}); "
          f"{'settled' if shot.settled else 'still changing or blank'}")
    return ok


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("recording", help="a .rrd file written by cbl run --record")
    p.add_argument("--out", default="webview.png", help="where the PNG goes (default webview.png)")
    p.add_argument("--size", default="1600x900", help="window size WxH (default 1600x900)")
    p.add_argument("--port", type=int, default=0, help="web viewer port (default: a free one)")
    p.add_argument("--grpc-port", type=int, default=0, help="data stream port (default: a free one)")
    p.add_argument("--chromium", help="the Chromium executable (default: found on PATH)")
    p.add_argument("--min-wait", type=float, default=15.0,
                   help="seconds before the first screenshot (default 15; the WASM boots slowly)")
    p.add_argument("--timeout", type=float, default=240.0,
                   help="give up polling after this many seconds (default 240)")
    return p


def _interrupt(*_: object) -> None:
    # SIGTERM unwinds like Ctrl-C, so the finally blocks stop both process groups
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        return check(args)
    except CheckError as e:
        print(f"webview check: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
