"""A learning run killed with SIGKILL resumes from its last saved episode with the same results."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cbl.record.readback import read_recording

ROOT = Path(__file__).resolve().parents[1]
PROGRAM = Path(__file__).parent / "programs" / "planar.cbl"


def cbl(*args: str, cwd: Path) -> subprocess.Popen:
    """``cbl ARGS`` that Ctrl-C (SIGINT) reaches, as in a terminal, also when this suite runs
    where SIGINT is ignored (a shell's background job: a child inherits the ignoring)."""
    return subprocess.Popen([sys.executable, "-m", "cbl.cli", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=interruptible)


def interruptible() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def run_args(progress: Path, episodes: int, *more: str) -> list[str]:
    return ["run", str(PROGRAM), "--program", "learn_reach_touch", "--scene", "front",
            "--scene", "hidden", "--plant", "planar", "--episodes", str(episodes), "--seed", "5",
            "--progress", str(progress), *(more or ("--no-record",))]


def records(progress: Path) -> list[dict]:
    return json.loads(progress.read_text())["records"]


def _first_ticks(path: Path) -> dict[int, tuple[int, float]]:
    """Each recorded episode's first (tick, sim_time), over every per-tick row."""
    first: dict[int, tuple[int, float]] = {}
    for entity in read_recording(path).entities.values():
        for ch in entity.chunks:
            if {"tick", "episode", "sim_time"} <= set(ch.times):
                for e, t, st in zip(ch.times["episode"], ch.times["tick"], ch.times["sim_time"]):
                    key = int(e)
                    first[key] = min(first.get(key, (int(t), round(float(st), 6))),
                                     (int(t), round(float(st), 6)))
    return first


def test_killed_run_resumes_with_the_same_results(tmp_path):
    """... and its summary holds every episode, as the uninterrupted run's, while the recording
    of the killed run is kept as it was and the resumed episodes go to a recording of their own."""
    episodes = 30
    whole = tmp_path / "whole.json"
    p = cbl(*run_args(whole, episodes, "--record", "whole.rrd", "--summary", "whole-summary.json"),
            cwd=tmp_path)
    assert p.wait(timeout=300) == 0, p.stderr.read()
    expected = records(whole)
    assert len(expected) == episodes

    cut = tmp_path / "cut.json"
    cut_args = run_args(cut, episodes, "--record", "cut.rrd", "--summary", "cut-summary.json")
    p = cbl(*cut_args, cwd=tmp_path)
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

    assert (tmp_path / "cut-summary.json.partial").is_file()
    recorded = (tmp_path / "cut.rrd").read_bytes()

    refused = cbl(*run_args(cut, episodes), cwd=tmp_path)  # the same command without --resume
    assert refused.wait(timeout=300) == 2 and "--resume continues it" in refused.stderr.read()
    assert records(cut) == saved

    p = cbl(*cut_args, "--resume", cwd=tmp_path)
    assert p.wait(timeout=300) == 0, p.stderr.read()
    assert records(cut) == expected
    assert (tmp_path / "cut.rrd").read_bytes() == recorded
    resumed = _first_ticks(tmp_path / f"cut.from-{len(saved)}.rrd")
    assert min(resumed) == len(saved)  # the resumed episodes, and their timelines go on where
    uninterrupted = _first_ticks(tmp_path / "whole.rrd")  # the stopped run's would have
    assert resumed == {e: uninterrupted[e] for e in resumed}
    summary = json.loads((tmp_path / "cut-summary.json").read_text())["episodes"]
    assert [e["episode"] for e in summary] == list(range(episodes))
    assert summary == json.loads((tmp_path / "whole-summary.json").read_text())["episodes"]
    assert not (tmp_path / "cut-summary.json.partial").exists()

    again = cbl(*cut_args, cwd=tmp_path)  # a finished run's progress is replaced by a new run
    assert again.wait(timeout=300) == 0, again.stderr.read()


def test_a_refused_resume_leaves_every_file_as_it_was(tmp_path):
    """--resume is checked before the recording or the summary is opened."""
    rrd, summary = tmp_path / "keep.rrd", tmp_path / "keep.json"
    rrd.write_bytes(b"an earlier recording")
    summary.write_text('{"episodes": []}')
    p = cbl(*run_args(tmp_path / "none.json", 3, "--record", str(rrd), "--summary", str(summary)),
            "--resume", cwd=tmp_path)
    assert p.wait(timeout=300) == 2 and "no saved progress" in p.stderr.read()
    other = tmp_path / "other.json"
    assert cbl(*run_args(other, 2), cwd=tmp_path).wait(timeout=300) == 0
    p = cbl(*run_args(other, 3, "--record", str(rrd), "--summary", str(summary)), "--resume",
            cwd=tmp_path)
    assert p.wait(timeout=300) == 1 and "saved for another plan" in p.stderr.read()
    assert rrd.read_bytes() == b"an earlier recording" and summary.read_text() == '{"episodes": []}'


def test_progress_names_no_file_of_the_users_to_replace(tmp_path):
    mine = tmp_path / "results.json"
    mine.write_text('{"mine": 1}')
    p = cbl(*run_args(mine, 2), cwd=tmp_path)
    assert p.wait(timeout=300) == 2 and "it is not replaced" in p.stderr.read()
    assert mine.read_text() == '{"mine": 1}'


def _planar_plan(plant):
    from dataclasses import replace

    from cbl.lang.load import load_program
    from cbl.learn.plan import plan_of

    checked = load_program(PROGRAM)
    plan = plan_of(checked.experiments["planar_staged"], seed=1, trial=0, episodes=3)
    return checked, replace(plan, plant=plant)


def test_a_trial_resumes_only_on_the_plant_it_was_saved_on(tmp_path):
    """A checkpoint names its plant and the plant's options (MuJoCo's physics rate): resuming
    it on another is refused, in one line that names both; a checkpoint saved before plans
    named their plant resumes as it did."""
    import pytest

    from cbl.errors import CblDataError
    from cbl.learn.trial import run_trial
    from cbl.learn.trial_file import load_trial, save_trial
    from cbl.plants import make_plant

    saved_on = (("kind", "planar"),)
    checked, plan = _planar_plan(saved_on)
    plant = make_plant("planar", checked.robot)
    ck = tmp_path / "trial.json"
    whole = run_trial(checked, plan, plant, checkpoint=ck, greedy_runs=False)
    assert len(whole["records"]) == 3 and load_trial(ck)["plan"]["plant"] == {"kind": "planar"}

    _, other = _planar_plan((("kind", "planar"), ("physics_hz", 200.0)))
    with pytest.raises(CblDataError, match=r"another plant \(planar, not planar physics_hz=200\)"):
        run_trial(checked, other, plant, checkpoint=ck, resume=True, greedy_runs=False)

    doc = load_trial(ck)  # cut back to one episode, saved without the plant (an older file)
    doc["records"], doc["done"] = doc["records"][:1], False
    del doc["plan"]["plant"]
    save_trial(ck, doc)
    _, plan2 = _planar_plan(saved_on)
    resumed = run_trial(checked, plan2, make_plant("planar", checked.robot), checkpoint=ck,
                        resume=True, greedy_runs=False)
    assert resumed["records"] == whole["records"]  # the same trial, the plant now recorded
    assert load_trial(ck)["plan"]["plant"] == {"kind": "planar"}


def test_a_caller_that_names_no_plant_resumes_a_trial_that_names_one(tmp_path):
    from cbl.learn.trial import run_trial
    from cbl.plants import make_plant

    checked, named = _planar_plan((("kind", "planar"),))
    ck = tmp_path / "trial.json"
    whole = run_trial(checked, named, make_plant("planar", checked.robot), checkpoint=ck,
                      greedy_runs=False)
    _, unnamed = _planar_plan(())
    again = run_trial(checked, unnamed, make_plant("planar", checked.robot), checkpoint=ck,
                      resume=True, greedy_runs=False)
    assert again["records"] == whole["records"]


def test_a_trial_resumes_only_with_the_run_parameters_it_was_saved_with(tmp_path):
    """A checkpoint records its run parameters (from the robot description's
    `[KIND.control]`): resuming it after `restores` changed is refused, in one line that names
    the parameter and both values; a checkpoint saved before plans recorded them resumes."""
    import pytest

    from cbl.errors import CblDataError
    from cbl.learn.trial import run_trial
    from cbl.learn.trial_file import load_trial, save_trial
    from cbl.plants import make_plant
    from cbl.runtime.params import RunParams

    checked, plan = _planar_plan((("kind", "planar"),))
    ck = tmp_path / "trial.json"
    whole = run_trial(checked, plan, make_plant("planar", checked.robot), checkpoint=ck,
                      params=RunParams(restores=0), greedy_runs=False)
    assert load_trial(ck)["plan"]["params"]["restores"] == 0
    doc = load_trial(ck)
    doc["records"], doc["done"] = doc["records"][:1], False
    save_trial(ck, doc)
    with pytest.raises(CblDataError, match=r"other run parameters \(restores 0, now 2\)"):
        run_trial(checked, plan, make_plant("planar", checked.robot), checkpoint=ck, resume=True,
                  params=RunParams(restores=2), greedy_runs=False)

    doc["plan"]["params"] = 5  # a damaged file: one line, not a traceback
    save_trial(ck, doc)
    with pytest.raises(CblDataError, match=r"plan\.params: must be an object"):
        run_trial(checked, plan, make_plant("planar", checked.robot), checkpoint=ck, resume=True,
                  params=RunParams(restores=0), greedy_runs=False)

    for bad in (5, ["params"]):  # a plan that is not an object at all
        save_trial(ck, {**doc, "plan": bad})
        with pytest.raises(CblDataError, match=r"plan: must be an object"):
            run_trial(checked, plan, make_plant("planar", checked.robot), checkpoint=ck,
                      resume=True, params=RunParams(restores=0), greedy_runs=False)

    del doc["plan"]["params"]  # an older file
    save_trial(ck, doc)
    resumed = run_trial(checked, plan, make_plant("planar", checked.robot), checkpoint=ck,
                        resume=True, params=RunParams(restores=0), greedy_runs=False)
    assert resumed["records"] == whole["records"]
    assert load_trial(ck)["plan"]["params"]["restores"] == 0  # recorded from now on


def test_episode_records_count_restores_and_older_records_without_the_count_load(tmp_path):
    """Each record says how often the scene was put back in its episode; a trial saved before
    records had that count loads and resumes; a record with a key of its own is refused."""
    import pytest

    from cbl.errors import CblDataError
    from cbl.learn.trial import run_trial
    from cbl.learn.trial_file import load_trial, save_trial
    from cbl.plants import make_plant

    checked, plan = _planar_plan((("kind", "planar"),))
    ck = tmp_path / "trial.json"
    whole = run_trial(checked, plan, make_plant("planar", checked.robot), checkpoint=ck,
                      greedy_runs=False)
    assert [r["restores"] for r in whole["records"]] == [0, 0, 0]  # the planar ball never falls
    doc = load_trial(ck)
    doc["records"], doc["done"] = doc["records"][:1], False
    for r in doc["records"]:
        del r["restores"]
    save_trial(ck, doc)
    assert "restores" not in load_trial(ck)["records"][0]
    again = run_trial(checked, plan, make_plant("planar", checked.robot), checkpoint=ck,
                      resume=True, greedy_runs=False)
    assert again["records"] == whole["records"]
    doc["records"][0]["fallen"] = 1
    save_trial(ck, doc)
    with pytest.raises(CblDataError, match=r"records\[0\] is not an episode record"):
        load_trial(ck)


def test_a_resume_goes_on_only_with_the_program_it_was_saved_by(tmp_path):
    """The saved progress names the program's file and the files it imports by hash: after an
    edit of either, --resume is one line naming what changed, not a run that mixes two
    programs' episodes. Progress saved before the hashes were recorded still resumes."""
    (tmp_path / "lib.cbl").write_text(PROGRAM.read_text())
    root = tmp_path / "root.cbl"
    root.write_text('import "lib.cbl"\n')
    progress = tmp_path / "p.json"
    args = ["run", str(root), "--program", "learn_reach_touch", "--scene", "front", "--plant",
            "planar", "--seed", "5", "--no-record", "--progress", str(progress)]

    def run(*more: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "cbl.cli", *args, *more], cwd=tmp_path,
                              capture_output=True, text=True, timeout=300)

    assert run("--episodes", "2").returncode == 0
    plan = json.loads(progress.read_text())["plan"]
    assert plan["file_hash"].startswith("sha256:") and plan["imports_hash"].startswith("sha256:")
    for edited, why in ((tmp_path / "lib.cbl", "a file it imports changed"),
                        (root, "the program's file changed")):
        text = edited.read_text()
        edited.write_text(text + "# an edit\n")
        out = run("--episodes", "2", "--resume")
        assert out.returncode == 1 and why in out.stderr and "Traceback" not in out.stderr, out.stderr
        edited.write_text(text)
    doc = json.loads(progress.read_text())
    del doc["plan"]["imports_hash"]
    doc["plan"]["file_hash"] = ""  # as cbl run saved it before session 14
    progress.write_text(json.dumps(doc))
    out = run("--episodes", "2", "--resume")
    assert out.returncode == 0, out.stderr
    assert len(json.loads(progress.read_text())["records"]) == 2


def test_a_resume_goes_on_only_with_the_robot_description_it_was_saved_with(tmp_path):
    """The saved progress names the robot's description by hash: after an edit of robot.toml
    (a scene's ranges, a resource), --resume is one line naming it, not a run that mixes
    episodes of two robots. Progress saved before the hash was recorded still resumes."""
    import shutil

    root = Path(__file__).resolve().parents[1]
    shutil.copytree(root / "robots" / "planar", tmp_path / "robots" / "planar")
    program = tmp_path / "planar.cbl"
    program.write_text(PROGRAM.read_text())
    progress = tmp_path / "p.json"
    args = ["run", str(program), "--program", "learn_reach_touch", "--scene", "front", "--plant",
            "planar", "--seed", "5", "--episodes", "2", "--no-record", "--progress", str(progress)]

    def run(*more: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "cbl.cli", *args, *more], cwd=tmp_path,
                              capture_output=True, text=True, timeout=300)

    assert run().returncode == 0
    assert json.loads(progress.read_text())["plan"]["robot_hash"].startswith("sha256:")
    toml = tmp_path / "robots" / "planar" / "robot.toml"
    text = toml.read_text()
    toml.write_text(text + "# an edit\n")
    out = run("--resume")
    assert out.returncode == 1 and "another version of the robot description" in out.stderr
    assert "Traceback" not in out.stderr and out.stderr.count("error:") == 1, out.stderr
    toml.write_text(text)
    assert run("--resume").returncode == 0
    doc = json.loads(progress.read_text())
    del doc["plan"]["robot_hash"]  # as saved before session 15
    progress.write_text(json.dumps(doc))
    toml.write_text(text + "# an edit\n")
    assert run("--resume").returncode == 0


