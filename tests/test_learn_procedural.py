"""The procedural policy recovers the paper's handedness rules from Dexter's scenes."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter

import numpy as np
import pytest
from sklearn.tree import DecisionTreeClassifier

from cbl.errors import CblDataError, CblResourceError, CblRuntimeError, CblTypeError
from cbl.lang.checked import ControllerAction, PrimitiveDef, Slot
from cbl.learn.procedural import ProceduralPolicy
from cbl.learn.synthetic import paper_binding_ok, paper_effector, scene_context, train_by_cycling
from cbl.learn.tree_json import predict_json
from cbl.robot import robot_by_name

DEXTER = robot_by_name("dexter")
REACH = ControllerAction((PrimitiveDef("reach", Slot("x", "type", "x", ("x_sat",)),
                                       Slot("arm", "class", "theta", DEXTER.classes["arm"])),))
TOUCH = PrimitiveDef("touch", Slot("f", "type", "f", DEXTER.sensors_of("f")),
                     Slot("hand", "class", "theta", DEXTER.classes["hand"]))
TOUCH_REACH = ControllerAction((TOUCH, REACH.primitives[0]))
FEATURES = ("position", "velocity", "volume")
SCENES = tuple(DEXTER.scenes)


def reach_ok(c, b) -> bool:
    return b["reach.effector"] == paper_effector(c)


def policy(seed: int = 0, **params) -> ProceduralPolicy:
    p = ProceduralPolicy(FEATURES, DEXTER, np.random.default_rng(seed), **params)
    p.choices(REACH.text, REACH)
    p.choices(TOUCH_REACH.text, TOUCH_REACH)
    return p


def train(p: ProceduralPolicy, action: ControllerAction, ok, episodes: int, seed: int) -> list[int]:
    """Cycle-through episodes; the number of tries per episode."""
    return train_by_cycling(p, action.text, DEXTER, episodes, np.random.default_rng(seed), ok)


def held_out(n: int, seed: int):
    rng = np.random.default_rng(seed)
    return [scene_context(DEXTER, SCENES[i % len(SCENES)], rng) for i in range(n)]


@pytest.fixture(scope="module")
def trained() -> ProceduralPolicy:
    p = policy(1)
    train(p, REACH, reach_ok, 150, seed=2)
    train(p, TOUCH_REACH, paper_binding_ok, 150, seed=3)
    return p


def test_tree_recovers_the_papers_rules(trained):
    contexts = held_out(700, seed=99)
    right = [reach_ok(c, trained.psi(REACH.text, c)) for c in contexts]
    assert np.mean(right) >= 0.95
    for scene in range(len(SCENES)):
        assert np.mean(right[scene::len(SCENES)]) >= 0.85, SCENES[scene]
    lines = trained.describe(REACH.text).splitlines()
    # as Fig. 8: the first decision sets the large object (volume, or its lower centre) apart
    assert [l for l in lines[1:] if "arm_both" in l and not l.startswith("   ")]
    assert any("velocity_y" in l for l in lines)


def test_pruning_keeps_the_rule_and_drops_the_cells_of_stray_outcomes():
    """One outcome in ten is recorded wrong (a hand that worked judged failed, or the reverse,
    as in MuJoCo). Unpruned, the tree grows cells around those outcomes; with ``ccp_alpha``
    it is Fig. 8's size again (both for the large ball, the side of motion, else the side of
    the object) and ranks better on contexts it has not seen."""
    leaves, right = {}, {}
    for alpha in (0.0, 0.05):
        p = policy(0, min_samples_leaf=4, ccp_alpha=alpha)
        flip = np.random.default_rng(100)
        train(p, REACH, lambda c, b: reach_ok(c, b) != (flip.random() < 0.1), 200, seed=0)
        leaves[alpha] = sum(1 for k in p.models[REACH.text].tree["left"] if k == -1)
        right[alpha] = np.mean([reach_ok(c, p.psi(REACH.text, c)) for c in held_out(700, seed=99)])
    assert leaves[0.05] <= 8 < 3 * leaves[0.05] <= leaves[0.0], leaves
    assert right[0.05] >= 0.98 and right[0.05] > right[0.0], right
    saved = ProceduralPolicy.from_json(json.loads(json.dumps(p.to_json())), DEXTER,
                                       np.random.default_rng(0))
    assert saved.params["ccp_alpha"] == 0.05 and saved.models[REACH.text].tree == p.models[REACH.text].tree


def test_rank_puts_the_right_binding_of_a_composite_first(trained):
    contexts = held_out(350, seed=98)
    assert np.mean([paper_binding_ok(c, trained.rank(TOUCH_REACH.text, c)[0]) for c in contexts]) >= 0.95
    ranked = trained.rank(TOUCH_REACH.text, contexts[0])
    assert len(ranked) == 3 and len({json.dumps(b, sort_keys=True) for b in ranked}) == 3


def test_cycle_through_gets_cheaper():
    p = policy(4)
    tries = train(p, REACH, reach_ok, 120, seed=5)
    assert np.mean(tries[:20]) > np.mean(tries[-40:]) and np.mean(tries[-40:]) < 1.15


def test_json_tree_predicts_as_the_fitted_tree(trained):
    d = json.loads(json.dumps(trained.to_json(), allow_nan=False))
    a = d["actions"][REACH.text]
    X = np.array(a["data"]["x"], dtype=float)
    b = np.array(a["data"]["binding"])  # every outcome: k worked, -(k + 1) failed
    y = np.where(np.array(a["data"]["success"], dtype=bool), b, -b - 1)
    clf = DecisionTreeClassifier(criterion="entropy", random_state=d["seed"]).fit(X, y)
    P = np.random.default_rng(0).uniform([0.2, -0.6, 0.7, -0.3, -0.3, -0.1, 0.0],
                                         [0.7, 0.6, 0.9, 0.3, 0.3, 0.1, 0.02], size=(2000, 7))
    assert np.array_equal(predict_json(a["tree"], P), clf.predict_proba(P))


def test_round_trip_ranks_identically(trained):
    d = json.loads(json.dumps(trained.to_json(), allow_nan=False))
    back = ProceduralPolicy.from_json(d, DEXTER, np.random.default_rng(7))
    trained.rng = np.random.default_rng(7)
    for c in held_out(50, seed=97):
        for key in (REACH.text, TOUCH_REACH.text):
            assert back.scores(key, c) == trained.scores(key, c)
    assert back.describe(REACH.text) == trained.describe(REACH.text)
    assert back.to_json() == d
    assert back.choices(REACH.text, REACH) == trained.choices(REACH.text, REACH)


def test_a_loaded_policy_needs_no_sklearn(trained, tmp_path):
    f = tmp_path / "p.json"
    f.write_text(json.dumps(trained.to_json()))
    code = f"""
