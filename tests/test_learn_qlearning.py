"""QTable: exact backups, convergence on a scripted chain, epsilon-greedy statistics, data."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cbl.errors import CblDataError, CblRuntimeError
from cbl.learn.qlearning import QTable

FWD, STAY = 0, 1
CHAIN = [("s0",), ("s1",), ("s2",), ("goal",)]


def table(seed: int = 0, n: int = 2, alpha: float = 0.1, gamma: float = 0.8,
          epsilon: float = 0.2, **kw) -> QTable:
    return QTable(n, alpha, gamma, epsilon, np.random.default_rng(seed), **kw)


def chain_step(i: int, a: int) -> tuple[int, float, bool]:
    """Deterministic chain s0 -> s1 -> s2 -> goal: FWD advances, STAY stays; +1 entering goal."""
    j = i + 1 if a == FWD else i
    return j, (1.0 if j == 3 and i != 3 else 0.0), j == 3


def test_single_update_by_hand():
    q = table()
    q.update(("a",), 1, 1.0, ("b",), terminal=False)
    assert q.value(("a",), 1) == pytest.approx(0.1)  # 0 + 0.1 (1 + 0.8 * 0 - 0)
    q.update(("b",), 0, 0.5, ("c",), terminal=True)
    assert q.value(("b",), 0) == pytest.approx(0.05)  # terminal: no bootstrap
    q.update(("a",), 1, 1.0, ("b",), terminal=False)
    assert q.value(("a",), 1) == pytest.approx(0.1 + 0.1 * (1.0 + 0.8 * 0.05 - 0.1))
    assert q.value(("a",), 0) == 0.0 and q.value(("zzz",), 1) == 0.0


def test_terminal_ignores_next_state_value():
    q = table()
    q.update(("b",), 0, 0.0, ("b",), terminal=False)
    q.update(("b",), 0, 5.0, ("c",), terminal=False)  # Q(b,0) = 0.5
    q.update(("a",), 0, 0.0, ("b",), terminal=True)
    assert q.value(("a",), 0) == 0.0


def hand_values(gamma: float) -> dict[tuple[tuple[str, ...], int], float]:
    """Q* of the chain: FWD from s2 pays 1; each step back multiplies by gamma; STAY = gamma V*."""
    v = {2: 1.0, 1: gamma, 0: gamma**2}
    out = {}
    for i in range(3):
        out[(CHAIN[i], FWD)] = v[i]
        out[(CHAIN[i], STAY)] = gamma * v[i]
    return out


def test_sweeps_converge_to_hand_values():
    q = table(alpha=0.1, gamma=0.8)
    for _ in range(2000):
        for i in range(3):
            for a in (FWD, STAY):
                j, r, done = chain_step(i, a)
                q.update(CHAIN[i], a, r, CHAIN[j], done)
    for (s, a), v in hand_values(0.8).items():
        assert q.value(s, a) == pytest.approx(v, abs=1e-9)
    assert q.value(("s0",), STAY) == pytest.approx(0.512)


def test_epsilon_greedy_episodes_learn_the_chain():
    q = table(seed=3, alpha=0.2, gamma=0.8, epsilon=0.3)
    for _ in range(1500):
        i = 0
        for _ in range(30):
            a = q.choose(CHAIN[i])
            j, r, done = chain_step(i, a)
            q.update(CHAIN[i], a, r, CHAIN[j], done)
            i = j
            if done:
                break
    for (s, a), v in hand_values(0.8).items():
        assert q.value(s, a) == pytest.approx(v, abs=0.02)
    assert all(q.greedy(s) == FWD for s in CHAIN[:3])
    assert q.policy() == {s: FWD for s in q.states()}


def test_choice_frequencies():
    q = table(seed=1, n=4, epsilon=0.2)
    q.update(("s",), 2, 1.0, ("t",), True)
    n = 20000
    counts = np.bincount([q.choose(("s",)) for _ in range(n)], minlength=4) / n
    assert counts[2] == pytest.approx(0.8 + 0.2 / 4, abs=0.01)
    for a in (0, 1, 3):
        assert counts[a] == pytest.approx(0.05, abs=0.01)


def test_ties_are_broken_by_rng_and_greedy_is_deterministic():
    q = table(seed=2, n=3, epsilon=0.0)
    q.update(("s",), 0, 1.0, ("t",), True)
    q.update(("s",), 2, 1.0, ("t",), True)
    picks = np.bincount([q.choose(("s",)) for _ in range(4000)], minlength=3) / 4000
    assert picks[1] == 0.0
    assert picks[0] == pytest.approx(0.5, abs=0.04) and picks[2] == pytest.approx(0.5, abs=0.04)
    assert {q.greedy(("s",)) for _ in range(50)} == {0}


def test_explore_false_never_explores():
    q = table(seed=4, n=5, epsilon=1.0)
    q.update(("s",), 3, 1.0, ("t",), True)
    assert {q.choose(("s",), explore=False) for _ in range(200)} == {3}


def test_start_policy_wins_ties_only():
    q = table(seed=5, n=3, epsilon=0.0, start=lambda s: 2 if s == ("s",) else None)
    assert {q.choose(("s",)) for _ in range(100)} == {2}
    assert q.greedy(("s",)) == 2
    q.update(("s",), 0, 1.0, ("t",), True)  # learned value beats the starting rule
    assert q.choose(("s",)) == 0 and q.greedy(("s",)) == 0
    assert q.value(("s",), 2) == 0.0  # the start policy changes no value


def run(seed: int) -> tuple[list[int], dict]:
    q = table(seed=seed, alpha=0.3)
    seq = []
    for _ in range(100):
        i = 0
        for _ in range(10):
            a = q.choose(CHAIN[i])
            seq.append(a)
            j, r, done = chain_step(i, a)
            q.update(CHAIN[i], a, r, CHAIN[j], done)
            i = j
            if done:
                break
    return seq, q.to_json()


def test_reproducible_with_a_seed():
    assert run(11) == run(11)
    assert run(11)[0] != run(12)[0]


def test_json_round_trip():
    _, d = run(7)
    text = json.dumps(d, allow_nan=False)
    q = QTable.from_json(json.loads(text), np.random.default_rng(0))
    assert q.to_json() == d
    assert q.states() == [tuple(e["state"]) for e in d["entries"]]


@pytest.mark.parametrize("forge, words", [
    (lambda d: d.pop("alpha"), "qtable.alpha: missing"),
    (lambda d: d.update(kind="pickle"), "qtable.kind"),
    (lambda d: d.update(gamma=1.5), "qtable.gamma"),
    (lambda d: d.update(n_actions=0), "qtable.n_actions"),
    (lambda d: d["entries"][0].update(values=[0.1]), "qtable.entries[0].values: must have 2"),
    (lambda d: d["entries"][0].update(values=[0.1, "x"]), "qtable.entries[0].values[1]"),
    (lambda d: d["entries"][0].update(state="s0"), "qtable.entries[0].state: must be a list"),
    (lambda d: d["entries"].append(dict(d["entries"][0])), "appears twice"),
    (lambda d: d["entries"].append({"state": ["a", "b"], "values": [0, 0]}), "different lengths"),
    (lambda d: d.update(entries={}), "qtable.entries: must be a list"),
])
def test_forged_tables_are_rejected(forge, words):
    _, d = run(1)
    forge(d)
    with pytest.raises(CblDataError) as e:
        QTable.from_json(d, np.random.default_rng(0))
    assert words in e.value.message


def test_bad_calls_are_clear_errors():
    q = table()
    with pytest.raises(CblRuntimeError, match="not in 0..1"):
        q.update(("s",), 2, 0.0, ("t",), False)
    with pytest.raises(CblRuntimeError, match="tuple of strings"):
        q.update(["s"], 0, 0.0, ("t",), False)  # type: ignore[arg-type]
    with pytest.raises(CblRuntimeError, match="tuple of strings"):
        q.choose(["s"])  # type: ignore[arg-type]
    with pytest.raises(CblRuntimeError, match="epsilon"):
        table(epsilon=1.2)
    with pytest.raises(CblRuntimeError, match="at least one action"):
        table(n=0)


@settings(max_examples=60, deadline=None)
@given(q0=st.floats(-10, 10), r=st.floats(-10, 10), nxt=st.floats(-10, 10),
       alpha=st.floats(0, 1), gamma=st.floats(0, 1), terminal=st.booleans())
def test_update_moves_toward_the_target(q0, r, nxt, alpha, gamma, terminal):
    """|Q' - target| = (1 - alpha) |Q - target| for any values (the backup is a contraction)."""
    q = QTable(2, 1.0, 0.0, 0.0, np.random.default_rng(0))
    q.update(("s",), 0, q0, ("end",), True)  # Q(s,0) = q0
    q.update(("t",), 1, nxt, ("end",), True)  # max Q(t, .) = max(nxt, 0)
    q.alpha, q.gamma = alpha, gamma
    target = r + (0.0 if terminal else gamma * max(nxt, 0.0))
    q.update(("s",), 0, r, ("t",), terminal)
    assert abs(q.value(("s",), 0) - target) == pytest.approx((1 - alpha) * abs(q0 - target), abs=1e-9)


