"""check programs: syntax, names, types, resources and every rule of the language

Prints each error as FILE:LINE:COL: error: MESSAGE with the line and a caret; exits 1 on any
error, 0 when every file is clean.
"""

from __future__ import annotations

import argparse
import sys

from cbl.commands import existing_files
from cbl.errors import ErrorList


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("files", nargs="+", metavar="FILE", help=".cbl files to check")
    parser.add_argument("-q", "--quiet", action="store_true", help="print nothing when clean")


def run(args: argparse.Namespace) -> int:
    from cbl.lang.load import load_program

    status = 0
    for path in existing_files(args.files):
        try:
            checked = load_program(path)
        except ErrorList as e:
            print(e.render(), file=sys.stderr)
            n = len(e.errors)
            print(f"{path}: {n} error{'s' if n != 1 else ''}", file=sys.stderr)
            status = 1
            continue
        if not args.quiet:
            print(f"{path}: ok ({_summary(checked)})")
    return status


def _summary(checked) -> str:
    parts = [(len(checked.potentials), "potential"), (len(checked.programs), "program"),
             (len(checked.experiments), "experiment")]
    return ", ".join(f"{n} {w}{'s' if n != 1 else ''}" for n, w in parts if n)
