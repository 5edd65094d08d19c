"""REPL commands through a Repl on the planar plant: :scene, :policy, :record, :help, :load,
aliases, and their usage errors."""

from __future__ import annotations

import io
from pathlib import Path

from cbl.repl import Repl, run_lines
from cbl.repl_commands import ALIASES, COMMANDS

PLANAR = Path(__file__).parent / "programs" / "planar.cbl"


def session(lines: list[str], load: bool = True) -> tuple[str, str, Repl]:
    out, err = io.StringIO(), io.StringIO()
    repl = Repl(plant="planar", out=out, err=err)
    if load:
        repl.start(str(PLANAR))
    run_lines(repl, lines)
    return out.getvalue(), err.getvalue(), repl


def test_scene_lists_resets_and_complains():
    out, err, repl = session([":scene", ":scene moving 7", ":scene hidden", ":scene frnt", ":scene a b c"])
    assert "  front   a target ahead, in the initial view and within reach" in out
    assert "planar plant, scene moving, seed 7" in out
    assert "planar plant, scene hidden, seed " in out
    assert "error: robot planar has no scene 'frnt'; did you mean front, far?" in err
    assert "error: usage: :scene NAME [SEED]" in err


def test_policy_of_the_last_program_run_or_named():
    out, err, _ = session([":scene hidden", ":run learn_reach_touch", ":policy", ":policy outer",
                           ":policy nope"])
    assert "program learn_reach_touch: state (saccade_track, reach, touch)" in out
    assert "state(s) seen (greedy action, Q):" in out  # it learned from the run
    assert "program outer: state (short_search, reach)" in out
    assert "error: unknown program 'nope'" in err


def test_load_and_check():
    out, err, repl = session([f":load {PLANAR}", ":check", ":load", ":load /no/such.cbl"], load=False)
    assert f"loaded {PLANAR}: robot planar; 4 potential(s), 6 program(s), 1 experiment(s)" in out
    assert "ok: robot planar" in out
    assert "error: usage: :load FILE" in err and "error: no such file: /no/such.cbl" in err


def test_record_off_and_status(tmp_path):
    f = tmp_path / "r.rrd"
    out, err, _ = session([f":record {f}", ":record", ":run reach(x_sat, arm)", ":record off",
                           ":record off"])
    assert err == ""
    assert f"recording to {f}" in out and f"recording saved: {f}" in out and "not recording" in out
    assert f.stat().st_size > 0


def test_help_and_aliases():
    out, err, repl = session([":help run", ":h", ":help frob", ":q", ":help"])
    assert ":run PROGRAM|ACTION\n    run a program, or one action" in out
    assert out.count("Commands:") == 1  # :h, then :q stopped reading
    assert "error: no command :frob" in err
    _, err, _ = session([":help :quti"])  # the command as it is typed, colon and all
    assert err.strip() == "error: no command :quti; did you mean :quit?; :help lists them"
    out, err, _ = session([":help q", ":help exit", ":help ?"])
    assert err == "" and out.count(":quit\n    leave") == 2 and "(also :q, :exit)" in out
    assert ":help [COMMAND]\n    this help\n    (also :h, :?)" in out
    out, err, repl = session([":state now", ":check it", ":quit now"])
    assert err.count("(it takes no argument)") == 3 and not repl.done
    assert set(ALIASES.values()) <= set(COMMANDS)


def test_paths_may_be_quoted(tmp_path):
    f = tmp_path / "with space.cbl"
    f.write_text(PLANAR.read_text())
    out, err, repl = session([f':load "{f}"', f":record '{tmp_path}/a b.rrd'"], load=False)
    assert err == "" and repl.session.file == f.resolve()
    assert f"recording the next runs to {tmp_path}/a b.rrd" in out