def test_the_running_action_wins_ties_after_the_start_policy():
    t = QTable(3, 0.5, 0.9, 0.0, np.random.default_rng(0))
    assert {t.choose(("X",), running=2) for _ in range(20)} == {2}
    t.update(("X",), 0, 1.0, ("1",), True)
    assert t.choose(("X",), running=2) == 0  # a better value is not a tie
    picks = {t.choose(("Y",)) for _ in range(40)}
    assert picks == {0, 1, 2}  # no running action: the seeded coin


def test_an_action_that_changed_nothing_is_avoided_among_equals():
    """The running action is kept among equals only while it moves the state: one whose last
    step left the state as it was goes last, and the coin decides among the others."""
    from cbl.learn.declarative import QPolicy
    from cbl.runtime.results import Transition

    t = QTable(3, 0.5, 0.9, 0.0, np.random.default_rng(0))
    assert {t.choose(("X",), avoid=1) for _ in range(40)} == {0, 2}
    t.update(("X",), 1, 1.0, ("1",), True)
    assert t.choose(("X",), avoid=1) == 1  # a better value is not a tie
    policy = QPolicy(QTable(3, 0.5, 0.9, 0.0, np.random.default_rng(0)), learning=False)
    stay = Transition("p", 0, ("1",), 2, "a", (), ("1",), 0.0, 1, 0.0, False, "settled")
    move = Transition("p", 0, ("1",), 2, "a", (), ("0",), 0.0, 1, 0.0, False, "state")
    policy.observe(stay)
    assert 2 not in {policy.choose(None, ("Y",)) for _ in range(40)}
    policy.observe(move)
    assert {policy.choose(None, ("Y",)) for _ in range(20)} == {2}


