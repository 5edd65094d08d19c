"""The procedural policy psi(a, f) = argmax_omega Pr(p = 1 | c_omega, a, f) (paper Eq. 10).

psi is learned per *objective*: per primitive abstract action such as ``reach(x, arm)``, over
its compatible bindings omega (:mod:`cbl.learn.bindings`) and the context columns f
(:mod:`cbl.learn.features`). The paper's Fig. 8 is one such tree, "for choosing which arm to
reach with", whichever composite the reach runs in. For each objective:

- a decision tree (scikit-learn, ``criterion="entropy"`` as the paper's C4.5) is fitted to
  every outcome, context -> what happened: class ``k`` where binding k made the declared
  transition, ``-(k + 1)`` where it did not. Its cells are where the outcomes differ, the
  paper's Fig. 8 (``volume > 0.004: arm_both``). A tree of the successes alone has no cell
  where a binding fails unless another one has succeeded there often enough to make its own:
  the right arm failing again and again on the large ball shared the cell of the small ball
  on the right, where it succeeds, and stayed first there;
- within the cell of context f, every recorded outcome of omega (successes and failures) is
  counted, and Pr(success | omega, f) is Laplace's (s + 1) / (s + f + 2), 1/2 untried
  (:mod:`cbl.learn.success`). Failures also teach through cycle-through: a context where one
  hand fails has the other options tried in the same episode, so the binding that works there
  is recorded, in the context of the choice.

A composite (``touch(f, hand) <| reach(x, arm)``) is the paper's multi-objective case: "the
set of procedural parameterizations that preserve the transitions of all objectives". Its
bindings are ranked by the product of its objectives' estimates, and its outcome is recorded
for each objective with that objective's part of the binding. So a right arm that failed
inside ``touch <| reach`` counts against the right arm for ``reach <| touch`` and ``reach``
too, in the same episode already.

``rank`` orders the bindings by that estimate, ties in a seeded random order: before any data
the order is random; after a failure the bindings not yet tried there come next. That is the
paper's "cycle-through": the interpreter tries the next binding in rank order when one does not
make the declared transition, and records every outcome.

``ccp_alpha`` (a program's ``procedural tree(..., ccp_alpha = A)``) prunes the fitted tree by
minimal cost-complexity, as C4.5 prunes its trees: outcomes that the predicates misjudge (a
hand that worked recorded as failed) otherwise grow cells of their own, and a REACHTOUCH tree
learned in MuJoCo had ~50 cells where Fig. 8 has 5.

``record`` counts an outcome at once (one walk down each tree); the trees themselves refit only
on ``fit()`` (call it once per episode), and only when new outcomes arrived. sklearn is imported
only there: a policy loaded from JSON ranks and describes itself with :mod:`cbl.learn.tree_json`.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any, Collection, Mapping, Sequence

import numpy as np

from cbl.errors import CblDataError, CblRuntimeError, CblTypeError, did_you_mean
from cbl.lang.checked import ControllerAction
from cbl.learn.bindings import ActionChoices, ActionLike, Binding
from cbl.learn.features import Context, FeatureEncoder
from cbl.learn.success import laplace
from cbl.learn.tree_json import CompiledTree, compile_tree, export_tree
from cbl.learn.tree_view import ViewLeaf, ViewNode, policy_view, render
from cbl.robot import Robot
from cbl.runtime.binding import mounts_agree

# the tree parameters a program may set: name -> (type, lowest value)
TREE_PARAMS: dict[str, tuple[type, float]] = {
    "max_depth": (int, 1),
    "min_samples_leaf": (int, 1),
    "min_samples_split": (int, 2),
    "max_leaf_nodes": (int, 2),
    "min_impurity_decrease": (float, 0.0),
    "ccp_alpha": (float, 0.0),  # minimal cost-complexity pruning, as C4.5 prunes (0: none)
}


@dataclass
class ActionModel:
    """The outcomes, the tree and the per-cell outcome counts of one objective."""

    choices: ActionChoices
    x: list[np.ndarray] = field(default_factory=list)
    binding: list[int] = field(default_factory=list)
    success: list[bool] = field(default_factory=list)
    tree: dict[str, Any] | None = None  # JSON, as saved
    fitted: int = 0  # how many outcomes (the first ones recorded) the tree was fitted on
    compiled: CompiledTree | None = field(default=None, init=False)
    counts: np.ndarray = field(default_factory=lambda: np.zeros(0), init=False)

    def __post_init__(self) -> None:
        self.set_tree(self.tree, self.fitted)

    def set_tree(self, tree: dict[str, Any] | None, fitted: int) -> None:
        """Install a tree and count every outcome in its cells: counts[leaf, binding] =
        (successes, failures)."""
        self.tree, self.fitted = tree, fitted
        self.compiled = None if tree is None else compile_tree(tree)
        nodes = 1 if self.compiled is None else len(self.compiled.left)
        self.counts = np.zeros((nodes, len(self.choices), 2))
        if self.x:
            leaves = self.leaves(np.array(self.x))
            ok = np.array(self.success, dtype=bool)
            np.add.at(self.counts, (leaves, np.array(self.binding), (~ok).astype(int)), 1.0)

    def leaves(self, X: np.ndarray) -> np.ndarray:
        if self.compiled is None:
            return np.zeros(len(X), dtype=np.intp)
        return self.compiled.leaves(X)

    @property
    def pending(self) -> int:
        return len(self.success) - self.fitted

    def add(self, x: np.ndarray, i: int, success: bool) -> None:
        """One outcome of binding ``i`` in encoded context ``x``."""
        self.x.append(x)
        self.binding.append(i)
        self.success.append(bool(success))
        self.counts[int(self.leaves(x[None, :])[0]), i, 0 if success else 1] += 1.0


@dataclass(frozen=True)
class Composite:
    """An action of several objectives: its bindings, and for each objective with open slots
    its key and, per binding of the composite, the index of that objective's part."""

    choices: ActionChoices
    parts: tuple[tuple[str, tuple[int, ...]], ...]


