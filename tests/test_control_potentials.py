"""The quadratic family and its references: phi and J = dphi/dtau against finite differences,
on random linear and nonlinear maps and on the planar plant; errors for bad definitions."""

from __future__ import annotations

from typing import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cbl.control.potentials import KINDS, make_potential
from cbl.control.primitive import Primitive
from cbl.control.sampled import SampleMemory
from cbl.errors import CblRuntimeError
from cbl.lang.checked import PotentialDef
from cbl.testing import Map, MapPlant, PlanarPlant, make_robot

H = 1e-6


def pot(ref=None, name="p") -> PotentialDef:
    return PotentialDef(name, "x", "theta", "quadratic", {} if ref is None else {"reference": ref})


def fd_grad(prim: Primitive, q: np.ndarray, put: Callable[[np.ndarray], None]) -> np.ndarray:
    """Central differences of phi over the primitive's motor variables."""
    out = np.zeros(prim.indices.size)
    for k, j in enumerate(prim.indices):
        x = q.copy()
        x[j] += H
        put(x)
        prim.evaluate()
        up = prim.phi
        x[j] -= 2 * H
        put(x)
        prim.evaluate()
        out[k] = (up - prim.phi) / (2 * H)
    put(q)
    return out


def nonlinear(A: np.ndarray, b: np.ndarray, c: np.ndarray) -> Map:
    """q -> c * tanh(A q) + b: smooth, far from linear at the scales drawn."""
    return Map(lambda q: c * np.tanh(A @ q) + b,
               lambda q: (c * (1 - np.tanh(A @ q) ** 2))[:, None] * A)


@st.composite
def map_plants(draw):
    """A plant with 2 effectors over random maps: sensor s (m values) moved by both, a
    configuration sensor c of effector e0, a stacked quantity of e0 (k copies of s's size)."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n0, n1, m, k = (int(rng.integers(1, 5)), int(rng.integers(1, 4)),
                    int(rng.integers(1, 4)), int(rng.integers(1, 3)))
    n = n0 + n1
    linear = draw(st.booleans())
    unmoved = draw(st.booleans())  # then e0 does not move s, and the plant says so

    def one(rows: int, zero_e0: bool = False) -> Map:
        A, b = rng.normal(size=(rows, n)), rng.normal(size=rows)
        if zero_e0:
            A[:, :n0] = 0.0
        if linear:
            return Map(lambda q: A @ q + b, lambda q: A)
        return nonlinear(A, b, rng.uniform(0.5, 2.0, rows))

    sel = np.zeros((n0, n))
    sel[:, :n0] = np.eye(n0)
    robot = make_robot("maps", {"s": "x", "c": "theta"}, ["e0", "e1"])
    plant = MapPlant(robot, n, {"e0": range(n0), "e1": range(n0, n)},
                     {"s": one(m, unmoved), "c": Map(lambda q: sel @ q, lambda q: sel)},
                     quantities={("e0", "x"): one(k * m)},
                     named={("center", "s"): rng.normal(size=m)},
                     q=rng.normal(size=n) * 0.7,
                     unmoved=frozenset({("s", "e0")}) if unmoved else frozenset())
    return plant, m, rng


def references(m: int, rng: np.random.Generator):
    yield "number", float(rng.normal()), "s", "e1"
    yield "vector", tuple(float(x) for x in rng.normal(size=m)), "s", "e1"
    yield "center", "center", "s", "e1"
    yield "sampled", "sampled", "c", "e0"
    yield "default", None, "s", "e0"


@settings(max_examples=40, deadline=None)
@given(map_plants())
def test_every_reference_kind_has_the_finite_difference_gradient(case):
    plant, m, rng = case

    def put(x: np.ndarray) -> None:
        plant.q[:] = x

    for label, ref, sensor, effector in references(m, rng):
        if ref is not None and (sensor, effector) in plant.unmoved:
            continue
        prim = Primitive(pot(ref), sensor, effector, plant, rng=np.random.default_rng(1))
        assert prim.evaluate(), label
        grad = prim.grad.copy()
        fd = fd_grad(prim, plant.q.copy(), put)
        assert np.allclose(grad, fd, rtol=1e-5, atol=1e-6 * max(1.0, prim.phi)), label


def test_phi_is_half_the_squared_error_for_each_reference():
    robot = make_robot("m", {"s": "x", "c": "theta"}, ["e"])
    plant = MapPlant(robot, 2, {"e": [0, 1]},
                     {"s": Map(lambda q: q + np.array([1.0, 2.0]), lambda q: np.eye(2)),
                      "c": Map(lambda q: q.copy(), lambda q: np.eye(2))},
                     quantities={("e", "x"): Map(lambda q: np.r_[q, q], lambda q: np.r_[np.eye(2), np.eye(2)])},
                     named={("center", "s"): np.array([1.0, 1.0])})
    plant.unmoved = frozenset({("s", "e")})  # the default reference subtracts no signal Jacobian
    cases = [(0.5, "s", 0.5 * (0.5**2 + 1.5**2)), ((1.0, 0.0), "s", 0.5 * 4.0),
             ("center", "s", 0.5 * 1.0), (None, "s", 0.5 * (1 + 4) * 2)]
    for ref, sensor, phi in cases:
        if ref is not None:
            plant.unmoved = frozenset()
        prim = Primitive(pot(ref), sensor, "e", plant)
        prim.evaluate()
        assert np.isclose(prim.phi, phi), ref


def test_default_reference_tiles_the_sensor_over_stacked_points():
    """arm_both's x quantity stacks two palms (6 values) against a 3-value target."""
    robot = make_robot("m", {"x_sat": "x"}, ["arm_both"])
    target = np.array([0.5, 0.0, 0.8])
    palms = Map(lambda q: q.copy(), lambda q: np.eye(6))
    plant = MapPlant(robot, 6, {"arm_both": range(6)},
                     {"x_sat": Map(lambda q: target, lambda q: np.zeros((3, 6)))},
                     quantities={("arm_both", "x"): palms}, q=np.arange(6.0) * 0.1,
                     unmoved=frozenset({("x_sat", "arm_both")}))
    prim = Primitive(pot(), "x_sat", "arm_both", plant)
    prim.evaluate()
    e = plant.q - np.tile(target, 2)
    assert np.isclose(prim.phi, 0.5 * e @ e)
    assert np.allclose(prim.grad, e)


