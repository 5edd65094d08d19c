"""The Rerun recorder: an observer of the interpreter that writes ``.rrd`` recordings.

Only this package imports rerun, and only once a recorder is asked for: ``Recorder`` is loaded
on first use, so ``import cbl.record`` stays light.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from cbl.record.recorder import Recorder

__all__ = ["Recorder"]


def __getattr__(name: str) -> Any:
    if name == "Recorder":
        from cbl.record.recorder import Recorder

        return Recorder
    raise AttributeError(f"module 'cbl.record' has no attribute '{name}'")