def test_the_robot_hash_covers_the_model_file_of_the_plant_that_reads_it(tmp_path):
    """For MuJoCo the robot's description is robot.toml and the MJCF file it names; the
    kinematic plant reads robot.toml alone, so an edit of dexter.xml leaves its hash as it was."""
    import shutil

    from cbl.learn.plan import robot_hash
    from cbl.robot import description_files, load_robot

    root = Path(__file__).resolve().parents[1]
    d = tmp_path / "dexter"
    shutil.copytree(root / "robots" / "dexter", d)
    robot = load_robot(d)
    assert [f.name for f in description_files(robot, "mujoco")] == ["robot.toml", "dexter.xml"]
    assert [f.name for f in description_files(robot, "kinematic")] == ["robot.toml"]
    before = {k: robot_hash(robot, k) for k in ("mujoco", "kinematic")}
    (d / "dexter.xml").write_text((d / "dexter.xml").read_text() + "<!-- an edit -->\n")
    assert robot_hash(robot, "mujoco") != before["mujoco"]
    assert robot_hash(robot, "kinematic") == before["kinematic"]
    (d / "robot.toml").write_text((d / "robot.toml").read_text() + "# an edit\n")
    assert robot_hash(robot, "kinematic") != before["kinematic"]


def test_a_refused_resume_names_every_file_that_changed(tmp_path):
    """The program's file, its imports and the robot's description are named together when
    more than one changed; anything else in the plan is another plan."""
    import pytest

    from cbl.errors import CblDataError
    from cbl.learn.trial_file import _check_resumable

    saved = {"file_hash": "a", "imports_hash": "a", "robot_hash": "a", "seed": 0}
    for changed, says in (({"robot_hash"}, "another version of the robot description (the "
                           "robot's robot.toml"),
                          ({"file_hash", "robot_hash"}, "of the program and of the robot "
                           "description (the program's file and the robot's robot.toml"),
                          ({"imports_hash"}, "of the program (a file it imports changed"),
                          ({"seed"}, "another plan")):
        wanted = {**saved, **{k: 1 if k == "seed" else "b" for k in changed}}
        with pytest.raises(CblDataError, match=re.escape(says)):
            _check_resumable(tmp_path / "t.json", saved, wanted)


