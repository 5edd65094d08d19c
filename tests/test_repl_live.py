"""The REPL's live half on the planar plant: the plant made on first use and kept between runs,
scenes and their seeds, learners that go on learning, :state, recording to a .rrd."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest

from cbl.errors import CblUsageError
from cbl.lang.load import load_program
from cbl.record import paths as P
from cbl.record.readback import read_recording
from cbl.repl import Repl, run_lines
from cbl.repl_live import Live, action_symbols
from cbl.repl_session import Session

PLANAR = Path(__file__).parent / "programs" / "planar.cbl"


@pytest.fixture(scope="module")
def checked():
    return load_program(PLANAR)


def live(**kw) -> tuple[Live, list[str]]:
    lines: list[str] = []
    return Live("planar", write=lines.append, **kw), lines


def test_plant_is_made_on_first_use_and_kept(checked):
    lv, _ = live(scene="front")
    assert lv.plant is None
    plant = lv.plant_for(checked.robot)
    assert lv.scene == "front" and lv.plant_for(checked.robot) is plant


def test_runs_continue_from_where_the_plant_is(checked):
    lv, _ = live(scene="front")
    first = lv.run(checked, "reach_only")
    assert first.result.outcome == "goal"
    t = first.time
    second = lv.run(checked, "reach_only")
    assert second.time > t  # no reset in between
    assert second.result.ticks < first.result.ticks  # the arm was already at the target


def test_scene_seeds_advance_unless_given(checked):
    lv, _ = live(seed=5)
    lv.plant_for(checked.robot)
    assert lv.scene_seed == 5
    lv.reset(checked.robot, "front")
    a = lv.plant.target_position.copy()
    assert lv.scene_seed == 6
    lv.reset(checked.robot, "front", 6)
    assert np.array_equal(lv.plant.target_position, a)
    with pytest.raises(CblUsageError, match="no scene 'frnt'; did you mean front"):
        lv.reset(checked.robot, "frnt")


def test_one_action_run_reports_its_controllers(checked):
    s = Session()
    s.load(PLANAR)
    c = s.with_action("touch(f, hand) <| reach(x, arm)", "<repl:1>", "", 6, "_repl_1")
    lv, lines = live(scene="front")
    report = lv.run(c, "_repl_1", action=True)
    assert report.label == "touch(f, hand) <| reach(x, arm)" and report.ending == "settled"
    assert action_symbols(report, c) == [("touch(f_hand, hand)", "1"), ("reach(x_sat, arm)", "1")]
    assert lines[0] == "running touch(f, hand) <| reach(x, arm)  [f_hand -> hand, x_sat -> arm]"
    assert not any("_repl_1" in line for line in lines)  # the made-up program stays out of sight


def test_learning_goes_on_over_runs(checked):
    lv, _ = live(scene="hidden")
    lv.run(checked, "learn_reach_touch")
    prog, learner = lv.learners["learn_reach_touch"]
    seen = len(learner.table.states())
    lv.reset(checked.robot, "front")
    lv.run(checked, "learn_reach_touch")
    assert lv.learners["learn_reach_touch"][1] is learner
    assert len(learner.table.states()) >= seen > 0


def test_state_lines(checked):
    lv, _ = live(scene="front")
    assert lv.state_lines(checked) == ["no plant yet: :scene NAME or :run makes one"]
    lv.run(checked, "reach_touch")
    text = "\n".join(lv.state_lines(checked))
    assert "planar plant of robot planar, scene front (seed 0)" in text
    assert "predicates after reach_touch (goal):" in text
    assert "state of reach_touch: (saccade_track, reach, touch) = (X, 1, 1)" in text
    assert "f_hand" in text and "locale = " in text


def test_recording_the_runs(tmp_path):
    path = tmp_path / "session.rrd"
    out, err = io.StringIO(), io.StringIO()
    repl = Repl(plant="planar", out=out, err=err)
    repl.start(str(PLANAR), record=str(path))
    run_lines(repl, [":scene front", ":run reach(x_sat, arm)", ":scene hidden", ":run reach_touch"])
    assert err.getvalue() == ""
    assert f"recording saved: {path}" in out.getvalue()
    rec = read_recording(path)
    _, pred = rec[P.controller("reach(x_sat, arm)", "predicate")].scalars()
    assert pred[-1] == 1.0
    assert {"/log/reach_touch", "/log/saccade_track"} <= set(rec.entities)
    # the one-action run is logged as the action, not as the REPL's program that ran it
    assert not any("_repl" in e for e in rec.entities)
    actions = [str(t[0]) for t in rec["/log/actions"].values("TextLog:text")]
    assert actions[0].startswith("reach(x_sat, arm)") and actions[0].endswith(" runs")
    assert actions[1].startswith("reach(x_sat, arm): settled after"), actions
    episodes = rec["/log/episode"].values("TextLog:text")
    assert any("scene hidden" in str(e) for e in episodes)  # :scene starts a new episode


def test_a_recorded_learning_run_holds_its_q_values_and_tree(tmp_path):
    """docs/viewing.md's Q-value and procedural tabs are there for the REPL's runs too: after
    each :run of a program that learns, its visited states' values and its trees."""
    path = tmp_path / "learn.rrd"
    out, err = io.StringIO(), io.StringIO()
    repl = Repl(plant="planar", out=out, err=err)
    repl.start(str(PLANAR), record=str(path))
    run_lines(repl, [":scene front", ":run learn_reach_touch", ":scene hidden", ":run learn_reach_touch"])
    assert err.getvalue() == ""
    rec = read_recording(path)
    q = [e for e in rec.entities if e.startswith(f"{P.LEARNING}/q/")]
    assert q, sorted(rec.entities)
    start = rec[P.path(P.LEARNING, "q", "learn_reach_touch", "(XXX)")]  # per program
    checked = load_program(PLANAR)
    names = [a.text for a in checked.programs["learn_reach_touch"].actions]
    assert start.values("SeriesLines:names") == [names]
    _, rows = start.rows("Scalars:scalars", P.TICK)
    assert len(rows) == 2 and all(len(r) == len(names) for r in rows)  # after each run
    assert "/log/q" in rec.entities  # (the planar robot's one arm and hand give psi no choice)


