"""The procedural tree as text: leaves labelled by the best binding, agreeing siblings merged."""

from __future__ import annotations

from cbl.learn.features import FeatureEncoder
from cbl.learn.tree_json import compile_tree
from cbl.learn.tree_view import ViewLeaf, ViewSplit, leaf_text, policy_view, render
from cbl.robot import robot_by_name

ENC = FeatureEncoder.for_robot(robot_by_name("dexter"), ("volume", "velocity"))
LABELS = ("reach(x_sat, arm_left)", "reach(x_sat, arm_right)", "reach(x_sat, arm_both)")

# volume <= 0.004 ? (velocity_y <= 0 ? left-ish : (velocity_y <= 0.1 ? right : right)) : both
TREE = compile_tree({
    "columns": list(ENC.columns), "classes": [0, 1, 2],
    "feature": [0, 2, -1, 2, -1, -1, -1], "threshold": [0.004, 0.0, 0, 0.1, 0, 0, 0],
    "left": [1, 2, -1, 4, -1, -1, -1], "right": [6, 3, -1, 5, -1, -1, -1],
    "missing_left": [False] * 7, "value": [[1 / 3, 1 / 3, 1 / 3]] * 7, "samples": [3.0] * 7,
})
BEST = {2: (0,), 4: (1,), 5: (1,), 6: (2,)}


def label(leaf: int) -> ViewLeaf:
    return ViewLeaf(BEST[leaf], 0.9 if leaf != 5 else 0.8, 0.9 if leaf != 5 else 0.8, 10)


def test_agreeing_siblings_merge():
    v = policy_view(TREE, label)
    assert isinstance(v, ViewSplit) and v.column == 0
    assert isinstance(v.left, ViewSplit) and v.left.right == ViewLeaf((1,), 0.8, 0.9, 20)


def test_render_reads_like_figure_8():
    lines = render(policy_view(TREE, label), ENC, LABELS)
    assert lines == [
        "volume >= 0.004: reach(x_sat, arm_both) (p=0.90, n=10)",  # (float32(0.004) > 0.004)
        "volume < 0.004:",
        "  velocity_y <= 0: reach(x_sat, arm_left) (p=0.90, n=10)",
        "  velocity_y > 0: reach(x_sat, arm_right) (p=0.80..0.90, n=20)",
    ]


def test_ties_are_shown():
    assert leaf_text(ViewLeaf((0, 2), 0.5, 0.5, 0), LABELS) == \
        "reach(x_sat, arm_left) | reach(x_sat, arm_both) (p=0.50, n=0)"
