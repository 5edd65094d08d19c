"""Row buffers of the recorder: what goes in comes out, in order, however the capacity grew."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cbl.record.buffer import Ragged, Rows

floats = st.floats(-1e6, 1e6, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.lists(floats, min_size=3, max_size=3), max_size=40), st.integers(1, 8))
def test_rows_round_trip(rows, capacity):
    b = Rows(3, capacity)
    for r in rows:
        b.next()[:] = r
    out = b.take()
    assert out.shape == (len(rows), 3)
    assert np.array_equal(out, np.array(rows, dtype=float).reshape(-1, 3))
    assert b.n == 0 and b.take().shape == (0, 3)


def test_rows_take_is_a_copy():
    b = Rows(2, 1)
    b.next()[:] = (1, 2)
    out = b.take()
    b.next()[:] = (3, 4)
    assert out.tolist() == [[1, 2]]


@settings(max_examples=50, deadline=None)
@given(st.lists(st.integers(0, 5), max_size=20))
def test_ragged_keeps_lengths(lengths):
    b = Ragged(3)
    src = np.arange(3 * sum(lengths), dtype=float).reshape(-1, 3)
    start = 0
    for n in lengths:
        block = src[start: start + n]
        b.add(block)
        start += n
    rows, got = b.take()
    assert got.tolist() == lengths
    assert np.array_equal(rows, src)
    assert b.n == 0


def test_ragged_copies_the_callers_array():
    b = Ragged(3)
    a = np.zeros((1, 3))
    b.add(a)
    a[:] = 7  # a plant buffer, overwritten next tick
    assert b.take()[0].tolist() == [[0, 0, 0]]
