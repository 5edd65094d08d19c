"""The Dexter MJCF model and its bindings: loads clean, every name resolves, errors are clear."""

from __future__ import annotations

import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest

from cbl.errors import CblPlantError, CblResourceError
from cbl.robot import load_robot
from cbl.sim.binding import bind
from cbl.sim.model import load_model


@pytest.fixture(scope="module")
def model(dexter) -> mujoco.MjModel:
    return load_model(dexter.path / "dexter.xml")


def test_model_loads_without_warnings(dexter, model):
    heard: list[str] = []
    old = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(heard.append)
    try:
        d = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, d, model.key("home").id)
        mujoco.mj_forward(model, d)
        mujoco.mj_step(model, d, 50)
    finally:
        mujoco.set_mju_user_warning(old)
    assert heard == []
    assert all(w.number == 0 for w in d.warning)


def test_model_is_the_described_robot(model):
    assert model.opt.timestep == pytest.approx(0.002)
    hinges = [model.joint(i).name for i in range(model.njnt)
              if model.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE]
    for side in ("left", "right"):
        assert [j for j in hinges if j.startswith(f"{side}_j")] == [f"{side}_j{i}" for i in range(1, 8)]
        assert {f"{side}_f1_spread", f"{side}_f2_spread", f"{side}_f1_flex", f"{side}_f2_flex",
                f"{side}_f3_flex"} <= set(hinges)
    assert model.cam_resolution[model.cam("head_cam_left").id].tolist() == [320, 240]
    base = model.cam_pos[model.cam("head_cam_left").id] - model.cam_pos[model.cam("head_cam_right").id]
    assert np.linalg.norm(base) == pytest.approx(0.1)
    assert model.cam_fovy[model.cam("head_cam_left").id] == pytest.approx(60.0)
    # every joint is limited (radians: no range wider than a turn) and servoed
    assert np.all(model.jnt_limited[model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE])
    assert np.all(np.abs(model.jnt_range) < 2 * np.pi)
    assert model.nu == len(hinges)


def test_robot_links_do_not_collide_with_each_other(model):
    robot = [g for g in range(model.ngeom) if model.geom_contype[g] == 2]
    assert len(robot) > 30
    for g in robot:
        assert model.geom_contype[g] & model.geom_conaffinity[robot[0]] == 0
    table = model.geom("table_top").id
    assert model.geom_contype[robot[0]] & model.geom_conaffinity[table]


def test_every_description_name_binds(dexter, model):
    b = bind(dexter, model)
    assert len(b.motors.joints) == 24
    assert b.effectors["arm_left"].motors.tolist() == list(range(7))
    assert b.effectors["arm_both"].motors.tolist() == list(range(14))
    assert b.effectors["hand_both"].motors.size == 8
    assert b.effectors["head"].motors.size == 2
    assert len(b.effectors["arm_both"].sites) == 2
    assert b.touch["f_hand_both"].adr.size == 6
    assert set(b.sources) == set(dexter.sensors)
    assert {"small_ball", "large_ball"} == set(b.objects)
    # the coupled spread: one motor drives both spread servos
    spread = dexter.effectors["hand_left"].plant["mujoco"]["joints"][0]
    k = b.motors.joints.index(spread)
    assert np.count_nonzero(b.motors.servo_motor == k) == 2


def _copy_robot(dexter, tmp_path: Path) -> Path:
    d = tmp_path / "dexter"
    shutil.copytree(dexter.path, d)
    return d


def test_a_bad_mjcf_is_one_plant_error(tmp_path):
    f = tmp_path / "bad.xml"
    f.write_text("<mujoco><worldbody><geom type='sphre' size='1'/></worldbody></mujoco>")
    with pytest.raises(CblPlantError, match=r"bad.xml: not a valid MJCF model.*sphre"):
        load_model(f)
    with pytest.raises(CblPlantError, match="no such MJCF file"):
        load_model(tmp_path / "missing.xml")


