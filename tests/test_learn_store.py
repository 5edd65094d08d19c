"""Policy files: round trip, atomic replacement, and rejection of corrupt or forged files."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cbl.control.sampled import SampleMemory
from cbl.errors import CblDataError
from cbl.lang.checked import ControllerAction, PrimitiveDef, Slot
from cbl.learn.procedural import ProceduralPolicy
from cbl.learn.qlearning import QTable
from cbl.learn.store import (check_program, load_policy, make_policy, save_policy,
                             source_hash, validate_policy, VERSION)
from cbl.learn.synthetic import paper_effector, scene_context
from cbl.robot import robot_by_name

DEXTER = robot_by_name("dexter")
REACH = ControllerAction((PrimitiveDef("reach", Slot("x", "type", "x", ("x_sat",)),
                                       Slot("arm", "class", "theta", DEXTER.classes["arm"])),))
SOURCE = "program reach_touch { }\n"


def learned(seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    q = QTable(3, 0.1, 0.8, 0.2, rng)
    q.update(("X", "0", "-"), 1, 1.0, ("X", "1", "1"), True)
    q.update(("X", "X", "X"), 2, 0.0, ("X", "0", "-"), False)
    p = ProceduralPolicy(("position", "velocity", "volume"), DEXTER, rng)
    p.choices(REACH.text, REACH)
    for scene in DEXTER.scenes:
        c = scene_context(DEXTER, scene, rng)
        for b in p.rank(REACH.text, c):
            ok = b["reach.effector"] == paper_effector(c)
            p.record(REACH.text, c, b, ok)
            if ok:
                break
    p.fit()
    return make_policy(program="reach_touch", file_hash=source_hash(SOURCE), seed=seed,
                       episodes=7, qtable=q.to_json(), procedural=p.to_json(),
                       references={"head": SampleMemory(configs=[[0.1, -0.2], [0.0, 0.3]]).to_json()},
                       trial=3)


def test_round_trip(tmp_path):
    f = tmp_path / "reach_touch.policy.json"
    d = learned()
    save_policy(f, d)
    back = load_policy(f)
    assert back == json.loads(json.dumps(d))
    assert back["meta"]["trial"] == 3 and back["meta"]["file_hash"].startswith("sha256:")
    q = QTable.from_json(back["qtable"], np.random.default_rng(0))
    assert q.value(("X", "0", "-"), 1) == pytest.approx(0.1)
    p = ProceduralPolicy.from_json(back["procedural"], DEXTER, np.random.default_rng(0))
    c = {"position": np.array([0.5, 0.3, 0.8]), "velocity": np.zeros(3), "volume": 1e-4}
    assert len(p.rank(REACH.text, c)) == 3
    check_program(back, "reach_touch", source_hash(SOURCE))
    assert not list(tmp_path.glob(".*.tmp"))  # no temporary file left behind


def test_saved_file_is_plain_json(tmp_path):
    f = tmp_path / "p.json"
    save_policy(f, learned())
    text = f.read_text(encoding="utf-8")
    assert text.startswith("{") and json.loads(text)["format"] == "cbl-policy"
    learn = Path(__file__).resolve().parents[1] / "cbl" / "learn"
    for name in ("store", "qlearning", "procedural", "procedural_json", "tree_json", "jsoncheck"):
        src = learn / f"{name}.py"
        assert "import pickle" not in src.read_text() and "joblib" not in src.read_text(), src


def test_overwrite_replaces_the_old_file(tmp_path):
    f = tmp_path / "p.json"
    save_policy(f, learned(0))
    save_policy(f, learned(1))
    assert load_policy(f)["meta"]["seed"] == 1


def test_a_crash_mid_write_leaves_the_old_file(tmp_path):
    f = tmp_path / "p.json"
    save_policy(f, learned(0))
    old = f.read_bytes()
    code = f"""
import os, json
import cbl.learn.store as store
real_fsync = os.fsync
def crash(fd):
    os.write(fd, b"garbage")  # more bytes on their way, then the process dies
    os._exit(9)
