"""Composite: the paper's prioritized law against a direct implementation, priority preserved
under <|, undefined primitives, damping near singularities, the step cap, the laws."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from cbl.control.compose import Composite
from cbl.control.primitive import Primitive
from cbl.errors import CblRuntimeError
from cbl.lang.checked import PotentialDef
from cbl.testing import Map, MapPlant, make_robot
from cbl.testing.mapplant import linear_map

EXACT = dict(damping=0.0, rank_tol=0.0, max_step=np.inf, gain=1.0)


def zero_ref(name: str) -> PotentialDef:
    return PotentialDef(name, "x", "theta", "quadratic", {"reference": 0.0})


@st.composite
def stacks(draw, levels: int = 3):
    """``levels`` primitives on random, overlapping effectors of a 7-variable plant, each a
    quadratic potential of a random linear signal; plus the plant."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = 7
    effs, sigs = {}, {}
    for i in range(levels):
        k = int(rng.integers(2, n + 1))
        effs[f"e{i}"] = sorted(rng.choice(n, size=k, replace=False).tolist())
        m = int(rng.integers(1, 4))
        sigs[f"s{i}"] = linear_map(rng.normal(size=(m, n)), rng.normal(size=m))
    robot = make_robot("stack", {s: "x" for s in sigs}, list(effs))
    plant = MapPlant(robot, n, effs, sigs, q=rng.normal(size=n))
    prims = [Primitive(zero_ref(f"p{i}"), f"s{i}", f"e{i}", plant) for i in range(levels)]
    return plant, prims


def embedded(p: Primitive, union: np.ndarray) -> np.ndarray:
    g = np.zeros(union.size)
    g[np.searchsorted(union, p.indices)] = p.grad
    return g


def paper_law(prims: list[Primitive], union: np.ndarray) -> np.ndarray:
    """dtau = -(J_k# phi_k + N_k J_{k-1}# phi_{k-1} + ...), N from the stacked superiors."""
    n = union.size
    dtau, stack = np.zeros(n), []
    for p in reversed(prims):
        J = embedded(p, union)[None, :]
        term = np.linalg.pinv(J)[:, 0] * p.phi
        if stack:
            S = np.vstack(stack)
            term = (np.eye(n) - np.linalg.pinv(S) @ S) @ term
        dtau += term
        stack.append(J[0])
    return -dtau


def well_conditioned(prims: list[Primitive], union: np.ndarray) -> bool:
    G = np.vstack([embedded(p, union) for p in prims])
    s = np.linalg.svd(G / np.linalg.norm(G, axis=1, keepdims=True), compute_uv=False)
    return s.min() > 1e-3 and all(np.linalg.norm(p.grad) > 1e-6 for p in prims)


