"""The `cbl` command: check and fmt, exit codes 0/1/2, error format, --debug, --version,
and no heavy imports on the check path."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from cbl import __version__
from cbl.cli import COMMANDS, main

BAD = """robot dexter
potential reach : x -> theta = quadratic()
program p {
    actions { reach(x, arm_middle) rech(x, arm) }
    learn qlearning(alpha = 2)
}
"""


@pytest.fixture
def bad_file(tmp_path):
    f = tmp_path / "bad.cbl"
    f.write_text(BAD)
    return f


def test_check_clean_exits_0(programs_dir, capsys):
    assert main(["check", str(programs_dir / "reach_touch.cbl")]) == 0
    assert "reach_touch.cbl: ok" in capsys.readouterr().out


def test_a_byte_order_mark_is_not_part_of_the_program(tmp_path, programs_dir, capsys):
    """Editors on Windows start UTF-8 files with one; check and fmt read past it."""
    f = tmp_path / "bom.cbl"
    f.write_bytes(b"\xef\xbb\xbf" + (programs_dir / "reach_touch.cbl").read_bytes())
    (tmp_path / "robots").symlink_to(programs_dir.parent / "robots")
    for name in ("saccade_track.cbl",):
        (tmp_path / name).write_bytes((programs_dir / name).read_bytes())
    assert main(["check", str(f)]) == 0, capsys.readouterr().err
    assert main(["fmt", "--check", str(f)]) == 0, capsys.readouterr()


def test_brackets_nested_past_reading_are_an_error_not_a_crash(tmp_path, capsys):
    f = tmp_path / "deep.cbl"
    f.write_text("robot dexter\npotential reach : x -> theta = quadratic()\n"
                 "program p { actions { " + "(" * 2000 + "reach(x, arm)" + ")" * 2000
                 + " } state (reach) policy { (_) => reach } }\n")
    for command in ("check", "fmt"):
        assert main([command, str(f)]) == 1
        err = capsys.readouterr().err  # on the line of the nesting, at its deepest bracket
        assert f"{f}:3:" in err and "error: brackets nested too deeply to read" in err


def test_a_file_that_ends_too_soon_shows_its_last_line_and_a_caret_after_it(tmp_path, capsys):
    f = tmp_path / "cut.cbl"
    f.write_text("robot dexter\nprogram p {\n  actions { }  # more to come\n\n")
    assert main(["check", str(f)]) == 1
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith(f"{f}:3:14: error: unexpected end of file")
    assert lines[1] == "      actions { }  # more to come" and lines[2] == " " * 17 + "^"


def test_a_byte_that_is_not_utf8_is_located(tmp_path, capsys):
    f = tmp_path / "latin1.cbl"
    f.write_bytes(b"robot dexter\n# caf\xe9\n")
    for command in ("check", "fmt"):
        assert main([command, str(f)]) == 1
        err = capsys.readouterr().err.splitlines()
        assert err[0] == f"{f}:2:6: error: not UTF-8 text: byte 0xe9 (a .cbl file is UTF-8)", err
        assert err[2] == " " * 9 + "^"


def test_check_errors_exit_1_with_every_error_and_caret(bad_file, capsys):
    assert main(["check", str(bad_file)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[0] == f"{bad_file}:4:24: error: unknown effector, class or type 'arm_middle'; " \
                     "did you mean arm_left, arm_right?"
    assert err[1] == "        actions { reach(x, arm_middle) rech(x, arm) }"
    assert err[2] == "                           ^"
    assert err[3].startswith(f"{bad_file}:4:36: error: unknown potential 'rech'")
    assert err[6].startswith(f"{bad_file}:5:29: error: alpha is a number from 0 to 1")
    assert err[-1] == f"{bad_file}: 3 errors"


def test_several_files_one_bad(bad_file, programs_dir, capsys):
    assert main(["check", str(programs_dir / "saccade_track.cbl"), str(bad_file)]) == 1
    out = capsys.readouterr()
    assert "saccade_track.cbl: ok" in out.out and "bad.cbl: 3 errors" in out.err


def test_usage_errors_exit_2(tmp_path, capsys):
    assert main(["check"]) == 2
    assert main(["check", str(tmp_path / "missing.cbl")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["check", str(tmp_path)]) == 2
    assert main(["frobnicate"]) == 2
    assert main([]) == 2
    assert main(["fmt", "--write", "--check", str(tmp_path)]) == 2


def test_version_and_help(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"cbl {__version__}"
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert all(c in out for c in COMMANDS)


def test_each_commands_help_opens_with_its_summary_as_a_sentence(capsys):
    for command in COMMANDS:
        assert main([command, "--help"]) == 0
        out = capsys.readouterr().out
        description = " ".join(out.split("\n\n")[1].split())
        summary = description.split(". ")[0]
        assert summary and summary[0].islower(), (command, description)
        rest = description[len(summary):]
        # the details that follow the summary begin a sentence of their own
        assert not rest or rest.startswith(". ") and rest[2].isupper(), (command, description)


def test_debug_shows_the_traceback(tmp_path, capsys):
    from cbl.errors import CblUsageError

    missing = str(tmp_path / "missing.cbl")
    assert main(["check", missing]) == 2
    assert "Traceback" not in capsys.readouterr().err
    with pytest.raises(CblUsageError):
        main(["--debug", "check", missing])
    with pytest.raises(CblUsageError):
        main(["check", "--debug", missing])


def test_fmt(tmp_path, capsys):
    f = tmp_path / "p.cbl"
    f.write_text("program p{learn qlearning()   # c\n}\n")
    assert main(["fmt", str(f)]) == 0
    assert capsys.readouterr().out == "program p {\n    learn qlearning()  # c\n}\n"
    assert main(["fmt", "--check", str(f)]) == 1
    assert "would reformat" in capsys.readouterr().out
    assert main(["fmt", "--write", str(f)]) == 0
    assert main(["fmt", "--check", str(f)]) == 0
    g = tmp_path / "bad.cbl"
    g.write_text("program {")
    assert main(["fmt", str(g)]) == 1
    assert "bad.cbl:1:9: error: unexpected '{'; expected a name" in capsys.readouterr().err


def test_fmt_write_keeps_each_files_permissions_and_goes_on_past_one_it_cannot_write(tmp_path, capsys):
    import os

    a, b = tmp_path / "a.cbl", tmp_path / "b.cbl"
    for f in (a, b):
        f.write_text("program p{learn qlearning()}\n")
    a.chmod(0o600)
    link = tmp_path / "l.cbl"
    link.symlink_to(b)
    assert main(["fmt", "--write", str(a), str(link)]) == 0
    assert a.stat().st_mode & 0o777 == 0o600 and a.read_text().startswith("program p {\n")
    assert link.is_symlink() and b.read_text().startswith("program p {\n")  # through the link
    if os.geteuid() == 0:
        pytest.skip("root writes a read-only file: the rest needs another user")
    for f in (a, b):
        f.write_text("program p{learn qlearning()}\n")
    a.chmod(0o444)
    assert main(["fmt", "--write", str(a), str(b)]) == 1
    assert f"{a}: not writable: not reformatted" in capsys.readouterr().err
    assert a.read_text() == "program p{learn qlearning()}\n" and b.read_text().startswith("program p {\n")


def test_a_lone_carriage_return_ends_a_line(tmp_path, capsys):
    """Old Mac line ends: a comment ends at its CR, and the code after it is code."""
    f = tmp_path / "cr.cbl"
    f.write_bytes(b"program p {\r    learn qlearning()  # c\r    limit 3\r}\r")
    assert main(["check", str(f)]) == 1  # (a program with no actions: the limit was read)
    err = capsys.readouterr().err
    assert "cr.cbl:1:9: error:" in err and "program p {" in err
    assert main(["fmt", str(f)]) == 0
    assert capsys.readouterr().out == "program p {\n    limit 3\n    learn qlearning()  # c\n}\n"


def test_an_errors_line_is_the_parsers_line_whatever_the_comments_hold(tmp_path, capsys):
    f = tmp_path / "u.cbl"
    f.write_text("# a \u2028 b \u0085 c\nprogram p {\n    frob\n}\n", encoding="utf-8")
    assert main(["check", str(f)]) == 1
    err = capsys.readouterr().err
    assert "u.cbl:3:5: error:" in err and "\n        frob\n        ^" in err


def test_real_entry_point_no_heavy_imports(programs_dir, bad_file):
    code = ("import sys, json; from cbl.cli import main; rc = main(sys.argv[1:]); "
            "heavy = [m for m in ('numpy', 'mujoco', 'rerun', 'sklearn', 'matplotlib') "
            "if m in sys.modules]; print(json.dumps([rc, heavy]))")
    for target, want in ((programs_dir / "experiments.cbl", 0), (bad_file, 1)):
        r = subprocess.run([sys.executable, "-c", code, "check", "-q", str(target)],
                           capture_output=True, text=True, timeout=60)
        assert json.loads(r.stdout.strip().splitlines()[-1]) == [want, []]
        assert "Traceback" not in r.stderr
    r = subprocess.run([sys.executable, "-m", "cbl.cli", "check", str(bad_file)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "Traceback" not in r.stderr and "^" in r.stderr


def test_a_file_name_the_system_refuses_is_one_line(tmp_path):
    import subprocess

    long = tmp_path / ("a" * 300 + ".cbl")
    out = subprocess.run([sys.executable, "-m", "cbl.cli", "check", str(long)],
                         capture_output=True, text=True)
    assert out.returncode == 1 and out.stderr.startswith("cbl: error: ")
    assert "name too long" in out.stderr.lower() and "Traceback" not in out.stderr


@pytest.mark.parametrize("argv, says", [
    (["learn", "x.cbl", "--jobs", "abc", "--out", "o"], "cbl learn: error: argument --jobs: invalid int value: 'abc'"),
    (["learn", "x.cbl"], "cbl learn: error: the following arguments are required: --out"),
    (["learn", "x.cbl", "--out", "o", "--bogus"], "cbl learn: error: unrecognized arguments: --bogus"),
    (["run", "x.cbl", "--plant", "foo"], "cbl run: error: argument --plant: invalid choice: 'foo'"),
    (["query", "p.json"], "cbl query: error: the following arguments are required: action;"),
    (["frob"], "cbl: error: argument COMMAND: invalid choice: 'frob'"),
    ([], "cbl: error: name a command: check, fmt, run, learn, query, repl, view"),
])
def test_a_bad_flag_is_one_line_naming_the_command(argv, says, capsys):
    """A bad flag is a one-line reason and exit 2 (argparse printed its usage block first, and
    an unknown flag of a command was said by the top-level parser)."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(says), err