os.fsync = crash
d = json.load(open({str(f)!r}))
d["meta"]["seed"] = 99
store.save_policy({str(f)!r}, d)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 9, out.stderr
    assert f.read_bytes() == old
    assert load_policy(f)["meta"]["seed"] == 0


def test_a_failed_replace_keeps_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    f = tmp_path / "p.json"
    save_policy(f, learned(0))
    old = f.read_bytes()

    def fail(*_):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("cbl.learn.store.os.replace", fail)
    with pytest.raises(CblDataError, match="cannot write the policy file: No space left"):
        save_policy(f, learned(1))
    assert f.read_bytes() == old and sorted(p.name for p in tmp_path.iterdir()) == ["p.json"]


def test_unwritable_folder(tmp_path):
    with pytest.raises(CblDataError, match="cannot write"):
        save_policy(tmp_path / "missing" / "p.json", learned())


def test_unsavable_values_are_refused(tmp_path):
    d = learned()
    d["meta"]["note"] = float("nan")
    with pytest.raises(CblDataError, match="not plain JSON"):
        save_policy(tmp_path / "p.json", d)
    d["meta"]["note"] = object()
    with pytest.raises(CblDataError, match="not plain JSON"):
        save_policy(tmp_path / "p.json", d)
    d = learned()
    d["references"] = {"x": float("nan")}  # (not a sample memory)
    with pytest.raises(CblDataError, match="references.x: sample memory: must be an object"):
        save_policy(tmp_path / "p.json", d)
    d = learned()
    d["qtable"]["alpha"] = 3.0
    with pytest.raises(CblDataError, match="qtable.alpha"):
        save_policy(tmp_path / "p.json", d)
    assert not (tmp_path / "p.json").exists()


def write(tmp_path: Path, data: bytes | str) -> Path:
    f = tmp_path / "bad.json"
    f.write_bytes(data if isinstance(data, bytes) else data.encode())
    return f


def edited(fn) -> str:
    d = json.loads(json.dumps(learned()))
    fn(d)
    return json.dumps(d)


@pytest.mark.parametrize("data, words", [
    (pickle.dumps({"format": "cbl-policy"}), "not a CBL policy file"),
    (b"\x80\x04\x95garbage\xff", "not a CBL policy file"),
    ('{"format": "cbl-policy", "vers', "not JSON"),
    ("[1, 2]", "policy: must be an object"),
    ('{"format": "other"}', "policy.format: must be 'cbl-policy'"),
    (edited(lambda d: d.update(version=VERSION + 1)), "newer than this CBL reads"),
    (edited(lambda d: d.update(version="1")), "policy.version: must be an integer"),
    (edited(lambda d: d.update(extra=1)), "unknown key(s) extra"),
    (edited(lambda d: d["meta"].pop("program")), "policy.meta.program: missing"),
    (edited(lambda d: d["meta"].update(episodes=-1)), "policy.meta.episodes"),
    (edited(lambda d: d["qtable"]["entries"][0].update(values=[1.0])), "qtable.entries[0].values"),
    (edited(lambda d: d["procedural"].update(kind="pickle")), "procedural.kind"),
    (edited(lambda d: d["procedural"]["actions"]["reach(x, arm)"]["tree"]["left"].__setitem__(0, 0)),
     "children"),
    (edited(lambda d: d.update(references=[1])), "references: must be an object"),
    (edited(lambda d: d.update(references={"head": 3})), "references.head: sample memory: must be an object"),
    (edited(lambda d: d["references"]["head"]["configs"].append([1.0])),
     "references.head: sample memory: configs differ in length"),
    (edited(lambda d: d["qtable"].update(actions=["a"])), "qtable.actions: must have 3 items, not 1"),
    (edited(lambda d: d["meta"].update(robot=5)), "policy.meta.robot: must be a string"),
    (json.dumps(learned()).replace('"alpha": 0.1', '"alpha": NaN'), "NaN is not a number"),
])
def test_corrupt_or_forged_files_are_one_line_errors(tmp_path, data, words):
    f = write(tmp_path, data)
    with pytest.raises(CblDataError) as e:
        load_policy(f)
    assert words in e.value.message
    assert e.value.message.startswith(str(f)) and "\n" not in e.value.message


