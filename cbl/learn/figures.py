"""Figures of a learning run: Fig. 5-style curves, a Fig. 4-style policy graph, a Fig. 8-style tree.

matplotlib (Agg) is imported inside the functions that draw, so nothing else pays for it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from cbl.learn.curves import Curve, trailing_mean


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> None:
    """A figure as PNG, atomically: a full disk leaves the earlier file, not half a new one."""
    import io

    from cbl.learn.store import write_atomic

    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    write_atomic(Path(path), buf.getvalue(), "figure")


def plot_curves(curves: Sequence[Curve], path: Path, *, title: str = "REACHTOUCH",
                window: int = 5, reference: Curve | None = None) -> None:
    """Average normalised reward per state transition against episode, one line per condition,
    the spread over trials shaded, stage switches dashed."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=120)
    styles = ["-", "--", ":", "-."]
    for i, c in enumerate(curves):
        x = np.arange(1, len(c.mean) + 1)
        m = trailing_mean(c.mean, window)
        s = trailing_mean(c.spread, window)
        ax.plot(x, m, styles[i % len(styles)], lw=2, label=f"{c.condition} ({c.trials} trials)")
        ax.fill_between(x, np.clip(m - s, 0, None), m + s, alpha=0.12)
        for sw in c.switches:
            ax.axvline(sw + 0.5, color="grey", lw=0.8, ls="--")
    if reference is not None:
        x = np.arange(1, len(reference.mean) + 1)
        ax.plot(x, trailing_mean(reference.mean, window), color="red", lw=1.5,
                label=f"{reference.condition} (reference, {reference.trials} trials)")
    if curves:
        ax.axhline(1.0 - curves[0].epsilon, color="black", lw=0.6, ls=":")
    ax.set_xlabel("episode")
    ax.set_ylabel("average reward per transition (normalised)")
    ax.set_ylim(0, 1.1)
    ax.set_title(f"{title}: trailing mean over {window} episodes")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


# --- the greedy declarative policy ----------------------------------------------------------


def state_text(state: Sequence[str]) -> str:
    return "(" + ",".join(state) + ")"


def policy_edges(greedy: Iterable[dict[str, Any]]) -> list[tuple[str, str, str]]:
    """(state, action, next state) along the greedy runs, each once, in order seen."""
    seen: dict[tuple[str, str, str], None] = {}
    for run in greedy:
        for step in run["path"]:
            seen[(state_text(step["state"]), step["action"], state_text(step["next"]))] = None
    return list(seen)


def policy_table(qtable: dict[str, Any] | None, actions: Sequence[str]) -> str:
    """The greedy action and its value in every state the Q-table holds, as aligned text."""
    if not qtable:
        return "no Q-table (the program does not learn)\n"
    rows = []
    tied = False
    for e in qtable["entries"]:
        v = np.array(e["values"])
        best = np.flatnonzero(v == v.max())
        a = int(best[0])
        q = f"{v[a]:.3f}"
        if len(best) > 1:  # the table does not tell them apart: a run picks one of them
            tied = True
            q += "  tied with " + "; ".join(actions[int(b)] for b in best[1:])
        rows.append((state_text(e["state"]), actions[a], q))
    w0 = max((len(r[0]) for r in rows), default=5)
    w1 = max((len(r[1]) for r in rows), default=6)
    out = [f"{'state':<{w0}}  {'greedy action':<{w1}}  Q"]
    out += [f"{s:<{w0}}  {a:<{w1}}  {q}" for s, a, q in sorted(rows)]
    if tied:
        out.append("(tied: the first listed in `actions` is shown; a run may take any of them)")
    return "\n".join(out) + "\n"


