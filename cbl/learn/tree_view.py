"""The procedural policy psi(a, f) of one action as readable, indented text (like Fig. 8).

The fitted tree's leaves are labelled by the binding of highest estimated Pr(success) there
(ties written ``a | b``; rank orders tied bindings at random), and sibling leaves that agree
are merged, so ``volume > 0.004: reach(x_sat, arm_both) (p=0.97)`` reads as the paper's tree.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence, Union

from cbl.learn.features import FeatureEncoder
from cbl.learn.tree_json import LEAF, CompiledTree


@dataclass(frozen=True)
class ViewLeaf:
    best: tuple[int, ...]  # the tied best bindings
    p_low: float
    p_high: float
    n: int  # outcomes counted in the merged leaves


@dataclass(frozen=True)
class ViewSplit:
    column: int
    threshold: float
    left: ViewNode  # x <= threshold
    right: ViewNode


ViewNode = Union[ViewLeaf, ViewSplit]
LeafLabel = Callable[[int], ViewLeaf]


def policy_view(tree: CompiledTree, label: LeafLabel, node: int = 0) -> ViewNode:
    """The tree with each leaf labelled by ``label(leaf_id)``, agreeing siblings merged."""
    if tree.left[node] == LEAF:
        return label(node)
    split = ViewSplit(int(tree.feature[node]), float(tree.threshold[node]),
                      policy_view(tree, label, int(tree.left[node])),
                      policy_view(tree, label, int(tree.right[node])))
    a, b = split.left, split.right
    if isinstance(a, ViewLeaf) and isinstance(b, ViewLeaf) and a.best == b.best:
        return ViewLeaf(a.best, min(a.p_low, b.p_low), max(a.p_high, b.p_high), a.n + b.n)
    return split


def render(node: ViewNode, encoder: FeatureEncoder, labels: Sequence[str],
           indent: str = "") -> list[str]:
    """Indented lines, a decisive condition first: ``volume > 0.004: reach(x_sat, arm_both)``."""
    if isinstance(node, ViewLeaf):
        return [indent + leaf_text(node, labels)]
    le, gt = encoder.split_text(node.column, node.threshold)
    branches = [(le, node.left), (gt, node.right)]
    if isinstance(node.right, ViewLeaf) and not isinstance(node.left, ViewLeaf):
        branches.reverse()
    lines = []
    for cond, child in branches:
        if isinstance(child, ViewLeaf):
            lines.append(f"{indent}{cond}: {leaf_text(child, labels)}")
        else:
            lines.append(f"{indent}{cond}:")
            lines += render(child, encoder, labels, indent + "  ")
    return lines


def leaf_text(leaf: ViewLeaf, labels: Sequence[str]) -> str:
    names = " | ".join(labels[i] for i in leaf.best)
    p = f"{leaf.p_high:.2f}"
    if leaf.p_low != leaf.p_high:
        p = f"{leaf.p_low:.2f}..{p}"
    return f"{names} (p={p}, n={leaf.n})"
