"""A program that learns, used as an action (LANGUAGE.md s.8: it "runs its own policy to its
goal or limit"): it learns from its own transitions while it runs, under whatever program runs
it, and its Q-table is saved with the policy and resumed with the trial."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cbl.errors import CblDataError
from cbl.lang.load import check_text
from cbl.learn.learner import learner_from_policy, learning_subprograms, new_learner
from cbl.learn.plan import plan_of, with_program
from cbl.learn.trial import run_trial
from cbl.plants import make_plant

ROOT = Path(__file__).resolve().parents[1]
PROGRAM = """robot planar
potential reach   : x -> theta     = quadratic()
potential track   : q -> theta     = quadratic(reference = center)
potential saccade : theta -> theta = quadratic(reference = sampled)
program look { actions { saccade(theta, head) track(q, head) } state (saccade, track)
               goal (_, 1) limit 8 learn qlearning(alpha = 0.5, gamma = 0.8, epsilon = 0.2) }
program by_rules { actions { look reach(x, arm) } state (look, reach)
                   policy { (X, _) => look (_, _) => reach } goal (_, 1) limit 4 }
program learner { actions { look reach(x, arm) } state (look, reach)
                  goal (_, 1) limit 6 learn qlearning() }
experiment e { program learner trials 1 stage 8 episodes { scenes front, hidden } }
"""


@pytest.fixture(scope="module")
def checked(tmp_path_factory):
    d = tmp_path_factory.mktemp("sub")
    (d / "sub.cbl").write_text(PROGRAM)
    return check_text(PROGRAM, str(d / "sub.cbl"), ROOT)


def test_a_learning_program_run_by_rules_learns_as_it_runs(checked):
    from cbl.learn.learner import interpreter_for

    learner = new_learner(checked, "by_rules", np.random.default_rng(0))
    assert learner.table is None and list(learner.subtables) == ["look"]
    plant = make_plant("planar", checked.robot)
    interp = interpreter_for(checked, plant, learner)
    for seed in range(3):
        ep = interp.run_episode("by_rules", scene="hidden", seed=seed)
        assert any(t.program == "look" for t in ep.result.transitions)
    assert learner.subtables["look"].states()  # it learned from its own transitions


def test_a_trial_saves_the_tables_and_resumes_to_the_same_result(checked, tmp_path):
    assert learning_subprograms(checked, "learner") == ["look"]
    plan = plan_of(checked.experiments["e"], seed=3, trial=0)
    plant = make_plant("planar", checked.robot)
    whole = run_trial(checked, plan, plant, checkpoint=tmp_path / "whole.json", greedy_runs=False)
    assert set(whole["policy"]["programs"]) == {"look"}
    cut = replace_episodes(plan, 5)
    run_trial(checked, cut, plant, checkpoint=tmp_path / "cut.json", greedy_runs=False)
    doc = json.loads((tmp_path / "cut.json").read_text())
    doc["plan"] = json.loads((tmp_path / "whole.json").read_text())["plan"]
    doc["done"] = False
    (tmp_path / "cut.json").write_text(json.dumps(doc))  # as a run of 8 stopped after 5 leaves it
    resumed = run_trial(checked, plan, make_plant("planar", checked.robot),
                        checkpoint=tmp_path / "cut.json", resume=True, greedy_runs=False)
    assert resumed["records"] == whole["records"]
    assert resumed["policy"]["programs"] == whole["policy"]["programs"]


def replace_episodes(plan, n):
    from dataclasses import replace

    return replace(plan, stages=(replace(plan.stages[0], episodes=n),))


def test_a_saved_table_is_checked_against_its_program(checked):
    rng = np.random.default_rng(0)
    learner = new_learner(checked, "by_rules", rng)
    learner.subtables["look"].update(("1", "0"), 0, 1.0, ("1", "1"), True)
    plan = plan_of(checked.experiments["e"], seed=0, trial=0)
    policy = learner.to_policy(plan, 1)
    back = learner_from_policy(checked, policy, rng)
    assert back.subtables["look"].states() == [("1", "0")]
    policy["programs"]["look"]["entries"][0]["state"] = ["1", "left"]
    with pytest.raises(CblDataError, match="state \\(1, left\\), which program 'look' cannot be in"):
        learner_from_policy(checked, policy, rng)
    policy["programs"] = {"reach_only": policy["programs"]["look"]}
    with pytest.raises(CblDataError, match="Q-tables of reach_only"):
        learner_from_policy(checked, policy, rng)


def test_a_flat_policy_with_unperceived_features_loads_back():
    """A discrete feature's state item is X while it is not perceived: a table with such states
    (flat_reach_touch's start state is all X) is one its program can be in."""
    from cbl.lang.load import load_program

    checked = load_program(ROOT / "programs" / "experiments.cbl")
    plan = plan_of(checked.experiments["flat"], seed=0, trial=0, episodes=3)
    plan = with_program(plan, ROOT / "programs" / "experiments.cbl", checked)
    doc = run_trial(checked, plan, make_plant("kinematic", checked.robot), greedy_runs=False)
    states = [tuple(e["state"]) for e in doc["policy"]["qtable"]["entries"]]
    assert any(s[-1] == "X" for s in states)  # motion not perceived
    back = learner_from_policy(checked, doc["policy"], np.random.default_rng(0))
    assert sorted(back.table.states()) == sorted(states)
