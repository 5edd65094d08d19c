"""A :class:`ProceduralPolicy` as JSON data, and back (validated, no sklearn, no pickle).

::

    {"kind": "procedural-tree", "features": [...], "columns": [...], "seed": N or null,
     "params": {...},
     "actions": {OBJECTIVE: {"slots": [{"key": "reach.effector", "candidates": [...]}, ...],
                       "bindings": [["x_sat", "arm_left"], ...], "labels": [...],
                       "data": {"binding": [i, ...], "success": [true, ...], "x": [[...], ...]},
                       "tree": TREE or null, "fitted": N}}}

``OBJECTIVE`` is a primitive abstract action as written (``reach(x, arm)``): psi is learned per
objective (composites rank by their objectives', see :mod:`cbl.learn.procedural`); a policy
saved before version 2 of the policy format held a model per composite action and is refused
with a reason. ``x`` rows hold ``null`` for an unknown (NaN) feature; ``TREE`` is
:mod:`cbl.learn.tree_json`'s, fitted on the first ``fitted`` outcomes (its classes: ``k`` where
binding k worked, ``-(k + 1)`` where it failed; a policy saved when trees were fitted on the
successes alone has classes ``k`` only, and loads as it is).
The per-cell outcome counts are not stored: loading recounts them from the data and the tree.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from cbl.errors import CblError
from cbl.learn import jsoncheck as jc
from cbl.learn.bindings import ActionChoices, OpenSlot
from cbl.learn.tree_json import compile_tree
from cbl.robot import Robot

if TYPE_CHECKING:
    from cbl.learn.procedural import ActionModel, ProceduralPolicy

KIND = "procedural-tree"


def policy_to_json(p: ProceduralPolicy) -> dict[str, Any]:
    return {
        "kind": KIND,
        "features": list(p.features),
        "columns": list(p.encoder.columns),
        "seed": p.seed,
        "params": dict(p.params),
        "actions": {k: _model_to_json(m) for k, m in p.models.items()},
    }


def _model_to_json(m: ActionModel) -> dict[str, Any]:
    c = m.choices
    return {
        "slots": [{"key": s.key, "candidates": list(s.candidates)} for s in c.slots],
        "bindings": [list(v) for v in c.values],
        "labels": list(c.labels),
        "data": {"binding": list(m.binding), "success": list(m.success),
                 "x": [jc.nan_to_null(x) for x in m.x]},
        "tree": m.tree,
        "fitted": m.fitted,
    }


def validate_procedural(d: Any, where: str = "procedural") -> dict[str, Any]:
    """Check a saved procedural policy without its robot: its kind, parameters, bindings,
    outcomes and trees. Returns the parsed parts (``models``: action key -> ActionModel)."""
    from cbl.learn.procedural import check_tree_params

    d = jc.obj(d, where)
    if jc.key(d, "kind", where) != KIND:
        raise jc.fail(f"{where}.kind", f"must be '{KIND}'")
    features = tuple(jc.strings(jc.key(d, "features", where), f"{where}.features"))
    columns = tuple(jc.strings(jc.key(d, "columns", where), f"{where}.columns"))
    try:
        params = check_tree_params(jc.obj(jc.key(d, "params", where), f"{where}.params"))
    except CblError as e:
        raise jc.fail(f"{where}.params", e.message) from None
    seed = jc.key(d, "seed", where)
    seed = None if seed is None else jc.integer(seed, f"{where}.seed", 0)
    actions = jc.obj(jc.key(d, "actions", where), f"{where}.actions")
    for k in actions:
        if "<|" in k:
            raise jc.fail(f"{where}.actions.{k}", "a model per composite action is from CBL's "
                          "policy format 1; psi is learned per objective since format 2: "
                          "learn it again (a run: in a new --out folder)")
    models = {k: _model_from_json(a, len(columns), f"{where}.actions.{k}")
              for k, a in actions.items()}
    return {"features": features, "columns": columns, "params": params, "seed": seed,
            "models": models}


def policy_from_json(cls: type[ProceduralPolicy], d: Any, robot: Robot,
                     rng: np.random.Generator, where: str) -> ProceduralPolicy:
    v = validate_procedural(d, where)
    try:
        p = cls(v["features"], robot, rng, **v["params"])
    except CblError as e:  # a feature this robot does not have: the file is at fault
        raise jc.fail(f"{where}.features", e.message) from None
    if v["columns"] != p.encoder.columns:
        raise jc.fail(f"{where}.columns", f"do not match robot '{robot.name}''s features "
                      f"({', '.join(p.encoder.columns)})")
    resources = {*robot.sensors, *robot.effectors}
    for key, m in v["models"].items():
        for i, slot in enumerate(m.choices.slots):
            strange = [r for r in slot.candidates if r not in resources]
            if strange:
                raise jc.fail(f"{where}.actions.{key}.slots[{i}].candidates",
                              f"{', '.join(strange)}: not a resource of robot '{robot.name}' "
                              "(the policy was learned on another robot?)")
    p.seed = v["seed"]
    p.models = v["models"]
    return p


def _model_from_json(a: Any, n_cols: int, where: str) -> ActionModel:
    from cbl.learn.procedural import ActionModel

    a = jc.obj(a, where)
    c = _choices(a, where)
    n = len(c)
    data = jc.obj(jc.key(a, "data", where), f"{where}.data")
    w = f"{where}.data"
    binding = [jc.integer(b, f"{w}.binding[{i}]", 0, n - 1)
               for i, b in enumerate(jc.lst(jc.key(data, "binding", w), f"{w}.binding"))]
    m = len(binding)
    success = [jc.boolean(s, f"{w}.success[{i}]")
               for i, s in enumerate(jc.lst(jc.key(data, "success", w), f"{w}.success", m))]
    x = [np.array(jc.numbers(r, f"{w}.x[{i}]", n_cols, nullable=True))
         for i, r in enumerate(jc.lst(jc.key(data, "x", w), f"{w}.x", m))]
    fitted = jc.integer(jc.key(a, "fitted", where), f"{where}.fitted", 0, len(success))
    tree = jc.key(a, "tree", where)
    if (tree is None) != (fitted == 0):
        raise jc.fail(f"{where}.tree", "a tree exists exactly when it was fitted on some outcome")
    if tree is not None:
        ct = compile_tree(tree, f"{where}.tree")
        if len(ct.columns) != n_cols or not all(
                isinstance(v, int) and not isinstance(v, bool) and -n <= v < n for v in ct.classes):
            raise jc.fail(f"{where}.tree", "must classify the policy's columns into outcomes of "
                          f"its bindings (k: binding k worked, -(k + 1): it failed; k in 0..{n - 1})")
    return ActionModel(c, x, binding, success, tree, fitted)


def _choices(a: dict[str, Any], where: str) -> ActionChoices:
    slots = []
    for i, s in enumerate(jc.lst(jc.key(a, "slots", where), f"{where}.slots")):
        w = f"{where}.slots[{i}]"
        s = jc.obj(s, w)
        slots.append(OpenSlot(jc.string(jc.key(s, "key", w), f"{w}.key"),
                              tuple(jc.strings(jc.key(s, "candidates", w), f"{w}.candidates"))))
    values = []
    for i, v in enumerate(jc.lst(jc.key(a, "bindings", where), f"{where}.bindings")):
        v = tuple(jc.strings(v, f"{where}.bindings[{i}]", len(slots)))
        if any(r not in s.candidates for r, s in zip(v, slots)):
            raise jc.fail(f"{where}.bindings[{i}]", "binds a slot to a resource it cannot take")
        values.append(v)
    if len(set(values)) != len(values):
        raise jc.fail(f"{where}.bindings", "a binding appears twice")
    labels = jc.strings(jc.key(a, "labels", where), f"{where}.labels", len(values))
    return ActionChoices(tuple(slots), tuple(values), tuple(labels))