import sys, json
sys.modules["sklearn"] = None  # any import of sklearn now fails
import numpy as np
from cbl.robot import robot_by_name
from cbl.learn.procedural import ProceduralPolicy
p = ProceduralPolicy.from_json(json.load(open({str(f)!r})), robot_by_name("dexter"), np.random.default_rng(0))
key = {REACH.text!r}
c = dict(position=np.array([0.5, 0.3, 0.8]), velocity=np.zeros(3), volume=np.array([1e-4]))
print(p.rank(key, c)[0]["reach.effector"]); print(p.describe(key).splitlines()[1])
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines()[0] == "arm_right"


def test_only_is_respected(trained):
    for c in held_out(30, seed=96):
        assert [b["reach.effector"] for b in trained.rank(REACH.text, c, {"arm_right"})] == ["arm_right"]
        assert len(trained.rank(REACH.text, c, {"arm_left", "arm_both"})) == 2
        assert trained.rank(TOUCH_REACH.text, c, {"arm_left", "hand_left"}) == [
            {"touch.sensor": "f_hand_left", "touch.effector": "hand_left",
             "reach.sensor": "x_sat", "reach.effector": "arm_left"}]
    assert trained.psi(REACH.text, held_out(1, 0)[0], {"head"}) is not None  # head names no slot here


def test_choices_keep_couplings():
    p = policy()
    bs = p.choices(TOUCH_REACH.text, TOUCH_REACH)
    assert len(bs) == 3
    assert all(DEXTER.sensors[b["touch.sensor"]].coupled == b["touch.effector"] for b in bs)