def policy_dot(edges: Sequence[tuple[str, str, str]], name: str) -> str:
    lines = [f'digraph "{name}" {{', "  rankdir=LR;", '  node [shape=box, fontname="Helvetica"];']
    for s, a, n in edges:
        lines.append(f'  "{s}" -> "{n}" [label="{a}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def plot_policy_graph(edges: Sequence[tuple[str, str, str]], path: Path, title: str) -> None:
    """States as boxes in columns by their distance from the start, greedy transitions as
    labelled arrows (Fig. 4 style)."""
    plt = _plt()
    depth = _depths(edges)
    cols: dict[int, list[str]] = {}
    for st, d in depth.items():
        cols.setdefault(d, []).append(st)
    pos = {st: (d, -i + (len(col) - 1) / 2) for d, col in cols.items() for i, st in enumerate(col)}
    width = max(cols, default=0) + 1
    height = max((len(c) for c in cols.values()), default=1)
    fig, ax = plt.subplots(figsize=(2.6 * width + 1, 1.4 * height + 1.2), dpi=120)
    for s, a, n in edges:
        (x0, y0), (x1, y1) = pos[s], pos[n]
        if s == n:
            ax.annotate("", xy=(x0 + 0.12, y0 + 0.18), xytext=(x0 - 0.12, y0 + 0.18),
                        arrowprops=dict(arrowstyle="->", connectionstyle="arc3,rad=-1.2"))
            ax.text(x0, y0 + 0.42, a, ha="center", fontsize=6)
            continue
        ax.annotate("", xy=(x1 - 0.28, y1), xytext=(x0 + 0.28, y0),
                    arrowprops=dict(arrowstyle="->", lw=1.2))
        ax.text((x0 + x1) / 2, (y0 + y1) / 2 + 0.12, a, ha="center", fontsize=6)
    for st, (x, y) in pos.items():
        ax.text(x, y, st, ha="center", va="center", fontsize=9, family="monospace",
                bbox=dict(boxstyle="round", fc="#eef3ff", ec="#335"))
    ax.set_xlim(-0.6, width - 0.4)
    ax.set_ylim(-height / 2 - 0.3, height / 2 + 0.6)
    ax.axis("off")
    ax.set_title(title)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def _depths(edges: Sequence[tuple[str, str, str]]) -> dict[str, int]:
    """Breadth-first distance of every state from the start states (those no edge enters)."""
    targets = {n for s, _, n in edges if n != s}
    order = list(dict.fromkeys([s for s, _, _ in edges] + [n for _, _, n in edges]))
    frontier = [s for s in order if s not in targets] or order[:1]
    depth = {s: 0 for s in frontier}
    while frontier:
        nxt = []
        for s, _, n in edges:
            if s in frontier and n not in depth:
                depth[n] = depth[s] + 1
                nxt.append(n)
        frontier = nxt
    for s in order:
        depth.setdefault(s, 0)
    return depth


# --- the procedural tree --------------------------------------------------------------------


MAX_DRAWN_LEAVES = 24  # a wider tree is drawn as its text: boxes that small cannot be read


def plot_trees(trees: Sequence[tuple[str, Any, Any, Sequence[str]]], path: Path, title: str,
               text: str) -> None:
    """Each objective's tree drawn as Fig. 8 draws it: a box per test (the context column),
    its two branches labelled with the condition, a rounded box per leaf with the binding psi
    chooses there, its estimated Pr(success) and the outcomes counted. ``trees``: (objective,
    view or None, encoder, labels) per objective (:meth:`ProceduralPolicy.view`). A tree of
    more than ``MAX_DRAWN_LEAVES`` cells, or a policy with no objective yet, is drawn as
    ``text``, its indented form."""
    from cbl.learn.tree_view import ViewLeaf, leaf_text

    plt = _plt()
    widths = [max(1, _leaves(v)) for _, v, _, _ in trees]
    if not trees or max(widths) > MAX_DRAWN_LEAVES:
        _plot_text(text, path, title)
        return
    depths = [_depth(v) for _, v, _, _ in trees]
    fig, axes = plt.subplots(len(trees), 1, squeeze=False, dpi=120,
                             figsize=(max(6.0, 2.9 * max(widths)),
                                      sum(1.25 * d + 1.3 for d in depths) + 0.4))
    for ax, (name, view, encoder, labels), depth, n in zip(axes[:, 0], trees, depths, widths):
        ax.axis("off")
        ax.set_title(name, fontsize=10, loc="left")
        if view is None:
            ax.text(0.5, 0.5, "no tree fitted yet: every context is one cell", ha="center",
                    va="center", fontsize=8, transform=ax.transAxes)
            continue
        places: list[tuple[Any, float, int]] = []
        _place(view, 0, [0.0], places)
        xy = {id(node): (x, -d) for node, x, d in places}
        for node, x, d in places:
            if isinstance(node, ViewLeaf):
                name_, _, rest = leaf_text(node, labels).rpartition(" (")
                ax.text(x, -d, f"{name_}\n({rest}", ha="center", va="center", fontsize=7,
                        bbox=dict(boxstyle="round", fc="#e9f6e9", ec="#363"))
                continue
            le, gt = encoder.split_text(node.column, node.threshold)
            column = encoder.columns[node.column]
            for child, cond in ((node.left, le), (node.right, gt)):
                cx, cy = xy[id(child)]
                ax.annotate("", xy=(cx, cy + 0.22), xytext=(x, -d - 0.22),
                            arrowprops=dict(arrowstyle="->", lw=1.0, color="#444"))
                branch = cond[len(column):].strip() if cond.startswith(column) else cond
                ax.text((x + cx) / 2, (-d + cy) / 2, branch, ha="center", va="center", fontsize=7,
                        bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none"))
            ax.text(x, -d, column, ha="center", va="center", fontsize=8, family="monospace",
                    bbox=dict(boxstyle="square", fc="#eef3ff", ec="#335"))
        ax.set_xlim(-0.7, n - 0.3)
        ax.set_ylim(-depth - 0.5, 0.5)
    fig.suptitle(title)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def _place(node: Any, depth: int, next_x: list[float], out: list[tuple[Any, float, int]]) -> float:
    """Leaves left to right one unit apart, each test above the middle of its children."""
    from cbl.learn.tree_view import ViewLeaf

    if isinstance(node, ViewLeaf):
        x = next_x[0]
        next_x[0] += 1.0
    else:
        x = (_place(node.left, depth + 1, next_x, out) + _place(node.right, depth + 1, next_x, out)) / 2
    out.append((node, x, depth))
    return x


def _leaves(node: Any) -> int:
    """Cells of a view (0: no tree)."""
    from cbl.learn.tree_view import ViewSplit

    if node is None:
        return 0
    return _leaves(node.left) + _leaves(node.right) if isinstance(node, ViewSplit) else 1


def _depth(node: Any) -> int:
    from cbl.learn.tree_view import ViewSplit

    return 1 + max(_depth(node.left), _depth(node.right)) if isinstance(node, ViewSplit) else 0


def _plot_text(text: str, path: Path, title: str) -> None:
    """Indented text in a figure."""
    plt = _plt()
    lines = text.splitlines() or ["(empty)"]
    fig, ax = plt.subplots(figsize=(max(6, 0.11 * max(len(s) for s in lines)), 0.3 * len(lines) + 1),
                           dpi=120)
    ax.axis("off")
    ax.set_title(title)
    ax.text(0, 1, "\n".join(lines), va="top", ha="left", family="monospace", fontsize=8,
            transform=ax.transAxes)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
