"""Validators for saved artifacts name the bad key."""

from __future__ import annotations

import math

import pytest

from cbl.errors import CblDataError
from cbl.learn import jsoncheck as jc


@pytest.mark.parametrize("call, words", [
    (lambda: jc.obj([], "a"), "a: must be an object, not a list"),
    (lambda: jc.key({}, "k", "a"), "a.k: missing"),
    (lambda: jc.integer(True, "a"), "must be an integer, not a boolean"),
    (lambda: jc.integer(5, "a", 0, 3), "5 is outside [0, 3]"),
    (lambda: jc.number(float("nan"), "a"), "must be a finite number, not nan"),
    (lambda: jc.number("1", "a"), "not a string"),
    (lambda: jc.numbers([1, None], "a"), "a[1]: must be a finite number, not null"),
    (lambda: jc.lst([1], "a", 2), "must have 2 items, not 1"),
    (lambda: jc.boolean(0, "a"), "must be true or false"),
])
def test_failures_name_the_key(call, words):
    with pytest.raises(CblDataError) as e:
        call()
    assert words in e.value.message


def test_nullable_numbers_and_nan_to_null():
    xs = jc.numbers([1, None], "a", nullable=True)
    assert xs[0] == 1.0 and math.isnan(xs[1])
    assert jc.nan_to_null([1.0, float("nan")]) == [1.0, None]
