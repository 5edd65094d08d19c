"""Growable numpy row buffers: per-tick values collect here and leave in one ``send_columns``.

One ``rr.log`` costs more than a control tick (40-150 us), so the recorder never logs a tick
on its own. It writes the tick's numbers into a preallocated row and sends every row of an
entity at once when an action or an episode ends.
"""

from __future__ import annotations

import numpy as np


class Rows:
    """Fixed-width float rows; capacity doubles when full, so appending allocates rarely."""

    def __init__(self, width: int, capacity: int = 256):
        self._a = np.empty((capacity, width))
        self.n = 0

    def next(self) -> np.ndarray:
        """The next row to fill in place (a view, valid until the next call)."""
        if self.n == len(self._a):
            grown = np.empty((2 * len(self._a), self._a.shape[1]))
            grown[: self.n] = self._a
            self._a = grown
        row = self._a[self.n]
        self.n += 1
        return row

    def take(self) -> np.ndarray:
        """The filled rows (a copy), leaving the buffer empty."""
        out = self._a[: self.n].copy()
        self.n = 0
        return out


class Ragged:
    """Rows of varying length (contacts, scene points): (k_i, width) blocks per tick."""

    def __init__(self, width: int):
        self.width = width
        self.blocks: list[np.ndarray] = []
        self.lengths: list[int] = []

    @property
    def n(self) -> int:
        return len(self.lengths)

    def add(self, block: np.ndarray, *, copy: bool = True) -> None:
        """Append one tick's block; ``copy=False`` for a fresh array nobody else writes."""
        block = np.asarray(block, dtype=float).reshape(-1, self.width)
        self.blocks.append(block.copy() if copy else block)  # a plant buffer changes next tick
        self.lengths.append(len(block))

    def take(self) -> tuple[np.ndarray, np.ndarray]:
        """(all rows stacked, per-tick lengths), leaving the buffer empty."""
        rows = np.concatenate(self.blocks) if self.blocks else np.empty((0, self.width))
        lengths = np.array(self.lengths, dtype=np.int64)
        self.blocks, self.lengths = [], []
        return rows, lengths
