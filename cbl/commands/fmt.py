"""format programs in the canonical form (comments kept)

Prints the formatted text; --write rewrites the files in place; --check only reports the
files that would change and exits 1 if there are any.
"""

from __future__ import annotations

import argparse
import sys

from cbl.commands import existing_files
from cbl.errors import CblUsageError, ErrorList


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("files", nargs="+", metavar="FILE", help=".cbl files to format")
    parser.add_argument("--write", action="store_true", help="rewrite the files in place")
    parser.add_argument("--check", action="store_true",
                        help="change nothing; exit 1 if a file is not formatted")


def run(args: argparse.Namespace) -> int:
    from cbl.lang.fmt import format_module
    from cbl.lang.load import read_source
    from cbl.lang.parse import parse

    if args.write and args.check:
        raise CblUsageError("--write and --check exclude each other")
    status = 0
    for path in existing_files(args.files):
        try:
            text = read_source(path, str(path))  # (a byte-order mark is dropped)
        except ErrorList as e:
            print(e.render(), file=sys.stderr)
            status = 1
            continue
        try:
            formatted = format_module(parse(text, str(path)))
        except ErrorList as e:
            print(e.render(), file=sys.stderr)
            status = 1
            continue
        if args.check:
            if formatted != text:
                print(f"would reformat {path}")
                status = 1
        elif args.write:
            if formatted != text:
                if not _rewrite(path, formatted):
                    status = 1
                    continue
                print(f"reformatted {path}")
        else:
            sys.stdout.write(formatted)
    return status


def _rewrite(path, text: str) -> bool:
    """The file replaced by its formatted text, atomically and with its permissions (a full
    disk leaves it as it was); False, said on stderr, when it cannot be: the other files go on."""
    import os

    from cbl.errors import CblDataError
    from cbl.learn.store import write_atomic

    if not os.access(path, os.W_OK):
        print(f"cbl: error: {path}: not writable: not reformatted", file=sys.stderr)
        return False
    try:
        write_atomic(path, text.encode("utf-8"), "program file")
    except CblDataError as e:
        print(f"cbl: {e.render()}", file=sys.stderr)
        return False
    return True
