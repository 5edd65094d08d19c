"""Reading a ``.rrd`` back as plain values, with rerun's own reader: for tests and checks.

An entity's rows may be split over several chunks, with different components in each; here
they are gathered per entity and sorted by a timeline. ``sim_time`` comes back in seconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
from rerun.chunk import RrdReader

from cbl.errors import CblDataError
from cbl.record import paths as P

_SKIP = {"log_time", "rerun.controls.RowId"}


@dataclass
class _Chunk:
    static: bool
    times: dict[str, np.ndarray]
    components: dict[str, list[Any]]


@dataclass
class Entity:
    path: str
    chunks: list[_Chunk] = field(default_factory=list)

    def components(self) -> set[str]:
        return {c for ch in self.chunks for c in ch.components}

    def timelines(self) -> set[str]:
        return {t for ch in self.chunks for t in ch.times}

    def rows(self, component: str, timeline: str = P.TICK) -> tuple[np.ndarray, list[Any]]:
        """(times, values) of ``component`` on ``timeline`` over all chunks, sorted by time."""
        times: list[np.ndarray] = []
        values: list[Any] = []
        for ch in self.chunks:
            if component in ch.components and timeline in ch.times:
                times.append(ch.times[timeline])
                values.extend(ch.components[component])
        if not times:
            return np.empty(0), []
        t = np.concatenate(times)
        order = np.argsort(t, kind="stable")
        return t[order], [values[i] for i in order]

    def scalars(self, timeline: str = P.TICK) -> tuple[np.ndarray, np.ndarray]:
        t, v = self.rows("Scalars:scalars", timeline)
        return t, np.array([x[0] if x else np.nan for x in v], dtype=float)

    def values(self, component: str) -> list[Any]:
        """Every value of ``component``, in chunk order, whatever its timelines."""
        return [v for ch in self.chunks for v in ch.components.get(component, [])]

    def static(self, component: str) -> list[Any]:
        return [v for ch in self.chunks if ch.static for v in ch.components.get(component, [])]


@dataclass
class Recording:
    entities: dict[str, Entity]
    blueprint_views: list[tuple[str, str]]  # (view class, origin)
    recording_ids: list[str]

    def __getitem__(self, path: str) -> Entity:
        return self.entities[path]

    def under(self, prefix: str) -> dict[str, Entity]:
        return {p: e for p, e in self.entities.items() if p == prefix or p.startswith(prefix + "/")}


def read_recording(path: str | Path) -> Recording:
    try:
        reader = RrdReader(path)
        recordings = reader.recordings()
        entities: dict[str, Entity] = {}
        for c in reader.stream():
            entities.setdefault(c.entity_path, Entity(c.entity_path)).chunks.append(_chunk(c))
        views = _views(reader)
    except (OSError, ValueError, RuntimeError) as e:
        raise CblDataError(f"cannot read recording '{path}': {e}") from None
    return Recording(entities, views, [r.recording_id for r in recordings])


def _chunk(c: Any) -> _Chunk:
    rb = c.to_record_batch()
    times = {}
    for name in c.timeline_names:
        if name in _SKIP:
            continue
        col = rb.column(name)
        values = col.cast(pa.int64()).to_numpy()
        times[name] = values / 1e9 if name == P.SIM_TIME else values
    comps = {n: rb.column(n).to_pylist() for n in rb.schema.names
             if n not in _SKIP and n not in times and ":" in n}
    return _Chunk(bool(c.is_static), times, comps)


def _views(reader: RrdReader) -> list[tuple[str, str]]:
    views = []
    for bp in reader.blueprints():
        for c in reader.stream(store=bp):
            rb = c.to_record_batch()
            names = rb.schema.names
            if "ViewBlueprint:class_identifier" in names:
                classes = rb.column("ViewBlueprint:class_identifier").to_pylist()
                origins = (rb.column("ViewBlueprint:space_origin").to_pylist()
                           if "ViewBlueprint:space_origin" in names else [[""]] * len(classes))
                views += [(k[0], o[0] if o else "") for k, o in zip(classes, origins)]
    return views