def test_missing_file(tmp_path):
    with pytest.raises(CblDataError, match="cannot read the policy file"):
        load_policy(tmp_path / "nope.json")


def test_check_program():
    d = validate_policy(learned())
    with pytest.raises(CblDataError, match="for program 'reach_touch', not 'saccade_track'"):
        check_program(d, "saccade_track")
    with pytest.raises(CblDataError, match="another version"):
        check_program(d, "reach_touch", source_hash(SOURCE + "# edited\n"))


def test_a_trial_file_that_cannot_be_written_says_so(tmp_path):
    from cbl.learn.trial_file import save_trial

    blocker = tmp_path / "trials"
    blocker.write_text("a file where the folder should be")
    with pytest.raises(CblDataError, match="cannot write the trial file"):
        save_trial(blocker / "trial-000.json", {"format": "cbl-trial"})


def test_a_trial_file_of_policy_format_1_is_refused_naming_the_file(tmp_path):
    """A run saved before psi was learned per objective does not resume silently with its
    per-composite models: the trial file and the reason, one line."""
    from cbl.learn.trial_file import load_trial, TRIAL_FORMAT, TRIAL_VERSION

    policy = learned()
    policy["version"] = 1
    actions = policy["procedural"]["actions"]
    actions["touch(f, hand) <| reach(x, arm)"] = actions[REACH.text]
    f = tmp_path / "trial-000.json"
    f.write_text(json.dumps({"format": TRIAL_FORMAT, "version": TRIAL_VERSION, "plan": {"stages": []},
                             "done": False, "records": [], "policy": policy}))
    with pytest.raises(CblDataError) as e:
        load_trial(f)
    assert e.value.message.startswith(f"{f}: procedural.actions.touch(f, hand) <| reach(x, arm)")
    assert "format 1" in e.value.message and "\n" not in e.value.message


def test_saved_files_get_the_mode_open_would_give_them(tmp_path):
    """Not mkstemp's 0600: a results folder shared with others stays readable to them."""
    import os

    from cbl.learn.store import write_atomic

    old = os.umask(0o022)
    try:
        write_atomic(tmp_path / "a.json", b"{}")
        os.umask(0o077)
        write_atomic(tmp_path / "b.json", b"{}")
    finally:
        os.umask(old)
    assert (tmp_path / "a.json").stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "b.json").stat().st_mode & 0o777 == 0o600


def test_a_policy_is_checked_against_the_program_and_robot_it_is_loaded_for():
    """Its Q-table's states are the program's, its robot is the program's, and the resources
    its procedural policy binds are that robot's: a policy of another program or robot is one
    clear error, not a run that binds resources the robot lacks."""
    from cbl.lang.load import load_program
    from cbl.learn.learner import learner_from_policy

    checked = load_program(Path(__file__).parents[1] / "programs" / "reach_touch.cbl")
    n = len(checked.programs["reach_touch"].actions)
    rng = np.random.default_rng(0)

    def policy(state, **meta):
        q = QTable(n, 0.1, 0.8, 0.2, rng)
        q.update(state, 0, 1.0, state, True)
        return make_policy(program="reach_touch", file_hash=source_hash(SOURCE), seed=0,
                           episodes=1, qtable=q.to_json(), **meta)

    assert learner_from_policy(checked, policy(("X", "0", "-"), robot="dexter"), rng).table
    for state in (("1", "1"), ("left", "small", "still"), ("Z", "Z", "Z")):
        with pytest.raises(CblDataError, match="cannot be in; its states are"):
            learner_from_policy(checked, policy(state), rng)
    with pytest.raises(CblDataError, match="learned on robot 'planar'; this program runs on 'dexter'"):
        learner_from_policy(checked, policy(("X", "0", "-"), robot="planar"), rng)
    planar = robot_by_name("planar")
    with pytest.raises(CblDataError, match="arm_left, arm_right, arm_both: not a resource of robot .planar."):
        ProceduralPolicy.from_json(learned()["procedural"], planar, rng)