def test_a_learned_policy_judges_the_declared_transition_by_its_values():
    from cbl.learn.declarative import QPolicy
    from cbl.runtime.results import Transition

    def t(state, nxt, reward=0.0, terminal=False):
        return Transition("p", 0, state, 0, "a", (), nxt, reward, 1, 0.0, terminal, "state")

    q = QTable(2, 0.5, 0.8, 0.0, np.random.default_rng(0))
    pol = QPolicy(q)
    q.known.add(0)  # (it has run action 0 with no choice of resources: see the test below)
    assert pol.judge(t(("A",), ("B",)), None) is None  # no values yet: no opinion
    assert pol.judge(t(("A",), ("B",), reward=1.0, terminal=True), None) is True
    q.update(("B",), 0, 1.0, ("G",), True)  # B leads to reward
    assert pol.judge(t(("A",), ("B",)), None) is True  # toward value
    assert pol.judge(t(("B",), ("A",)), True) is False  # away from it, converged or not
    assert pol.judge(t(("B",), ("B",)), False) is False  # no change


def test_with_a_step_cost_the_step_toward_the_less_negative_value_made_it():
    """reward -0.1 at (_): every value is below 0, and the values still tell the steps apart."""
    from cbl.learn.declarative import QPolicy
    from cbl.runtime.results import Transition

    def t(state, nxt, reward=-0.1, terminal=False, reason="state"):
        return Transition("p", 0, state, 0, "a", (), nxt, reward, 1, 0.0, terminal, reason)

    q = QTable(1, 1.0, 0.8, 0.0, np.random.default_rng(0))
    pol = QPolicy(q)
    q.known.add(0)
    q.update(("far",), 0, -0.5, ("far",), True)
    q.update(("near",), 0, -0.1, ("near",), True)
    assert (q.value(("far",), 0), q.value(("near",), 0)) == (-0.5, -0.1)
    assert pol.judge(t(("far",), ("near",)), None) is True
    assert pol.judge(t(("near",), ("far",)), None) is False
    assert pol.judge(t(("new",), ("other",)), None) is None  # neither valued yet
    assert pol.judge(t(("near",), ("new",)), None) is None  # 0 is not valued yet, not better
    assert pol.judge(t(("near",), ("end",), terminal=True, reason="plant"), None) is False  # fell
    assert pol.judge(t(("near",), ("goal",), reward=0.9, terminal=True), None) is True
    # a goal that pays only the step cost: its terminal 0 is a real value, above the state's
    assert pol.judge(t(("near",), ("goal",), reward=-0.1, terminal=True, reason="program"), None) is True


