"""The kinematic Dexter's arms: forward kinematics, the analytic Jacobian, the mirror image."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cbl.kinematic.arm import MIRROR_SIGN, ArmGeometry, ArmKinematics, mirror_limits
from cbl.kinematic.model import DexterModel

M = DexterModel()
LOW, HIGH = np.array(M.arm_low), np.array(M.arm_high)
angles = st.lists(st.floats(-1.0, 1.0), min_size=7, max_size=7).map(
    lambda u: LOW + (np.array(u) + 1.0) / 2.0 * (HIGH - LOW))


def finite_difference(arm: ArmKinematics, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    J = np.zeros((3, 7))
    for k in range(7):
        d = np.zeros(7)
        d[k] = h
        arm.update(q + d)
        plus = arm.cp.copy()
        arm.update(q - d)
        J[:, k] = (plus - arm.cp) / (2 * h)
    return J


@settings(max_examples=60, deadline=None)
@given(q=angles, side=st.sampled_from(["left", "right"]))
def test_jacobian_matches_finite_differences(q, side):
    arm = ArmKinematics(M.arm(side))
    arm.update(q)
    J = arm.jac.copy()
    assert np.allclose(J, finite_difference(arm, q), atol=1e-7)


@settings(max_examples=40, deadline=None)
@given(q=angles)
def test_right_arm_is_the_mirror_image_of_the_left(q):
    left, right = ArmKinematics(M.arm("left")), ArmKinematics(M.arm("right"))
    left.update(q)
    right.update(q * MIRROR_SIGN)
    mirror = np.array([1.0, -1.0, 1.0])
    assert np.allclose(right.cp, left.cp * mirror)
    assert np.allclose(right.elbow, left.elbow * mirror)
    # the mirrored Jacobian: rows mirror in y, columns of the z joints flip
    assert np.allclose(right.jac, mirror[:, None] * left.jac * MIRROR_SIGN[None, :])


@settings(max_examples=30, deadline=None)
@given(q=angles)
def test_link_lengths_hold_and_wrist_roll_does_not_move_the_control_point(q):
    arm = ArmKinematics(M.arm("left"))
    arm.update(q)
    g = M.arm("left")
    assert np.isclose(np.linalg.norm(arm.elbow - np.array(g.shoulder)), g.upper)
    assert np.isclose(np.linalg.norm(arm.wrist - arm.elbow), g.forearm)
    assert np.isclose(np.linalg.norm(arm.cp - arm.wrist), g.hand)
    assert np.allclose(arm.jac[:, 6], 0.0)


def test_hanging_arm_at_zero():
    arm = ArmKinematics(ArmGeometry((0.0, -0.25, 1.3), 0.55, 0.3, 0.13, False))
    arm.update(np.zeros(7))
    assert np.allclose(arm.cp, [0.0, -0.25, 1.3 - 0.98])


def test_rest_posture_is_in_front_of_each_shoulder():
    for side, sign in (("left", -1), ("right", 1)):
        arm = ArmKinematics(M.arm(side))
        rest = np.array(M.arm_rest) * (MIRROR_SIGN if side == "right" else 1.0)
        arm.update(rest)
        assert arm.cp[0] > 0.2 and sign * arm.cp[1] > 0.25
        assert np.linalg.svd(arm.jac, compute_uv=False).min() > 0.1  # well away from singular


def test_mirror_limits_swap_and_negate_the_z_joints():
    lo, hi = mirror_limits(LOW, HIGH)
    z = MIRROR_SIGN < 0
    assert np.allclose(lo[z], -HIGH[z]) and np.allclose(hi[z], -LOW[z])
    assert np.allclose(lo[~z], LOW[~z]) and np.allclose(hi[~z], HIGH[~z])
