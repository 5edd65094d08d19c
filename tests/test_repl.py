"""The REPL driven line by line (in process, and as `cbl repl` with a pipe for stdin): located
errors and the session goes on, declarations accepted, live runs on the planar plant printing
their predicates, :help, :quit, Ctrl-C during a run, exit status."""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path


from cbl.repl import Repl, run_lines

PLANAR = Path(__file__).parent / "programs" / "planar.cbl"
FOREVER = """program forever {
    actions { reach(x_sat, arm) }
    state (reach)
    policy { (_) => reach }
    limit 1000000
}"""


def repl_run(lines: list[str], **kw) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    repl = Repl(plant="planar", out=out, err=err, **kw)
    repl.start(str(PLANAR))
    status = run_lines(repl, lines)
    return status, out.getvalue(), err.getvalue()


def test_bad_line_shows_located_error_and_the_session_goes_on():
    status, out, err = repl_run([
        "potential bar : x -> thta = quadratic()",
        "potential bar : x -> theta = quadratic()",
    ])
    assert err.splitlines() == ["<repl:1>:1:22: error: unknown type 'thta'; did you mean theta?",
                                "    potential bar : x -> thta = quadratic()",
                                "                         ^"]
    assert "defined potential bar" in out
    assert status == 1  # a script with an error fails


def test_clean_script_exits_0_and_blocks_span_lines():
    status, out, err = repl_run([
        "# a comment, then an empty line",
        "",
        "program p {",
        "    actions { reach(x, arm) }",
        "    state (reach)",
        "    policy { (_) => reach }",
        "    goal (1)",
        "}",
        ":check",
    ])
    assert err == "" and status == 0
    assert "defined program p" in out
    assert "ok: robot planar; 4 potential(s), 7 program(s), 1 experiment(s)" in out


def test_run_action_prints_its_predicate_reaching_1():
    status, out, err = repl_run([":scene front", ":run reach(x_sat, arm)", ":state"])
    assert err == "", err
    lines = out.splitlines()
    assert "running reach(x_sat, arm)" in lines
    change = [line for line in lines if "reach(x_sat, arm): 0 -> 1" in line]
    assert len(change) == 1 and change[0].strip().startswith("t=")
    assert any(line.startswith("reach(x_sat, arm): 1  (settled") for line in lines)
    assert "predicates after reach(x_sat, arm) (settled):" in lines


def test_run_program_and_a_composite_action():
    status, out, err = repl_run([":scene hidden", ":run reach_touch",
                                 ":scene front", ":run touch(f, hand) <| reach(x, arm)"])
    assert err == "", err
    assert "reach_touch starts in (X, X, X)" in out
    assert "  saccade_track starts in (X, X)" in out  # the sub-program, indented
    assert "reach_touch: goal, predicate 1" in out
    assert "touch(f_hand, hand): 1  (settled" in out


def test_run_errors_point_into_the_command_line():
    status, out, err = repl_run([":run reach(x_sat, arn)", ":run nothing_here", ":run"])
    lines = err.splitlines()
    assert lines[0].startswith("<repl:1>:1:19: error: unknown effector, class or type 'arn'")
    assert lines[1] == "    :run reach(x_sat, arn)"
    assert any("nothing_here" in line for line in lines)
    assert "error: usage: :run PROGRAM-OR-ACTION" in lines


def test_a_declaration_goes_on_over_lines_outside_brackets_as_in_a_file():
    """A newline is white space (LANGUAGE.md s.1): `potential p` alone on a line goes on at the
    next; a blank line ends an unfinished one, and its error points at its end."""
    status, out, err = repl_run(["potential p2", "    : x -> theta = quadratic()", "program q",
                                 "{ actions { p2(x_sat, arm) } state (p2) policy { (_) => p2 } limit 1 }",
                                 ":run q", "potential broken", ""])
    assert "defined potential p2" in out and "defined program q" in out and "q: " in out
    assert err.splitlines()[:3] == ["<repl:4>:1:17: error: unexpected end of file; expected ':'",
                                    "    potential broken", "                    ^"], err


