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
              "policy.dot", "policy.png", "planar_staged/tree.txt", "planar_staged/tree.png"):
        assert (o / f).stat().st_size > 0, f
    lines = (o / "curves.csv").read_text().splitlines()
    assert lines[0] == "condition,episode,mean,spread,trials" and len(lines) == 1 + 10
    s = json.loads((o / "summary.json").read_text())["planar_staged"]
    assert s["trials"] == 2 and s["episodes"] == 10 and s["after_switch"][0]["switch"] == 6
    assert s["trial_numbers"] == [0, 1]
    assert s["plant"] == {"kind": "planar"}  # what the trials ran on
    greedy = s["greedy"]["scenes"]  # each trial's greedy runs after learning
    assert greedy and all(v["runs"] == 2 for v in greedy.values()) and 0 <= s["greedy"]["mean"]
    assert json.loads((o / "policy.json").read_text())["qtable"]["entries"]
    assert "digraph" in (o / "policy.dot").read_text()
    assert len(list((o / "trials" / "planar_staged").glob("trial-*.json"))) == 2
    # the run ends with its figures: one row per condition, from the summary it wrote
    goals = sum(r["goal"] for f in sorted((o / "trials" / "planar_staged").glob("trial-*.json"))
                for r in json.loads(f.read_text())["records"][-10:])
    assert s["goal_share_at_plateau"] == goals / 20
    stdout = out.stdout.splitlines()
    header = next(i for i, line in enumerate(stdout) if line.startswith("condition "))
    to_90 = s["episodes_to_90_percent_of_plateau"]
    assert stdout[header + 1].split() == [
        "planar_staged", "2", "10", f"{s['final_mean']:.2f}", f"{s['plateau']:.2f}",
        "-" if to_90 is None else str(to_90), f"{100 * s['goal_share_at_plateau']:.1f}%",
        f"{s['greedy']['mean']:.2f}"]
    assert "planar_staged: within 10 % of its plateau" in out.stdout