def test_sigterm_ends_a_run_as_ctrl_c_does(tmp_path):
    """`kill` (SIGTERM) closes the recording and keeps the progress, as Ctrl-C does: the .rrd
    reads back (it had no footer) and the run resumes."""
    progress = tmp_path / "p.json"
    p = cbl(*run_args(progress, 2000, "--record", "t.rrd"), cwd=tmp_path)
    deadline = time.time() + 300
    while time.time() < deadline and not (progress.exists() and len(records(progress)) >= 3):
        time.sleep(0.02)
    p.send_signal(signal.SIGTERM)
    assert p.wait(timeout=60) == 130 and "cbl: interrupted" in p.stderr.read()
    assert read_recording(tmp_path / "t.rrd").entities
    assert 3 <= len(records(progress)) < 2000


def test_a_second_run_on_the_same_progress_is_refused_while_the_first_runs(tmp_path):
    progress = tmp_path / "p.json"
    first = cbl(*run_args(progress, 2000), cwd=tmp_path)
    deadline = time.time() + 300
    while time.time() < deadline and not progress.exists():
        time.sleep(0.02)
    second = cbl(*run_args(progress, 5), "--resume", cwd=tmp_path)
    assert second.wait(timeout=120) == 2 and "in use by another cbl process" in second.stderr.read()
    first.send_signal(signal.SIGINT)
    assert first.wait(timeout=60) == 130
    from cbl.learn.lock import hold

    hold(tmp_path / ".p.json.lock", "p.json")  # the lock went with the first process


