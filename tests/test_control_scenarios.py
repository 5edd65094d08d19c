"""Scenarios on the planar plant, driving Composite.tick in a plain loop: reach, touch <| reach,
posture <| reach, a vanishing target, saccade-then-track with a sample memory, noise."""

from __future__ import annotations

import numpy as np

from cbl.control import Composite, ConvergenceEstimator, Primitive, SampleMemory
from cbl.lang.checked import PotentialDef
from cbl.testing import PlanarPlant

REACH = PotentialDef("reach", "x", "theta", "quadratic")
TOUCH = PotentialDef("touch", "f", "theta", "quadratic", {"reference": 2.0})
TRACK = PotentialDef("track", "q", "theta", "quadratic", {"reference": "center"})
SACCADE = PotentialDef("saccade", "theta", "theta", "quadratic", {"reference": "sampled"})
POSTURE = PotentialDef("posture", "theta", "theta", "quadratic", {"reference": (0.0, 0.0)})


def run(plant: PlanarPlant, comp: Composite, watch: list[Primitive], ticks: int):
    """Tick ``comp`` and step the plant; per tick, each watched primitive's phi and its
    estimator's verdict (phi NaN when undefined)."""
    ests = [ConvergenceEstimator() for _ in watch]
    phis = np.full((ticks, len(watch)), np.nan)
    conv = np.zeros((ticks, len(watch)), dtype=bool)
    for t in range(ticks):
        comp.tick(plant)
        plant.step()
        for k, (p, est) in enumerate(zip(watch, ests)):
            est.update(p.phi if p.defined else None, plant.control_dt)
            phis[t, k] = p.phi
            conv[t, k] = est.converged
    return phis, conv


def first(mask: np.ndarray) -> int:
    hits = np.flatnonzero(mask)
    return int(hits[0]) if hits.size else -1


def test_reach_converges_and_the_estimator_says_so():
    plant = PlanarPlant(scene="front", seed=0)
    reach = Primitive(REACH, "x_sat", "arm", plant)
    phis, conv = run(plant, Composite([reach]), [reach], 200)
    hand = plant.quantity("arm", "x")[0]
    assert np.linalg.norm(hand - plant.target_position) < 1e-4
    settled = first(np.sqrt(2 * phis[:, 0]) < 1e-3)  # within a millimetre
    declared = first(conv[:, 0])
    assert 0 < settled <= declared <= settled + 30  # within 0.3 s
    assert np.all(np.diff(phis[:, 0]) <= 1e-12)  # never goes uphill
    assert conv[-1, 0]


def test_touch_subject_to_reach_keeps_reachs_convergence():
    alone = PlanarPlant(scene="front", seed=1)
    r1 = Primitive(REACH, "x_sat", "arm", alone)
    reach_only, _ = run(alone, Composite([r1]), [r1], 150)

    plant = PlanarPlant(scene="front", seed=1)
    reach = Primitive(REACH, "x_sat", "arm", plant)
    touch = Primitive(TOUCH, "f_hand", "hand", plant)
    phis, conv = run(plant, Composite([touch, reach]), [reach, touch], 150)
    assert np.allclose(phis[:, 0], reach_only[:, 0], rtol=1e-9, atol=1e-15)
    # touch is undefined until the hand reaches the target, then closes to 2 N
    assert np.isnan(phis[0, 1]) and not np.isnan(phis[-1, 1])
    assert np.isclose(plant.signal("f_hand")[0], 2.0, atol=1e-3)
    assert conv[-1].all()


def test_posture_in_reachs_nullspace_leaves_reach_close_to_its_goal():
    """Same arm. The 1 x n gradient leaves reach a nullspace of rank n - 1 (the paper's
    form), first order only: posture's motion around the target costs reach a residual error
    that shrinks with the step cap (about 0.4 m per rad of max_step here), where the swapped
    priority lets posture win outright."""
    errors = []
    for max_step in (0.05, 0.01):
        plant = PlanarPlant(scene="front", seed=2)
        reach = Primitive(REACH, "x_sat", "arm", plant)
        posture = Primitive(POSTURE, "theta_arm", "arm", plant)
        phis, conv = run(plant, Composite([posture, reach], max_step=max_step),
                         [reach, posture], 300)
        assert conv[-1, 0]
        assert phis[-1, 1] < 0.5 * phis[0, 1]  # posture did use the nullspace
        errors.append(np.sqrt(2 * phis[-1, 0]))
        if max_step == 0.05:
            alone = PlanarPlant(scene="front", seed=2)
            r1 = Primitive(REACH, "x_sat", "arm", alone)
            reach_only, _ = run(alone, Composite([r1], max_step=max_step), [r1], 1)
            assert np.isclose(phis[0, 0], reach_only[0, 0], rtol=1e-3)  # first order
    assert errors[0] < 0.025 and errors[1] < 0.3 * errors[0]

    free = PlanarPlant(scene="front", seed=2)
    r2 = Primitive(REACH, "x_sat", "arm", free)
    p2 = Primitive(POSTURE, "theta_arm", "arm", free)
    run(free, Composite([r2, p2]), [], 300)  # reach subject to posture
    assert np.linalg.norm(free.quantity("arm", "x")[0] - free.target_position) > 0.1


