"""MujocoPlant: the Plant protocol on real MuJoCo; Jacobians against finite differences."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cbl.sim
from cbl.errors import CblPlantError, CblRuntimeError
from cbl.runtime.plant import Plant
from cbl.sim.plant import MujocoPlant


@pytest.fixture(scope="module")
def plant() -> MujocoPlant:
    return cbl.sim.load("dexter")


def test_it_is_a_plant(plant, dexter):
    assert isinstance(plant, Plant)
    assert plant.robot is dexter and plant.n_motor == 24
    assert plant.control_dt == pytest.approx(0.01) and plant.substeps == 5
    assert plant.model.opt.timestep == pytest.approx(0.002)
    seen = np.concatenate([plant.motor_indices(e) for e in ("arm_left", "arm_right", "hand_left",
                                                            "hand_right", "head")])
    assert sorted(seen.tolist()) == list(range(24))
    for e in dexter.effectors:
        ix = plant.motor_indices(e)
        assert np.all(np.diff(ix) > 0)
        lo, hi = plant.motor_limits(e)
        assert lo.shape == hi.shape == ix.shape and np.all(lo < hi)
    assert np.array_equal(plant.motor_indices("arm_both"),
                          np.r_[plant.motor_indices("arm_left"), plant.motor_indices("arm_right")])


def test_rates_are_settable(dexter):
    p = cbl.sim.load(dexter, physics_hz=1000, control_hz=50)
    assert p.substeps == 20 and p.control_dt == pytest.approx(0.02)
    p.step()
    assert p.time == pytest.approx(0.02)
    with pytest.raises(CblPlantError, match="whole multiple"):
        cbl.sim.load(dexter, physics_hz=500, control_hz=300)


def test_unknown_names_are_clear_errors(plant):
    with pytest.raises(CblRuntimeError, match="no sensor 'x_sta'.*x_sat"):
        plant.signal("x_sta")
    with pytest.raises(CblRuntimeError, match="no effector 'arm_lfet'.*arm_left"):
        plant.motor_indices("arm_lfet")
    with pytest.raises(CblRuntimeError, match="no scene 'small_frnt'.*small_front"):
        plant.reset("small_frnt", 0)


def _fd(plant, effector, read, h=1e-6):
    """Finite differences of read() w.r.t. the measured joints of ``effector``."""
    m, d = plant.model, plant.data
    adr = plant.b.motors.qadr[plant.motor_indices(effector)]
    y0 = read().copy()
    J = np.zeros((y0.size, adr.size))
    for k, a in enumerate(adr):
        d.qpos[a] += h
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        J[:, k] = (read() - y0) / h
        d.qpos[a] -= h
    mujoco.mj_forward(m, d)
    return J


@pytest.mark.parametrize("effector", ["arm_left", "arm_right", "arm_both"])
def test_arm_quantity_jacobian_matches_finite_differences(plant, effector):
    plant.reset(None, 0)
    x, J = plant.quantity(effector, "x")
    x, J = x.copy(), J.copy()
    sites = plant.b.effectors[effector].sites
    assert x.shape == (3 * len(sites),) and J.shape == (x.size, 7 * len(sites))
    fd = _fd(plant, effector,
             lambda: np.concatenate([plant.b.signs * plant.data.site_xpos[s] for s in sites]))
    assert np.allclose(J, fd, atol=1e-5)
    if effector == "arm_both":  # each palm moves with its own arm only
        assert not J[:3, 7:].any() and not J[3:, :7].any()


@settings(max_examples=25, deadline=None)
@given(st.sampled_from(["arm_left", "arm_right"]), st.integers(0, 2**32 - 1))
def test_arm_quantity_jacobian_matches_finite_differences_anywhere_in_its_range(plant, effector, seed):
    """Not only at home: any configuration within the joints' limits (at the limits the
    finite difference would step outside them)."""
    plant.reset(None, 0)
    ix = plant.motor_indices(effector)
    lo, hi = plant.b.motors.lower[ix], plant.b.motors.upper[ix]
    q = np.random.default_rng(seed).uniform(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo))
    plant.data.qpos[plant.b.motors.qadr[ix]] = q
    mujoco.mj_forward(plant.model, plant.data)
    plant.refresh()
    x, J = plant.quantity(effector, "x")
    J = J.copy()
    sites = plant.b.effectors[effector].sites
    fd = _fd(plant, effector,
             lambda: np.concatenate([plant.b.signs * plant.data.site_xpos[s] for s in sites]))
    assert np.allclose(J, fd, atol=1e-5)


def test_the_quantity_is_in_the_robot_frame(plant):
    plant.reset(None, 0)
    left = plant.quantity("arm_left", "x")[0]
    right = plant.quantity("arm_right", "x")[0]
    assert left[1] < 0 < right[1]  # the robot's left is -y
    assert left[0] > 0.1 and abs(left[1] + right[1]) < 1e-9  # ahead, mirror images


def test_theta_quantities_and_the_head_sensor(plant):
    plant.reset(None, 0)
    q, J = plant.quantity("head", "theta")
    assert np.array_equal(J, np.eye(2))
    assert np.allclose(plant.signal("theta_head"), q)
    assert np.array_equal(plant.signal_jacobian("theta_head", "head"), np.eye(2))
    assert plant.signal_jacobian("theta_head", "arm_left") is None
    assert plant.quantity("hand_left", "x") is None
    assert plant.quantity("arm_left", "q") is None


def test_signal_jacobian_pairs(plant):
    plant.reset("small_front", 0)
    assert plant.signal_jacobian("x_sat", "arm_left") is None  # no motor moves the target
    assert plant.signal_jacobian("q_sat", "arm_left") is None  # the arms do not move the eyes
    assert plant.signal_jacobian("q_sat", "head").shape == (2, 2)
    A = plant.signal_jacobian("f_hand_left", "hand_left")
    assert A.shape == (3, 4) and not A[:, 0].any()  # the spread does not press
    assert np.all(np.diag(A[:, 1:]) > 0) and np.count_nonzero(A) == 3
    both = plant.signal_jacobian("f_hand_both", "hand_both")
    assert both.shape == (6, 8) and np.array_equal(both[:3, :4], A) and not both[:3, 4:].any()
    assert plant.signal_jacobian("f_hand_left", "hand_both").shape == (3, 8)
    assert plant.signal_jacobian("f_hand_left", "hand_right") is None
    assert plant.named_reference("center", "q_sat").tolist() == [160.0, 120.0]
    assert plant.named_reference("center", "q_sat") is plant.named_reference("center", "q_sat")  # made once
    assert plant.named_reference("center", "x_sat") is None
    assert plant.named_reference("somewhere", "q_sat") is None


def test_closing_a_finger_on_the_ball_raises_its_force_as_the_stiffness_model_says(plant):
    """Hold the left hand around the ball, then close the thumb a little: the force it gains
    matches the model's gain in sign and roughly in size (the ball gives a little)."""
    _grasp_front(plant)
    hand = plant.motor_indices("hand_left")
    A = plant.signal_jacobian("f_hand_left", "hand_left")
    f0 = plant.signal("f_hand_left").copy()
    dq = np.zeros(4)
    dq[3] = 0.02  # the thumb
    plant.apply(hand, dq)
    for _ in range(30):
        plant.step()
    df = plant.signal("f_hand_left") - f0
    predicted = A[2, 3] * 0.02
    assert df[2] > 0.3 * predicted and df[2] < 1.5 * predicted