def test_record_twice_to_one_file_and_off_before_any_run():
    """The same target again would start the recording over (losing what it holds): it is
    kept; :record off before any run says nothing was written; a seed is ASCII digits."""
    out, err, _ = session([":record x.rrd", ":record x.rrd", ":record off", ":scene front \u00b2"])
    assert "already recording to x.rrd" in out
    assert "no longer recording to x.rrd (nothing ran: no file written)" in out
    assert "usage: :scene NAME [SEED]" in err and "internal error" not in err


def test_a_bad_record_target_at_start_is_a_usage_error_as_a_bad_scene_is(tmp_path):
    import pytest

    from cbl.errors import CblUsageError

    repl = Repl(plant="planar", out=io.StringIO(), err=io.StringIO())
    with pytest.raises(CblUsageError, match="does not exist"):
        repl.start(str(PLANAR), record=str(tmp_path / "nope" / "x.rrd"))


def test_a_command_typed_inside_an_unfinished_declaration_is_said_to_be_part_of_it():
    """A line beginning with ':' may be CBL (`potential p` then `: x -> theta`), so it is read
    into the declaration; a command's name gets a note saying so, and no error of its own."""
    out, err, repl = session(["potential p9", ":x -> theta = quadratic()", "program z {", ":quit", "}"])
    assert "p9" in repl.session.checked.potentials
    assert "note: ':quit' is read as part of the unfinished declaration" in err


def test_record_and_scene_arguments_as_typed():
    """An empty target is the usage line; a URL without rerun+ is named as typed (a Path made
    'http://x' read 'http:/x'); a quoted scene name is the name."""
    out, err, _ = session([":record ''", ":record http://foo", ":scene 'front'"])
    assert "usage: :record [FILE.rrd|URL|spawn|off]" in err
    assert "cannot record to 'http://foo': not a .rrd file" in err
    assert "planar plant, scene front" in out


def test_check_loads_the_file_that_failed_at_start_and_says_so(tmp_path):
    f = tmp_path / "p.cbl"
    f.write_text("robot planar\nprogram q { actions { frob } }\n")
    out, err = io.StringIO(), io.StringIO()
    repl = Repl(plant="planar", out=out, err=err)
    repl.start(str(f))
    assert "unknown program 'frob'" in err.getvalue()
    f.write_text(PLANAR.read_text())
    run_lines(repl, [":check"])
    assert f"loaded {f}: robot planar" in out.getvalue()


def test_a_learned_policy_is_saved_and_a_new_session_goes_on_from_it(tmp_path):
    f = tmp_path / "p.json"
    out, err, repl = session([":scene hidden", ":run learn_reach_touch", ":run learn_reach_touch",
                              f":policy save {f}"])
    assert err == ""
    assert f"saved the policy of learn_reach_touch to {f}: a Q-table of " in out and "from 2 run(s)" in out
    from cbl.learn.store import load_policy

    doc = load_policy(f)  # the format `cbl run --save-policy` writes, validated
    assert doc["meta"]["program"] == "learn_reach_touch" and doc["meta"]["episodes"] == 2
    saved = {tuple(e["state"]) for e in doc["qtable"]["entries"]}
    learned = repl.live.learned(repl.session.checked, "learn_reach_touch")
    assert saved == set(learned.table.states()) and saved
    # a new session: the policy loaded before any plant exists survives the plant's making
    typed = "program zz { actions { reach(x_sat, arm) } state (reach) policy { (_) => reach } limit 1 }"
    out, err, repl = session([f":policy load {f}", typed, ":scene hidden", ":policy"])
    assert err == "" and f"loaded the policy of learn_reach_touch from {f}" in out
    assert "program learn_reach_touch:" in out  # :policy shows the one loaded, not zz
    assert f"learned, {len(saved)} state(s) seen (greedy action, Q):" in out
    out, err, repl = session([f":policy load {f}", ":scene front", ":run learn_reach_touch",
                              ":run reach_touch", f":policy save {f}"])  # (reach_touch: no learning)
    assert err == "" and "from 3 run(s)" in out  # it learned on from the two saved runs