def test_learn_unknown_experiment_is_a_usage_error(tmp_path):
    out = subprocess.run([sys.executable, "-m", "cbl.cli", "learn", str(PROGRAM), "--experiment",
                          "nope", "--out", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode == 2 and "unknown experiment 'nope'" in out.stderr
    out = subprocess.run([sys.executable, "-m", "cbl.cli", "learn", str(PROGRAM), "--experiment",
                          "planar_staged", "--experiment", "planar_staged", "--out", str(tmp_path)],
                         capture_output=True, text=True)
    assert out.returncode == 2 and "--experiment planar_staged is given twice" in out.stderr


def _learn(*args):
    return subprocess.run([sys.executable, "-m", "cbl.cli", "learn", str(PROGRAM), "--experiment",
                           "planar_staged", "--trials", "2", "--jobs", "2", "--plant", "planar",
                           *map(str, args)], capture_output=True, text=True, timeout=600)


def test_a_reference_run_lends_its_optimum_and_is_checked_before_any_trial(tmp_path):
    """``--reference RUN/curves.csv``: the reference is drawn beside the curves, and each scene
    is normalised by the better of the two runs' bests (a run that stops exploring may never see
    a scene's best); a broken reference is a usage error before anything runs."""
    ref, out = tmp_path / "ref", tmp_path / "out"
    assert _learn("--out", ref).returncode == 0
    s = json.loads((ref / "summary.json").read_text())
    s["planar_staged"]["optimum_per_scene"] = {k: 10.0 for k in s["planar_staged"]["optimum_per_scene"]}
    (ref / "summary.json").write_text(json.dumps(s))  # a reference that did far better
    got = _learn("--out", out, "--reference", ref / "curves.csv")
    assert got.returncode == 0, got.stderr
    assert (out / "figure.png").stat().st_size > 0
    mine = json.loads((out / "summary.json").read_text())["planar_staged"]
    assert mine["program"] == s["planar_staged"]["program"]
    assert set(mine["optimum_per_scene"].values()) == {10.0}
    assert mine["optimum_from"][-1] == str(ref / "curves.csv")
    assert mine["final_mean"] < 0.2  # normalised by the lent optimum
    s["planar_staged"]["optimum_per_scene"] = {"front": "high"}
    (ref / "summary.json").write_text(json.dumps(s))
    bad = _learn("--out", tmp_path / "bad", "--reference", ref / "curves.csv")
    assert bad.returncode == 2 and "is not a summary.json" in bad.stderr
    assert not (tmp_path / "bad").exists()  # refused before anything was made
    missing = _learn("--out", tmp_path / "bad", "--reference", tmp_path / "nowhere.csv")
    assert missing.returncode == 2 and "not a curves.csv" in missing.stderr
    short = tmp_path / "short.csv"
    short.write_text("condition,episode,mean,spread,trials\nstaged,0,0.3\n")
    cut = _learn("--out", tmp_path / "bad", "--reference", short)
    assert cut.returncode == 2 and "not a curves.csv" in cut.stderr and "internal" not in cut.stderr


def test_a_stopped_run_is_not_started_over_without_resume(tmp_path):
    """Its unfinished trials are what --resume continues: the same command without it refuses
    to replace them (a finished run's trials are replaced)."""
    out = tmp_path / "o"
    assert _learn("--out", out).returncode == 0
    trial = out / "trials" / "planar_staged" / "trial-001.json"
    doc = json.loads(trial.read_text())
    doc["done"], doc["records"], doc["greedy"] = False, doc["records"][:4], []  # as a stop leaves it
    trial.write_text(json.dumps(doc))
    again = _learn("--out", out)
    assert again.returncode == 2 and "1 unfinished trial(s) (planar_staged/trial-001.json)" in again.stderr
    assert json.loads(trial.read_text()) == doc
    assert _learn("--out", out, "--resume").returncode == 0
    assert json.loads(trial.read_text())["done"]
    assert _learn("--out", out).returncode == 0


def test_a_resume_that_fails_leaves_the_earlier_results_as_they_were(tmp_path):
    """A resume whose trials were saved for another plan fails each trial with one line, and
    writes no report: the earlier run's curves, summary and figure stay, not a report of trial
    files that are not this run's."""
    out = tmp_path / "o"
    assert _learn("--out", out).returncode == 0
    before = {f: (out / f).read_bytes() for f in ("curves.csv", "summary.json", "figure.png")}
    trials = {f: f.read_bytes() for f in (out / "trials").rglob("*.json")}
    again = _learn("--out", out, "--resume", "--episodes", "5", "--trials", "3")
    assert again.returncode == 1 and "Traceback" not in again.stderr, again.stderr
    assert again.stderr.count("saved for another plan") == 2, again.stderr
    assert "nothing ran, nothing written" in again.stderr and "wrote" not in again.stdout
    assert {f: (out / f).read_bytes() for f in before} == before
    # checked before any trial ran: the third, which had nothing saved, was not run either
    assert {f: f.read_bytes() for f in (out / "trials").rglob("*.json")} == trials


def test_a_resume_after_an_edit_of_an_imported_file_is_refused(tmp_path):
    """The trials name the files the program imports by hash, as they name the program's own:
    an edit of an imported file between a run and its --resume fails each trial with one line."""
    (tmp_path / "lib.cbl").write_text(PROGRAM.read_text())
    root = tmp_path / "root.cbl"
    root.write_text('import "lib.cbl"\n')
    args = [sys.executable, "-m", "cbl.cli", "learn", str(root), "--experiment", "planar_staged",
            "--trials", "1", "--plant", "planar", "--out", str(tmp_path / "o")]
    assert subprocess.run(args, capture_output=True, text=True, timeout=600).returncode == 0
    (tmp_path / "lib.cbl").write_text(PROGRAM.read_text() + "# an edit\n")
    again = subprocess.run(args + ["--resume"], capture_output=True, text=True, timeout=600)
    assert again.returncode == 1 and "a file it imports changed" in again.stderr, again.stderr


def test_a_bad_physics_rate_is_one_line_before_any_trial(tmp_path):
    out = _learn("--physics-hz", "200", "--out", tmp_path / "o")
    assert out.returncode == 2 and "--physics-hz is MuJoCo's physics rate; --plant planar has none" \
        in out.stderr and "Traceback" not in out.stderr, out.stderr
    for hz, why in (("250", "must be a whole multiple of control_hz (100)"),
                    ("nan", "must be positive and finite"), ("0", "must be positive and finite")):
        out = subprocess.run([sys.executable, "-m", "cbl.cli", "learn", str(PROGRAM), "--plant", "mujoco",
                              "--physics-hz", hz, "--out", str(tmp_path / "p")],
                             capture_output=True, text=True, timeout=120)
        assert out.returncode == 2 and f"--physics-hz {hz}" in out.stderr and why in out.stderr, out.stderr
        assert "Traceback" not in out.stderr and not (tmp_path / "p").exists()


def test_physics_hz_reaches_the_trials_mujoco(tmp_path):
    """`--physics-hz 200` steps the workers' MuJoCo at 5 ms: the same trial and seed go another
    way than at the default 500 Hz, and the trial file and summary name the rate."""
    import pytest

    pytest.importorskip("mujoco")
    experiments = Path(__file__).resolve().parents[1] / "programs" / "experiments.cbl"
    ticks = {}
    for hz in ("200", None):
        out = tmp_path / f"o{hz}"
        args = [sys.executable, "-m", "cbl.cli", "learn", str(experiments), "--experiment", "staged",
                "--trials", "1", "--episodes", "2", "--jobs", "1", "--out", str(out)]
        run = subprocess.run(args + (["--physics-hz", hz] if hz else []), capture_output=True,
                             text=True, timeout=600)
        assert run.returncode == 0, run.stderr
        doc = json.loads((out / "trials" / "staged" / "trial-000.json").read_text())
        plant = {"kind": "mujoco", **({"physics_hz": float(hz)} if hz else {})}
        assert doc["plan"]["plant"] == plant
        assert json.loads((out / "summary.json").read_text())["staged"]["plant"] == plant
        ticks[hz] = [r["ticks"] for r in doc["records"]]
    assert ticks["200"] != ticks[None], ticks


def test_the_top_policy_answers_query_when_the_last_condition_learns_no_tree(tmp_path):
    """staged then flat (flat learns no procedural policy): the top-level policy.json is
    staged's, with its tree, so `cbl query DIR/policy.json` works as the README says."""
    root = Path(__file__).resolve().parents[1]
    out = tmp_path / "o"
    (out / "trials").mkdir(parents=True)  # a folder of an earlier cbl learn run
    (out / "tree.txt").write_text("an earlier run's\n")
    run = subprocess.run([sys.executable, "-m", "cbl.cli", "learn", str(root / "programs" / "experiments.cbl"),
                          "--experiment", "staged", "--experiment", "flat", "--trials", "1",
                          "--episodes", "34", "--jobs", "2", "--plant", "kinematic", "--out", str(out)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    top = json.loads((out / "policy.json").read_text())
    assert top["meta"]["program"] == "reach_touch" and top["procedural"]
    assert (out / "tree.txt").read_text() == (out / "staged" / "tree.txt").read_text()
    assert not (out / "flat" / "tree.txt").exists()
    q = subprocess.run([sys.executable, "-m", "cbl.cli", "query", str(out / "policy.json"), "reach",
                        "position=0.5,-0.3,0.8", "volume=0.0005"], capture_output=True, text=True)
    assert q.returncode == 0 and "reach.effector=" in q.stdout, q.stderr


def test_a_reference_is_drawn_by_the_condition_that_learns_the_same_program(tmp_path):
    """A Fig. 6 run (reach_touch) beside a Fig. 5 run whose curves.csv starts with flat: the
    reference curve drawn is staged's, the first that learns reach_touch, not flat's."""
    from cbl.learn.report import read_reference

    (tmp_path / "curves.csv").write_text("condition,episode,mean,spread,trials\n"
                                         "flat,0,0.1,0.0,2\nflat,1,0.2,0.0,2\n"
                                         "staged,0,0.5,0.1,2\nstaged,1,0.6,0.1,2\n")
    (tmp_path / "summary.json").write_text(json.dumps({
        "flat": {"program": "flat_reach_touch", "optimum_per_scene": {"a": 0.2}},
        "staged": {"program": "reach_touch", "optimum_per_scene": {"a": 0.5}}}))
    ref = read_reference(str(tmp_path / "curves.csv"))
    assert ref.curve_for("reach_touch").condition == "staged"
    assert ref.curve_for("flat_reach_touch").condition == "flat"
    assert ref.curve_for("other").condition == "flat"  # none learns it: the first
    assert ref.optima == {"flat_reach_touch": {"a": 0.2}, "reach_touch": {"a": 0.5}}


def test_a_second_learn_on_the_same_out_is_refused_while_the_first_runs(tmp_path):
    import signal
    import time

    out = tmp_path / "o"
    args = [sys.executable, "-m", "cbl.cli", "learn", str(PROGRAM), "--experiment", "planar_staged",
            "--trials", "200", "--jobs", "1", "--plant", "planar", "--out", str(out)]
    # (SIGINT at its default in the child, as in a terminal, even where this suite runs with
    # SIGINT ignored: a shell's background job)
    first = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 120
    while time.time() < deadline and not list(out.glob("trials/*/trial-*.json")):
        time.sleep(0.05)
    second = subprocess.run(args[:-2] + ["--seed", "5", "--out", str(out)], capture_output=True,
                            text=True, timeout=120)
    first.send_signal(signal.SIGINT)
    assert first.wait(timeout=60) == 130  # Ctrl-C stops the run (with --jobs 1 it stopped a trial)
    assert second.returncode == 2 and "is in use by another cbl process" in second.stderr
    assert len(list(out.glob("trials/*/trial-*.json"))) < 200


def test_a_rerun_says_which_earlier_outputs_its_report_is_not_of(tmp_path):
    """A finished run's trials are replaced; the ones this run does not have stay, and are named."""
    out = tmp_path / "o"
    first = _learn("--out", out)
    assert first.returncode == 0 and "earlier run" not in first.stderr
    again = _learn("--out", out, "--trials", "1")
    assert again.returncode == 0
    assert ("also holds 1 output(s) of an earlier run (trials/planar_staged/trial-001.json)"
            in again.stderr)
    assert (out / "trials" / "planar_staged" / "trial-001.json").is_file()  # kept
    assert json.loads((out / "summary.json").read_text())["planar_staged"]["trials"] == 1


def test_a_plant_that_cannot_drive_the_robot_is_one_line_before_any_trial(tmp_path):
    out = subprocess.run([sys.executable, "-m", "cbl.cli", "learn",
                          str(Path(__file__).parents[1] / "programs" / "experiments.cbl"),
                          "--experiment", "staged", "--plant", "planar", "--trials", "2",
                          "--out", str(tmp_path / "o")], capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and out.stderr.strip().splitlines() == [
        "cbl: error: --plant planar cannot drive robot 'dexter': its description has no [planar] "
        "table (it has [mujoco])"], out.stderr
    assert not (tmp_path / "o" / "trials").exists()


def test_learn_refuses_to_replace_files_it_did_not_write_or_reads(tmp_path):
    """Before any trial runs: a file of someone else's under a report file's name, the program
    (or an import) and the --reference are never replaced; an unreadable trial file is kept;
    an empty --out is refused. Exit 2, and every file as it was."""
    import shutil

    root = Path(__file__).resolve().parents[1]
    progs = tmp_path / "progs"
    shutil.copytree(root / "programs", progs)
    base = [sys.executable, "-m", "cbl.cli", "learn", str(progs / "experiments.cbl"), "--experiment",
            "concurrent", "--trials", "1", "--episodes", "2", "--plant", "kinematic"]

    def learn(*extra):
        return subprocess.run([*base, *extra], capture_output=True, text=True, timeout=300)

    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "policy.json").write_text('{"my": "notes"}')
    (mine / "tree.txt").write_text("notes\n")
    r = learn("--out", str(mine))
    assert r.returncode == 2 and "holds policy.json, tree.txt, which the report would replace, and nothing" in r.stderr
    assert (mine / "policy.json").read_text() == '{"my": "notes"}' and not (mine / "trials").exists()
    r = learn("--out", str(progs))  # the programs' folder: its experiments.cbl is not at risk,
    assert r.returncode == 0, r.stderr  # but a report file named as a program file would be
    shutil.copy(progs / "experiments.cbl", progs / "policy.txt")
    r = subprocess.run([*base[:4], str(progs / "policy.txt"), *base[5:], "--out", str(progs)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "the report's policy.txt would replace" in r.stderr, r.stderr
    assert (progs / "policy.txt").read_text() == (progs / "experiments.cbl").read_text()
    done = tmp_path / "done"
    assert learn("--out", str(done)).returncode == 0
    curves = (done / "curves.csv").read_text()
    r = learn("--out", str(done), "--reference", str(done / "curves.csv"))
    assert r.returncode == 2 and "the report's curves.csv would replace" in r.stderr
    assert (done / "curves.csv").read_text() == curves
    trial = done / "trials" / "concurrent" / "trial-000.json"
    trial.write_text(trial.read_text()[:300])
    r = learn("--out", str(done))
    assert r.returncode == 2 and "1 trial file(s) that cannot be read: concurrent/trial-000.json" in r.stderr
    assert len(trial.read_text()) == 300
    r = learn("--out", "")
    assert r.returncode == 2 and r.stderr.strip() == (
        "cbl: error: --out names no folder: give one (it is made if it does not exist)")