def test_before_data_the_order_is_seeded_and_random():
    c = held_out(1, seed=1)[0]
    a, b = policy(3), policy(3)
    assert [a.rank(REACH.text, c) for _ in range(5)] == [b.rank(REACH.text, c) for _ in range(5)]
    p = policy(8)
    first = Counter(p.rank(REACH.text, c)[0]["reach.effector"] for _ in range(3000))
    assert set(first) == {"arm_left", "arm_right", "arm_both"}
    assert all(abs(n / 3000 - 1 / 3) < 0.04 for n in first.values())


def test_a_failure_moves_a_binding_behind_the_untried_ones():
    p = policy(2)
    c = held_out(1, seed=2)[0]
    b = {"reach.sensor": "x_sat", "reach.effector": "arm_right"}
    p.record(REACH.text, c, b, False)
    for _ in range(20):
        ranked = p.scores(REACH.text, c)
        assert ranked[-1] == (b, pytest.approx(1 / 3))
        assert [s for _, s in ranked[:2]] == [0.5, 0.5]
    assert p.pending == 1  # the failure waits for the next fit
    p.fit()
    assert p.pending == 0 and p.models[REACH.text].tree["classes"] == [-2]  # arm_right failed
    assert p.scores(REACH.text, c)[-1] == (b, pytest.approx(1 / 3))
    p.record(REACH.text, c, {"reach.sensor": "x_sat", "reach.effector": "arm_both"}, True)
    assert p.pending == 1 and p.rank(REACH.text, c)[0]["reach.effector"] == "arm_both"



def test_estimate_is_the_score_rank_gives_and_draws_no_tie_break(trained):
    """``estimate`` rates one binding as ``scores`` does (a composite by the product of its
    objectives'), without drawing from the policy's random generator: asking it changes no
    later ranking."""
    from cbl.learn.binder import ProceduralBinder, to_pairs

    for c in held_out(40, seed=5):
        for key in (REACH.text, TOUCH_REACH.text):
            for b, score in trained.scores(key, c):
                assert trained.estimate(key, c, b) == pytest.approx(score)
    a, b = policy(4), policy(4)
    c = held_out(1, seed=4)[0]
    a.estimate(REACH.text, c, {"reach.sensor": "x_sat", "reach.effector": "arm_left"})
    assert [a.rank(REACH.text, c) for _ in range(5)] == [b.rank(REACH.text, c) for _ in range(5)]
    binder = ProceduralBinder(trained)
    large = next(x for x in held_out(40, seed=6) if x["volume"] > 0.004)
    both, left = (to_pairs(REACH, {"reach.sensor": "x_sat", "reach.effector": e})
                  for e in ("arm_both", "arm_left"))
    assert binder.prefers(REACH, large, both, left) and not binder.prefers(REACH, large, left, both)
    assert not binder.prefers(REACH, large, both, both)  # strictly better only

def test_a_binding_that_fails_in_one_context_gets_a_cell_of_its_own():
    """The right arm works on the small ball on the right and fails on the large ball again and
    again, where nothing else has been tried yet: the failures alone part the large ball from
    the small one, so the right arm drops behind the untried arms there and stays first on the
    right. (A tree of the successes alone has one class here, one cell, and the right arm's
    30 successes kept it first for the large ball too.)"""
    p = policy(3, min_samples_leaf=4)
    rng = np.random.default_rng(4)
    right = {"reach.sensor": "x_sat", "reach.effector": "arm_right"}
    for _ in range(30):
        p.record(REACH.text, scene_context(DEXTER, "small_right", rng), right, True)
    for _ in range(6):
        p.record(REACH.text, scene_context(DEXTER, "large_center", rng), right, False)
    p.fit()
    large = [scene_context(DEXTER, "large_center", rng) for _ in range(20)]
    small = [scene_context(DEXTER, "small_right", rng) for _ in range(20)]
    assert all(p.rank(REACH.text, c)[0] != right for c in large)
    assert all(p.rank(REACH.text, c)[0] == right for c in small)


def test_fit_refits_only_with_new_outcomes(trained):
    p = policy(5)
    train(p, REACH, reach_ok, 10, seed=6)
    tree = p.models[REACH.text].tree
    p.fit()
    assert p.models[REACH.text].tree is tree
    c = held_out(1, seed=3)[0]
    p.record(REACH.text, c, p.rank(REACH.text, c)[-1], False)
    p.fit()
    assert p.models[REACH.text].tree is not tree and p.pending == 0