def test_a_vanishing_target_undefines_the_controller_and_stops_it():
    plant = PlanarPlant(scene="front", seed=3)
    reach = Primitive(REACH, "x_sat", "arm", plant)
    comp = Composite([reach])
    run(plant, comp, [reach], 5)
    plant.set_target(present=False)
    assert plant.signal("x_sat") is None and plant.signal("q_sat") is None
    q = plant.q.copy()
    phis, conv = run(plant, comp, [reach], 20)
    assert not reach.defined and np.isnan(phis).all() and not conv.any()
    assert np.array_equal(plant.q, q)  # nothing to follow: no motion


def test_saccade_then_track_finds_a_hidden_target_and_remembers_where():
    memory = SampleMemory("planar", "head")
    rng = np.random.default_rng(7)
    tries = []
    for episode in range(2):
        plant = PlanarPlant(scene="hidden", seed=11)
        saccade = Primitive(SACCADE, "theta_head", "head", plant, memory=memory, rng=rng)
        track = Primitive(TRACK, "q_sat", "head", plant)
        n = 0
        while not track.evaluate():
            n += 1
            assert n <= 60, "no saccade found the target"
            saccade.resample()
            _, conv = run(plant, Composite([saccade]), [saccade], 60)
            assert conv[-1, 0]  # each saccade converges on its sampled configuration
        tries.append(n)
        phis, conv = run(plant, Composite([track]), [track], 100)
        assert conv[-1, 0] and phis[-1, 0] < 1e-6  # centred in the image
        memory.add(plant.signal("theta_head"))
    assert tries[0] >= 1  # out of view at first: it had to search
    assert len(memory) == 2


def test_a_remembered_configuration_brings_the_target_into_view():
    first_ep = PlanarPlant(scene="hidden", seed=11)
    bearing = np.arctan2(first_ep.target_position[1], first_ep.target_position[0])
    memory = SampleMemory("planar", "head", explore=0.0, configs=[[bearing, 0.6]])
    plant = PlanarPlant(scene="hidden", seed=11)
    saccade = Primitive(SACCADE, "theta_head", "head", plant, memory=memory,
                        rng=np.random.default_rng(0))
    run(plant, Composite([saccade]), [saccade], 60)
    assert plant.signal("q_sat") is not None


def test_noisy_reach_still_converges_and_is_declared():
    plant = PlanarPlant(scene="front", seed=4, noise={"x_sat": 0.002})
    reach = Primitive(REACH, "x_sat", "arm", plant)
    phis, conv = run(plant, Composite([reach]), [reach], 300)
    assert np.linalg.norm(plant.quantity("arm", "x")[0] - plant.target_position) < 0.01
    declared = first(conv[:, 0])
    assert 0 < declared < 100
    assert conv[declared:, 0].mean() > 0.95  # and it stays declared


def test_an_unreachable_target_converges_with_the_arm_stretched_toward_it():
    plant = PlanarPlant(scene="far", seed=5)
    reach = Primitive(REACH, "x_sat", "arm", plant)
    phis, conv = run(plant, Composite([reach]), [reach], 300)
    assert np.all(np.isfinite(plant.q))
    hand, target = plant.quantity("arm", "x")[0], plant.target_position
    assert np.isclose(np.linalg.norm(hand), 0.55, atol=1e-3)  # fully stretched
    assert np.isclose(np.linalg.norm(target - hand), np.linalg.norm(target) - 0.55, atol=1e-3)
    assert conv[-1, 0] and phis[-1, 0] > 0.01


def test_track_follows_a_moving_target():
    plant = PlanarPlant(scene="moving", seed=6)
    track = Primitive(TRACK, "q_sat", "head", plant)
    phis, _ = run(plant, Composite([track]), [track], 200)
    assert np.sqrt(2 * phis[-1, 0]) < 1.0  # within a pixel while it moves


def test_transpose_law_descends_too():
    plant = PlanarPlant(scene="front", seed=0)
    reach = Primitive(REACH, "x_sat", "arm", plant)
    phis, _ = run(plant, Composite([reach], law="transpose", gain=2000.0), [reach], 300)
    assert np.all(np.diff(phis[:, 0]) <= 1e-12)
    assert phis[-1, 0] < 0.05 * phis[0, 0]


def test_noisy_touch_reach_and_track_are_declared_and_stay_declared():
    noise = {"x_sat": 0.002, "f_hand": 0.05, "q_sat": 1.0}
    plant = PlanarPlant(scene="front", seed=1, noise=noise)
    reach = Primitive(REACH, "x_sat", "arm", plant)
    touch = Primitive(TOUCH, "f_hand", "hand", plant)
    _, conv = run(plant, Composite([touch, reach]), [reach, touch], 300)
    assert 0 < first(conv[:, 1]) < 150 and conv[-100:].all()
    assert abs(plant.signal("f_hand")[0] - 2.0) < 0.25

    plant = PlanarPlant(scene="front", seed=1, noise=noise)
    track = Primitive(TRACK, "q_sat", "head", plant)
    phis, conv = run(plant, Composite([track]), [track], 300)
    assert 0 < first(conv[:, 0]) < 100 and conv[-100:].mean() > 0.95
    assert np.sqrt(2 * phis[-100:, 0]).mean() < 4.0  # a few pixels of noise from the centre
