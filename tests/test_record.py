"""The recorder on a synthetic stream of hook calls, read back with rerun's own reader."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cbl.errors import CblUsageError
from cbl.lang.checked import (
    CheckedProgram,
    ControllerAction,
    PatternDef,
    PotentialDef,
    PrimitiveDef,
    ProgramDef,
    RewardDef,
    RuleDef,
    Slot,
    StateItem,
)
from cbl.record import Recorder
from cbl.record import paths as P
from cbl.record.readback import read_recording
from cbl.runtime.observer import PrimitiveSample, TickView
from cbl.runtime.results import EpisodeResult, ProgramResult, Transition

KEY = "reach(x_sat, arm_left)"
DT = 0.01
TICKS = 150


def _checked() -> CheckedProgram:
    reach = PrimitiveDef("reach", Slot("x", "type", "x", ("x_sat",)),
                         Slot("arm", "class", "theta", ("arm_left", "arm_right")))
    action = ControllerAction((reach,))
    one = PatternDef(("1",))
    prog = ProgramDef("go", (action,), (StateItem("potential", "reach"),),
                      policy=(RuleDef(PatternDef(("_",)), 0),), goals=(one,),
                      rewards=(RewardDef(1.0, one),), limit=3)
    return CheckedProgram("t.cbl", None, {"reach": PotentialDef("reach", "x", "theta", "quadratic")},
                          {"go": prog}, {})


CHECKED = _checked()
ACTION = CHECKED.programs["go"].actions[0].text


def _episode(r: Recorder, ep: int, reached: bool = True) -> EpisodeResult:
    """One converging reach (phi = e^{-4t}) as the interpreter would report it."""
    r.on_episode_start(ep, "front", ep)
    r.on_program_start("go", 0, ("X",))
    r.on_action_start("go", 0, ("X",), ACTION, (("x_sat", "arm_left"),))
    symbol = "X"
    for k in range(1, TICKS + 1):
        if k % r.tick_every:
            continue
        t = k * DT
        phi, dphi = math.exp(-4 * t), -4 * math.exp(-4 * t)
        symbol = "0" if abs(dphi) > 0.05 or not reached else "1"
        r.on_tick(TickView(k, t, "go", (symbol,), ACTION,
                           (PrimitiveSample(KEY, "reach", phi, dphi, symbol),)))
    tr = Transition("go", 0, ("X",), 0, ACTION, (("x_sat", "arm_left"),), (symbol,),
                    1.0 if reached else 0.0, TICKS, TICKS * DT, reached, "state")
    r.on_transition(tr)
    result = ProgramResult("go", "1" if reached else "-", "goal" if reached else "limit", (tr,), TICKS)
    r.on_program_end(result, 0)
    ep_result = EpisodeResult(ep, "front", ep, result, tr.reward)
    r.on_episode_end(ep_result, {})
    return ep_result


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("record") / "run.rrd"
    q = {("X",): [(ACTION, 0.5)]}
    with Recorder(path, checked=CHECKED, program="go", recording_id="test-run",
                  q_values=lambda s: q.get(s, [(ACTION, 0.0)]),
                  tree_text=lambda: "volume > 0.5: arm_both\nelse: arm_left") as r:
        for ep in range(3):
            _episode(r, ep, reached=ep != 1)
    return read_recording(path)


def test_entities_and_timelines(recorded):
    ents = recorded.entities
    for series in ("phi", "dphi", "predicate", "symbol"):
        assert P.controller(KEY, series) in ents
    for path in ("/policy/go", "/log/go", "/log/episode", "/log/q", "/program",
                 "/learning/reward_per_transition", "/procedural/tree"):
        assert path in ents, path
    assert {"sim_time", "tick"} <= recorded[P.controller(KEY, "phi")].timelines()
    assert {"sim_time", "tick", "episode"} <= recorded["/log/episode"].timelines()
    assert recorded.recording_ids == ["test-run"]


def test_phi_decreases_and_predicate_ends_at_one(recorded):
    t, phi = recorded[P.controller(KEY, "phi")].scalars("sim_time")
    first = t <= TICKS * DT + 1e-9
    assert first.sum() == TICKS
    assert np.all(np.diff(phi[first]) < 0)
    _, pred = recorded[P.controller(KEY, "predicate")].scalars()
    assert pred[TICKS - 1] == 1.0 and pred[0] == 0.0
    assert set(pred) <= {-2.0, -1.0, 0.0, 1.0}
    _, symbols = recorded[P.controller(KEY, "symbol")].rows("TextLog:text")
    assert [x[0] for x in symbols[:2]] == [f"{KEY}: 0", f"{KEY}: 1"]  # only the changes


def test_sim_time_is_continuous_across_episodes(recorded):
    t, _ = recorded[P.controller(KEY, "phi")].scalars("sim_time")
    ticks, _ = recorded[P.controller(KEY, "phi")].scalars("tick")
    assert len(t) == 3 * TICKS
    assert np.all(np.diff(t) > 0) and np.all(np.diff(ticks) > 0)
    assert t[-1] == pytest.approx(3 * TICKS * DT)


def test_learning_curve_on_the_episode_timeline(recorded):
    ep, curve = recorded["/learning/reward_per_transition"].scalars("episode")
    assert list(ep) == [0, 1, 2]
    assert list(curve) == [1.0, 0.0, 1.0]
    q = recorded[P.path(P.LEARNING, "q", "(X)")]  # one entity per state, a series per action
    _, rows = q.rows("Scalars:scalars", "episode")
    assert rows == [[0.5], [0.5], [0.5]]
    assert q.values("SeriesLines:names") == [[ACTION]]
    docs = recorded["/procedural/tree"].rows("TextDocument:text", "episode")[1]
    assert len(docs) == 1 and "arm_both" in docs[0][0]  # logged once: the text did not change


def test_policy_graph_highlights_the_current_state(recorded):
    g = recorded["/policy/go"]
    _, ids = g.rows("GraphNodes:node_ids")
    _, radii = g.rows("GraphNodes:radii")
    _, edges = g.rows("GraphEdges:edges")
    first, last = ids[0], ids[-1]
    assert first == ["s:X"]  # the start state, alone
    assert set(last) == {"s:X", "s:1", "s:0", "a:X|0"}  # states and the action taken
    big = [i for i, r in zip(last, radii[-1]) if r == max(radii[-1])]
    assert big == ["s:1"]  # the last episode ended in (1)
    assert {"first": "s:X", "second": "a:X|0"} in [e if isinstance(e, dict) else
                                                   {"first": e[0], "second": e[1]} for e in edges[-1]]
    # the whole graph is sent when it grew; a step that only moved the current state sends
    # the colours and sizes alone (the viewer joins them with the last nodes)
    assert len(ids) < len(radii) and len(edges) == len(ids)
    assert len(radii[-1]) == len(last)


def test_text_logs_tell_the_story(recorded):
    _, text = recorded["/log/go"].rows("TextLog:text")
    lines = [x[0] for x in text]
    assert lines[0] == "go starts in (X)"
    assert lines[1] == f"(X): {ACTION}  [x_sat -> arm_left]"
    assert lines[2].startswith(f"(X) --{ACTION}--> (1) reward 1")
    _, q = recorded["/log/q"].rows("TextLog:text")
    assert q[0][0] == f"Q(X): {ACTION} = 0.500"


def test_blueprint_is_stored(recorded):
    classes = {k for k, _ in recorded.blueprint_views}
    assert {"3D", "TimeSeries", "Graph", "TextLog", "TextDocument"} <= classes
    assert ("3D", "/world") in recorded.blueprint_views
    assert ("Graph", "/policy/go") in recorded.blueprint_views


def test_every_n_ticks(tmp_path: Path):
    path = tmp_path / "sparse.rrd"
    with Recorder(path, checked=CHECKED, program="go", every=10) as r:
        assert r.tick_every == 10
        _episode(r, 0)
    _, phi = read_recording(path)[P.controller(KEY, "phi")].scalars()
    assert len(phi) == TICKS // 10


def test_flush_at_action_end_once_enough_rows(tmp_path: Path):
    path = tmp_path / "f.rrd"
    r = Recorder(path, checked=CHECKED, program="go", flush_rows=10)
    r.on_episode_start(0, None, 0)
    for k in range(1, 21):
        r.on_tick(TickView(k, k * DT, "go", ("0",), ACTION,
                           (PrimitiveSample(KEY, "reach", 1.0 / k, -1.0, "0"),)))
    assert r.signals.pending == 20
    r.on_transition(Transition("go", 0, ("X",), 0, ACTION, (), ("0",), 0.0, 20, 0.2, False, "state"))
    assert r.signals.pending == 0
    r.close()
    r.close()  # twice is harmless


def test_unknown_program_and_bad_every(tmp_path: Path):
    with pytest.raises(CblUsageError, match="unknown program 'og'.*go"):
        Recorder(tmp_path / "x.rrd", checked=CHECKED, program="og")
    with pytest.raises(CblUsageError, match="N >= 1"):
        Recorder(tmp_path / "x.rrd", checked=CHECKED, program="go", every=0)