def test_what_cycle_through_finds_gets_its_own_cell():
    """Large balls: the one-hand reaches failed and the two-handed one, tried next in the same
    episode, worked: the tree cuts that context off, so the two-handed reach ranks first there
    (and the left one stays first on a small ball on the left)."""
    p = policy(4)
    small = {"position": [0.5, -0.3, 0.8], "velocity": [0, 0, 0], "volume": [1.5e-4]}
    large = {"position": [0.5, 0.0, 0.8], "velocity": [0, 0, 0], "volume": [1.0e-2]}
    left = {"reach.sensor": "x_sat", "reach.effector": "arm_left"}
    right = {"reach.sensor": "x_sat", "reach.effector": "arm_right"}
    both = {"reach.sensor": "x_sat", "reach.effector": "arm_both"}
    for _ in range(5):
        p.record(REACH.text, small, left, True)
        p.record(REACH.text, large, left, False)
        p.record(REACH.text, large, right, False)
        p.record(REACH.text, large, both, True)
    p.fit()
    assert p.rank(REACH.text, large)[0]["reach.effector"] == "arm_both"
    assert p.rank(REACH.text, small)[0]["reach.effector"] == "arm_left"


def test_reproducible_with_a_seed():
    a, b = policy(9), policy(9)
    assert train(a, REACH, reach_ok, 40, seed=1) == train(b, REACH, reach_ok, 40, seed=1)
    assert a.to_json() == b.to_json()


def test_tree_parameters():
    p = policy(0, max_depth=1)
    train(p, REACH, reach_ok, 40, seed=1)
    assert len(p.models[REACH.text].tree["left"]) == 3
    with pytest.raises(CblTypeError, match="did you mean max_depth"):
        ProceduralPolicy(FEATURES, DEXTER, np.random.default_rng(0), max_dept=3)
    with pytest.raises(CblTypeError, match="an integer >= 1"):
        ProceduralPolicy(FEATURES, DEXTER, np.random.default_rng(0), min_samples_leaf=0.5)
    with pytest.raises(CblTypeError, match="at least one context feature"):
        ProceduralPolicy((), DEXTER, np.random.default_rng(0))
    with pytest.raises(CblResourceError, match="unknown context feature 'colour'"):
        ProceduralPolicy(("colour",), DEXTER, np.random.default_rng(0))


def test_unknown_features_in_a_context_are_learned_around():
    p = policy(6)
    rng = np.random.default_rng(0)
    for i in range(60):
        c = scene_context(DEXTER, SCENES[i % len(SCENES)], rng)
        if i % 3 == 0:
            c["velocity"] = None
        for b in p.rank(REACH.text, c):
            p.record(REACH.text, c, b, reach_ok(c, b))
            if reach_ok(c, b):
                break
        p.fit()
    d = json.loads(json.dumps(p.to_json(), allow_nan=False))
    assert None in d["actions"][REACH.text]["data"]["x"][0]
    back = ProceduralPolicy.from_json(d, DEXTER, np.random.default_rng(0))
    c = {**held_out(1, seed=5)[0], "velocity": None}
    assert len(back.scores(REACH.text, c)) == 3
    assert back.models[REACH.text].counts.sum() == len(p.models[REACH.text].success)


def test_misuse_is_a_clear_error():
    p = policy()
    c = held_out(1, seed=4)[0]
    with pytest.raises(CblRuntimeError, match="call choices"):
        p.rank("reach(x, head)", c)
    with pytest.raises(CblRuntimeError, match="not a compatible binding"):
        p.record(REACH.text, c, {"reach.sensor": "x_sat", "reach.effector": "head"}, True)
    with pytest.raises(CblDataError, match="not this action's"):
        p.choices(REACH.text, TOUCH_REACH)
    with pytest.raises(CblRuntimeError, match="no feature 'volume'"):
        p.rank(REACH.text, {"position": np.zeros(3), "velocity": np.zeros(3)})


