"""`cbl learn` end to end on the planar robot: parallel trials and every output a researcher reads."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

PROGRAM = Path(__file__).parent / "programs" / "planar.cbl"


def test_learn_writes_curves_summary_figures_and_policy(tmp_path):
    out = subprocess.run([sys.executable, "-m", "cbl.cli", "learn", str(PROGRAM), "--experiment",
                          "planar_staged", "--trials", "2", "--jobs", "2", "--plant", "planar",
                          "--out", str(tmp_path / "o")], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    o = tmp_path / "o"
    for f in ("curves.csv", "figure.png", "summary.json", "policy.json", "policy.txt",
              "policy.dot", "policy.png"):
        assert (o / f).stat().st_size > 0, f
    lines = (o / "curves.csv").read_text().splitlines()
    assert lines[0] == "condition,episode,mean,spread,trials" and len(lines) == 1 + 10
    s = json.loads((o / "summary.json").read_text())["planar_staged"]
    assert s["trials"] == 2 and s["episodes"] == 10 and s["after_switch"][0]["switch"] == 6
    greedy = s["greedy"]["scenes"]  # each trial's greedy runs after learning
    assert greedy and all(v["runs"] == 2 for v in greedy.values()) and 0 <= s["greedy"]["mean"]
    assert json.loads((o / "policy.json").read_text())["qtable"]["entries"]
    assert "digraph" in (o / "policy.dot").read_text()
    assert len(list((o / "trials" / "planar_staged").glob("trial-*.json"))) == 2


def test_learn_unknown_experiment_is_a_usage_error(tmp_path):
    out = subprocess.run([sys.executable, "-m", "cbl.cli", "learn", str(PROGRAM), "--experiment",
                          "nope", "--out", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode == 2 and "unknown experiment 'nope'" in out.stderr