def test_a_missing_name_is_one_resource_error(dexter, tmp_path):
    d = _copy_robot(dexter, tmp_path)
    toml = d / "robot.toml"
    toml.write_text(toml.read_text().replace('site = "left_cp"', 'site = "left_cpp"'))
    with pytest.raises(CblResourceError) as e:
        bind(load_robot(d), load_model(d / "dexter.xml"))
    msg = str(e.value)
    assert "robot.toml" in msg and "effectors.arm_left.mujoco.site" in msg
    assert "left_cpp" in msg and "left_cp" in msg.split("did you mean")[1]


def test_a_scene_no_object_can_present_is_refused_when_the_model_is_bound(dexter, tmp_path):
    """Its radius range must lie in one [mujoco.objects] range: else a run failed at the first
    episode drawing it (31 episodes in, leaving unfinished progress)."""
    d = _copy_robot(dexter, tmp_path)
    toml = d / "robot.toml"
    text = toml.read_text()
    i = text.index("[scenes.large_center]")
    j = text.index("radius = ", i)
    toml.write_text(text[:j] + "radius = [0.22, 0.25]" + text[text.index("\n", j):])
    with pytest.raises(CblResourceError, match=r"scenes.large_center.radius.*no object's radius range"):
        bind(load_robot(d), load_model(d / "dexter.xml"))


def test_a_joint_without_a_servo_is_an_error(dexter, tmp_path):
    d = _copy_robot(dexter, tmp_path)
    xml = d / "dexter.xml"
    text = xml.read_text()
    xml.write_text(text.replace('<position name="head_pan_a" joint="head_pan"',
                                '<position name="head_pan_a" joint="head_tilt"'))
    with pytest.raises(CblResourceError, match="head_pan.*needs exactly one position servo"):
        bind(load_robot(d), load_model(xml))


def test_servos_hold_the_home_posture_for_two_seconds(model):
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key("home").id)
    q0 = d.qpos.copy()
    mujoco.mj_step(model, d, 1000)
    hinge = np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE)
    adr = model.jnt_qposadr[hinge]
    assert np.max(np.abs(d.qpos[adr] - q0[adr])) < 0.01
    assert np.max(np.abs(d.qvel[model.jnt_dofadr[hinge]])) < 1e-3
    assert all(w.number == 0 for w in d.warning)


@pytest.mark.parametrize("edit,message", [
    ("left_f1_flex = -0.8,", r"key 'effectors\.arm_both\.mujoco\.preshape': 'left_f1_flexx' is not a motor "
                             r"joint; did you mean left_f1_flex"),
    ("left_f2_flex = -0.8,", r"preshape\.left_f2_flex': -9 is outside the joint's range -1\.5\.\.0\.7"),
])
def test_a_bad_preshape_is_one_resource_error(dexter, tmp_path, edit, message):
    d = _copy_robot(dexter, tmp_path)
    toml = d / "robot.toml"
    bad = {"left_f1_flex = -0.8,": "left_f1_flexx = -0.8,", "left_f2_flex = -0.8,": "left_f2_flex = -9,"}[edit]
    text = toml.read_text()
    assert edit in text
    toml.write_text(text.replace(edit, bad, 1))
    with pytest.raises(CblResourceError, match=message):
        bind(load_robot(d), load_model(d / "dexter.xml"))


def test_a_bad_lost_below_is_one_resource_error(dexter, tmp_path):
    d = _copy_robot(dexter, tmp_path)
    toml = d / "robot.toml"
    text = toml.read_text()
    assert "lost_below = 0.55" in text
    toml.write_text(text.replace("lost_below = 0.55", 'lost_below = "low"'))
    with pytest.raises(CblResourceError, match=r"mujoco\.objects\.large_ball\.lost_below"):
        bind(load_robot(d), load_model(d / "dexter.xml"))
