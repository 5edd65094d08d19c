"""A learning run killed with SIGKILL resumes from its last saved episode with the same results."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

PROGRAM = Path(__file__).parent / "programs" / "planar.cbl"


def cbl(*args: str, cwd: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "cbl.cli", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def run_args(progress: Path, episodes: int) -> list[str]:
    return ["run", str(PROGRAM), "--program", "learn_reach_touch", "--scene", "front",
            "--scene", "hidden", "--plant", "planar",
            "--episodes", str(episodes), "--seed", "5", "--no-record", "--progress", str(progress)]


def records(progress: Path) -> list[dict]:
    return json.loads(progress.read_text())["records"]


def test_killed_run_resumes_with_the_same_results(tmp_path):
    episodes = 30
    whole = tmp_path / "whole.json"
    p = cbl(*run_args(whole, episodes), cwd=tmp_path)
    assert p.wait(timeout=300) == 0, p.stderr.read()
    expected = records(whole)
    assert len(expected) == episodes

    cut = tmp_path / "cut.json"
    p = cbl(*run_args(cut, episodes), cwd=tmp_path)
    deadline = time.time() + 300
    while time.time() < deadline:
        if cut.exists() and 3 <= len(records(cut)) < episodes:
            break
        time.sleep(0.02)
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    saved = records(cut)
    assert 3 <= len(saved) < episodes  # killed mid-run; the file is whole (atomic writes)
    assert saved == expected[:len(saved)]  # at most the running episode is lost

    p = cbl(*run_args(cut, episodes), "--resume", cwd=tmp_path)
    assert p.wait(timeout=300) == 0, p.stderr.read()
    assert records(cut) == expected
