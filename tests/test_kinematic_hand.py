"""Fingertip contact of the kinematic hand: the spring model, its Jacobians, the push."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cbl.kinematic.hand import NO_CONTACT, contact
from cbl.kinematic.model import DexterModel

G = DexterModel().hand()
flex = st.floats(-0.8, 0.55)


def tip_distance(beta: float, distance: float) -> float:
    rho = G.base - G.finger * math.sin(beta)
    z = G.finger * math.cos(beta)
    return math.hypot(rho, z - (G.palm_to_cp + distance))


def test_far_ball_no_contact():
    assert contact(G, 0.3, 0.3, 0.3, 0.5, 0.04) is NO_CONTACT


def test_force_is_the_spring_on_the_penetration():
    c = contact(G, 0.2, 0.3, 0.4, 0.0, 0.04)
    for i, b in enumerate((0.2, 0.3, 0.4)):
        depth = 0.04 - tip_distance(b, 0.0)
        assert depth > 0
        assert math.isclose(c.force[i], G.stiffness * depth)
    assert c.touching == 3


def test_closing_the_fingers_around_a_small_ball_raises_the_force():
    lo = contact(G, 0.3, 0.3, 0.3, 0.0, 0.035).force[0]
    hi = contact(G, 0.4, 0.4, 0.4, 0.0, 0.035).force[0]
    assert hi > lo > 0


@settings(max_examples=80, deadline=None)
@given(b=st.tuples(flex, flex, flex), distance=st.floats(0.0, 0.2), radius=st.floats(0.03, 0.15))
def test_jacobians_match_finite_differences(b, distance, radius):
    c = contact(G, *b, distance, radius)
    h = 1e-7
    for i in range(3):
        up = list(b)
        dn = list(b)
        up[i] += h
        dn[i] -= h
        fu, fd = contact(G, *up, distance, radius), contact(G, *dn, distance, radius)
        if (fu.force[i] > 0) == (fd.force[i] > 0) == (c.force[i] > 0):  # not at the contact edge
            assert math.isclose((fu.force[i] - fd.force[i]) / (2 * h), c.dforce[i],
                                rel_tol=1e-4, abs_tol=1e-3)
    fu = contact(G, *b, distance + h, radius)
    fd = contact(G, *b, max(0.0, distance - h), radius)
    if distance > h and all((x > 0) == (y > 0) for x, y in zip(fu.force, fd.force)):
        num = (np.array(fu.force) - np.array(fd.force)) / (2 * h)
        assert np.allclose(num, c.dforce_dD, rtol=1e-4, atol=1e-3)


def test_pushes_point_from_the_hand_into_the_ball():
    # a large ball just ahead of the fingertips: the tips press it away from the palm
    c = contact(G, 0.35, 0.35, 0.35, 0.135, 0.13)
    assert c.touching == 3 and c.push > 0
    # the palm inside the ball pushes too
    deep = contact(G, 0.35, 0.35, 0.35, 0.02, 0.13)
    assert deep.push > c.push