@settings(max_examples=60, deadline=None)
@given(stacks())
def test_composite_is_the_papers_prioritized_law(case):
    plant, prims = case
    comp = Composite(prims, **EXACT)
    for p in prims:
        p.evaluate()
    assume(well_conditioned(prims, comp.union))
    assert np.allclose(comp.compose(), paper_law(prims, comp.union), rtol=1e-7, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(stacks(levels=2))
def test_inferior_does_not_change_the_superiors_first_order_progress(case):
    """a <| b: J_b dtau is the same with and without a (and equals -phi_b)."""
    plant, (a, b) = case
    both = Composite([a, b], **EXACT)
    alone = Composite([b], **EXACT)
    for p in (a, b):
        p.evaluate()
    assume(well_conditioned([a, b], both.union))
    with_a = embedded(b, both.union) @ both.compose()
    without = b.grad @ alone.compose()
    assert np.isclose(with_a, without, rtol=1e-7, atol=1e-9)
    assert np.isclose(without, -b.phi, rtol=1e-7)


@settings(max_examples=60, deadline=None)
@given(stacks(levels=3))
def test_every_superior_keeps_its_progress_in_three_levels(case):
    plant, (a, b, c) = case
    full = Composite([a, b, c], **EXACT)
    for p in (a, b, c):
        p.evaluate()
    assume(well_conditioned([a, b, c], full.union))
    dtau = full.compose().copy()
    top = Composite([b, c], **EXACT)
    top_dtau = top.compose()
    # c sees only its own term; b sees what it sees in b <| c
    assert np.isclose(embedded(c, full.union) @ dtau, -c.phi, rtol=1e-7, atol=1e-9)
    jb_full = embedded(b, full.union) @ dtau
    jb_top = embedded(b, top.union) @ top_dtau
    assert np.isclose(jb_full, jb_top, rtol=1e-6, atol=1e-9)


def test_undefined_primitives_contribute_nothing_and_constrain_nothing():
    robot = make_robot("m", {"s": "x", "t": "x"}, ["e"])
    A = np.array([[1.0, 2.0, 0.5]])
    visible = {"t": True}
    plant = MapPlant(robot, 3, {"e": [0, 1, 2]},
                     {"s": linear_map(np.array([[0.3, -1.0, 2.0]]), np.array([1.0])),
                      "t": Map(lambda q: (A @ q + 1.0) if visible["t"] else None, lambda q: A)},
                     q=np.array([0.1, 0.2, 0.3]))
    lo, hi = Primitive(zero_ref("lo"), "s", "e", plant), Primitive(zero_ref("hi"), "t", "e", plant)
    both, alone = Composite([lo, hi], **EXACT), Composite([lo], **EXACT)
    visible["t"] = False
    lo.evaluate(), hi.evaluate()
    assert not hi.defined
    assert np.allclose(both.compose(), alone.compose())


def test_gradients_embed_into_the_union_columns():
    robot = make_robot("m", {"s": "x", "t": "x"}, ["a", "b"])
    plant = MapPlant(robot, 6, {"a": [4, 0], "b": [5, 2]},  # unsorted, interleaved
                     {"s": linear_map(np.eye(6)[[0, 4]], np.array([1.0, 2.0])),
                      "t": linear_map(np.eye(6)[[2, 5]], np.array([3.0, 4.0]))})
    pa = Primitive(zero_ref("pa"), "s", "a", plant)
    pb = Primitive(zero_ref("pb"), "t", "b", plant)
    comp = Composite([pa, pb], **EXACT)
    assert comp.union.tolist() == [0, 2, 4, 5]
    comp.tick(plant)
    assert np.allclose(comp.dtau, paper_law([pa, pb], comp.union))
    # disjoint effectors on identity maps: each error halves (gain 1)
    after = [plant.signal("s"), plant.signal("t")]
    assert np.allclose(after[0], [0.5, 1.0]) and np.allclose(after[1], [1.5, 2.0])


def singular_plant(shrink: float) -> tuple[MapPlant, list[Primitive]]:
    """Two superiors with (nearly) parallel gradients, and a gradient of size ``shrink``."""
    robot = make_robot("m", {"s": "x", "t": "x", "u": "x"}, ["e"])
    plant = MapPlant(robot, 3, {"e": [0, 1, 2]},
                     {"s": linear_map(np.array([[0.0, 1.0, 1.0]]), np.array([1.0])),
                      "t": linear_map(np.array([[1.0, shrink, 0.0]]), np.array([1.0])),
                      "u": linear_map(np.array([[1.0, 0.0, 0.0]]) * shrink, np.array([1.0]))})
    return plant, [Primitive(zero_ref(n), s, "e", plant)
                   for n, s in (("p0", "s"), ("p1", "t"), ("p2", "u"))]


@pytest.mark.parametrize("shrink", [1e-3, 1e-6, 1e-9, 1e-12, 0.0])
def test_damped_composite_stays_finite_near_singularities(shrink):
    plant, prims = singular_plant(shrink)
    comp = Composite(prims, damping=0.5, max_step=np.inf)
    comp.tick(plant)
    assert np.all(np.isfinite(comp.dtau))
    # each damped term is at most 1/damping, so three terms at most 3 / 0.5
    assert np.linalg.norm(comp.dtau) <= 3 / 0.5 + 1e-9


def test_without_damping_a_vanishing_gradient_would_blow_up():
    plant, prims = singular_plant(1e-9)
    exact = Composite(prims[2:], damping=0.0, max_step=np.inf)
    exact.tick(plant)
    assert np.linalg.norm(exact.dtau) > 1e8  # what the damping is there to prevent


def test_the_cap_keeps_the_superiors_step_and_shortens_the_inferiors():
    plant, prims = singular_plant(1.0)
    for p in prims:
        p.evaluate()
    top = Composite(prims[2:], max_step=np.inf).compose().copy()
    full = Composite(prims, max_step=np.inf).compose().copy()
    # a cap below the superior's own step: its direction, at the cap; nothing else
    small = Composite(prims, max_step=0.5 * np.linalg.norm(top)).compose()
    assert np.allclose(small, 0.5 * top)
    # a cap between the superior's step and the whole: the superior's step is all there
    cap = 0.5 * (np.linalg.norm(top) + np.linalg.norm(full))
    mid = Composite(prims, max_step=cap).compose()
    assert np.isclose(np.linalg.norm(mid), cap)
    g = prims[2].grad
    assert np.isclose(g @ mid, g @ top)  # the superior's progress is untouched
    # no cap reached: the whole law
    assert np.allclose(Composite(prims, max_step=10 * np.linalg.norm(full)).compose(), full)


def test_transpose_law_uses_J_transpose_phi():
    plant, prims = singular_plant(1.0)
    a, b = prims[0], prims[1]
    comp = Composite([a, b], law="transpose", gain=0.5, damping=0.0, rank_tol=0.0, max_step=np.inf)
    for p in (a, b):
        p.evaluate()
    gb, ga = b.grad, a.grad
    N = np.eye(3) - np.outer(gb, gb) / (gb @ gb)
    assert np.allclose(comp.compose(), -0.5 * (gb * b.phi + N @ ga * a.phi))


def test_a_single_primitive_composite_spans_its_effector():
    plant, prims = singular_plant(1.0)
    comp = Composite(prims[:1], **EXACT)
    comp.tick(plant)
    assert comp.union.tolist() == [0, 1, 2]
    assert np.isclose(prims[0].grad @ comp.dtau, -prims[0].phi)


def test_bad_options_and_non_finite_steps_are_errors():
    plant, prims = singular_plant(1.0)
    with pytest.raises(CblRuntimeError, match="unknown control law 'pinvv'.*pinv"):
        Composite(prims, law="pinvv")
    with pytest.raises(CblRuntimeError, match="at least one"):
        Composite([])
    with pytest.raises(CblRuntimeError, match="gain"):
        Composite(prims, gain=-1.0)
    with pytest.raises(CblRuntimeError, match="max_step"):
        Composite(prims, max_step=0.0)
    plant.q[:] = np.nan
    with pytest.raises(CblRuntimeError, match=r"p0\(s, e\).*non-finite"):
        Composite(prims).tick(plant)


class _PresetPlant(MapPlant):
    """Signals fixed in advance (no allocation of its own per call)."""

    def signal(self, sensor):
        return self.fixed[sensor]

    def signal_jacobian(self, sensor, effector):
        return self.fixed_jac[sensor]


def test_a_tick_allocates_no_arrays():
    import tracemalloc

    n = 30
    rng = np.random.default_rng(0)
    robot = make_robot("m", {"s": "x", "t": "x", "u": "x"}, ["a", "b", "c"])
    effs = {"a": range(0, 20), "b": range(10, 30), "c": range(0, 30)}
    plant = _PresetPlant(robot, n, effs, {})
    plant.fixed = {s: rng.normal(size=3) * 0.01 for s in "stu"}
    plant.fixed_jac = {"s": rng.normal(size=(3, 20)), "t": rng.normal(size=(3, 20)),
                       "u": rng.normal(size=(3, 30))}
    prims = [Primitive(zero_ref(f"p{s}"), s, e, plant) for s, e in zip("stu", "abc")]
    comp = Composite(prims, max_step=np.inf)
    comp.tick(plant)
    assert np.any(comp.dtau)
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    tracemalloc.reset_peak()
    for _ in range(200):
        comp.tick(plant)
    current, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    # one n-vector is 240 bytes of data; an n x n temporary would be 7200
    assert current - base < 200 and peak - base < 2000


def test_an_effector_listed_out_of_order_still_embeds_by_index():
    robot = make_robot("m", {"s": "x", "t": "x"}, ["fwd", "rev"])
    A = np.array([[1.0, 3.0]])
    plant = MapPlant(robot, 2, {"fwd": [0, 1], "rev": [1, 0]},
                     {"s": linear_map(A, np.array([1.0])), "t": linear_map(A, np.array([1.0]))})
    pf, pr = Primitive(zero_ref("a"), "s", "fwd", plant), Primitive(zero_ref("b"), "t", "rev", plant)
    pf.evaluate(), pr.evaluate()
    assert pr.grad.tolist() == [3.0, 1.0]  # over the effector's own order
    fwd, rev = Composite([pf], **EXACT), Composite([pr], **EXACT)
    assert fwd.union.tolist() == rev.union.tolist() == [0, 1]
    assert np.allclose(fwd.compose(), rev.compose())


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 4))
def test_an_inferior_on_other_columns_skips_the_projection_bit_for_bit(seed, levels):
    """touch(f, hand) <| reach(x, arm): N g = g exactly when no superior shares g's columns."""
    rng = np.random.default_rng(seed)
    n = 9
    cols = np.array_split(rng.permutation(n), levels)  # disjoint effectors
    effs = {f"e{i}": sorted(c.tolist()) for i, c in enumerate(cols)}
    sigs = {f"s{i}": linear_map(rng.normal(size=(2, n)), rng.normal(size=2)) for i in range(levels)}
    plant = MapPlant(make_robot("disjoint", {s: "x" for s in sigs}, list(effs)), n, effs, sigs,
                     q=rng.normal(size=n))
    prims = [Primitive(zero_ref(f"p{i}"), f"s{i}", f"e{i}", plant) for i in range(levels)]
    for p in prims:
        p.evaluate()
    skipped = Composite(prims, max_step=10.0)
    full = Composite(prims, max_step=10.0)
    assert all(skipped._alone)
    full._alone = [False] * levels
    assert np.array_equal(skipped.compose(), full.compose())


