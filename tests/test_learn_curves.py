"""Learning curves and the summary: the paper's figure of merit from trial documents."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest

from cbl.learn.curves import curve_of, curves_csv, episodes_to, greedy_per_scene, shared_optima, summary_of


def doc(records, stages=((2, ("a",)), (2, ("b",)))):
    return {
        "plan": {"stages": [{"episodes": n, "scenes": list(s), "only": []} for n, s in stages]},
        "records": [{"scene": s, "reward": r, "transitions": t} for s, r, t in records],
        "greedy": [],
    }


def test_each_episode_is_normalised_by_its_scenes_best():
    d1 = doc([("a", 1, 4), ("a", 1, 2), ("b", 0, 5), ("b", 1, 3)])
    d2 = doc([("a", 1, 2), ("a", 0, 9), ("b", 1, 6), ("b", 1, 3)])
    c = curve_of("x", [d1, d2], epsilon=0.2)
    assert c.optimum == {"a": 0.5, "b": pytest.approx(1 / 3)}
    # episode 0: (0.25/0.5 + 0.5/0.5) / 2; episode 2: (0 + (1/6)/(1/3)) / 2
    assert c.mean[0] == pytest.approx(0.75) and c.mean[2] == pytest.approx(0.25)
    assert c.spread[1] == pytest.approx(0.5) and c.switches == (2,)


def test_conditions_that_learn_the_same_program_share_its_optimum():
    """Staged and concurrent both learn REACHTOUCH: one optimum per scene for both, the best
    either reached, so their curves compare; flat, another program, keeps its own."""
    staged = [doc([("a", 1, 4), ("b", 1, 3)])]
    concurrent = [doc([("a", 1, 2), ("b", 1, 6)])]
    flat = [doc([("a", 1, 5), ("b", 1, 5)])]
    optima = shared_optima({"staged": staged, "concurrent": concurrent, "flat": flat, "none": []},
                           {"staged": "rt", "concurrent": "rt", "flat": "flat_rt", "none": "rt"})
    assert optima["staged"] == optima["concurrent"] == ({"a": 0.5, "b": pytest.approx(1 / 3)},
                                                         ["staged", "concurrent"])
    assert optima["flat"] == ({"a": 0.2, "b": 0.2}, ["flat"]) and "none" not in optima
    c = curve_of("staged", staged, 0.2, optima["staged"][0])
    assert c.mean[0] == pytest.approx(0.5)  # 0.25 against the shared 0.5, not its own 0.25


def test_summary_counts_episodes_to_90_percent_over_a_full_window():
    good = [("a", 1, 2)] * 30
    bad = [("a", 0, 5)] * 10
    c = curve_of("x", [doc(bad + good, ((40, ("a",)),))], epsilon=0.2)
    s = summary_of(c, window=10)
    assert s["episodes_to_90_percent"] == 18  # 0.72 = 0.9 x 0.8 first reached at episode 18
    assert s["final_mean"] == pytest.approx(1.0) and s["trials"] == 1
    assert episodes_to(c, 2.0) is None
    assert s["plateau"] == pytest.approx(1.0)  # the last quarter: episodes 30-40
    assert s["episodes_to_90_percent_of_plateau"] == 19  # 0.9 first reached at episode 19


def test_the_recovery_after_a_switch_is_measured_against_the_plateau_too():
    """A staged curve that tops out at 2/3 never reaches 90 % of 0.8 (the epsilon-greedy
    optimum) after its switch, so the recovery reads against its own plateau as well."""
    stage1 = [("a", 1, 2)] * 12  # 1.0
    stage2 = [("b", 1, 2)] + [("b", 0, 5)] * 3 + [("b", 1, 3)] * 24  # 1.0, 0 (the dip), then 2/3
    c = curve_of("x", [doc(stage1 + stage2, ((12, ("a",)), (28, ("b",))))], epsilon=0.2)
    s = summary_of(c, window=10)
    assert s["plateau"] == pytest.approx(2 / 3)  # the last quarter: episodes 30-40
    after = s["after_switch"][0]
    assert after["switch"] == 12 and after["episodes_to_within_10_percent"] is None
    # the trailing mean over 5 episodes first reaches 0.6 at episode 20, 9 after the switch
    assert after["episodes_to_within_10_percent_of_plateau"] == 9


def test_the_greedy_policies_are_summarised_per_scene_against_the_optimum():
    d1, d2 = doc([("a", 1, 2)]), doc([("a", 1, 2)])
    d1["greedy"] = [{"scene": "a", "goal": True, "reward": 1.0, "transitions": 4},
                    {"scene": "b", "goal": False, "reward": 0.0, "transitions": 30}]
    d2["greedy"] = [{"scene": "a", "goal": True, "reward": 1.0, "transitions": 2}]
    g = greedy_per_scene([d1, d2], {"a": 0.5, "b": 0.25})
    a, b = g["scenes"]["a"], g["scenes"]["b"]
    assert a == {"runs": 2, "goal": 1.0, "transitions": 3.0, "normalised": pytest.approx(0.75)}
    assert b == {"runs": 1, "goal": 0.0, "transitions": 30.0, "normalised": 0.0}
    assert g["mean"] == pytest.approx(0.5)  # (0.5 + 1 + 0) / 3
    assert greedy_per_scene([doc([("a", 1, 2)])], {"a": 0.5}) == {"mean": None, "scenes": {}}


def test_csv_has_a_row_per_condition_and_episode():
    c = curve_of("staged", [doc([("a", 1, 2)] * 4)])
    rows = list(csv.DictReader(io.StringIO(curves_csv([c]))))
    assert [r["episode"] for r in rows] == ["0", "1", "2", "3"]
    assert {r["condition"] for r in rows} == {"staged"} and np.isclose(float(rows[0]["mean"]), 1.0)


def test_the_goal_share_at_the_plateau_counts_its_last_quarter_of_episodes():
    from cbl.learn.curves import goal_share_at_plateau

    def doc(goals):
        return {"records": [{"episode": e, "goal": g} for e, g in enumerate(goals)]}

    # 40 episodes: the plateau is the last 10; 7 of them reached the goal in one trial, 10 in the other
    a = doc([False] * 30 + [True] * 7 + [False] * 3)
    b = doc([False] * 30 + [True] * 10)
    assert goal_share_at_plateau([a, b], 40) == 17 / 20
    assert goal_share_at_plateau([doc([True] * 200)], 200) == 1.0
    assert goal_share_at_plateau([a], 9) is None  # too short to have a plateau


def test_the_results_table_has_a_row_per_condition_and_says_what_is_missing():
    from cbl.learn.results_table import results_table

    summary = {
        "staged": {"trials": 100, "episodes": 200, "final_mean": 0.6312, "plateau": 0.6249,
                   "episodes_to_90_percent_of_plateau": 13, "goal_share_at_plateau": 0.997,
                   "greedy": {"mean": 0.68},
                   "after_switch": [{"switch": 30, "episodes_to_within_10_percent_of_plateau": 41}]},
        "concurrent": {"trials": 100, "episodes": 200, "final_mean": 0.6, "plateau": 0.59,
                       "episodes_to_90_percent_of_plateau": None, "goal_share_at_plateau": None,
                       "greedy": {"mean": None}},
    }
    lines = results_table(summary, "OUT/summary.json").splitlines()
    assert lines[0].split()[:3] == ["condition", "trials", "episodes"]
    assert lines[1].split() == ["staged", "100", "200", "0.63", "0.62", "13", "99.7%", "0.68"]
    assert lines[2].split() == ["concurrent", "100", "200", "0.60", "0.59", "-", "-", "-"]
    assert len({len(line) for line in lines[:2]}) == 1  # columns aligned
    assert lines[3] == "staged: within 10 % of its plateau 41 episodes after the switch at episode 30"
    assert "OUT/summary.json has the rest" in lines[-1]