def test_cbl_run_reads_a_policy_the_repl_saved(tmp_path):
    f = tmp_path / "p.json"
    session([":scene front", ":run learn_reach_touch", f":policy save {f} learn_reach_touch"])
    from cbl.cli import main

    assert main(["run", str(PLANAR), "--program", "learn_reach_touch", "--plant", "planar",
                 "--policy", str(f), "--greedy", "--episodes", "1", "--no-record",
                 "--progress", str(tmp_path / "p.progress.json")]) == 0


def test_policy_files_that_cannot_be_saved_or_loaded_are_refused(tmp_path):
    other = tmp_path / "notes.json"
    other.write_text('{"mine": 1}')
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "cbl-policy", "version": 2}')
    out, err, repl = session([f":policy save {tmp_path}/a.json",  # which program?
                              f":policy save {tmp_path}/a.json learn_reach_touch",  # nothing yet
                              f":policy save {tmp_path}/a.json reach_touch",  # does not learn
                              ":scene front", ":run learn_reach_touch",
                              f":policy save {other}", f":policy save {PLANAR} learn_reach_touch",
                              f":policy save {tmp_path}/no/such/a.json", f":policy save {tmp_path}",
                              f":policy load {bad}", f":policy load {tmp_path}/none.json",
                              ":policy save", ":policy load", ":policy load a b", ":policy a b"])
    lines = err.splitlines()
    assert lines.pop(0) == ("error: which program? :policy save FILE PROGRAM (no program that "
                            "learns has run yet)")
    assert lines[0] == ("error: program 'learn_reach_touch' has learned nothing in this session "
                        "yet: :run learn_reach_touch first, or :policy load a policy of it")
    assert lines[1].startswith("error: program 'reach_touch' does not learn")
    assert lines[2] == (f"error: {other}: holds something other than a CBL policy: it is not "
                        "replaced (remove it, or name another file)")
    assert lines[3] == f"error: {PLANAR} is a program file of this session: it is not replaced"
    assert "does not exist" in lines[4] and "is a folder" in lines[5]
    assert lines[6].startswith(f"error: {bad}: ") and "meta" in lines[6]
    assert lines[7] == f"error: no such file: {tmp_path}/none.json"
    assert lines[8:] == ["error: usage: :policy save FILE [PROGRAM]", "error: usage: :policy load FILE",
                         "error: usage: :policy load FILE",
                         f"error: usage: {COMMANDS[':policy'].usage}"]
    assert other.read_text() == '{"mine": 1}' and not (tmp_path / "a.json").exists()
    # nor over the file the session records to (the recording would replace the policy)
    _, err, _ = session([":scene front", ":run learn_reach_touch", f":record {tmp_path}/r.rrd",
                         f":policy save {tmp_path}/r.rrd"])
    assert err.strip() == f"error: {tmp_path}/r.rrd is the file this session records to: save the policy to another"
    assert repl.live.learned(repl.session.checked, "learn_reach_touch") is not None


def test_a_policy_of_another_robot_or_program_is_refused(tmp_path):
    f = tmp_path / "p.json"
    session([":scene front", ":run learn_reach_touch", f":policy save {f}"])
    from cbl.learn.store import load_policy, save_policy

    doc = load_policy(f)
    assert doc["meta"]["robot"] == "planar"  # (the REPL names it, tree or not: checked on load)
    doc["meta"]["robot"] = "dexter"
    save_policy(tmp_path / "dexter.json", doc)
    doc["meta"].update(robot="planar", program="gone")
    save_policy(tmp_path / "gone.json", doc)
    _, err, _ = session([f":policy load {tmp_path}/dexter.json", f":policy load {tmp_path}/gone.json"])
    assert err.splitlines() == [
        f"error: {tmp_path}/dexter.json: the policy was learned on robot 'dexter'; this program "
        "runs on 'planar'",
        f"error: {tmp_path}/gone.json: the policy is for program 'gone', which this file does not declare"]