def test_apply_adds_up_and_respects_limits_speed_and_following_error(plant):
    plant.reset(None, 0)
    head = plant.motor_indices("head")
    q0 = plant.commands.q[head].copy()
    plant.apply(head, np.array([0.001, 0.0]))
    plant.apply(head, np.array([0.001, 0.0]))
    plant.step()
    assert plant.commands.q[head][0] == pytest.approx(q0[0] + 0.002)
    plant.apply(head, np.array([10.0, 0.0]))  # faster than the head can turn
    plant.step()
    step = plant.b.motors.speed[head[0]] * plant.control_dt
    assert plant.commands.q[head][0] == pytest.approx(q0[0] + 0.002 + step)
    for _ in range(300):
        plant.apply(head, np.array([10.0, 10.0]))
        plant.step()
    lo, hi = plant.motor_limits("head")
    assert np.allclose(plant.commands.q[head], hi)
    measured = plant.signal("theta_head")
    assert np.all(np.abs(plant.commands.q[head] - measured) <= plant.b.motors.band[head] + 1e-12)


def test_a_blocked_joint_does_not_wind_up(plant):
    """The left hand pushing down into the table: the command leads the measured joints by
    about the band (a little more where the push bends a joint back) and stops there."""
    plant.reset(None, 0)
    arm = plant.motor_indices("arm_left")

    def push(ticks: int) -> float:
        for _ in range(ticks):
            x, J = plant.quantity("arm_left", "x")
            e = np.array([0.0, 0.0, -1.0])  # far below the table top
            plant.apply(arm, 0.05 * J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(3), e))
            plant.step()
        return float(np.max(np.abs(plant.commands.q[arm]
                                   - plant.commands.measured(plant.data)[arm])))

    early, late = push(400), push(400)
    band = float(plant.b.motors.band[arm].max())
    assert late <= early + 0.01 and late < 2 * band
    assert plant.status() is None


