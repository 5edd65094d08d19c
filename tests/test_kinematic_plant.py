"""The kinematic Dexter implements the Plant protocol exactly (cbl/runtime/plant.py)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from cbl.errors import CblResourceError, CblUsageError
from cbl.kinematic import KinematicPlant, load
from cbl.kinematic.scripted import reach_step
from cbl.runtime.plant import Plant

SIZES = {"arm_left": 7, "arm_right": 7, "arm_both": 14, "hand_left": 4, "hand_right": 4,
         "hand_both": 8, "head": 2}
SIGNAL_SIZES = {"x_sat": 3, "q_sat": 2, "f_hand_left": 3, "f_hand_right": 3, "f_hand_both": 6,
                "theta_head": 2}


@pytest.fixture
def plant(dexter):
    return KinematicPlant(dexter)


def test_is_a_plant(plant, dexter):
    assert isinstance(plant, Plant)
    assert plant.robot is dexter and plant.n_motor == 24 and plant.control_dt == 0.01
    from cbl.plants import make_plant

    assert isinstance(make_plant("kinematic", dexter), KinematicPlant)


def test_motor_vector(plant):
    seen = []
    for e, n in SIZES.items():
        idx = plant.motor_indices(e)
        assert idx.size == n and np.all(np.diff(idx) > 0)
        lo, hi = plant.motor_limits(e)
        assert lo.shape == hi.shape == (n,) and np.all(lo < hi)
        if not e.endswith("both"):
            seen.extend(idx.tolist())
    assert sorted(seen) == list(range(24))
    for both, (a, b) in (("arm_both", ("arm_left", "arm_right")),
                         ("hand_both", ("hand_left", "hand_right"))):
        assert np.array_equal(plant.motor_indices(both),
                              np.concatenate([plant.motor_indices(a), plant.motor_indices(b)]))
    assert np.all((plant.q >= plant.low) & (plant.q <= plant.high))


def test_time_advances_per_tick_and_resets(plant):
    plant.reset("small_front", 0)
    for _ in range(3):
        plant.step()
    assert np.isclose(plant.time, 0.03)
    plant.reset("small_front", 0)
    assert plant.time == 0.0


def test_signals_have_their_sizes_or_are_none(plant):
    plant.reset(None, 0)
    for s in ("x_sat", "q_sat", "f_hand_left", "f_hand_right", "f_hand_both"):
        assert plant.signal(s) is None
    assert plant.signal("theta_head").shape == (2,)
    plant.reset("small_front", 1)
    assert plant.signal("x_sat").shape == (3,) and plant.signal("q_sat").shape == (2,)
    assert plant.named_reference("center", "q_sat").tolist() == [160.0, 120.0]
    assert plant.named_reference("center", "x_sat") is None
    assert plant.named_reference("sampled", "q_sat") is None


def test_quantities(plant):
    plant.reset("large_center", 0)
    for side in ("left", "right"):
        x, J = plant.quantity(f"arm_{side}", "x")
        assert x.shape == (3,) and J.shape == (3, 7)
    x, J = plant.quantity("arm_both", "x")
    assert x.shape == (6,) and J.shape == (6, 14)
    # both palms beside the object: offset toward each other by the perceived radius + grip
    s = plant.perception.r_hat + plant.model.grip_offset
    assert np.allclose(x[:3], plant.arm("left").cp + [0, s, 0])
    assert np.allclose(x[3:], plant.arm("right").cp - [0, s, 0])
    assert np.allclose(J[:3, 7:], 0) and np.allclose(J[3:, :7], 0)
    q, I = plant.quantity("head", "theta")
    assert np.array_equal(q, plant.q[22:]) and np.array_equal(I, np.eye(2))
    assert plant.quantity("head", "x") is None and plant.quantity("hand_left", "f") is None


def test_jacobian_structure(plant):
    plant.reset("small_front", 0)
    for s in SIGNAL_SIZES:
        for e in SIZES:
            J = plant.signal_jacobian(s, e)
            mine = (s == "q_sat" and e == "head") or (s == "theta_head" and e == "head") or (
                s.startswith("f_hand") and e.split("_")[0] in ("arm", "hand")
                and (s.endswith("both") or e.endswith("both") or s.split("_")[-1] == e.split("_")[-1]))
            if not mine:
                assert J is None, (s, e)
            else:
                assert J is not None and J.shape == (SIGNAL_SIZES[s], SIZES[e]), (s, e)


def touching_plant(dexter, scene, arm, seed=0, ticks=300):
    p = KinematicPlant(dexter)
    p.reset(scene, seed)
    for _ in range(ticks):
        reach_step(p, arm)
        p.step()
    return p


def numeric_jacobian(p, sensor, effector, h=1e-6):
    idx = p.motor_indices(effector)
    q0 = p.q.copy()
    cols = []
    for i in idx:
        vals = []
        for d in (h, -h):
            p.q[:] = q0
            p.q[i] += d
            p.invalidate()
            vals.append(p.signal(sensor).copy())
        cols.append((vals[0] - vals[1]) / (2 * h))
    p.q[:] = q0
    p.invalidate()
    return np.column_stack(cols)


def test_jacobians_match_finite_differences(dexter):
    p = touching_plant(dexter, "small_front", "arm_left")
    for s, e in [("f_hand_left", "hand_left"), ("f_hand_left", "arm_left"),
                 ("f_hand_left", "hand_both"), ("f_hand_left", "arm_both"), ("q_sat", "head")]:
        assert p.signal(s) is not None, s
        J = p.signal_jacobian(s, e).copy()
        num = numeric_jacobian(p, s, e)
        assert np.allclose(J, num, rtol=1e-4, atol=1e-3), (s, e, J, num)
    assert np.array_equal(p.signal_jacobian("theta_head", "head"), np.eye(2))


def one_tick_response(p, sensor, effector, h=1e-5):
    """d signal / d command over one tick, the ball free to settle (a squeeze moves it)."""
    q0, pos, vel = p.q.copy(), p.ball.position.copy(), p.ball.velocity.copy()

    def replay(k):
        p.q[:], p.ball.position[:], p.ball.velocity[:] = q0, pos, vel
        p.invalidate()
        for side in ("left", "right"):
            p._prev_cp[side][:] = p.arm(side).cp
        dq = np.zeros(p.motor_indices(effector).size)
        if k is not None:
            dq[k] = h
        p.apply(p.motor_indices(effector), dq)
        p.step()
        return p.signal(sensor).copy()

    base = replay(None)
    return np.column_stack([(replay(k) - base) / h for k in range(p.motor_indices(effector).size)])


def test_squeeze_jacobians_include_the_ball_settling(dexter):
    p = touching_plant(dexter, "large_center", "arm_both")
    assert p.grasp() is not None
    for s, e in [("f_hand_both", "hand_both"), ("f_hand_both", "arm_both"),
                 ("f_hand_right", "hand_right"), ("f_hand_left", "arm_left")]:
        J = p.signal_jacobian(s, e).copy()
        got = one_tick_response(p, s, e)
        scale = np.abs(J).max()
        assert np.abs(J - got).max() < 0.1 * scale, (s, e, J, got)
        if s == "f_hand_both" and e == "hand_both":  # the left's flexion moves the right's forces
            assert np.abs(J[3:, 1:4]).max() > 0.1 * scale


def test_a_squeeze_leaves_nothing_in_the_jacobians_of_the_next_touch(dexter):
    """The coupled terms of a two-handed squeeze are not left in a Jacobian once the hands
    let go: the next episode's one-handed touch on the same plant has the Jacobian a fresh
    plant gives (what --resume on a new process relies on, and the control law reads)."""
    p = touching_plant(dexter, "large_center", "arm_both")
    assert p.grasp() is not None and np.abs(p.signal_jacobian("f_hand_both", "hand_both")[3:, 1:4]).max() > 0
    p.reset("small_front", 0)
    for _ in range(300):
        reach_step(p, "arm_left")
        p.step()
    fresh = touching_plant(dexter, "small_front", "arm_left")
    for s, e in [("f_hand_both", "hand_both"), ("f_hand_both", "arm_both"), ("f_hand_left", "arm_left")]:
        assert np.array_equal(p.signal_jacobian(s, e), fresh.signal_jacobian(s, e)), (s, e)


def test_apply_adds_up_and_the_limits_hold(plant):
    plant.reset(None, 0)
    head = plant.motor_indices("head")
    q0 = plant.q[22:].copy()
    plant.apply(head, np.array([0.004, 0.0]))
    plant.apply(head, np.array([0.004, -0.002]))
    plant.step()
    assert np.allclose(plant.q[22:], q0 + [0.008, -0.002])
    for _ in range(200):
        plant.apply(head, np.array([1.0, 1.0]))
        plant.step()
    assert np.allclose(plant.q[22:], plant.high[22:])


def test_speed_limit_keeps_the_direction(plant):
    plant.reset(None, 0)
    arm = plant.motor_indices("arm_left")
    q0 = plant.q[:7].copy()
    cmd = np.array([0.5, -0.25, 0.0, 0.1, 0.0, 0.0, 0.0])
    plant.apply(arm, cmd)
    plant.step()
    dq = plant.q[:7] - q0
    assert np.isclose(np.abs(dq).max(), plant.model.arm_speed * plant.control_dt)
    assert np.allclose(dq / np.abs(dq).max(), cmd / np.abs(cmd).max())


def test_each_hand_stays_on_its_side(plant):
    plant.reset("small_right", 0)  # a ball out of the left hand's side
    for _ in range(400):
        reach_step(plant, "arm_left")
        plant.step()
        assert plant.arm("left").cp[1] <= -plant.model.midline_margin + 1e-3
    assert plant.signal("f_hand_left") is None


def test_reset_is_seeded(plant, dexter):
    plant.reset("small_left_moving_right", 7)
    a = (plant.ball.radius, plant.ball.position.copy(), plant.ball.velocity.copy())
    other = KinematicPlant(dexter)
    other.reset("small_left_moving_right", 7)
    assert a[0] == other.ball.radius and np.array_equal(a[1], other.ball.position)
    other.reset("small_left_moving_right", 8)
    assert a[0] != other.ball.radius
    plant.reset("small_left_moving_right", 7)
    assert np.array_equal(plant.q, plant.body.rest)


def test_status_reports_a_non_finite_command_instead_of_raising(plant):
    plant.reset("small_front", 0)
    assert plant.status() is None
    plant.apply(plant.motor_indices("arm_left"), np.full(7, np.nan))
    plant.step()
    assert "not finite" in plant.status()
    plant.reset("small_front", 0)
    assert plant.status() is None


def test_bad_names_and_options_are_clear_errors(plant, dexter):
    with pytest.raises(CblResourceError, match="arm_left"):
        plant.motor_indices("arm_lft")
    with pytest.raises(CblResourceError, match="x_sat"):
        plant.signal("x_sta")
    with pytest.raises(CblResourceError, match="head"):
        plant.signal_jacobian("q_sat", "haed")
    with pytest.raises(CblResourceError, match="small_front"):
        plant.reset("small_frnt", 0)
    with pytest.raises(CblUsageError, match="pixel_noise"):
        load(dexter, pixel_nois=1.0)
    with pytest.raises(CblUsageError):
        load(dexter, arm_speed=-1.0)


@pytest.mark.parametrize("option, words", [
    ({"held_radius": -1.0}, "held_radius must be > 0"),  # (every ball would lie free)
    ({"image_width": 0}, "image_width must be a whole number of pixels >= 2"),  # (blind)
    ({"near": -1.0}, "near must be > 0"),
    ({"palm_stiffness": -5.0}, "palm_stiffness must be > 0"),
    ({"grip_offset": -0.1}, "grip_offset must be >= 0"),
    ({"fovy": 200.0}, "fovy must be between 0 and 180 degrees"),
    ({"fovy": "60"}, "fovy must be a number, not '60'"),  # (a TypeError before)
    ({"held_radius": None}, "held_radius must be a number"),
])
def test_an_option_out_of_its_range_is_refused(dexter, option, words):
    with pytest.raises(CblUsageError, match=words):
        load(dexter, **option)


def test_refuses_a_robot_that_is_not_dexter():
    from cbl.testing.planar import load_planar

    with pytest.raises(CblResourceError, match="models Dexter"):
        KinematicPlant(load_planar())


def test_imports_neither_mujoco_nor_rerun():
    code = ("import sys; sys.modules['mujoco'] = None; sys.modules['rerun'] = None\n"
            "import cbl.kinematic, cbl.kinematic.scripted\n"
            "from cbl.robot import robot_by_name\n"
            "p = cbl.kinematic.load(robot_by_name('dexter')); p.reset('small_front', 0); p.step()\n"
            "print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and "ok" in out.stdout, out.stderr


def test_a_recording_sees_the_arms_and_the_ball_in_the_mujoco_recordings_frame(dexter):
    """scene_points: each arm from shoulder to control point and the ball's centre, mirrored in
    y as the MuJoCo plant's world is (a ball on the robot's left, y < 0, shows at y > 0)."""
    p = KinematicPlant(dexter)
    p.reset("small_left", 0)
    pts = p.scene_points()
    assert set(pts) == {"arm_left", "arm_right", "ball"}
    assert p.ball.position[1] < 0 < pts["ball"][1]
    left = pts["arm_left"]
    assert left.shape == (4, 3) and np.allclose(left[3], p.arm("left").cp * [1, -1, 1])
    assert pts["arm_left"][0, 1] > 0 > pts["arm_right"][0, 1]  # the left shoulder on world +y
