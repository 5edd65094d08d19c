"""The ``cbl`` command: a small dispatcher over the modules in :mod:`cbl.commands`.

Each command lives in ``cbl/commands/NAME.py`` with ``add_arguments(parser)`` and
``run(args) -> int``. Only the command that runs is imported, so ``cbl check`` never pays for
numpy, MuJoCo or Rerun. Exit status: 0 clean, 1 errors in the user's files, 2 usage errors,
130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
from types import ModuleType

from cbl import __version__
from cbl.errors import CblError, CblUsageError

COMMANDS = ("check", "fmt", "run", "learn", "query", "repl", "view")


# Rerun's SDK logs a lost viewer itself, twice, as coloured Rust ERROR lines (the gRPC write,
# then the flush at close); cbl says it once, in its own words, when the recording closes
# (cbl.commands.run). Its other warnings stay; a RUST_LOG the user set is left as it is.
RERUN_LOG = "warn,re_grpc_client=off,re_sdk::recording_stream=off"


def _terminate(signum, frame):
    """SIGTERM ends a command as Ctrl-C does: its recording and progress are closed."""
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    args_in = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args_in
    if argv is None:  # (the real command line, not a test calling main)
        signal.signal(signal.SIGTERM, _terminate)
        os.environ.setdefault("RUST_LOG", RERUN_LOG)  # read when rerun is first imported
    try:
        return _dispatch(args_in)
    except KeyboardInterrupt:
        if debug:
            raise
        if argv is None:  # a second Ctrl-C while Python shuts down printed a traceback
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        print("cbl: interrupted", file=sys.stderr)
        return 130
    except CblUsageError as e:
        if debug:
            raise
        print(f"cbl: {e.render()}", file=sys.stderr)
        return 2
    except CblError as e:
        if debug:
            raise
        print(e.render(), file=sys.stderr)
        return 1
    except BrokenPipeError:
        return 1
    except OSError as e:  # the file system said no (a name too long, a folder not writable, ...)
        if debug:
            raise
        where = f"{e.filename}: " if e.filename else ""
        print(f"cbl: error: {where}{e.strerror or e}", file=sys.stderr)
        return 1
    except Exception as e:  # a bug in CBL: say so briefly; --debug shows the traceback
        if debug:
            raise
        print(f"cbl: internal error: {type(e).__name__}: {e} (run with --debug for the "
              f"traceback)", file=sys.stderr)
        return 3


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line, naming the command and where its usage is."""

    def error(self, message: str):  # type: ignore[override]
        head = "the following arguments are required: "
        if message.startswith(head):  # (argparse lists a missing positional's optional
            optional = {a.metavar or a.dest for a in self._actions  # followers too)
                        if not a.option_strings and a.nargs in ("*", "?")}
            names = [n for n in message[len(head):].split(", ") if n not in optional]
            message = head + ", ".join(names)
        self.exit(2, f"{self.prog}: error: {message}; see {self.prog} --help\n")


def _dispatch(argv: list[str]) -> int:
    chosen = next((a for a in argv if not a.startswith("-")), None)
    names = (chosen,) if chosen in COMMANDS else COMMANDS
    parser = _parser({n: _module(n) for n in names})
    try:
        args, extra = parser.parse_known_args(argv)
        if extra:  # said by the command's own parser: `cbl learn: error: ...`
            sub = parser._cbl_commands.get(getattr(args, "command", None), parser)  # type: ignore[attr-defined]
            sub.error(f"unrecognized arguments: {' '.join(extra)}")
    except SystemExit as e:  # argparse: --help, --version (0) or a usage error (2)
        return int(e.code or 0)
    if args.command is None:
        print("cbl: error: name a command: " + ", ".join(COMMANDS) + "; see cbl --help",
              file=sys.stderr)
        return 2
    return int(args.run(args))


def _module(name: str) -> ModuleType:
    return importlib.import_module(f"cbl.commands.{name}")


def _parser(modules: dict[str, ModuleType]) -> argparse.ArgumentParser:
    parser = _Parser(prog="cbl", description="CBL, the Control Basis Language.")
    parser._cbl_commands = {}  # type: ignore[attr-defined]
    parser.add_argument("--version", action="version", version=f"cbl {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show Python tracebacks instead of short error messages")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, module in modules.items():
        doc = (module.__doc__ or "").strip().splitlines()
        rest = " ".join(line.strip() for line in doc[1:] if line.strip())
        p = sub.add_parser(name, help=doc[0] if doc else None,
                           description=(f"{doc[0]}. {rest}" if rest else doc[0]) if doc else None)
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help=argparse.SUPPRESS)
        module.add_arguments(p)
        p.set_defaults(run=module.run)
        parser._cbl_commands[name] = p  # type: ignore[attr-defined]
    return parser


if __name__ == "__main__":
    sys.exit(main())
