"""Per-controller time series: phi, dphi/dt and the predicate of each running primitive.

Each controller key has its own buffer of (tick, time, phi, dphi, code) rows, since different
controllers run on different ticks. The predicate goes out twice: as a number for the plot
(X=-2, -=-1, 0=0, 1=1) and, when it changes, as its symbol in a text log.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import rerun as rr

from cbl.record import paths as P
from cbl.record.buffer import Rows
from cbl.runtime.observer import PrimitiveSample

_STYLE = {
    "phi": rr.SeriesLines(names=["phi"], widths=[2.0]),
    "dphi": rr.SeriesLines(names=["dphi/dt"]),
    "predicate": rr.SeriesLines(names=["predicate"], interpolation_mode="StepAfter"),
}


class ControllerSignals:
    def __init__(self) -> None:
        self._rows: dict[str, Rows] = {}
        self._symbol: dict[str, str] = {}  # last symbol seen per key
        self._changes: dict[str, list[tuple[int, float, str]]] = {}

    @property
    def pending(self) -> int:
        return sum(r.n for r in self._rows.values())

    def keys(self) -> list[str]:
        return list(self._rows)

    def add(self, tick: int, time: float, samples: Sequence[PrimitiveSample],
            rec: rr.RecordingStream) -> None:
        for s in samples:
            rows = self._rows.get(s.key)
            if rows is None:
                rows = self._new_key(s.key, rec)
            row = rows.next()
            row[0], row[1], row[2], row[3] = tick, time, s.phi, s.dphi
            row[4] = P.PREDICATE_CODE.get(s.symbol, np.nan)
            if self._symbol.get(s.key) != s.symbol:
                self._symbol[s.key] = s.symbol
                self._changes[s.key].append((tick, time, s.symbol))

    def flush(self, rec: rr.RecordingStream, index: P.Indexer = P.index) -> None:
        for key, rows in self._rows.items():
            if rows.n:
                self._send(rec, key, rows.take(), index)
            changes = self._changes[key]
            if changes:
                self._send_symbols(rec, key, changes, index)
                changes.clear()

    def _new_key(self, key: str, rec: rr.RecordingStream) -> Rows:
        rows = self._rows[key] = Rows(5)
        self._changes[key] = []
        for series, style in _STYLE.items():
            rec.log(P.controller(key, series), style, static=True)
        return rows

    @staticmethod
    def _send(rec: rr.RecordingStream, key: str, a: np.ndarray, index: P.Indexer) -> None:
        columns = index(a[:, 0], a[:, 1])
        for col, series in ((2, "phi"), (3, "dphi"), (4, "predicate")):
            rec.send_columns(P.controller(key, series), indexes=columns,
                             columns=rr.Scalars.columns(scalars=a[:, col]))

    @staticmethod
    def _send_symbols(rec: rr.RecordingStream, key: str,
                      changes: list[tuple[int, float, str]], index: P.Indexer) -> None:
        ticks, times, symbols = zip(*changes)
        rec.send_columns(
            P.controller(key, "symbol"),
            indexes=index(np.array(ticks), np.array(times)),
            columns=rr.TextLog.columns(text=[f"{key}: {s}" for s in symbols]),
        )