def test_a_resume_goes_on_only_as_the_run_began_greedy_or_from_its_policy(tmp_path):
    """--greedy and --policy are part of what a run is: a resume that changes either is
    refused (it mixed learning and greedy episodes in one trial, or ignored the --policy)."""
    def run(*more: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "cbl.cli", *run_args(tmp_path / "p.json", 4), *more],
                              cwd=tmp_path, capture_output=True, text=True, timeout=300)

    def stop_after_two() -> None:
        doc = json.loads((tmp_path / "p.json").read_text())
        doc["done"], doc["records"] = False, doc["records"][:2]  # as a stopped run leaves it
        (tmp_path / "p.json").write_text(json.dumps(doc))

    assert run("--save-policy", "pol.json").returncode == 0
    stop_after_two()
    out = run("--resume", "--greedy")
    assert out.returncode == 1 and "saved for a run without --policy or --greedy, not with --greedy" in out.stderr
    (tmp_path / "p.json").unlink()
    assert run("--policy", "pol.json").returncode == 0
    stop_after_two()
    out = run("--resume")
    assert out.returncode == 1 and "saved for a run with --policy" in out.stderr
    assert run("--resume", "--policy", "pol.json").returncode == 0


def _stopped_progress(tmp_path: Path) -> tuple[Path, dict]:
    """A finished 3-episode run's progress, made to look stopped after 2 (as a kill leaves it)."""
    progress = tmp_path / "p.json"
    assert cbl(*run_args(progress, 3), cwd=tmp_path).wait(timeout=300) == 0
    doc = json.loads(progress.read_text())
    doc["done"], doc["records"], doc["greedy"] = False, doc["records"][:2], []
    return progress, doc


