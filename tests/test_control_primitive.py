"""Primitive: evaluation, undefined references, buffers reused, sampled drawn per activation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cbl.control.primitive import Primitive
from cbl.control.sampled import SampleMemory
from cbl.errors import CblRuntimeError
from cbl.lang.checked import PotentialDef
from cbl.testing import PlanarPlant

REACH = PotentialDef("reach", "x", "theta", "quadratic")
TRACK = PotentialDef("track", "q", "theta", "quadratic", {"reference": "center"})
SACCADE = PotentialDef("saccade", "theta", "theta", "quadratic", {"reference": "sampled"})


def test_evaluate_fills_phi_and_the_same_grad_buffer():
    plant = PlanarPlant(scene="front")
    p = Primitive(REACH, "x_sat", "arm", plant)
    assert p.indices.tolist() == [0, 1] and not p.defined and math.isnan(p.phi)
    buf = p.grad
    assert p.evaluate() and p.defined
    e = plant.quantity("arm", "x")[0] - plant.signal("x_sat")
    assert np.isclose(p.phi, 0.5 * e @ e)
    assert p.grad is buf and np.allclose(buf, e @ plant.quantity("arm", "x")[1])
    assert p.text == "reach(x_sat, arm)"


def test_undefined_reference_gives_false_nan_and_zero_grad():
    plant = PlanarPlant(scene="front")
    p = Primitive(TRACK, "q_sat", "head", plant)
    assert p.evaluate()
    plant.set_target(present=False)
    assert not p.evaluate()
    assert not p.defined and math.isnan(p.phi) and not np.any(p.grad)
    plant.set_target(present=True)
    assert p.evaluate() and p.defined


def test_sampled_without_memory_samples_the_prior_and_is_defined():
    plant = PlanarPlant(scene="absent")
    p = Primitive(SACCADE, "theta_head", "head", plant, rng=np.random.default_rng(4))
    assert p.evaluate()  # no target anywhere, and still a reference: the prior
    assert isinstance(p.memory, SampleMemory) and len(p.memory) == 0
    lo, hi = plant.motor_limits("head")
    ref = plant.signal("theta_head") - p.grad  # grad = e for an identity Jacobian
    assert np.all(ref >= lo) and np.all(ref <= hi)


def test_sampled_reference_is_drawn_once_per_activation():
    plant = PlanarPlant(scene="front")
    p = Primitive(SACCADE, "theta_head", "head", plant, rng=np.random.default_rng(5))
    p.evaluate()
    first = p.phi
    for _ in range(5):
        p.evaluate()
        assert p.phi == first
    p.resample()
    p.evaluate()
    assert p.phi != first


def test_non_sampled_primitives_have_no_memory_and_resample_is_a_no_op():
    plant = PlanarPlant(scene="front")
    p = Primitive(REACH, "x_sat", "arm", plant, memory=SampleMemory())
    assert p.memory is None
    p.evaluate()
    before = p.phi
    p.resample()
    p.evaluate()
    assert p.phi == before


def test_unknown_resources_are_named_with_suggestions():
    plant = PlanarPlant()
    with pytest.raises(CblRuntimeError, match="unknown sensor 'x_sa'.*x_sat"):
        Primitive(REACH, "x_sa", "arm", plant)
    with pytest.raises(CblRuntimeError, match="unknown effector 'arms'.*arm"):
        Primitive(REACH, "x_sat", "arms", plant)


def test_a_fixed_reference_gives_the_potential_its_size_and_others_none():
    """scale = phi with the signal at zero, 1/2 |r|^2 over the signal's components, known
    once the primitive has been defined; a reference with no fixed value has no size."""
    plant = PlanarPlant(scene="front")
    pose = Primitive(PotentialDef("pose", "theta", "theta", "quadratic", {"reference": 0.5}),
                     "theta_arm", "arm", plant)
    vec = Primitive(PotentialDef("pose", "theta", "theta", "quadratic",
                                 {"reference": (0.3, -0.4)}), "theta_arm", "arm", plant)
    reach = Primitive(REACH, "x_sat", "arm", plant)
    assert pose.scale == vec.scale == reach.scale == math.inf  # not evaluated yet
    assert pose.evaluate() and vec.evaluate() and reach.evaluate()
    assert pose.scale == pytest.approx(0.5 * 2 * 0.25)  # two joints at 0.5
    assert vec.scale == pytest.approx(0.5 * (0.09 + 0.16))
    assert reach.scale == math.inf
