"""Points a plant offers through ``scene_points() -> {name: (N, 3) array}``: the target, the
hands, whatever a plant without a MuJoCo model can show. Each name is one entity
``/world/points/<name>``; a name missing at a tick draws nothing there."""

from __future__ import annotations

from typing import Callable, Mapping

import numpy as np
import rerun as rr

from cbl.record import paths as P
from cbl.record.buffer import Ragged, Rows

PALETTE = [(230, 60, 60), (60, 120, 230), (60, 180, 90), (230, 160, 30), (150, 80, 200)]
RADIUS = 0.02
_EMPTY = np.empty((0, 3))

PointSource = Callable[[], Mapping[str, object]]


class ScenePoints:
    def __init__(self, source: PointSource):
        self.source = source
        self.index = Rows(2)
        self.blocks: dict[str, Ragged] = {}

    @property
    def pending(self) -> int:
        return self.index.n

    def sample(self, tick: int, time: float, rec: rr.RecordingStream) -> None:
        points = self.source()
        row = self.index.next()
        row[0], row[1] = tick, time
        for name in points:
            if name not in self.blocks:
                self._new(name, rec)
        n = self.index.n
        for name, block in self.blocks.items():
            while block.n < n - 1:  # a name new since this flush began: nothing before it
                block.add(_EMPTY)
            block.add(np.asarray(points[name], dtype=float) if name in points else _EMPTY)

    def flush(self, rec: rr.RecordingStream, indexer: P.Indexer = P.index) -> None:
        if not self.index.n:
            return
        a = self.index.take()
        index = indexer(a[:, 0], a[:, 1])
        for name, block in self.blocks.items():
            rows, lengths = block.take()
            rec.send_columns(P.path(P.WORLD, "points", name), indexes=index,
                             columns=rr.Points3D.columns(positions=rows).partition(lengths))

    def _new(self, name: str, rec: rr.RecordingStream) -> Ragged:
        color = PALETTE[len(self.blocks) % len(PALETTE)]
        rec.log(P.path(P.WORLD, "points", name),
                rr.Points3D.from_fields(radii=[RADIUS], colors=[color], labels=[name]), static=True)
        block = self.blocks[name] = Ragged(3)
        return block
