"""The Fig. 8-style drawing of psi: a box per test above its two branches, a box per cell."""

from __future__ import annotations

import numpy as np

from cbl.learn import figures
from cbl.learn.tree_view import ViewLeaf
from test_learn_procedural import REACH, policy, reach_ok, train


def test_the_drawing_puts_each_test_above_its_two_branches(tmp_path):
    p = policy(0, min_samples_leaf=4, ccp_alpha=0.05)
    train(p, REACH, reach_ok, 120, seed=0)
    view, labels = p.view(REACH.text)
    places: list = []
    figures._place(view, 0, [0.0], places)
    at = {id(node): (x, d) for node, x, d in places}
    leaves = [x for node, x, _ in places if isinstance(node, ViewLeaf)]
    assert leaves == [float(i) for i in range(len(leaves))] and 3 <= len(leaves) <= 8
    for node, x, d in places:
        if not isinstance(node, ViewLeaf):
            (lx, ld), (rx, rd) = at[id(node.left)], at[id(node.right)]
            assert ld == rd == d + 1 and lx < x < rx and np.isclose(x, (lx + rx) / 2)
    out = tmp_path / "tree.png"
    none = policy(1)  # an objective with no tree yet is drawn as one cell
    figures.plot_trees([(REACH.text, view, p.encoder, labels),
                        ("touch", *none.view(REACH.text)[:1], none.encoder, labels)], out,
                       "psi", p.describe(REACH.text))
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_tree_too_wide_to_read_is_drawn_as_its_text(tmp_path):
    p = policy(0, min_samples_leaf=1)
    flip = np.random.default_rng(3)
    train(p, REACH, lambda c, b: reach_ok(c, b) != (flip.random() < 0.3), 200, seed=1)
    view, labels = p.view(REACH.text)
    assert figures._leaves(view) > figures.MAX_DRAWN_LEAVES
    drawn, text = tmp_path / "a.png", tmp_path / "b.png"
    figures.plot_trees([(REACH.text, view, p.encoder, labels)], drawn, "psi", p.describe(REACH.text))
    figures._plot_text(p.describe(REACH.text), text, "psi")
    assert drawn.read_bytes() == text.read_bytes()


def test_the_policy_table_says_where_the_values_tie():
    from cbl.learn.figures import policy_table

    table = {"entries": [{"state": ["X", "0"], "values": [0.5, 0.2, 0.5]},
                         {"state": ["1", "1"], "values": [0.0, 0.9, 0.1]}]}
    text = policy_table(table, ["a", "b", "c"]).splitlines()
    assert text[1].split() == ["(1,1)", "b", "0.900"]
    assert text[2].split()[:5] == ["(X,0)", "a", "0.500", "tied", "with"] and text[2].endswith("with c")
    assert text[-1].startswith("(tied: the first listed")
    untied = policy_table({"entries": table["entries"][1:]}, ["a", "b", "c"])
    assert "tied" not in untied