class ProceduralPolicy:
    """psi(a, f) for every registered action, learned from recorded outcomes."""

    def __init__(self, features: tuple[str, ...], robot: Robot, rng: np.random.Generator,
                 **tree_params: Any):
        if not features:
            raise CblTypeError("a procedural tree needs at least one context feature")
        self.encoder = FeatureEncoder.for_robot(robot, tuple(features))
        self.robot = robot
        self.rng = rng
        self.params = check_tree_params(tree_params)
        self.seed: int | None = None  # the trees' random_state, drawn at the first fit
        self.models: dict[str, ActionModel] = {}  # objective (primitive text) -> its model
        self.composites: dict[str, Composite] = {}  # composite action key -> its objectives
        self._assembled: dict[str, Composite] = {}  # composites of a loaded policy's objectives

    @property
    def features(self) -> tuple[str, ...]:
        return self.encoder.names

    def choices(self, action_key: str, action: ActionLike) -> list[Binding]:
        """Register ``action`` under ``action_key`` (a composite: each of its objectives under
        the primitive's text); its compatible bindings, in a fixed order."""
        c = ActionChoices.of(action, self.robot)
        prims = tuple(action.primitives if isinstance(action, ControllerAction) else action)
        if len(prims) == 1:
            self._objective(action_key, c)
            return c.bindings()
        known = self.composites.get(action_key)
        if known is not None or action_key in self.models:
            if known is None or known.choices != c:
                raise CblDataError(f"the policy's bindings for '{action_key}' are not this "
                                   "action's (was it learned for another program?)")
            return c.bindings()
        parts = []
        bindings = c.bindings()
        for p in prims:
            pc = ActionChoices.of((p,), self.robot)
            if not pc.slots:
                continue  # a bound primitive: nothing to choose
            self._objective(p.text, pc)
            parts.append((p.text, tuple(pc.index({s.key: b[s.key] for s in pc.slots})
                                        for b in bindings)))
        self.composites[action_key] = Composite(c, tuple(parts))
        return bindings

    def _objective(self, key: str, c: ActionChoices) -> None:
        m = self.models.get(key)
        if m is None:
            self.models[key] = ActionModel(c)
        elif m.choices != c:
            raise CblDataError(f"the policy's bindings for '{key}' are not this action's "
                               "(was it learned for another program?)")

    def rank(self, action_key: str, context: Context,
             only: Collection[str] | None = None) -> list[Binding]:
        """The compatible bindings allowed by ``only``, best first (empty when ``only`` allows
        none)."""
        return [b for b, _ in self.scores(action_key, context, only)]

    def scores(self, action_key: str, context: Context,
               only: Collection[str] | None = None) -> list[tuple[Binding, float]]:
        """``rank`` with each binding's estimated Pr(success) (a composite's: the product of
        its objectives')."""
        comp = self._composite(action_key)
        choices = self._choices(action_key, comp)
        allowed = [i for i in range(len(choices)) if choices.allowed(i, only)]
        p = self._estimates(action_key, comp, context, allowed)
        tie = self.rng.permutation(len(allowed))
        order = sorted(range(len(allowed)), key=lambda k: (-p[k], tie[k]))
        return [(choices.binding(allowed[k]), float(p[k])) for k in order]

    def estimate(self, action_key: str, context: Context, binding: Mapping[str, str]) -> float:
        """Pr(success) of one binding in ``context``, as :meth:`scores` rates it (no random
        tie-break drawn)."""
        comp = self._composite(action_key)
        i = self._choices(action_key, comp).index(binding)
        return float(self._estimates(action_key, comp, context, [i])[0])

    def _choices(self, action_key: str, comp: Composite | None) -> ActionChoices:
        """The bindings of ``action_key``: its own, or those of ``comp``, its composite."""
        return self._model(action_key).choices if comp is None else comp.choices

    def _estimates(self, action_key: str, comp: Composite | None, context: Context,
                   allowed: list[int]) -> np.ndarray:
        """Pr(success) of the bindings ``allowed`` (indices into the action's choices): Laplace's
        estimate in the context's cell, for a composite (``comp``) the product of its
        objectives'."""
        x = self.encoder.encode(context)[None, :]
        if comp is None:
            m = self._model(action_key)
            c = m.counts[int(m.leaves(x)[0])]
            return laplace(c[allowed, 0], c[allowed, 1])
        p = np.ones(len(allowed))
        for key, idx in comp.parts:
            m = self.models[key]
            c = m.counts[int(m.leaves(x)[0])]
            ix = [idx[i] for i in allowed]
            p *= laplace(c[ix, 0], c[ix, 1])
        return p

    def psi(self, action_key: str, context: Context,
            only: Collection[str] | None = None) -> Binding | None:
        """The first choice of ``rank``, or None when ``only`` leaves none."""
        r = self.rank(action_key, context, only)
        return r[0] if r else None

    def record(self, action_key: str, context: Context, binding: Mapping[str, str],
               success: bool) -> None:
        """One outcome: whether ``binding`` made the declared transition in ``context`` (for a
        composite, one outcome of each objective's part of it)."""
        x = self.encoder.encode(context)
        comp = self._composite(action_key)
        if comp is None:
            m = self._model(action_key)
            m.add(x, m.choices.index(binding), success)
            return
        i = comp.choices.index(binding)
        for key, idx in comp.parts:
            self.models[key].add(x, idx[i], success)

    @property
    def pending(self) -> int:
        """Outcomes no tree has been fitted on yet."""
        return sum(m.pending for m in self.models.values())

    def fit(self) -> None:
        """Refit the tree of every action with new outcomes."""
        for m in self.models.values():
            if m.pending:
                m.set_tree(self._fit_tree(m), len(m.success))

    def _fit_tree(self, m: ActionModel) -> dict[str, Any]:
        from sklearn.tree import DecisionTreeClassifier  # only here: checking never pays for it

        if self.seed is None:  # drawn once, so every refit (also after loading) repeats
            self.seed = int(self.rng.integers(2**31 - 1))
        clf = DecisionTreeClassifier(criterion="entropy", random_state=self.seed, **self.params)
        clf.fit(np.array(m.x), outcome_classes(m.binding, m.success))
        return export_tree(clf, self.encoder.columns)

    def describe(self, action_key: str,
                 view: tuple[ViewNode | None, tuple[str, ...]] | None = None) -> str:
        """psi for this action as an indented tree (cells as of the last ``fit``); ``view``:
        :meth:`view`'s answer for it, where the caller has it already."""
        m = self._model(action_key)
        head = (f"{action_key}: {len(m.binding)} outcome(s), {sum(m.success)} success(es); "
                f"context {', '.join(self.encoder.columns)}")
        view, labels = view if view is not None else self.view(action_key)
        if view is None:
            return "\n".join([head, "  no tree fitted yet; in every context: " +
                              _leaf_summary(m, 0, labels)])
        return "\n".join([head, *render(view, self.encoder, labels, "  ")])

    def view(self, action_key: str) -> tuple[ViewNode | None, tuple[str, ...]]:
        """psi for this action as the tree a drawing shows (agreeing siblings merged; None
        before any tree is fitted), with the bindings' labels."""
        m = self._model(action_key)
        if m.compiled is None:
            return None, m.choices.labels
        return policy_view(m.compiled, lambda leaf: _label(m, leaf)), m.choices.labels

    def to_json(self) -> dict[str, Any]:
        """Every outcome and every fitted tree as plain JSON data."""
        from cbl.learn.procedural_json import policy_to_json

        return policy_to_json(self)

    @classmethod
    def from_json(cls, d: Any, robot: Robot, rng: np.random.Generator,
                  where: str = "procedural") -> ProceduralPolicy:
        """A policy saved by :meth:`to_json`; CblDataError naming the bad key otherwise."""
        from cbl.learn.procedural_json import policy_from_json

        return policy_from_json(cls, d, robot, rng, where)

    def _model(self, action_key: str) -> ActionModel:
        m = self.models.get(action_key)
        if m is None:
            hint = did_you_mean(action_key, list(self.models))
            raise CblRuntimeError(f"no procedural choices registered for '{action_key}' "
                                  f"(call choices() first){hint}")
        return m

    def _composite(self, action_key: str) -> Composite | None:
        """The registered composite ``action_key``; for a policy loaded from JSON (which holds
        its objectives only) a composite ``A <| B`` of learned objectives is put together from
        them: their bindings' product, mounted effectors with their mounts (cbl query)."""
        comp = self.composites.get(action_key) or self._assembled.get(action_key)
        if comp is not None or action_key in self.models:
            return comp
        keys = action_key.split(" <| ")
        if len(keys) < 2 or not all(k in self.models for k in keys):
            return None
        ms = [self.models[k].choices for k in keys]
        slots = tuple(s for c in ms for s in c.slots)
        rows, parts = [], []
        for combo in itertools.product(*(range(len(c)) for c in ms)):
            values = tuple(v for c, i in zip(ms, combo) for v in c.values[i])
            effectors = [(s.key, v) for s, v in zip(slots, values) if s.key.endswith(".effector")]
            if mounts_agree(tuple(effectors), self.robot):
                rows.append((values, " <| ".join(c.labels[i] for c, i in zip(ms, combo))))
                parts.append(combo)
        choices = ActionChoices(slots, tuple(v for v, _ in rows), tuple(lb for _, lb in rows))
        comp = Composite(choices, tuple((k, tuple(p[j] for p in parts)) for j, k in enumerate(keys)))
        self._assembled[action_key] = comp  # not a registration: choices() registers its own
        return comp