def test_a_composite_teaches_its_objectives():
    """psi is learned per objective (paper Eq. 10): the left arm and hand failing inside
    ``touch <| reach`` put the left arm last for ``reach <| touch`` and for ``reach`` alone, in
    the same episode (before any refit); the saved policy holds the two objectives only."""
    reach_touch = ControllerAction((REACH.primitives[0], TOUCH))
    p = policy(5)
    p.choices(reach_touch.text, reach_touch)
    c = held_out(1, seed=6)[0]
    left = {"touch.sensor": "f_hand_left", "touch.effector": "hand_left",
            "reach.sensor": "x_sat", "reach.effector": "arm_left"}
    p.record(TOUCH_REACH.text, c, left, False)
    assert sorted(p.models) == ["reach(x, arm)", "touch(f, hand)"]
    assert p.rank(reach_touch.text, c)[-1] == left
    assert p.rank(REACH.text, c)[-1] == {"reach.sensor": "x_sat", "reach.effector": "arm_left"}
    scores = dict((b["reach.effector"], s) for b, s in p.scores(reach_touch.text, c))
    assert scores == {"arm_left": pytest.approx(1 / 3 * 1 / 3), "arm_right": 0.25,
                      "arm_both": 0.25}  # the product of the objectives' Laplace estimates
    assert sorted(p.to_json()["actions"]) == ["reach(x, arm)", "touch(f, hand)"]


def test_a_loaded_policy_ranks_a_composite_of_its_objectives(trained):
    back = ProceduralPolicy.from_json(json.loads(json.dumps(trained.to_json())), DEXTER,
                                      np.random.default_rng(0))
    c = held_out(7, seed=8)
    for ctx in c:  # not registered after loading: put together from the objectives (cbl query)
        got = {tuple(sorted(b.items())): s for b, s in back.scores(TOUCH_REACH.text, ctx)}
        want = {tuple(sorted(b.items())): s for b, s in trained.scores(TOUCH_REACH.text, ctx)}
        assert got == want  # the same three bindings (a hand goes with its arm), the same odds
    back.choices(TOUCH_REACH.text, TOUCH_REACH)  # a run registers it later: no conflict
    assert back.rank(TOUCH_REACH.text, c[0])[0] == trained.rank(TOUCH_REACH.text, c[0])[0]


def test_a_policy_of_format_1_is_refused_with_its_reason(trained):
    d = json.loads(json.dumps(trained.to_json()))
    d["actions"][TOUCH_REACH.text] = d["actions"][REACH.text]
    with pytest.raises(CblDataError, match="per objective since format 2"):
        ProceduralPolicy.from_json(d, DEXTER, np.random.default_rng(0))


def forgeries():
    k = REACH.text
    return [
        (lambda d: d.update(kind="tree"), "procedural.kind"),
        (lambda d: d.update(features=["colour"]), "unknown context feature 'colour'"),
        (lambda d: d["columns"].reverse(), "procedural.columns: do not match"),
        (lambda d: d["params"].update(max_depth=0), "procedural.params"),
        (lambda d: d["actions"][k]["data"]["binding"].__setitem__(0, 7), "binding[0]"),
        (lambda d: d["actions"][k]["data"]["x"][0].pop(), "x[0]: must have 7 items"),
        (lambda d: d["actions"][k]["data"]["success"].pop(), "success: must have"),
        (lambda d: d["actions"][k].update(fitted=10_000), "fitted"),
        (lambda d: d["actions"][k].update(tree=None), "a tree exists exactly when"),
        (lambda d: d["actions"][k]["tree"]["classes"].__setitem__(-1, 99), "into outcomes of its bindings"),
        (lambda d: d["actions"][k]["tree"]["columns"].pop(), "columns"),
        (lambda d: d["actions"][k]["bindings"][0].__setitem__(1, "head"), "cannot take"),
        (lambda d: d["actions"][k]["bindings"].append(["x_sat", "arm_left"]), "appears twice"),
        (lambda d: d["actions"][k]["labels"].pop(), "labels: must have 3"),
        (lambda d: d["actions"][k]["tree"]["left"].__setitem__(0, 0), "children"),
    ]


@pytest.mark.parametrize("forge, words", forgeries())
def test_forged_policies_are_rejected(trained, forge, words):
    d = json.loads(json.dumps(trained.to_json()))
    forge(d)
    with pytest.raises(CblDataError) as e:
        ProceduralPolicy.from_json(d, DEXTER, np.random.default_rng(0))
    assert words in e.value.message


def test_importing_the_learning_core_does_not_import_sklearn_mujoco_or_rerun():
    code = ("import sys, cbl.learn.procedural, cbl.learn.store, cbl.learn.reward, "
            "cbl.learn.qlearning, cbl.learn.synthetic\n"
            "print(sorted(m for m in ('sklearn', 'mujoco', 'rerun') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