def test_divergence_is_a_reason_not_a_crash(dexter):
    p = cbl.sim.load(dexter)
    p.reset("small_front", 0)
    assert p.status() is None
    p.apply(p.motor_indices("head"), np.array([np.nan, 0.0]))
    p.step()
    reason = p.status()
    assert reason is not None and "\n" not in reason and "t=" in reason
    p.reset("small_front", 0)
    assert p.status() is None


def test_reset_is_seeded_and_starts_at_home(plant):
    plant.reset("small_right_moving_left", 7)
    a = (plant.presentation, plant.data.qpos.copy())
    for _ in range(20):
        plant.step()
    plant.reset("small_right_moving_left", 7)
    assert plant.presentation == a[0] and np.array_equal(plant.data.qpos, a[1])
    assert plant.time == 0.0
    plant.reset("small_right_moving_left", 8)
    assert plant.presentation != a[0]


def _grasp_front(plant) -> None:
    """The left hand closed on the small ball in front: the plant-agnostic scripted loops."""
    from cbl.kinematic.scripted import reach_step, touch_step

    plant.reset("small_front", 0)
    for _ in range(500):
        reach_step(plant, "arm_left", gain=0.1, damping=0.01)
        touch_step(plant, "hand_left", reference=2.0, gain=0.3)
        plant.step()
    f = plant.signal("f_hand_left")
    assert f is not None and np.all(np.abs(f - 2.0) < 0.3)