def _contributions(prims: list[Primitive], union: np.ndarray) -> list[np.ndarray]:
    """Each primitive's own term of the composite it is in (lowest first), over ``union``: the
    command of it and its superiors less the command of the superiors alone."""
    def command(ps):
        comp = Composite(ps, **EXACT)
        out = np.zeros(union.size)
        out[np.searchsorted(union, comp.union)] = comp.compose()
        return out

    full = [command(prims[i:]) for i in range(len(prims))] + [np.zeros(union.size)]
    return [full[i] - full[i + 1] for i in range(len(prims))]


@settings(max_examples=60, deadline=None)
@given(stacks(levels=4))
def test_each_term_lies_in_the_nullspace_of_its_superiors(case):
    """J N = 0 on the projector the composite itself builds: an inferior's term moves no
    superior's potential, to first order (the composite's, not cbl.control.linalg's)."""
    plant, prims = case
    union = Composite(prims, **EXACT).union
    for p in prims:
        p.evaluate()
    assume(well_conditioned(prims, union))
    terms = _contributions(prims, union)
    scale = max(np.linalg.norm(t) for t in terms)
    for i, term in enumerate(terms):
        for sup in prims[i + 1:]:
            g = embedded(sup, union)
            assert abs(g.dot(term)) <= 1e-8 * np.linalg.norm(g) * max(scale, 1.0)