def outcome_classes(binding: Sequence[int], success: Sequence[bool]) -> np.ndarray:
    """The tree's classes: ``k`` for a success of binding k, ``-(k + 1)`` for a failure."""
    b = np.asarray(binding, dtype=int)
    return np.where(np.asarray(success, dtype=bool), b, -b - 1)


def _label(m: ActionModel, leaf: int) -> ViewLeaf:
    p = laplace(m.counts[leaf, :, 0], m.counts[leaf, :, 1])
    best = tuple(int(i) for i in np.flatnonzero(p == p.max()))
    return ViewLeaf(best, float(p.max()), float(p.max()), int(m.counts[leaf].sum()))


def _leaf_summary(m: ActionModel, leaf: int, labels: tuple[str, ...]) -> str:
    c = m.counts[leaf]
    tried = [f"{labels[i]}: {int(c[i, 0])} ok, {int(c[i, 1])} failed"
             for i in range(len(labels)) if c[i].any()]
    rest = len(labels) - len(tried)
    return "; ".join(tried + [f"{rest} binding(s) untried, in a seeded random order"] * bool(rest))


def check_tree_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """Validate ``procedural tree(...)`` parameters; ``features`` is not one of them."""
    out = {}
    for k, v in params.items():
        if k not in TREE_PARAMS:
            hint = did_you_mean(k, list(TREE_PARAMS))
            raise CblTypeError(f"unknown decision-tree parameter '{k}'{hint}")
        kind, low = TREE_PARAMS[k]
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and v >= low
        if kind is int:
            ok = ok and float(v).is_integer()
        if not ok:
            raise CblTypeError(f"decision-tree parameter {k} = {v!r} must be "
                               f"{'an integer' if kind is int else 'a number'} >= {low:g}")
        out[k] = int(v) if kind is int else float(v)
    return out