def test_a_tick_is_its_substeps_of_plain_mj_step_and_reads_the_new_state(dexter):
    """A tick is ``substeps`` plain mj_steps bit for bit (a held ball's holder included, set
    for the tick before its substeps); the poses read after it are those of the state it ended
    in, and the contacts and their forces (what a recorder reads) come from one and the same
    solve. The sensors, computed on a tick's last substep only, read as plain mj_steps'
    (every substep's) would."""
    p = cbl.sim.load(dexter)
    p.reset("small_left_moving_right", 3)
    m, twin = p.model, mujoco.MjData(p.model)
    what = mujoco.mjtState.mjSTATE_INTEGRATION
    state = np.zeros(mujoco.mj_stateSize(m, what))
    mujoco.mj_getState(m, p.data, state, what)
    mujoco.mj_setState(m, twin, state, what)
    arm = p.motor_indices("arm_left")
    for k in range(40):
        p.apply(arm, np.full(arm.size, 0.004 if k < 20 else -0.004))
        p.step()
        twin.ctrl[:], twin.mocap_pos[:] = p.data.ctrl, p.data.mocap_pos
        mujoco.mj_step(m, twin, p.substeps)
        assert np.array_equal(twin.qpos, p.data.qpos) and np.array_equal(twin.qvel, p.data.qvel)
        assert np.array_equal(twin.sensordata, p.data.sensordata)  # (computed once a tick)
    mujoco.mj_kinematics(m, twin)
    assert np.array_equal(twin.site_xpos, p.data.site_xpos)
    x, _ = p.quantity("arm_left", "x")
    assert np.array_equal(x, p.b.signs * p.data.site_xpos[p.b.effectors["arm_left"].sites[0]])
    p.refresh()
    p.percept()  # a camera frame: the cameras' poses of the state the tick ended in
    mujoco.mj_camlight(m, twin)
    assert np.array_equal(twin.cam_xpos, p.data.cam_xpos)
    # the contacts are the last substep's, with that substep's forces
    _grasp_front(p)
    d, f = p.data, np.zeros(6)
    before = np.zeros(mujoco.mj_stateSize(m, what))
    forces = []
    for _ in range(3):
        mujoco.mj_getState(m, d, before, what)
        p.step()
        mujoco.mj_setState(m, twin, before, what)
        mujoco.mj_step(m, twin, p.substeps - 1)
        mujoco.mj_forward(m, twin)  # the last substep's solve
        assert d.ncon == twin.ncon > 0
        assert np.array_equal(d.sensordata, twin.sensordata) and d.sensordata.any()
        assert np.array_equal(d.contact.pos, twin.contact.pos)
        for i in range(d.ncon):
            mujoco.mj_contactForce(m, d, i, f)
            got = f.copy()
            mujoco.mj_contactForce(m, twin, i, f)
            forces.append(np.allclose(got, f, rtol=0, atol=1e-9))
    assert all(forces)


def test_a_commit_keeps_the_command_within_the_band_the_speed_and_the_limits(plant):
    """The servo targets' rule, for any measured q, command and requested change: the change is
    capped at the motors' speed, the command ends no further than band from q (or where it was,
    if that is further), and within the joint limits (the two clips, written out)."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from cbl.sim.motors import Commands

    m = plant.b.motors
    n = len(m.joints)
    d = mujoco.MjData(plant.model)
    c = Commands(m, plant.control_dt, d)
    unit = st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n).map(np.array)

    @settings(max_examples=200, deadline=None)
    @given(unit, unit, st.lists(st.floats(-0.2, 0.2), min_size=n, max_size=n).map(np.array))
    def check(q01, cmd01, dq):
        span = m.upper - m.lower
        q = m.lower - 0.1 * span + 1.2 * span * q01  # a pushed joint may pass its limit
        cmd = np.clip(m.lower + span * cmd01, m.lower, m.upper)  # (lower + span may round past)
        d.qpos[m.qadr] = q
        c.q[:] = cmd
        c.pending[:] = dq
        c.commit(d)
        want = np.clip(cmd + np.clip(dq, -c.step, c.step),
                       np.minimum(q - m.band, cmd), np.maximum(q + m.band, cmd))
        want = np.clip(want, m.lower, m.upper)
        assert np.array_equal(c.q, want)
        # and what the rule is for, each on its own: never faster than the speed, never
        # against the request, never past a limit, never further from q than band or than it was
        moved = c.q - cmd
        assert np.all(np.abs(moved) <= c.step + 1e-12)
        assert np.all(moved * dq >= 0.0)
        assert np.all((m.lower <= c.q) & (c.q <= m.upper))
        assert np.all(np.abs(c.q - q) <= np.maximum(m.band, np.abs(cmd - q)) + 1e-12)
        free = (np.abs(cmd + np.clip(dq, -c.step, c.step) - q) <= m.band) & \
            (m.lower + c.step <= cmd) & (cmd <= m.upper - c.step)
        assert np.allclose(moved[free], np.clip(dq, -c.step, c.step)[free], rtol=0, atol=1e-12)
        assert not c.pending.any()
        assert np.array_equal(d.ctrl[m.servo], c.q[m.servo_motor])

    check()