def test_bindings_are_judged_only_for_actions_seen_to_run_without_a_choice():
    """The paper's concurrent learner "does not know if this is due to having a poor
    declarative or poor procedural policy, and hence can not 'cycle-through'": the values judge
    a binding only for an action the learner has run with a single compatible binding (as the
    staged learner runs every action in its first stage). The knowledge is saved with the table."""
    from cbl.learn.declarative import QPolicy
    from cbl.runtime.results import Transition

    binding = (("x_sat", "arm_left"),)

    def t(action, state, nxt, chosen, reward=0.0):
        return Transition("p", 0, state, action, "a", binding, nxt, reward, 1, 0.0, False, "state",
                          chosen)

    q = QTable(2, 0.5, 0.8, 0.0, np.random.default_rng(0))
    q.update(("B",), 0, 1.0, ("G",), True)
    q.update(("B",), 1, 1.0, ("G",), True)
    pol = QPolicy(q)
    pol.observe(t(0, ("A",), ("B",), chosen=True))  # psi chose the resources: nothing learned of it
    assert q.known == set() and pol.judge(t(0, ("B",), ("A",), chosen=True), True) is None
    QPolicy(q, learning=False).observe(t(0, ("A",), ("B",), chosen=False))  # a greedy run: no learning
    assert q.known == set()
    pol.observe(t(0, ("A",), ("B",), chosen=False))  # the only binding there was: its own doing
    assert q.known == {0}
    assert pol.judge(t(0, ("B",), ("A",), chosen=True), True) is False  # now it can tell
    assert pol.judge(t(1, ("B",), ("A",), chosen=True), True) is None  # action 1: still not
    back = QTable.from_json(q.to_json(), np.random.default_rng(0))
    assert back.known == {0} and q.to_json()["known"] == [0]
    old = q.to_json()
    del old["known"]  # a table saved before this rule: its learner judged every action
    assert QTable.from_json(old, np.random.default_rng(0)).known == {0, 1}
    for bad, says in (([2], "known[0]"), ([0, 0], "appears twice"), ("0", "must be a list")):
        with pytest.raises(CblDataError, match=says.replace("[", r"\[").replace("]", r"\]")):
            QTable.from_json({**q.to_json(), "known": bad}, np.random.default_rng(0))