def test_run_errors_name_what_was_typed_not_the_program_the_action_runs_in():
    """:run ACTION runs the action in a one-action program of the REPL's own: its name stays out
    of the messages, a comment after the action is a comment, an action cut short is said so
    at its end, and a caret points at the argument even when its text is in ':run'."""
    status, out, err = repl_run([":run reach(x_sat, arm)   # to the target", ":run r",
                                 ":run reach(x_sat, arm) <|", ":run nope"])
    assert "reach(x_sat, arm): 1" in out
    lines = err.splitlines()
    assert lines[0].startswith("<repl:2>:1:6: error: unknown program 'r'"), lines
    assert lines[2] == "         ^"
    assert lines[3] == "<repl:3>:1:26: error: the action ends too soon; expected an action", lines
    assert "_repl" not in err and "'}'" not in err
    _, _, err = repl_run([":run 3"])  # the '}' that could follow is the REPL's own wrapper's
    assert "unexpected number 3; expected an action\n" in err, err
    _, _, err = repl_run([":run reach(x_sat, arm) reach(x_sat, arm)"])
    assert err.startswith("<repl:1>:1:24: error: :run runs one action, and this is 2"), err


def test_a_program_named_as_the_repls_own_does_not_clash():
    program = "program _repl_2 { actions { reach(x_sat, arm) } state (reach) policy { (_) => reach } limit 1 }"
    status, out, err = repl_run([program, ":run reach(x_sat, arm)", ":run _repl_2"])
    assert err == "" and "defined program _repl_2" in out and "reach(x_sat, arm): 1" in out


def test_help_and_quit_stop_reading():
    status, out, err = repl_run([":help", ":quit", "potential never : x -> thta = quadratic()"])
    assert ":run PROGRAM|ACTION" in out and ":quit" in out
    assert err == "" and status == 0


def test_unknown_command_and_unfinished_block():
    status, out, err = repl_run([":rnu reach(x, arm)", "program p {", "    actions { reach(x, arm) }"])
    assert "error: unknown command :rnu; did you mean :run?" in err
    assert "<repl:2>:" in err  # the unclosed block is checked at the end of input, and fails
    assert status == 1


def test_no_robot_is_a_clear_error():
    out, err = io.StringIO(), io.StringIO()
    repl = Repl(plant="planar", out=out, err=err)
    run_lines(repl, [":run reach(x_sat, arm)", ":scene front", ":state"])
    assert err.getvalue().count("error: no robot") == 2
    assert "no plant yet" in out.getvalue()


class _Interrupting(io.StringIO):
    """Output that presses Ctrl-C (a real SIGINT to this process) once a run has printed a change."""

    pressed = False

    def write(self, s: str) -> int:
        n = super().write(s)
        if not self.pressed and "reach(x_sat, arm): 0 -> 1" in s:
            self.pressed = True
            signal.raise_signal(signal.SIGINT)
        return n


def test_ctrl_c_during_run_stops_it_and_the_session_goes_on():
    out, err = _Interrupting(), io.StringIO()
    repl = Repl(plant="planar", out=out, err=err)
    repl.start(str(PLANAR))
    before = signal.getsignal(signal.SIGINT)
    status = run_lines(repl, [":scene front", FOREVER, ":run forever", ":state", ":quit"])
    assert signal.getsignal(signal.SIGINT) is before  # the run's handler is gone again
    text = out.getvalue()
    assert out.pressed and "forever: stopped, predicate -" in text
    assert "stopped at t = " in text
    assert "state of forever: (reach) = (1)" in text  # :state ran after the stop
    assert status == 0, err.getvalue()