def test_a_corrupt_progress_file_is_one_line_on_resume_and_never_run_on(tmp_path):
    """Every way a hand-edited or damaged progress file can be wrong is refused before any
    episode runs, in one line that says where; nothing is written."""
    progress, doc = _stopped_progress(tmp_path)

    def edited(change) -> str:
        d = json.loads(json.dumps(doc))
        change(d)
        return json.dumps(d)

    cases = [
        (edited(lambda d: d["records"][1].update(reward="abc")), "records[1].reward: must be a finite number"),
        (edited(lambda d: d["records"][0].update(goal="yes")), "records[0].goal: must be true or false"),
        (json.dumps(doc).replace('"reward": 1.0', '"reward": NaN', 1), "NaN is not a JSON number"),
        (edited(lambda d: d.update(done="no")), "done: must be true or false"),
        (edited(lambda d: d.update(records=d["records"] * 5)), "10 episode records for a plan of 3"),
        (edited(lambda d: d["records"][1].update(episode=7)), "records[1].episode is 7, not 1"),
        (edited(lambda d: d["records"][0].update(scene="nowhere")), "records[0].scene 'nowhere'"),
        (edited(lambda d: d["records"][0].update(ticks=[1])), "records[0].ticks: must be an integer"),
        (edited(lambda d: d.update(greedy="x")), "greedy: must be a list"),
        (edited(lambda d: d.update(done=True)), "2 episode records for a plan of 3 episodes (it says it is done)"),
    ]
    assert '"reward": 1.0' in json.dumps(doc)
    for text, why in cases:
        progress.write_text(text)
        p = cbl(*run_args(progress, 3, "--no-record", "--resume"), cwd=tmp_path)
        err = p.stderr.read()
        assert p.wait(timeout=300) == 1, (why, err)
        assert why in err and "Traceback" not in err and len(err.strip().splitlines()) == 1, (why, err)
        assert progress.read_text() == text  # not replaced
    progress.write_text(json.dumps(doc))  # the file as the kill left it goes on
    p = cbl(*run_args(progress, 3, "--no-record", "--resume"), cwd=tmp_path)
    assert p.wait(timeout=300) == 0, p.stderr.read()
    assert len(records(progress)) == 3


