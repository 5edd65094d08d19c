"""A hand that has lost its grip takes its pre-grasp shape again (cbl.sim.regrasp), on MuJoCo."""

from __future__ import annotations

import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import cbl.sim
from cbl.errors import CblResourceError
from cbl.lang.load import load_program
from cbl.plants import run_params
from cbl.robot import load_robot
from cbl.runtime.interpreter import Interpreter
from cbl.sim.binding import bind
from cbl.sim.model import load_model

ROOT = Path(__file__).resolve().parents[1]
HELD = (SimpleNamespace(on=True),)  # a pre-shape holding the fingers (arm_both's, while on)


@pytest.fixture(scope="module")
def plant():
    return cbl.sim.load("dexter")


def _right_hand(plant):
    """The right hand's reflex and its home finger commands."""
    (grasp,) = [g for g, _ in plant._regrasps if g.sensor == "f_hand_right"]
    return grasp


def _touching(plant, sensor="f_hand_right") -> bool:
    return plant.signal(sensor) is not None


def _touch_the_ball_on_the_right(plant, seed: int = 1) -> None:
    checked = load_program(ROOT / "programs" / "reach_touch_by_hand.cbl")
    interp = Interpreter(checked, plant, params=run_params("mujoco", checked.robot))
    ep = interp.run_episode("reach_touch_by_hand", scene="small_right", seed=seed)
    assert ep.goal and _touching(plant)


def test_the_fingers_of_a_hand_that_lost_contact_go_back_home_and_touch_again(plant):
    """The state a learned policy got stuck in: the ball held between fingers the touch had
    opened, no contact, the reach converged. The reflex closes them to home, 0.15 s later."""
    _touch_the_ball_on_the_right(plant)
    grasp = _right_hand(plant)
    home = grasp.home.copy()
    assert grasp.after == 15 and np.all(home < 0)  # Dexter's home hand is open a little
    plant.commands.preset(grasp.motors, home - 0.35)  # opened past home: the contact goes
    lost = None
    for tick in range(120):
        plant.step()
        if lost is None and not _touching(plant):
            lost = tick
        if lost is not None and tick < lost + 14:  # still waiting: the fingers stay open
            assert np.allclose(plant.commands.q[grasp.motors], home - 0.35)
    assert lost is not None and lost < 30
    assert np.allclose(plant.commands.q[grasp.motors], home)
    assert _touching(plant)  # the ball rests on the fingers again: the touch has its reference


def test_a_finger_closed_past_home_is_left_where_it_is(plant):
    """The readings fed by hand: contact, then none."""
    plant.reset("small_right", 0)
    grasp = _right_hand(plant)
    home = grasp.home.copy()
    shape = home + np.array([-0.35, -0.35, 0.2])  # F1 and F2 open, the thumb closed past home
    plant.commands.preset(grasp.motors, shape)
    grasp.tick(True, plant.commands, holders=())
    for _ in range(grasp.after - 1):
        grasp.tick(False, plant.commands, holders=())
    assert np.allclose(plant.commands.q[grasp.motors], shape)
    grasp.tick(False, plant.commands, holders=())
    assert np.allclose(plant.commands.q[grasp.motors], [home[0], home[1], shape[2]])


def test_a_pre_shape_keeps_the_hand_as_it_is(plant):
    plant.reset("small_right", 0)
    grasp = _right_hand(plant)
    opened = grasp.home - 0.5  # a two-handed reach opens every finger
    plant.commands.preset(grasp.motors, opened)
    grasp.tick(True, plant.commands, holders=HELD)
    for _ in range(2 * grasp.after):
        grasp.tick(False, plant.commands, holders=HELD)
    assert np.allclose(plant.commands.q[grasp.motors], opened)
    (_, shapes), = [(g, sh) for g, sh in plant._regrasps if g is grasp]
    assert [sh.ix.size for sh in shapes] == [6]  # arm_both's pre-shape holds the right fingers


def test_nothing_moves_before_the_hand_has_touched_or_while_it_touches(plant):
    plant.reset("small_right", 0)
    grasp = _right_hand(plant)
    opened = grasp.home - 0.2
    plant.commands.preset(grasp.motors, opened)
    for _ in range(40):  # never touched this episode: no grip was lost
        plant.step()
    assert np.allclose(plant.commands.q[grasp.motors], opened)
    _touch_the_ball_on_the_right(plant)
    before = plant.commands.q[grasp.motors].copy()
    for _ in range(40):  # touching: the touch controller's fingers are its own
        plant.step()
        assert _touching(plant)
    assert np.array_equal(plant.commands.q[grasp.motors], before)


@pytest.mark.parametrize("value,message", [("1.5", "whole number"), ("-3", "0 or more"),
                                           ('"soon"', "must be a number")])
def test_a_bad_regrasp_after_is_one_resource_error(dexter, tmp_path, value, message):
    d = tmp_path / "dexter"
    shutil.copytree(dexter.path, d)
    toml = d / "robot.toml"
    text = toml.read_text()
    assert text.count("regrasp_after = 15") == 2
    toml.write_text(text.replace("regrasp_after = 15", f"regrasp_after = {value}", 1))
    with pytest.raises(CblResourceError, match=f"sensors.f_hand_left.mujoco.regrasp_after.*{message}"):
        bind(load_robot(d), load_model(d / "dexter.xml"))
