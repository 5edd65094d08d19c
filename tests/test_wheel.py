"""Packaging: the wheel ships the grammar and the robots; an installed `cbl check` works from
another folder. Slow: builds the wheel and installs it, with its dependencies, into a clean
virtual environment."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow


def run(cmd, cwd=None, timeout=1200):
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, capture_output=True, text=True,
                       timeout=timeout)
    assert r.returncode == 0, f"{cmd}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


def test_installed_wheel_checks_a_program_elsewhere(repo_root, tmp_path):
    dist = tmp_path / "dist"
    run([sys.executable, "-m", "pip", "wheel", ".", "--no-deps", "-w", dist], cwd=repo_root)
    (wheel,) = dist.glob("cbl-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "cbl/grammar/cbl.lark" in names
    assert "cbl/robots/dexter/robot.toml" in names
    assert "cbl/commands/check.py" in names

    venv = tmp_path / "venv"
    run([sys.executable, "-m", "venv", venv])
    run([venv / "bin" / "python", "-m", "pip", "install", "-q", wheel])

    work = tmp_path / "elsewhere"
    work.mkdir()
    for name in ("reach_touch.cbl", "saccade_track.cbl"):
        shutil.copy(repo_root / "programs" / name, work / name)
    r = run([venv / "bin" / "cbl", "check", "reach_touch.cbl"], cwd=work)
    assert "reach_touch.cbl: ok" in r.stdout
    bad = work / "bad.cbl"
    bad.write_text("robot dexter\nprogram p { actions { rech(x, arm) } learn qlearning() }\n")
    r = subprocess.run([venv / "bin" / "cbl", "check", "bad.cbl"], cwd=work,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "bad.cbl:2:23: error: unknown potential 'rech'" in r.stderr
    assert Path(work).is_dir()