@settings(max_examples=60, deadline=None)
@given(stacks(levels=3), st.integers(0, 2**32 - 1))
def test_the_composites_projector_is_idempotent_and_annuls_its_superiors(case, seed):
    """N N = N and J_sup N = 0 for the implicit projector N = I - sum w h h^T that a compose
    leaves for its lowest primitive (its two superiors)."""
    plant, prims = case
    comp = Composite(prims, **EXACT)
    comp.compose()
    for p in prims:
        p.evaluate()
    assume(well_conditioned(prims, comp.union))
    comp.compose()
    v = np.random.default_rng(seed).normal(size=comp.union.size)
    once = comp._project(v, 2).copy()
    twice = comp._project(once.copy(), 2).copy()
    assert np.allclose(twice, once, atol=1e-9 * np.linalg.norm(v))
    for sup in prims[1:]:
        g = embedded(sup, comp.union)
        assert abs(g.dot(once)) <= 1e-8 * np.linalg.norm(g) * np.linalg.norm(v)


def test_a_superior_almost_in_the_span_of_a_higher_one_is_damped():
    """rank_tol: a superior whose gradient is (nearly) a higher one's adds no constraint of its
    own, so the inferior keeps the direction that the near-copy's sliver of difference would
    have taken from it; with rank_tol = 0 that sliver removes a whole direction."""
    n = 3
    effs = {f"e{i}": [0, 1, 2] for i in range(3)}
    sigs = {"s0": linear_map(np.array([[0.0, 1.0, 1.0]]), np.array([1.0])),  # the inferior
            "s1": linear_map(np.array([[1.0, 1e-7, 0.0]]), np.array([1.0])),  # ~ the top one
            "s2": linear_map(np.array([[1.0, 0.0, 0.0]]), np.array([1.0]))}  # the top
    robot = make_robot("near", {s: "x" for s in sigs}, list(effs))
    plant = MapPlant(robot, n, effs, sigs, q=np.zeros(n))

    def inferior_term(rank_tol: float, with_copy: bool) -> np.ndarray:
        names = ["0", "1", "2"] if with_copy else ["0", "2"]
        prims = [Primitive(zero_ref(f"p{i}"), f"s{i}", f"e{i}", plant) for i in names]
        for p in prims:
            p.evaluate()
        opts = dict(EXACT, rank_tol=rank_tol)
        return Composite(prims, **opts).compose() - Composite(prims[1:], **opts).compose()

    alone = inferior_term(1e-3, with_copy=False)  # under the top one only: e1 and e2 both move
    assert abs(alone[1]) > 0.1 and abs(alone[2]) > 0.1
    damped = inferior_term(1e-3, with_copy=True)
    assert np.allclose(damped, alone, atol=1e-6 * np.linalg.norm(alone))
    exact = inferior_term(0.0, with_copy=True)  # the sliver along e1 takes e1 away altogether
    assert abs(exact[1]) < 1e-6 * np.linalg.norm(alone) and abs(exact[2]) > 0.1
