"""Events of a run (text lines, per-episode numbers, policy-graph snapshots), buffered per
entity and sent with one ``send_columns`` each at a flush.

An event is rarer than a tick but one ``rr.log`` still costs 40-150 us (more under load), and
a short episode of the kinematic plant has dozens of them; batching makes a recorded episode
cost a handful of sends. Each event carries all three timelines, stamped when it happened.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import rerun as rr

from cbl.record import paths as P
from cbl.record.graph import GraphSnapshot

Stamp = tuple[int, int, float]  # episode, tick, sim_time


def _index(stamps: list[Stamp]) -> list[rr.TimeColumn]:
    a = np.array(stamps, dtype=float).reshape(-1, 3)
    return [rr.TimeColumn(P.EPISODE, sequence=a[:, 0].astype(np.int64)), *P.index(a[:, 1], a[:, 2])]


class Events:
    """A policy graph is sent whole (nodes, labels, edges) only when its shape changed: a step
    that only moves the current state sends the nodes' colours and sizes, which the viewer joins
    with the last shape (at 1,370 steps of a 200-episode trial, whole snapshots of up to 90 nodes
    each were most of what recording cost)."""

    def __init__(self) -> None:
        self._text: dict[str, list[tuple[Stamp, str, str]]] = {}
        self._scalar: dict[str, list[tuple[Stamp, float]]] = {}
        self._series: dict[str, list[tuple[Stamp, tuple[float, ...]]]] = {}
        self._series_names: dict[str, tuple[str, ...]] = {}  # styled at the first flush
        self._graph: dict[str, list[tuple[Stamp, GraphSnapshot]]] = {}
        self._restyle: dict[str, list[tuple[Stamp, GraphSnapshot]]] = {}
        self._shape: dict[str, tuple] = {}  # per graph: the ids, labels and edges last sent
        self._styled: set[str] = set()

    @property
    def pending(self) -> int:
        return sum(len(v) for d in (self._text, self._scalar, self._series, self._graph,
                                    self._restyle)
                   for v in d.values())

    def text(self, stamp: Stamp, path: str, text: str, level: str = rr.TextLogLevel.INFO) -> None:
        self._text.setdefault(path, []).append((stamp, text, level))

    def scalar(self, stamp: Stamp, path: str, value: float) -> None:
        self._scalar.setdefault(path, []).append((stamp, float(value)))

    def series(self, stamp: Stamp, path: str, names: Sequence[str], values: Sequence[float]) -> None:
        """One value of each of several named series that share ``path`` (one plot, one send):
        the names are the path's for good, fixed at its first value."""
        if path not in self._series_names:
            self._series_names[path] = tuple(names)
            self._series[path] = []
        self._series[path].append((stamp, tuple(float(v) for v in values)))

    def graph(self, stamp: Stamp, path: str, snap: GraphSnapshot) -> None:
        shape = (snap.ids, snap.labels, snap.edges)
        if self._shape.get(path) == shape:
            self._restyle.setdefault(path, []).append((stamp, snap))
        else:
            self._shape[path] = shape
            self._graph.setdefault(path, []).append((stamp, snap))

    def flush(self, rec: rr.RecordingStream) -> None:
        for path, rows in self._text.items():
            if rows:
                stamps, texts, levels = zip(*rows)
                rec.send_columns(path, indexes=_index(list(stamps)),
                                 columns=rr.TextLog.columns(text=list(texts), level=list(levels)))
                rows.clear()
        for path, vals in self._scalar.items():
            if vals:
                stamps, values = zip(*vals)
                rec.send_columns(path, indexes=_index(list(stamps)),
                                 columns=rr.Scalars.columns(scalars=np.array(values)))
                vals.clear()
        for path, rows in self._series.items():
            if rows:
                if path not in self._styled:
                    rec.log(path, rr.SeriesLines(names=list(self._series_names[path])), static=True)
                    self._styled.add(path)
                stamps, values = zip(*rows)
                rec.send_columns(path, indexes=_index(list(stamps)), columns=rr.Scalars.columns(
                    scalars=np.array(_flat(values), dtype=float)).partition([len(v) for v in values]))
                rows.clear()
        for path, snaps in self._graph.items():
            if snaps:
                self._send_graph(rec, path, snaps)
                snaps.clear()
        for path, snaps in self._restyle.items():
            if snaps:
                graphs = [g for _, g in snaps]
                rec.send_columns(path, indexes=_index([st for st, _ in snaps]),
                                 columns=rr.GraphNodes.columns(
                                     colors=_flat(g.colors for g in graphs),
                                     radii=_flat(g.radii for g in graphs),
                                 ).partition([len(g.ids) for g in graphs]))
                snaps.clear()

    def _send_graph(self, rec: rr.RecordingStream, path: str,
                    snaps: list[tuple[Stamp, GraphSnapshot]]) -> None:
        if path not in self._styled:
            rec.log(path, rr.GraphNodes.from_fields(show_labels=True),
                    rr.GraphEdges.from_fields(graph_type="directed"), static=True)
            self._styled.add(path)
        index = _index([s for s, _ in snaps])
        graphs = [g for _, g in snaps]
        nodes = rr.GraphNodes.columns(
            node_ids=_flat(g.ids for g in graphs), labels=_flat(g.labels for g in graphs),
            colors=_flat(g.colors for g in graphs), radii=_flat(g.radii for g in graphs),
        ).partition([len(g.ids) for g in graphs])
        edges = rr.GraphEdges.columns(edges=_flat(g.edges for g in graphs)).partition(
            [len(g.edges) for g in graphs])
        rec.send_columns(path, indexes=index, columns=nodes)
        rec.send_columns(path, indexes=index, columns=edges)


def _flat(parts: Any) -> list[Any]:
    return [x for p in parts for x in p]
