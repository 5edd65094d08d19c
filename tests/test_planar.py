"""PlanarPlant: the Plant protocol, kinematics and camera against finite differences, view and
contact, scenes, noise."""

from __future__ import annotations

import numpy as np
import pytest

from cbl.errors import CblRuntimeError
from cbl.runtime.plant import Plant
from cbl.testing import PlanarPlant, load_planar
from cbl.testing.planar import arm_kinematics, camera_projection


def test_it_is_a_plant_over_its_description():
    p = PlanarPlant()
    assert isinstance(p, Plant)
    r = load_planar()
    assert r.name == "planar" and set(r.effectors) == {"arm", "hand", "head"}
    assert set(r.sensors) == {"x_sat", "q_sat", "f_hand", "theta_head", "theta_arm"}
    assert r.sensors["f_hand"].coupled == "hand"
    assert p.n_motor == 5 and p.control_dt == 0.01
    assert [p.motor_indices(e).tolist() for e in ("arm", "hand", "head")] == [[0, 1], [2], [3, 4]]
    lo, hi = p.motor_limits("head")
    assert lo.tolist() == [-1.6, -0.3] and hi.tolist() == [1.6, 1.3]
    assert set(r.scenes) >= {"front", "hidden", "moving", "far", "absent"}


def test_arm_jacobian_matches_finite_differences():
    rng = np.random.default_rng(0)
    links = np.array([0.3, 0.25])
    for _ in range(20):
        q = rng.uniform(-2.5, 2.5, 2)
        x, J = np.zeros(3), np.zeros((3, 2))
        arm_kinematics(q, links, x, J)
        fd = np.zeros((3, 2))
        for j in range(2):
            a, b, xa, xb = q.copy(), q.copy(), np.zeros(3), np.zeros(3)
            a[j] += 1e-6
            b[j] -= 1e-6
            arm_kinematics(a, links, xa, np.zeros((3, 2)))
            arm_kinematics(b, links, xb, np.zeros((3, 2)))
            fd[:, j] = (xa - xb) / 2e-6
        assert np.allclose(J, fd, atol=1e-8)


def test_camera_jacobian_matches_finite_differences():
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(50):
        p = rng.normal(size=3) + [1.0, 0.0, -0.3]
        pan, tilt = rng.uniform(-1, 1), rng.uniform(-0.3, 1.0)
        got = camera_projection(p, pan, tilt, 200.0)
        if got is None:
            continue
        uv, J, _ = got
        fd = np.zeros((2, 2))
        for j, (dp, dt) in enumerate(((1e-6, 0.0), (0.0, 1e-6))):
            up = camera_projection(p, pan + dp, tilt + dt, 200.0)
            dn = camera_projection(p, pan - dp, tilt - dt, 200.0)
            fd[:, j] = (up[0] - dn[0]) / 2e-6
        assert np.allclose(J, fd, rtol=1e-5, atol=1e-4)
        checked += 1
    assert checked > 20


def test_camera_conventions():
    """Pan turns toward +y (the robot's right), u grows to the right, v downward."""
    ahead = camera_projection(np.array([1.0, 0.0, 0.0]), 0.0, 0.0, 200.0)[0]
    assert np.allclose(ahead, 0.0)
    right = camera_projection(np.array([1.0, 0.2, 0.0]), 0.0, 0.0, 200.0)[0]
    below = camera_projection(np.array([1.0, 0.0, -0.2]), 0.0, 0.0, 200.0)[0]
    assert right[0] > 0 and below[1] > 0
    assert np.allclose(camera_projection(np.array([1.0, 0.2, 0.0]), np.arctan(0.2), 0.0, 200.0)[0], 0.0)
    assert camera_projection(np.array([-1.0, 0.0, 0.0]), 0.0, 0.0, 200.0) is None


def test_target_in_view_or_not():
    p = PlanarPlant(scene="front", seed=1)
    assert p.signal("x_sat") is not None and p.signal("q_sat") is not None
    assert np.allclose(p.signal("x_sat"), p.target_position)
    u, v = p.signal("q_sat")
    assert 0 <= u <= 320 and 0 <= v <= 240
    assert p.signal_jacobian("q_sat", "head").shape == (2, 2)
    assert p.signal_jacobian("q_sat", "arm") is None and p.signal_jacobian("x_sat", "arm") is None
    hidden = PlanarPlant(scene="hidden", seed=1)
    assert hidden.signal("x_sat") is None and hidden.signal("q_sat") is None
    bearing = np.arctan2(hidden.target_position[1], hidden.target_position[0])
    hidden.set_configuration("head", [bearing, 0.6])
    assert hidden.signal("q_sat") is not None


