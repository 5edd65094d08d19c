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
    if not path.parent.is_dir():
        return f"folder '{path.parent}' does not exist"
    if not os.access(path.parent, os.W_OK):
        return f"folder '{path.parent}' is not writable"
    return None
