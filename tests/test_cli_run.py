"""`cbl run` end to end: exit 0, the summary JSON, the .rrd file read back through rerun's reader."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cbl.record import paths as P
from cbl.record.readback import read_recording

ROOT = Path(__file__).resolve().parents[1]


def cbl(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cbl.cli", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=600)


def test_run_learns_and_records_on_mujoco(tmp_path):
    pytest.importorskip("mujoco")
    out = cbl("run", str(ROOT / "programs" / "experiments.cbl"), "--experiment", "staged",
              "--episodes", "3", "--record", "rt.rrd", "--summary", "s.json",
              "--save-policy", "p.json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "staged: 3 episodes on mujoco" in out.stdout
    summary = json.loads((tmp_path / "s.json").read_text())["episodes"]
    assert len(summary) == 3
    for e in summary:
        assert e["scene"] in ("small_front", "small_hidden")
        assert e["transitions"] and set(e["context"]) >= {"position", "velocity", "volume"}
    assert sum(e["goal"] for e in summary) >= 2
    assert json.loads((tmp_path / "p.json").read_text())["meta"]["program"] == "reach_touch"
    rec = read_recording(tmp_path / "rt.rrd")
    _, phi = rec[P.controller("reach(x_sat, arm_left)", "phi")].scalars()
    phi = phi[np.isfinite(phi)]
    assert phi.size > 10 and phi.min() < 0.2 * phi.max()  # the reach converges
    assert rec.under(P.WORLD)  # the 3-D scene is there


def test_run_a_program_with_a_bad_scene_is_a_usage_error(tmp_path):
    out = cbl("run", str(ROOT / "programs" / "reach_touch_by_hand.cbl"), "--scene", "nowhere",
              "--no-record", cwd=tmp_path)
    assert out.returncode == 2
    assert "unknown scene 'nowhere'" in out.stderr and "Traceback" not in out.stderr


def test_run_default_records_to_name_rrd(tmp_path):
    out = cbl("run", str(ROOT / "tests" / "programs" / "planar.cbl"), "--plant", "planar",
              "--program", "reach_only", "--scene", "front", "--episodes", "2", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "reach_only.rrd").is_file() and "recording:" in out.stdout
    rec = read_recording(tmp_path / "reach_only.rrd")
    _, pred = rec[P.controller("reach(x_sat, arm)", "predicate")].scalars()
    assert pred[-1] == 1.0  # the predicate ends converged


def test_query_prints_the_binding_psi_chooses(tmp_path):
    pytest.importorskip("mujoco")
    out = cbl("run", str(ROOT / "programs" / "experiments.cbl"), "--experiment", "concurrent",
              "--episodes", "2", "--no-record", "--save-policy", "p.json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    q = cbl("query", "p.json", "touch(f, hand) <| reach(x, arm)", "position=0.5,-0.3,0.8",
            "velocity=0,0.2,0", "volume=0.0005", cwd=tmp_path)
    assert q.returncode == 0, q.stderr
    lines = dict(line.split("=") for line in q.stdout.split())
    assert set(lines) == {"touch.sensor", "touch.effector", "reach.sensor", "reach.effector"}
    side = lines["reach.effector"].removeprefix("arm_")
    assert lines["touch.effector"] == f"hand_{side}" and lines["touch.sensor"] == f"f_hand_{side}"
    short = cbl("query", "p.json", "touch <| reach", "position=0.5,-0.3,0.8", "velocity=0,0.2,0",
                "volume=0.0005", cwd=tmp_path)
    assert short.returncode == 0 and short.stdout == q.stdout, short.stderr
    bad = cbl("query", "p.json", "touch <| grasp", cwd=tmp_path)
    assert bad.returncode == 2 and "no learned action 'grasp'" in bad.stderr
    bad = cbl("query", "p.json", "each", cwd=tmp_path)  # a name inside 'reach(' is not 'reach'
    assert bad.returncode == 2 and "no learned action 'each'" in bad.stderr
    bad = cbl("query", "p.json", "reach", "colour=red", cwd=tmp_path)
    assert bad.returncode == 2 and "unknown context feature 'colour'" in bad.stderr
    bad = cbl("query", "p.json", "reach", "locale=left", cwd=tmp_path)  # Dexter's, not the tree's
    assert bad.returncode == 2, bad.stderr
    assert "the policy's tree does not read 'locale': it reads position, velocity, volume" in bad.stderr
    bad = cbl("query", "p.json", "reach", "position=inf,-inf,1", cwd=tmp_path)
    assert bad.returncode == 2 and "takes finite numbers" in bad.stderr
    bad = cbl("query", "p.json", "reach", "volume=0.1", "volume=0.2", cwd=tmp_path)
    assert bad.returncode == 2 and "'volume' is given twice" in bad.stderr
    bad = cbl("query", "p.json", "touch <| touch", cwd=tmp_path)
    assert bad.returncode == 2 and "joins different objectives" in bad.stderr
    tight = cbl("query", "p.json", "touch(f,hand)<|reach(x,arm)", "position=0.5,-0.3,0.8",
                "velocity=0,0.2,0", "volume=0.0005", cwd=tmp_path)
    assert tight.returncode == 0 and tight.stdout == q.stdout, tight.stderr


def test_run_puts_the_fallen_large_ball_back_and_says_so(tmp_path):
    """`cbl run` on MuJoCo with the description's restores: reach_touch_by_hand's one-handed
    pushes roll the large ball off the table twice, the experimenter puts it back each time,
    both hands touch it; the summary and the recording's episode log say so."""
    pytest.importorskip("mujoco")
    out = cbl("run", str(ROOT / "programs" / "reach_touch_by_hand.cbl"), "--scene", "large_center",
              "--episodes", "1", "--record", "lb.rrd", "--summary", "s.json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    [e] = json.loads((tmp_path / "s.json").read_text())["episodes"]
    assert e["goal"] and e["message"] == ""
    assert len(e["restores"]) == 2 and all("large_ball fell out of play" in r for r in e["restores"])
    assert [t["reason"] for t in e["transitions"] if t["depth"] == 0].count("plant") == 2
    log = [t[0] for t in read_recording(tmp_path / "lb.rrd")[f"{P.LOG}/episode"].values("TextLog:text")]
    put_back = [t for t in log if t.startswith("the scene is put back")]
    assert len(put_back) == 2 and "(2 this episode)" in put_back[1]


def test_run_checks_the_rate_flags_before_anything_runs(tmp_path):
    """A rate MuJoCo cannot run, or a rate for a plant that has none, is one line and exit 2,
    before the program is loaded or anything is written (not a plant error after the start,
    not a flag silently dropped)."""
    program = str(ROOT / "programs" / "experiments.cbl")
    for args, why in ((("--physics-hz", "7"), "--physics-hz 7: physics_hz (7) must be a whole multiple"),
                      (("--physics-hz", "0"), "--physics-hz 0: physics_hz and control_hz must be positive"),
                      (("--physics-hz", "1e9"), "is at most 1000 physics steps a control tick"),
                      (("--control-hz", "300"), "--control-hz 300: physics_hz (500) must be a whole multiple"),
                      (("--plant", "kinematic", "--physics-hz", "200"),
                       "--physics-hz is MuJoCo's physics rate; --plant kinematic has none"),
                      (("--plant", "kinematic", "--control-hz", "50"),
                       "--control-hz is MuJoCo's control rate; --plant kinematic has none")):
        out = cbl("run", program, "--experiment", "staged", "--episodes", "1", *args, cwd=tmp_path)
        assert out.returncode == 2 and why in out.stderr, (args, out.stderr)
        assert len(out.stderr.strip().splitlines()) == 1 and not list(tmp_path.iterdir()), args


def test_the_files_a_run_writes_are_checked_before_it_starts(tmp_path):
    (tmp_path / "adir").mkdir()
    program = str(Path(__file__).parent / "programs" / "planar.cbl")
    for args, why in ((("--summary", "adir"), "--summary adir: is a folder"),
                      (("--save-policy", "nope/p.json"), "folder 'nope' does not exist")):
        out = cbl("run", program, "--program", "learn_reach_touch", "--plant", "planar",
                  "--episodes", "1", "--no-record", *args, cwd=tmp_path)
        assert out.returncode == 2 and why in out.stderr, out.stderr
        assert sorted(p.name for p in tmp_path.iterdir()) == ["adir"]  # nothing ran
    out = cbl("run", program, "--experiment", "planar_staged", "--plant", "planar", "--episodes",
              "11", "--no-record", cwd=tmp_path)
    assert out.returncode == 2 and "experiment 'planar_staged' has 10 episodes" in out.stderr


def test_a_policy_is_not_run_against_another_list_of_actions(tmp_path):
    """A Q-table's columns are the program's actions in order: the saved table names them, and
    a program whose actions were reordered since refuses it in one line (the count alone
    matched: before, the values went to the wrong actions without a word)."""
    planar = ROOT / "tests" / "programs" / "planar.cbl"
    out = cbl("run", str(planar), "--program", "learn_reach_touch", "--plant", "planar",
              "--episodes", "2", "--no-record", "--save-policy", "p.json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    saved = json.loads((tmp_path / "p.json").read_text())
    assert saved["qtable"]["actions"][1:3] == ["reach(x, arm)", "touch(f, hand)"]
    swapped = tmp_path / "planar.cbl"
    text = planar.read_text()
    head, rest = text.split("program learn_reach_touch {", 1)
    rest = rest.replace("        reach(x, arm)\n        touch(f, hand)\n",
                        "        touch(f, hand)\n        reach(x, arm)\n", 1)
    swapped.write_text(head + "program learn_reach_touch {" + rest)
    for f, code in ((swapped, 1), (planar, 0)):
        out = cbl("run", str(f), "--program", "learn_reach_touch", "--plant", "planar",
                  "--episodes", "1", "--no-record", "--greedy", "--policy", "p.json",
                  "--progress", "again.json", cwd=tmp_path)
        assert out.returncode == code, out.stderr
    assert out.returncode == 0
    out = cbl("run", str(swapped), "--program", "learn_reach_touch", "--plant", "planar",
              "--episodes", "1", "--no-record", "--policy", "p.json", cwd=tmp_path)
    assert out.returncode == 1 and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert ("learned over other actions: its action 2 is 'reach(x, arm)', program "
            "'learn_reach_touch' has 'touch(f, hand)' there") in out.stderr


def test_a_policy_with_references_of_an_effector_the_robot_lacks_is_refused(tmp_path):
    planar = ROOT / "tests" / "programs" / "planar.cbl"
    out = cbl("run", str(planar), "--program", "learn_reach_touch", "--plant", "planar",
              "--episodes", "1", "--no-record", "--save-policy", "p.json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    doc = json.loads((tmp_path / "p.json").read_text())
    doc["references"]["nosuch"] = {"format": "cbl.sample_memory", "version": 1, "robot": "",
                                   "effector": "", "explore": 0.2, "spread": 0.05,
                                   "capacity": 10, "configs": [[0.1, 0.2]]}
    (tmp_path / "p.json").write_text(json.dumps(doc))
    out = cbl("run", str(planar), "--program", "learn_reach_touch", "--plant", "planar",
              "--episodes", "1", "--no-record", "--policy", "p.json", cwd=tmp_path)
    assert out.returncode == 1 and "references are of effector(s) nosuch" in out.stderr, out.stderr


def test_output_files_never_replace_each_other_the_program_or_someone_elses_file(tmp_path):
    """Two flags naming one file, a flag naming the program or a file of another kind, and a
    run that would save over the policy it starts from: each a usage error before the run,
    and every file as it was."""
    import shutil

    planar = tmp_path / "planar.cbl"
    shutil.copy(ROOT / "tests" / "programs" / "planar.cbl", planar)
    source = planar.read_text()
    base = ("run", "planar.cbl", "--program", "learn_reach_touch", "--plant", "planar",
            "--episodes", "1", "--no-record")
    (tmp_path / "mine.json").write_text('{"mine": 1}')
    cases = [
        (("--save-policy", "planar.cbl"), "--save-policy planar.cbl is a program file this run reads"),
        (("--summary", "e.json", "--progress", "e.json"), "--progress and --summary name the same file"),
        (("--summary", "x.json", "--save-policy", "./x.json"), "--summary and --save-policy name the same file"),
        (("--save-policy", "mine.json"), "--save-policy mine.json holds something other than a CBL policy"),
        (("--summary", "mine.json"), "--summary mine.json holds something other than a cbl run summary"),
    ]
    recorded = [a for a in base if a != "--no-record"]  # the default recording, NAME.rrd
    cases.append((("--save-policy", "learn_reach_touch.rrd"),
                  "--save-policy and the default recording name the same file (learn_reach_touch.rrd)"))
    for extra, why in cases:
        out = cbl(*(recorded if "recording" in why else base), *extra, cwd=tmp_path)
        assert out.returncode == 2 and why in out.stderr, (extra, out.stderr)
    assert planar.read_text() == source and (tmp_path / "mine.json").read_text() == '{"mine": 1}'
    assert not (tmp_path / "e.json").exists() and not (tmp_path / "x.json").exists()
    assert not (tmp_path / "learn_reach_touch.rrd").exists()
    assert cbl(*base, "--save-policy", "p.json", cwd=tmp_path).returncode == 0
    out = cbl(*base, "--policy", "p.json", "--save-policy", "p.json", "--progress", "again.json",
              cwd=tmp_path)
    assert out.returncode == 2 and "would replace the --policy the run starts from" in out.stderr


def test_a_link_given_as_an_output_stays_a_link_and_its_target_is_written(tmp_path):
    planar = ROOT / "tests" / "programs" / "planar.cbl"
    (tmp_path / "real").mkdir()
    link = tmp_path / "p.json"
    link.symlink_to(tmp_path / "real" / "p.json")  # dangling until the run writes its target
    out = cbl("run", str(planar), "--program", "learn_reach_touch", "--plant", "planar",
              "--episodes", "1", "--no-record", "--save-policy", "p.json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert link.is_symlink() and json.loads((tmp_path / "real" / "p.json").read_text())["format"] == "cbl-policy"



def test_a_viewer_that_goes_away_mid_run_loses_no_result_of_the_run(tmp_path):
    """A live run whose viewer ends before the run does (a gRPC sink killed mid-run): the run
    finishes, prints its report, saves its progress and summary, and says in one line that the
    recording failed, exit 1, with no Rust log of rerun's beside it (its two coloured ERROR
    lines said the same). Before, the recorder's error at close lost the report and the
    summary (exit 2)."""
    import socket
    import time

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    sink = subprocess.Popen([sys.executable, "-c", "import sys, time, rerun as rr; rr.init('sink'); "
                             f"print(rr.serve_grpc(grpc_port={port}), flush=True); time.sleep(300)"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        assert sink.stdout.readline().strip() == f"rerun+http://127.0.0.1:{port}/proxy"
        run = subprocess.Popen([sys.executable, "-m", "cbl.cli", "run", str(ROOT / "programs" / "experiments.cbl"),
                                "--experiment", "staged", "--episodes", "150", "--plant", "kinematic",
                                "--connect", f"rerun+http://127.0.0.1:{port}/proxy", "--summary", "s.json",
                                "--progress", "p.json"], cwd=tmp_path, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True,
                               env={k: v for k, v in os.environ.items() if k != "RUST_LOG"})
        deadline = time.time() + 120
        while time.time() < deadline and not (tmp_path / "p.json").exists():
            time.sleep(0.05)
        sink.kill()
        out, err = run.communicate(timeout=300)
    finally:
        sink.kill()
    assert run.returncode == 1, err
    assert "staged: 150 episodes on kinematic" in out and "summary: s.json" in out
    assert len(json.loads((tmp_path / "s.json").read_text())["episodes"]) == 150
    assert json.loads((tmp_path / "p.json").read_text())["done"] is True
    last = [line for line in err.splitlines() if line.startswith("cbl:")]
    assert len(last) == 1 and "failed" in last[0] and "the run finished: its progress and summary are saved" in last[0]
    assert "ERROR" not in err and "re_grpc_client" not in err


def test_connect_takes_a_viewers_address_not_a_file(tmp_path):
    """--connect a.rrd wrote (and replaced) a.rrd: it is a usage error, and the file stays."""
    (tmp_path / "a.rrd").write_bytes(b"mine")
    out = cbl("run", str(ROOT / "programs" / "reach_touch.cbl"), "--program", "reach_touch",
              "--episodes", "1", "--plant", "kinematic", "--connect", "a.rrd", cwd=tmp_path)
    assert out.returncode == 2 and "--connect a.rrd: not a viewer's address" in out.stderr
    assert (tmp_path / "a.rrd").read_bytes() == b"mine"