def test_runs_without_a_reset_go_on_along_the_tick_timeline(tmp_path):
    """Each :run counts its ticks from 0 while the plant's time goes on: the recording's tick
    follows the plant's time (it stalled on the first run's last tick)."""
    path = tmp_path / "two.rrd"
    repl = Repl(plant="planar", out=io.StringIO(), err=io.StringIO())
    repl.start(str(PLANAR), record=str(path))
    run_lines(repl, [":scene front", ":run reach(x_sat, arm)", ":run reach_touch"])
    rec = read_recording(path)
    e = rec[P.controller("reach(x_sat, arm)", "phi")]
    ticks, _ = e.scalars(P.TICK)
    times, _ = e.scalars(P.SIM_TIME)
    dt = float(times[1] - times[0]) / float(ticks[1] - ticks[0])
    assert np.allclose(np.asarray(times) / dt, ticks) and len(set(ticks)) == len(ticks)


def test_record_target_checked_at_once(tmp_path):
    out, err = io.StringIO(), io.StringIO()
    repl = Repl(plant="planar", out=out, err=err)
    repl.start(str(PLANAR))
    run_lines(repl, [f":record {tmp_path}/nope/x.rrd", f":record {tmp_path}/x.txt", ":record"])
    assert "folder" in err.getvalue() and "not a .rrd file" in err.getvalue()
    assert "not recording" in out.getvalue()


def test_a_bad_start_scene_is_a_clear_error_and_makes_no_plant(checked):
    lv, _ = live(scene="nowhere")
    with pytest.raises(CblUsageError, match="--scene: robot planar has no scene 'nowhere'"):
        lv.plant_for(checked.robot)
    assert lv.plant is None


PSI = """robot dexter
potential reach : x -> theta = quadratic()
potential touch : f -> theta = quadratic(reference = 2.0)
program by_psi {
    actions { touch(f, hand) <| reach(x, arm) }
    state (reach, touch)
    policy { (_, _) => touch(f, hand) <| reach(x, arm) }
    goal (_, 1)
    limit 12
    procedural tree(features = [position])
}
"""


def test_a_run_teaches_psi_the_binding_that_touched(programs_dir):
    """A REPL run ends like an episode: the binding that reached the goal is recorded as a
    success for psi (and the ones cycled away as failures)."""
    from cbl.lang.load import check_text

    dexter = check_text(PSI, "<repl>", base_dir=programs_dir)
    lv = Live("kinematic", write=[].append, scene="small_right")
    report = lv.run(dexter, "by_psi")
    assert report.result.outcome == "goal"
    proc = lv.learners["by_psi"][1].procedural
    for objective, right in (("touch(f, hand)", "hand_right"), ("reach(x, arm)", "arm_right")):
        model = proc.models[objective]  # psi is learned per objective, from the composite's run
        won = [model.choices.labels[b] for b, ok in zip(model.binding, model.success) if ok]
        assert won and all(right in label for label in won), (objective, won)


def test_a_recording_asked_for_before_the_first_scene_holds_that_scene(tmp_path):
    path = tmp_path / "first.rrd"
    repl = Repl(plant="planar", out=io.StringIO(), err=io.StringIO())
    repl.start(str(PLANAR))
    run_lines(repl, [f":record {path}", ":scene front 0", ":run reach(x_sat, arm)",
                     ":scene hidden", ":run reach(x_sat, arm)", ":record off"])
    episodes = [str(e[0]) for e in read_recording(path)["/log/episode"].values("TextLog:text")]
    assert episodes[0] == "episode 0 begins: scene front, seed 0" and len(episodes) == 2, episodes


def test_a_recorded_learning_run_with_a_choice_of_hands_holds_its_tree(tmp_path):
    """On Dexter (kinematic plant) psi has arms and hands to choose from: after the runs the
    recording holds the procedural trees as text."""
    path = tmp_path / "tree.rrd"
    repl = Repl(plant="kinematic", out=io.StringIO(), err=io.StringIO())
    repl.start(str(Path(__file__).parents[1] / "programs" / "reach_touch.cbl"), record=str(path))
    run_lines(repl, [":scene small_front", ":run reach_touch", ":scene small_right", ":run reach_touch",
                     ":scene small_left", ":run reach_touch", ":record off"])
    rec = read_recording(path)
    _, docs = rec["/procedural/tree"].rows("TextDocument:text", P.TICK)
    assert docs and "reach(x, arm)" in str(docs[-1][0])
    assert any(e.startswith(f"{P.LEARNING}/q/reach_touch/") for e in rec.entities)
