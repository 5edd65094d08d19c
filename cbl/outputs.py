"""The files a command writes, checked before it writes them (before a run starts, not after
it ends): one reason, in words, for each way a path cannot take a file."""

from __future__ import annotations

import os
from pathlib import Path


def output_problem(path: Path) -> str | None:
    """Why a file cannot be written where ``path`` says, checked before a run writes it
    (a folder there, no such folder, a folder not writable); None when it can."""
    if path.is_dir():
        return "is a folder, not a file"
    if path.exists() and not os.access(path, os.W_OK):
        return "is not writable (it is not replaced)"
    where = Path(os.path.realpath(path)).parent if path.is_symlink() else path.parent
    if not where.is_dir():  # (a link's file is written where the link points)
        return f"folder '{where}' does not exist"
    if not os.access(where, os.W_OK):
        return f"folder '{where}' is not writable"
    if not path.exists() and not path.is_symlink():  # tried: os.access says yes to root
        return _cannot_create(path)  # where the file system says no (/sys, /proc)
    return None


def _cannot_create(path: Path) -> str | None:
    """Why a new file cannot be made at ``path`` (made and removed at once), or None."""
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:  # (made meanwhile by someone else: not ours to judge)
        return None
    except OSError as e:
        return f"cannot make a file there ({e.strerror or e})"
    os.close(fd)
    try:
        os.unlink(path)
    except OSError:
        pass
    return None


def same_files(named: dict[str, Path], sources: list[Path]) -> str | None:
    """Why the files a command is told to write cannot all be written: two of them are one file
    (links followed), or one is a program file it reads. ``named``: flag -> path. None when they
    are all different."""
    seen: dict[str, str] = {}
    for flag, path in named.items():
        real = os.path.realpath(path)
        if real in seen:
            return f"{seen[real]} and {flag} name the same file ({path}): each needs its own"
        seen[real] = flag
    for src in sources:
        flag = seen.get(os.path.realpath(src))
        if flag is not None:
            return f"{flag} {named[flag]} is a program file this run reads: it is not replaced"
    return None


def program_files(file: str | os.PathLike, checked) -> list[Path]:
    """The files a command reads a program from: ``file`` and those it imports (a
    :class:`~cbl.lang.checked.CheckedProgram`'s sources that are files), which no output of
    the command may replace."""
    return [Path(file), *(Path(f) for f, _ in checked.sources if Path(f).is_file())]


def json_object(path: Path) -> dict | None:
    """The JSON object a file holds, or None (not readable, not JSON, not an object)."""
    import json

    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    return doc if isinstance(doc, dict) else None


def is_policy_file(path: Path) -> bool:
    """Whether ``path`` holds a CBL policy (what ``--save-policy`` may replace)."""
    from cbl.learn.store import FORMAT

    doc = json_object(path)
    return doc is not None and doc.get("format") == FORMAT


def holds_other(path: Path, kind: str, ours) -> str | None:
    """Why ``path`` is not to be replaced by a file of ``kind``: it holds something else
    (``ours(path)`` is false). An empty file, as mktemp makes, holds nothing to lose."""
    if path.is_file() and path.stat().st_size > 0 and not ours(path):
        return f"holds something other than {kind}: it is not replaced (remove it, or name another file)"
    return None


def policy_target_problem(path: Path) -> str | None:
    """Why a policy cannot be saved to ``path``: :func:`output_problem`'s reasons, or a file
    there that holds something else."""
    return output_problem(path) or holds_other(path, "a CBL policy", is_policy_file)
