"""Recording real interpreter runs on the planar test plant: hand-written and learning programs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cbl.lang.load import load_program
from cbl.learn.declarative import QPolicy, new_table
from cbl.record import Recorder
from cbl.record import paths as P
from cbl.record.readback import read_recording
from cbl.runtime.interpreter import Interpreter
from cbl.testing.planar import PlanarPlant

TESTS = Path(__file__).parent
PROGRAMS = TESTS / "programs" / "planar.cbl"
LEARNER = """
program reach_touch_learn {
    actions {
        saccade_track
        touch(f, hand) <| reach(x, arm)
    }
    state (saccade_track, reach, touch)
    reward 1 at (_, _, 1)
    goal (_, _, 1)
    learn qlearning(alpha = 0.5, gamma = 0.8, epsilon = 0.2)
    limit 12
}
"""


class PointsPlanar(PlanarPlant):
    """The planar plant offering what it can show: it has no MuJoCo model."""

    def scene_points(self) -> dict[str, np.ndarray]:
        hand = self.quantity("arm", "x")
        points = {"hand": hand[0]} if hand else {}
        if self.target_present:
            points["target"] = self.target_position
        return points


@pytest.fixture(scope="module")
def checked():
    return load_program(PROGRAMS)


def _reach_key(rec) -> str:
    keys = [p for p in rec.under(P.CONTROLLERS) if p.endswith("/phi") and "reach" in p]
    assert len(keys) == 1
    return keys[0]


def test_hand_written_program_hidden_target(tmp_path: Path, checked):
    path = tmp_path / "hidden.rrd"
    plant = PointsPlanar(checked.robot)
    with Recorder(path, checked=checked, program="reach_touch", plant=plant) as r:
        ep = Interpreter(checked, plant, observers=[r]).run_episode("reach_touch", scene="hidden", seed=1)
    assert ep.goal
    rec = read_recording(path)
    # the sub-program ran and has its own graph and log
    assert {"/policy/reach_touch", "/policy/saccade_track", "/log/saccade_track"} <= set(rec.entities)
    _, phi = rec[_reach_key(rec)].scalars()
    finite = phi[np.isfinite(phi)]
    assert finite[-1] < 0.05 * finite.max()  # the reach converged
    touch = [p for p in rec.under(P.CONTROLLERS) if p.endswith("/predicate") and "touch" in p]
    _, pred = rec[touch[0]].scalars()
    assert pred[-1] == 1.0
    ticks, hand = rec["/world/points/hand"].rows("Points3D:positions")
    assert len(ticks) == ep.result.ticks + 1  # every tick, and the reset pose before them
    _, target = rec["/world/points/target"].rows("Points3D:positions")
    assert len(target[-1]) == 1


def test_learning_run_logs_curve_and_q_values(tmp_path: Path, checked):
    f = tmp_path / "learn.cbl"
    f.write_text(PROGRAMS.read_text() + LEARNER)
    c = load_program(f)
    program = c.programs["reach_touch_learn"]
    table = new_table(program, np.random.default_rng(0))

    def q_values(state):
        return [(a.text, table.value(state, i)) for i, a in enumerate(program.actions)]

    plant = PointsPlanar(c.robot)
    path = tmp_path / "learn.rrd"
    episodes = 4
    with Recorder(path, checked=c, program="reach_touch_learn", plant=plant, every=5,
                  q_values=q_values) as r:
        interp = Interpreter(c, plant, policies={program.name: QPolicy(table)}, observers=[r])
        results = [interp.run_episode(program.name, episode=e, scene="front", seed=e)
                   for e in range(episodes)]
    rec = read_recording(path)
    eps, curve = rec["/learning/reward_per_transition"].scalars("episode")
    assert list(eps) == list(range(episodes))
    expect = [e.reward / len(e.top_transitions) for e in results]
    assert curve == pytest.approx(expect)
    q = rec.under(f"{P.LEARNING}/q")
    assert q, "Q-values of visited states"
    start = rec[P.path(P.LEARNING, "q", "(XXX)")]
    assert start.values("SeriesLines:names") == [[a.text for a in program.actions]]
    _, rows = start.rows("Scalars:scalars", "episode")
    assert len(rows) == episodes and len(rows[-1]) == len(program.actions)
    assert rows[-1] == pytest.approx([table.value(("X", "X", "X"), i)
                                      for i in range(len(program.actions))])
    # every 5th tick is recorded, on one clock that runs on across episodes
    ticks, _ = rec[_reach_key(rec)].scalars()
    steps = np.diff(ticks)
    assert np.all(steps > 0) and np.median(steps) == 5


def test_per_tick_rows_carry_the_episode_they_were_recorded_in(tmp_path: Path, checked):
    """Rows are buffered across episodes and sent together: each still says its episode, so a
    viewer scrubbing the episode timeline shows the signals and the scene of that episode."""
    plant = PointsPlanar(checked.robot)
    path = tmp_path / "eps.rrd"
    with Recorder(path, checked=checked, program="reach_touch", plant=plant,
                  flush_rows=10 ** 9, flush_seconds=10 ** 9) as r:  # one flush, at the close
        interp = Interpreter(checked, plant, observers=[r])
        results = [interp.run_episode("reach_touch", episode=e, scene="front", seed=e)
                   for e in (3, 4, 5)]
    rec = read_recording(path)
    for entity, component in ((_reach_key(rec), "Scalars:scalars"),
                              (P.path(P.WORLD, "points", "hand"), "Points3D:positions")):
        ticks, _ = rec[entity].rows(component, P.TICK)
        episodes, _ = rec[entity].rows(component, P.EPISODE)
        assert sorted(set(episodes.tolist())) == [3, 4, 5], entity
        assert len(episodes) == len(ticks) > 3
    # sorted by tick, the episodes run 3, 4, 5 in blocks: each episode's ticks after the last's
    ticks, _ = rec[_reach_key(rec)].scalars()
    by_tick = rec[_reach_key(rec)].chunks
    pairs = sorted((int(t), int(e)) for ch in by_tick if P.TICK in ch.times and P.EPISODE in ch.times
                   for t, e in zip(ch.times[P.TICK], ch.times[P.EPISODE]))
    assert [e for _, e in pairs] == sorted(e for _, e in pairs)
    assert all(r.result.ticks > 0 for r in results)
