"""Exported trees predict exactly as the fitted sklearn tree; forged trees are rejected."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.tree import DecisionTreeClassifier

from cbl.errors import CblDataError, CblRuntimeError
from cbl.learn.tree_json import compile_tree, export_tree, predict_json


def fitted(seed: int, n: int = 200, d: int = 4, classes=(0, 1, 2), nan: float = 0.0, **kw):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, d))
    X[:, 1] = np.round(X[:, 1], 1)  # repeated values: thresholds between float32 neighbours
    y = np.array(classes)[(X[:, 0] > 0).astype(int) + (X[:, 2] > 0.5)] if len(classes) == 3 else \
        np.array(classes)[(X[:, 0] > 0).astype(int)]
    if nan:
        X[rng.random(X.shape) < nan] = np.nan
    clf = DecisionTreeClassifier(criterion="entropy", random_state=seed, **kw).fit(X, y)
    return clf, X, rng


def round_trip(d: dict) -> dict:
    return json.loads(json.dumps(d, allow_nan=False))


def probes(clf, X: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Random points, training points, and points exactly at and next to every threshold."""
    t = clf.tree_
    inner = np.flatnonzero((t.children_left >= 0) & np.isfinite(t.threshold))
    at = np.repeat(X[:1], len(inner), axis=0)
    at[np.arange(len(inner)), t.feature[inner]] = t.threshold[inner]
    near = at.copy()
    near[np.arange(len(inner)), t.feature[inner]] = np.nextafter(
        t.threshold[inner].astype(np.float32), np.float32(np.inf))
    return np.vstack([rng.normal(scale=2, size=(500, X.shape[1])), X, at, near])


@pytest.mark.parametrize("seed", range(4))
def test_json_tree_predicts_exactly_as_sklearn(seed):
    clf, X, rng = fitted(seed)
    tree = round_trip(export_tree(clf, ("a", "b", "c", "d")))
    P = probes(clf, X, rng)
    assert np.array_equal(predict_json(tree, P), clf.predict_proba(P))
    assert np.array_equal(compile_tree(tree).leaves(P), clf.apply(P.astype(np.float32)))


def test_missing_values_route_as_sklearn():
    clf, X, rng = fitted(5, nan=0.1)
    tree = round_trip(export_tree(clf, ("a", "b", "c", "d")))
    P = probes(clf, np.nan_to_num(X), rng)
    P[rng.random(P.shape) < 0.3] = np.nan
    assert "inf" in tree["threshold"]  # the "known left, NaN right" split survives JSON
    assert np.array_equal(predict_json(tree, P), clf.predict_proba(P))


def test_classes_and_single_leaf_trees():
    clf, X, rng = fitted(6, classes=(False, True), max_depth=2)
    tree = round_trip(export_tree(clf, tuple("abcd")))
    assert tree["classes"] == [False, True]
    one = DecisionTreeClassifier(criterion="entropy").fit(X[:5], [3] * 5)
    t1 = round_trip(export_tree(one, tuple("abcd")))
    assert t1["left"] == [-1] and t1["classes"] == [3]
    assert np.array_equal(predict_json(t1, X), one.predict_proba(X))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 60), depth=st.one_of(st.none(), st.integers(1, 6)))
def test_exactness_on_random_data(seed, n, depth):
    rng = np.random.default_rng(seed)
    X = np.round(rng.normal(size=(n, 3)), int(rng.integers(0, 4)))
    y = rng.integers(0, 3, size=n)
    clf = DecisionTreeClassifier(criterion="entropy", max_depth=depth, random_state=seed).fit(X, y)
    P = np.vstack([X, rng.normal(size=(50, 3))])
    assert np.array_equal(predict_json(round_trip(export_tree(clf, ("u", "v", "w"))), P),
                          clf.predict_proba(P))


def forgeries():
    def cyc(t):
        i = next(i for i in range(1, len(t["left"])) if t["left"][i] != -1)
        t["left"][i] = 0

    def share(t):
        t["right"][0] = t["left"][0]

    return [
        (cyc, "children must be later nodes"),
        (share, "children must be later nodes"),
        (lambda t: t["feature"].__setitem__(0, 9), "feature[0]: must name one of the 4 columns"),
        (lambda t: t["threshold"].pop(), "threshold: must have"),
        (lambda t: t["value"][0].__setitem__(0, -1.0), "cannot be negative"),
        (lambda t: t["value"][1].append(0.0), "value[1]: must have 3 items"),
        (lambda t: t.update(classes=[]), "classes"),
        (lambda t: t.update(classes=[{}, 1, 2]), "classes"),
        (lambda t: t["missing_left"].__setitem__(0, 1), "missing_left[0]"),
        (lambda t: t["threshold"].__setitem__(0, None), "threshold[0]: must be a finite number"),
        (lambda t: t.pop("samples"), "tree.samples: missing"),
        (lambda t: t.update(left=[]), "at least one node"),
    ]


@pytest.mark.parametrize("forge, words", forgeries())
def test_forged_trees_are_rejected(forge, words):
    clf, _, _ = fitted(1)
    t = copy.deepcopy(export_tree(clf, tuple("abcd")))
    forge(t)
    with pytest.raises(CblDataError) as e:
        compile_tree(t)
    assert words in e.value.message


def test_wrong_width_input_is_a_clear_error():
    clf, X, _ = fitted(2)
    with pytest.raises(CblRuntimeError, match="expects 4 columns, not 3"):
        predict_json(export_tree(clf, tuple("abcd")), X[:, :3])
