"""Decision trees as plain JSON data, and prediction from that data alone.

A fitted scikit-learn ``DecisionTreeClassifier`` is exported node by node (arrays indexed by
node id, as sklearn's own ``tree_``)::

    {"columns": [...], "classes": [...], "feature": [...], "threshold": [...],
     "left": [...], "right": [...], "missing_left": [...], "value": [[...], ...],
     "samples": [...]}

``left``/``right`` are -1 at a leaf (``feature`` is then -1 too); a threshold is a number or
``"inf"`` (sklearn's split that sends every known value left, NaN right); ``value[i]`` is the class
distribution at node i (sklearn's fractions, in ``classes`` order); ``samples[i]`` the weighted
number of training samples that reached it. :func:`predict_json` walks the same arrays the way
sklearn does (inputs cast to float32, ``x <= threshold`` goes left, NaN goes where
``missing_left`` says), so a loaded tree predicts exactly as the fitted one, without sklearn.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from cbl.errors import CblRuntimeError
from cbl.learn import jsoncheck as jc

LEAF = -1


@dataclass(frozen=True)
class CompiledTree:
    """A validated JSON tree as numpy arrays, ready to predict."""

    columns: tuple[str, ...]
    classes: tuple[Any, ...]
    feature: np.ndarray
    threshold: np.ndarray
    left: np.ndarray
    right: np.ndarray
    missing_left: np.ndarray
    value: np.ndarray
    samples: np.ndarray

    def leaves(self, X: np.ndarray) -> np.ndarray:
        """The leaf id each row of X reaches."""
        X32 = np.atleast_2d(np.asarray(X, dtype=np.float64)).astype(np.float32)
        if X32.shape[1] != len(self.columns):
            raise CblRuntimeError(
                f"the tree expects {len(self.columns)} columns, not {X32.shape[1]}")
        node = np.zeros(len(X32), dtype=np.intp)
        for _ in range(len(self.left)):  # children follow parents, so depth < node count
            rows = np.flatnonzero(self.left[node] != LEAF)
            if rows.size == 0:
                break
            at = node[rows]
            x = X32[rows, self.feature[at]].astype(np.float64)
            go_left = np.where(np.isnan(x), self.missing_left[at], x <= self.threshold[at])
            node[rows] = np.where(go_left, self.left[at], self.right[at])
        return node

    def proba(self, X: np.ndarray) -> np.ndarray:
        """Class probabilities per row, as ``DecisionTreeClassifier.predict_proba``."""
        return self.value[self.leaves(X)]


def export_tree(clf: Any, columns: tuple[str, ...]) -> dict[str, Any]:
    """A fitted single-output ``DecisionTreeClassifier`` as JSON data."""
    t = clf.tree_
    leaf = t.children_left == -1
    return {
        "columns": list(columns),
        "classes": [c.item() if hasattr(c, "item") else c for c in clf.classes_],
        "feature": np.where(leaf, LEAF, t.feature).tolist(),
        "threshold": [_threshold_out(x) for x in np.where(leaf, 0.0, t.threshold)],
        "left": t.children_left.tolist(),
        "right": t.children_right.tolist(),
        "missing_left": [bool(m) for m in t.missing_go_to_left],
        "value": t.value[:, 0, :].tolist(),
        "samples": t.weighted_n_node_samples.tolist(),
    }


def predict_json(tree: dict[str, Any] | CompiledTree, X: np.ndarray) -> np.ndarray:
    """Class probabilities of the rows of X from an exported tree (no sklearn needed)."""
    t = tree if isinstance(tree, CompiledTree) else compile_tree(tree)
    return t.proba(X)


def compile_tree(d: Any, where: str = "tree") -> CompiledTree:
    """Validate an exported tree (CblDataError naming the bad key) and compile it."""
    d = jc.obj(d, where)
    columns = tuple(jc.strings(jc.key(d, "columns", where), f"{where}.columns"))
    classes = tuple(jc.lst(jc.key(d, "classes", where), f"{where}.classes"))
    if not classes or not all(isinstance(c, (bool, int, str)) for c in classes):
        raise jc.fail(f"{where}.classes",
                      "must be a non-empty list of booleans, integers or strings")
    left = _ints(d, "left", where)
    n = len(left)
    if n == 0:
        raise jc.fail(f"{where}.left", "a tree has at least one node")
    right = _ints(d, "right", where, n)
    feature = _ints(d, "feature", where, n)
    threshold = np.array([_threshold_in(x, w) for x, w in _items(d, "threshold", where, n)])
    missing = [jc.boolean(m, w) for m, w in _items(d, "missing_left", where, n)]
    value = np.array([jc.numbers(r, w, len(classes)) for r, w in _items(d, "value", where, n)])
    samples = np.array(jc.numbers(jc.key(d, "samples", where), f"{where}.samples", n))
    if (value < 0).any() or (samples < 0).any():
        raise jc.fail(where, "class values and sample counts cannot be negative")
    _check_structure(left, right, feature, len(columns), where)
    return CompiledTree(columns, classes, feature, threshold, left, right,
                        np.array(missing, dtype=bool), value.reshape(n, len(classes)), samples)


def _threshold_out(x: float) -> float | str:
    """sklearn splits "every known value left, NaN right" at threshold +inf; JSON has no inf."""
    return float(x) if np.isfinite(x) else ("inf" if x > 0 else "-inf")


def _threshold_in(x: Any, where: str) -> float:
    if x in ("inf", "-inf"):
        return float(x)
    return jc.number(x, where)


def _ints(d: dict[str, Any], name: str, where: str, n: int | None = None) -> np.ndarray:
    return np.array([jc.integer(v, w) for v, w in _items(d, name, where, n)], dtype=np.intp)


def _items(d: dict[str, Any], name: str, where: str, n: int | None) -> list[tuple[Any, str]]:
    """The items of list ``d[name]`` (of length n), each with its key path."""
    w = f"{where}.{name}"
    return [(v, f"{w}[{i}]") for i, v in enumerate(jc.lst(jc.key(d, name, where), w, n))]


def _check_structure(left: np.ndarray, right: np.ndarray, feature: np.ndarray, n_cols: int,
                     where: str) -> None:
    """Leaves have no children; an inner node's children come after it and each node has one
    parent, so every walk ends (a forged file cannot loop)."""
    n = len(left)
    parents = np.zeros(n, dtype=int)
    for i in range(n):
        if left[i] == LEAF or right[i] == LEAF:
            if not (left[i] == LEAF and right[i] == LEAF and feature[i] == LEAF):
                raise jc.fail(f"{where}.left[{i}]", "a leaf has both children -1 and feature -1")
            continue
        if not (i < left[i] < n and i < right[i] < n and left[i] != right[i]):
            raise jc.fail(f"{where}.left[{i}]", "children must be later nodes of the tree")
        if not 0 <= feature[i] < n_cols:
            raise jc.fail(f"{where}.feature[{i}]", f"must name one of the {n_cols} columns")
        parents[left[i]] += 1
        parents[right[i]] += 1
    if parents[0] != 0 or (parents[1:] != 1).any():
        raise jc.fail(where, "every node but the root must have exactly one parent")