def test_absent_target_undefines_every_target_signal():
    p = PlanarPlant(scene="absent")
    assert not p.target_present
    assert all(p.signal(s) is None for s in ("x_sat", "q_sat", "f_hand"))
    assert p.signal("theta_head") is not None and p.signal("theta_arm") is not None
    assert p.context()["volume"][0] == 0.0


def test_force_is_defined_only_at_the_target_and_grows_with_closure():
    p = PlanarPlant(scene="front")
    assert p.signal("f_hand") is None
    p.set_target(position=p.quantity("arm", "x")[0] + [0.02, 0.0, 0.0])
    forces = []
    for g in np.linspace(0.05, 1.45, 7):  # inside the limits, for the differences
        p.set_configuration("hand", [g])
        forces.append(float(p.signal("f_hand")[0]))
        J = p.signal_jacobian("f_hand", "hand")[0, 0]
        p.set_configuration("hand", [g + 1e-6])
        up = p.signal("f_hand")[0]
        p.set_configuration("hand", [g - 1e-6])
        assert np.isclose(J, (up - p.signal("f_hand")[0]) / 2e-6, rtol=1e-5)
    assert all(b > a for a, b in zip(forces, forces[1:]))
    assert forces[0] < 0.5 and forces[-1] > 5.0
    p.set_target(position=[0.0, 0.5, 0.0])
    assert p.signal("f_hand") is None


def test_apply_adds_up_and_clips_to_the_limits():
    p = PlanarPlant()
    q0 = p.q.copy()
    p.apply(np.array([3, 4]), np.array([0.1, -0.1]))
    p.apply(np.array([3]), np.array([0.05]))
    assert np.allclose(p.q[3:5] - q0[3:5], [0.15, -0.1])
    p.apply(np.array([0, 2]), np.array([100.0, -100.0]))
    assert p.q[0] == 2.8 and p.q[2] == 0.0
    assert np.allclose(p.signal("theta_head"), q0[3:5])  # signals refresh at step
    p.step()
    assert np.allclose(p.signal("theta_head"), p.q[3:5])


def test_step_advances_time_and_moves_a_moving_target():
    p = PlanarPlant(scene="moving", seed=2)
    assert 0.02 <= p.target_velocity[1] <= 0.04
    start = p.target_position.copy()
    for _ in range(100):
        p.step()
    assert np.isclose(p.time, 1.0)
    assert np.allclose(p.target_position, start + p.target_velocity * 1.0)
    assert p.context()["motion"] == "right"


def test_reset_is_seeded_and_scenes_are_checked():
    a, b = PlanarPlant(scene="front", seed=5), PlanarPlant(scene="front", seed=5)
    assert np.array_equal(a.target_position, b.target_position)
    b.reset("front", 6)
    assert not np.array_equal(a.target_position, b.target_position)
    assert 0.35 <= b.target_position[0] <= 0.42 and b.time == 0.0
    with pytest.raises(CblRuntimeError, match="no scene 'frnt'.*front"):
        a.reset("frnt", 0)


def test_noise_changes_per_tick_not_within_a_tick():
    p = PlanarPlant(scene="front", noise={"x_sat": 0.01, "q_sat": 2.0}, seed=3)
    first = p.signal("x_sat").copy()
    assert np.array_equal(first, p.signal("x_sat"))
    assert not np.allclose(first, p.target_position)
    p.step()
    assert not np.array_equal(first, p.signal("x_sat"))
    clean = PlanarPlant(scene="front", seed=3)
    assert np.array_equal(clean.signal("x_sat"), clean.target_position)


def test_references_quantities_context_and_errors():
    p = PlanarPlant(scene="front")
    assert np.allclose(p.named_reference("center", "q_sat"), [160, 120])
    assert p.named_reference("center", "x_sat") is None
    x, J = p.quantity("arm", "x")
    assert x.shape == (3,) and J.shape == (3, 2) and x[2] == 0.0
    th, I = p.quantity("head", "theta")
    assert np.allclose(th, p.q[3:5]) and np.allclose(I, np.eye(2))
    assert p.quantity("head", "x") is None
    ctx = p.context()
    assert set(ctx) == {"position", "velocity", "volume", "locale", "motion"}
    assert ctx["motion"] == "still" and ctx["locale"] in ("left", "right")
    assert p.status() is None
    with pytest.raises(CblRuntimeError, match="no sensor 'x_sta'.*x_sat"):
        p.signal("x_sta")
    with pytest.raises(CblRuntimeError, match="no effector 'hands'.*hand"):
        p.motor_indices("hands")
