"""The `cbl` command (placeholder until the language issue lands)."""
import sys


def main(argv: list[str] | None = None) -> int:
    print("cbl: not yet implemented", file=sys.stderr)
    return 2