class _Stop(Exception):
    pass


def test_a_program_without_psi_resumes_with_the_binding_that_last_succeeded(tmp_path):
    """Without a procedural model the binding that last succeeded goes first in the next
    episode: that carries over episodes, so it is saved with the trial and a run stopped
    between any two episodes goes on exactly as one that was not."""
    from cbl.lang.checked import StageDef
    from cbl.lang.load import load_program
    from cbl.learn.plan import on_plant, Plan
    from cbl.learn.trial import run_trial
    from cbl.learn.trial_file import load_trial
    from cbl.plants import make_plant

    checked = load_program(Path(__file__).parents[1] / "programs" / "reach_touch_by_hand.cbl")
    plan = Plan("reach_touch_by_hand",
                (StageDef(8, ("small_right", "small_left", "small_front"), ()),), 2, 0, "rtbh")
    plan = on_plant(plan, checked.robot, "kinematic")

    def run(ck, stop_after=None, resume=False):
        def on_episode(rec):
            if stop_after is not None and rec.episode + 1 == stop_after:
                raise _Stop
        return run_trial(checked, plan, make_plant("kinematic", checked.robot), checkpoint=ck,
                         resume=resume, greedy_runs=False, on_episode=on_episode)

    whole = run(tmp_path / "whole.json")
    assert load_trial(tmp_path / "whole.json")["binder"]["last_success"]  # something to carry
    for k in (2, 4, 6):
        ck = tmp_path / f"cut{k}.json"
        try:
            run(ck, stop_after=k)
        except _Stop:
            pass
        assert len(load_trial(ck)["records"]) == k
        assert run(ck, resume=True)["records"] == whole["records"], k