class _Bouncing(_Interrupting):
    """Two SIGINTs back to back: one press that the terminal (or the key) sent twice."""

    def write(self, s: str) -> int:
        n = io.StringIO.write(self, s)
        if not self.pressed and "reach(x_sat, arm): 0 -> 1" in s:
            self.pressed = True
            signal.raise_signal(signal.SIGINT)
            signal.raise_signal(signal.SIGINT)
        return n


def test_a_ctrl_c_sent_twice_at_once_is_one_press():
    out, err = _Bouncing(), io.StringIO()
    repl = Repl(plant="planar", out=out, err=err)
    repl.start(str(PLANAR))
    status = run_lines(repl, [":scene front", FOREVER, ":run forever", ":state", ":quit"])
    text = out.getvalue()
    assert out.pressed and "forever: stopped, predicate -" in text and "state of forever" in text
    assert status == 0 and "Traceback" not in err.getvalue(), err.getvalue()


def _cbl(*args: str, **kw) -> subprocess.Popen:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen([sys.executable, "-m", "cbl.cli", "repl", *args], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, **kw)


def test_cbl_repl_reads_a_pipe():
    p = _cbl(str(PLANAR), "--plant", "planar", "--scene", "front")
    out, err = p.communicate("potential bad : x -> thta = quadratic()\n"
                             ":run reach(x_sat, arm)\n:quit\n", timeout=60)
    assert p.returncode == 1
    assert "<repl:1>:1:22: error: unknown type 'thta'" in err
    assert "reach(x_sat, arm): 0 -> 1" in out
    assert "cbl>" not in out  # no prompt on a pipe


def test_cbl_repl_sigint_during_run(tmp_path):
    p = _cbl(str(PLANAR), "--plant", "planar")
    assert p.stdin and p.stdout
    p.stdin.write(FOREVER + "\n:run forever\n")
    p.stdin.flush()
    deadline = time.monotonic() + 60
    for line in p.stdout:  # wait until the run is under way
        if "reach(x_sat, arm): 0 -> 1" in line or time.monotonic() > deadline:
            break
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(":policy forever\n", timeout=60)
    assert "forever: stopped" in out, err
    assert "policy (first match wins):" in out  # the session went on after the stop
    assert p.returncode == 0, err


def test_run_reach_on_dexter_in_mujoco(programs_dir):
    out, err = io.StringIO(), io.StringIO()
    repl = Repl(plant="mujoco", scene="small_front", out=out, err=err)
    repl.start(str(programs_dir / "reach_touch.cbl"))
    assert repl.live.plant is None  # made lazily, at the first run
    status = run_lines(repl, [":run reach(x_sat, arm_left)"])
    assert status == 0, err.getvalue()
    assert type(repl.live.plant).__module__.startswith("cbl.sim")
    lines = out.getvalue().splitlines()
    assert any(line.strip().startswith("t=") and line.endswith("reach(x_sat, arm_left): 0 -> 1")
               for line in lines)
    assert any(line.startswith("reach(x_sat, arm_left): 1  (settled") for line in lines)


def test_mujoco_and_rerun_are_imported_only_when_used():
    code = (
        "import io, sys\n"
        "from cbl.repl import Repl, run_lines\n"
        "r = Repl(plant='planar', out=io.StringIO(), err=io.StringIO())\n"
        f"r.start({str(PLANAR)!r})\n"
        "run_lines(r, ['potential foo : x -> theta = quadratic()', ':run reach(x_sat, arm)', ':state'])\n"
        "assert r.errors == 0\n"
        "print(sorted(m for m in ('mujoco', 'rerun', 'prompt_toolkit') if m in sys.modules))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_cbl_repl_usage_errors():
    for args in (["nothere.cbl"], ["--action-ticks", "0"], ["--plant", "nope"], ["--seed", "-1"],
                 [str(PLANAR), "--plant", "planar", "--scene", "nowhere"]):
        p = _cbl(*args)
        out, err = p.communicate("", timeout=60)
        assert p.returncode == 2, (args, err)
