"""One process at a time on a run's files: a second `cbl run` on the same progress file, or a
second `cbl learn` on the same --out, is refused instead of mixing the two runs' results.

The lock is the operating system's (``flock`` on a lock file beside the files): it goes with
the process that holds it, however that process ends, so no stale lock is ever left to clear.
Where the platform has no ``flock`` nothing is locked.
"""

from __future__ import annotations

from pathlib import Path
from typing import IO

from cbl.errors import CblUsageError

_held: list[IO[str]] = []  # open for the process's life: closing a file lets its lock go


def hold(path: Path, what: str) -> None:
    """Lock ``path`` (created if need be) for the rest of this process; ``what`` names the
    files it guards in the refusal."""
    try:
        import fcntl
    except ImportError:  # (not POSIX)
        return
    f = open(path, "a", encoding="utf-8")
    try:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.close()
        raise CblUsageError(f"{what} is in use by another cbl process (it holds {path}): wait "
                            "for it to end, or use other files") from None
    _held.append(f)