def test_a_plan_saved_naming_the_default_rate_resumes_the_default_run(tmp_path):
    """Before session 18 `--physics-hz 500` was written into the plan; now a rate at its default
    is left out. Such a saved plan still resumes, with the flag or without it; another rate is
    still another plant."""
    import pytest

    from cbl.errors import CblDataError
    from cbl.learn.plan import plan_json
    from cbl.learn.trial_file import _check_resumable

    _, plan = _planar_plan(())
    base = plan_json(plan)
    saved = dict(base, plant={"kind": "mujoco", "physics_hz": 500.0})
    _check_resumable(tmp_path / "p.json", saved, dict(base, plant={"kind": "mujoco"}))
    _check_resumable(tmp_path / "p.json", dict(base, plant={"kind": "mujoco"}), saved)
    with pytest.raises(CblDataError, match="another plant"):
        _check_resumable(tmp_path / "p.json", dict(base, plant={"kind": "mujoco", "physics_hz": 200.0}),
                         dict(base, plant={"kind": "mujoco"}))


def _children(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            out += [int(c) for c in (task / "children").read_text().split()]
        except OSError:
            pass
    return out


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def test_the_workers_of_a_learn_killed_with_sigkill_end_with_it(tmp_path):
    """kill -9 of `cbl learn --jobs 2` leaves no worker running on (the lock went with the
    parent, so a --resume was let in beside workers still writing its trial files)."""
    if not Path("/proc/self/task").is_dir():
        import pytest

        pytest.skip("needs Linux's /proc")
    out = tmp_path / "o"
    experiments = Path(__file__).resolve().parents[1] / "programs" / "experiments.cbl"
    p = cbl("learn", str(experiments), "--experiment", "concurrent", "--plant", "kinematic",
            "--trials", "2", "--episodes", "400", "--jobs", "2", "--out", str(out), cwd=tmp_path)
    deadline = time.time() + 120
    workers: list[int] = []
    while time.time() < deadline and not (workers and list(out.glob("trials/*/trial-*.json"))):
        workers = [c for c in _children(p.pid) if "spawn_main" in
                   Path(f"/proc/{c}/cmdline").read_text(errors="replace")]
        time.sleep(0.05)
    assert len(workers) == 2, workers
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    deadline = time.time() + 3  # (a trial of 400 episodes runs for minutes)
    while time.time() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.05)
    assert not any(_alive(w) for w in workers)


@pytest.mark.slow
def test_a_resumed_mujoco_recording_goes_on_where_the_stopped_one_would_have(tmp_path):
    """The README's run, short: staged on Dexter in MuJoCo, killed after two saved episodes
    and resumed. The resumed episodes' recording starts with the next episode, at the tick
    and sim_time the uninterrupted run's has there (over every per-tick row of the MuJoCo
    recorder's entities), and the results are the same (the planar test above checks the
    same on a plant without a 3-D scene)."""
    def args(progress: str, rrd: str) -> list[str]:
        return ["run", str(ROOT / "programs" / "experiments.cbl"), "--experiment", "staged",
                "--episodes", "5", "--progress", progress, "--record", rrd]

    p = cbl(*args("whole.json", "whole.rrd"), cwd=tmp_path)
    assert p.wait(timeout=600) == 0, p.stderr.read()
    expected = records(tmp_path / "whole.json")
    p = cbl(*args("cut.json", "cut.rrd"), cwd=tmp_path)
    deadline = time.time() + 600
    while time.time() < deadline and not ((tmp_path / "cut.json").exists()
                                          and len(records(tmp_path / "cut.json")) >= 2):
        time.sleep(0.02)
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    saved = records(tmp_path / "cut.json")
    assert 2 <= len(saved) < 5 and saved == expected[:len(saved)]
    p = cbl(*args("cut.json", "cut.rrd"), "--resume", cwd=tmp_path)
    assert p.wait(timeout=600) == 0, p.stderr.read()
    assert records(tmp_path / "cut.json") == expected
    resumed = _first_ticks(tmp_path / f"cut.from-{len(saved)}.rrd")
    uninterrupted = _first_ticks(tmp_path / "whole.rrd")
    assert min(resumed) == len(saved) and resumed == {e: uninterrupted[e] for e in resumed}
