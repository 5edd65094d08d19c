"""Entity paths and timelines of a CBL recording: one place, so the blueprint and the loggers
agree. Names from programs (controller keys, states, bodies) are escaped, so a key such as
``reach(x_sat, arm_left)`` stays one readable path part."""

from __future__ import annotations

from typing import Callable, Iterable

import numpy as np
import rerun as rr

SIM_TIME = "sim_time"  # duration: plant time, continuous across episodes
EPISODE = "episode"  # sequence: the episode number
TICK = "tick"  # sequence: control ticks, continuous across episodes

WORLD = "/world"
CONTROLLERS = "/controllers"
POLICY = "/policy"
LOG = "/log"
LEARNING = "/learning"
PROCEDURAL = "/procedural"
CAMERAS = "/cameras"
PROGRAM = "/program"

# the predicate as a number for the time-series view (LANGUAGE.md s.5 symbols)
PREDICATE_CODE = {"X": -2.0, "-": -1.0, "0": 0.0, "1": 1.0}


def part(name: str) -> str:
    """One escaped path part."""
    return rr.escape_entity_path_part(name)


def path(root: str, *names: str) -> str:
    return "/".join([root, *(part(n) for n in names)])


def controller(key: str, series: str) -> str:
    """``/controllers/<key>/<series>``: series is ``phi``, ``dphi``, ``predicate`` or ``symbol``."""
    return f"{CONTROLLERS}/{part(key)}/{series}"


def controller_key(potential: str, sensor: str, effector: str) -> str:
    """The interpreter's controller key (the same text as
    ``cbl.runtime.interpreter.controller_key``; spelled here so building a blueprint does not
    import the control stack)."""
    return f"{potential}({sensor}, {effector})"


def index(ticks: np.ndarray, times: np.ndarray) -> list[rr.TimeColumn]:
    """The time columns of buffered rows: global ticks and sim_time seconds (a recording's
    ``Clock.index`` adds the episode)."""
    return [rr.TimeColumn(TICK, sequence=np.asarray(ticks).astype(np.int64)),
            rr.TimeColumn(SIM_TIME, duration=np.asarray(times, dtype=float))]


# the time columns of buffered rows from their ticks and times (index above, Clock.index)
Indexer = Callable[[np.ndarray, np.ndarray], "list[rr.TimeColumn]"]


def includes(paths: Iterable[str]) -> list[str]:
    return [f"+ {p}" for p in paths]