@pytest.fixture
def planar() -> PlanarPlant:
    return PlanarPlant(scene="front", seed=3)


PLANAR_CASES = [
    ("reach", "x", None, "x_sat", "arm", None),
    ("track", "q", "center", "q_sat", "head", None),
    ("touch", "f", 2.0, "f_hand", "hand", "near"),
    ("saccade", "theta", "sampled", "theta_head", "head", None),
    ("posture", "theta", (0.3, 1.0), "theta_arm", "arm", None),
]


@pytest.mark.parametrize("name,cit,ref,sensor,effector,setup", PLANAR_CASES)
def test_planar_potentials_have_the_finite_difference_gradient(planar, name, cit, ref, sensor,
                                                               effector, setup):
    if setup == "near":  # hand at the target, finger partly closed: force defined
        planar.set_target(position=planar.quantity("arm", "x")[0] + [0.01, 0.0, 0.0])
        planar.set_configuration("hand", [0.4])
    defn = PotentialDef(name, cit, "theta", "quadratic", {} if ref is None else {"reference": ref})
    prim = Primitive(defn, sensor, effector, planar)
    assert prim.evaluate()
    grad = prim.grad.copy()
    idx = prim.indices

    def put(x: np.ndarray) -> None:
        planar.set_configuration(effector, x[idx])

    fd = fd_grad(prim, planar.q.copy(), put)
    assert np.allclose(grad, fd, rtol=1e-5, atol=1e-7 * max(1.0, prim.phi)), (grad, fd)


def test_unknown_kind_and_parameter_are_named():
    plant = PlanarPlant()
    with pytest.raises(CblRuntimeError, match="unknown kind 'quadratc'.*quadratic"):
        make_potential(PotentialDef("p", "x", "theta", "quadratc"), plant, "x_sat", "arm",
                       None, np.random.default_rng())
    with pytest.raises(CblRuntimeError, match="no parameter 'referenc'.*reference"):
        make_potential(PotentialDef("p", "x", "theta", "quadratic", {"referenc": 1.0}), plant,
                       "x_sat", "arm", None, np.random.default_rng())
    assert KINDS == {"quadratic": ("reference",)}


def test_bad_references_are_clear_errors():
    plant = PlanarPlant()
    with pytest.raises(CblRuntimeError, match="knows no reference 'middle'"):
        Primitive(pot("middle"), "q_sat", "head", plant)
    with pytest.raises(CblRuntimeError, match="no quantity of type 'q'"):
        Primitive(pot(), "q_sat", "head", plant)
    wrong = Primitive(pot((1.0, 2.0, 3.0)), "q_sat", "head", plant)
    with pytest.raises(CblRuntimeError, match="reference has 3 values but sensor 'q_sat' gives 2"):
        wrong.evaluate()
    unmoved = Primitive(pot(0.0), "q_sat", "arm", plant)
    with pytest.raises(CblRuntimeError, match="does not move sensor 'q_sat'"):
        unmoved.evaluate()


def test_sampled_draws_from_the_memory_it_is_given():
    plant = PlanarPlant()
    mem = SampleMemory("planar", "head", explore=0.0, spread=0.0)
    mem.add([0.25, 0.5])
    prim = Primitive(pot("sampled"), "theta_head", "head", plant, memory=mem)
    prim.evaluate()
    assert np.isclose(prim.phi, 0.5 * np.sum((plant.q[3:5] - [0.25, 0.5]) ** 2))
    assert prim.memory is mem
