"""Closed loops on the MuJoCo Dexter with plain numpy steps in place of the controllers:
reaching and touching are earned (and the wrong hand physically fails)."""

from __future__ import annotations

import numpy as np
import pytest

import cbl.sim

HAND = {"arm_left": "hand_left", "arm_right": "hand_right", "arm_both": "hand_both"}
CENTER = np.array([160.0, 120.0])


@pytest.fixture(scope="module")
def plant():
    return cbl.sim.load("dexter")


def dls(J: np.ndarray, e: np.ndarray, lam: float = 0.05) -> np.ndarray:
    return J.T @ np.linalg.solve(J @ J.T + lam * lam * np.eye(J.shape[0]), e)


def reach_touch(plant, scene: str, seed: int, arm: str, ticks: int = 800, may_fall: bool = False) -> dict:
    """Track with the head, reach x_sat with ``arm`` (DLS on its control points), close its
    hand under a force loop toward 2 N per fingertip once a fingertip touches. Returns the
    longest time all fingertips held 2 +- 0.5 N and the end state. The plant reports nothing
    wrong, unless ``may_fall``: then the object falling out of play ends the loop."""
    plant.reset(scene, seed)
    hand = HAND[arm]
    ia, ih, head = plant.motor_indices(arm), plant.motor_indices(hand), plant.motor_indices("head")
    for _ in range(200):  # look around to the left until the target is in both views
        if plant.signal("x_sat") is not None:
            break
        plant.apply(head, np.array([0.012, 0.0]))
        plant.step()
    run = best = 0
    for _ in range(ticks):
        q = plant.signal("q_sat")
        if q is not None:
            plant.apply(head, 0.1 * np.linalg.pinv(plant.signal_jacobian("q_sat", "head")) @ (CENTER - q))
        xs = plant.signal("x_sat")
        x, J = plant.quantity(arm, "x")
        if xs is not None:
            plant.apply(ia, np.clip(dls(J, 0.08 * (np.tile(xs, x.size // 3) - x)), -0.05, 0.05))
        f = plant.signal("f_" + hand)
        if f is not None:
            A = plant.signal_jacobian("f_" + hand, hand)
            plant.apply(ih, 0.3 * np.linalg.pinv(A) @ (2.0 - f))
        plant.step()
        if may_fall and plant.status() is not None and "fell out of play" in plant.status():
            break
        assert plant.status() is None, plant.status()
        ok = f is not None and bool(np.all(np.abs(f - 2.0) < 0.5))
        run = run + 1 if ok else 0
        best = max(best, run)
    ob = plant.b.objects[plant.presentation.object]
    return {"held": best * plant.control_dt, "end": run * plant.control_dt,
            "f": plant.signal("f_" + hand), "status": plant.status(),
            "moved": float(np.linalg.norm(plant.b.signs * plant.data.xpos[ob.body]
                                          - plant.presentation.position))}


@pytest.mark.parametrize("seed", [0, 1])
def test_the_left_hand_reaches_and_touches_the_ball_in_front(plant, seed):
    out = reach_touch(plant, "small_front", seed, "arm_left")
    assert out["end"] > 2.0, out  # the last 2 s with each fingertip near 2 N
    assert np.all(np.abs(out["f"] - 2.0) < 0.3)
    x = plant.quantity("arm_left", "x")[0]
    assert np.linalg.norm(x - plant.signal("x_sat")) < 0.01  # the ball sits at the control point


def test_the_head_centres_the_target(plant):
    plant.reset("small_front", 2)
    head = plant.motor_indices("head")
    q0 = plant.signal("q_sat").copy()
    for _ in range(150):
        q = plant.signal("q_sat")
        plant.apply(head, 0.2 * np.linalg.pinv(plant.signal_jacobian("q_sat", "head")) @ (CENTER - q))
        plant.step()
    assert np.linalg.norm(q0 - CENTER) > 30
    assert np.linalg.norm(plant.signal("q_sat") - CENTER) < 2.0


@pytest.mark.parametrize("scene, right_arm, wrong_arm", [
    ("small_right", "arm_right", "arm_left"),
    ("small_right_moving_left", "arm_left", "arm_right"),
])
def test_only_the_right_hand_touches(plant, scene, right_arm, wrong_arm):
    good = reach_touch(plant, scene, 3, right_arm)
    bad = reach_touch(plant, scene, 3, wrong_arm)
    assert good["end"] > 2.0, good
    assert bad["held"] < 0.3, bad  # never near 2 N on every fingertip for long


@pytest.mark.slow
@pytest.mark.parametrize("scene, arm", [
    ("small_front", "arm_left"), ("small_left", "arm_left"), ("small_hidden", "arm_left"),
    ("small_right", "arm_right"), ("small_right_moving_left", "arm_left"),
    ("small_left_moving_right", "arm_right")])
def test_every_small_scene_is_touched_by_its_hand(plant, scene, arm):
    """Not always (a ball caught on a fingertip in a sideways arrival stays there): 6 of 8."""
    ends = [reach_touch(plant, scene, seed, arm, ticks=900)["end"] for seed in range(8)]
    assert sum(e > 1.0 for e in ends) >= 6, ends


@pytest.mark.slow
@pytest.mark.parametrize("scene, arm", [
    ("small_left", "arm_right"), ("small_right", "arm_left"),
    ("small_left_moving_right", "arm_left"), ("small_right_moving_left", "arm_right")])
def test_the_wrong_hand_never_touches(plant, scene, arm):
    for seed in range(6):
        assert reach_touch(plant, scene, seed, arm)["held"] < 0.3


def test_one_hand_pushes_the_large_ball_off_two_hands_keep_it(plant):
    """One hand pushes the ball off its stand and it rolls off the table: the plant ends the
    episode (a ball pinned against a rail by one hand would read as touched)."""
    one = reach_touch(plant, "large_center", 1, "arm_left", ticks=600, may_fall=True)
    two = reach_touch(plant, "large_center", 1, "arm_both", ticks=600)
    assert one["moved"] > 0.3 and "large_ball fell out of play" in one["status"], one
    assert two["moved"] < 0.05 and two["status"] is None
    assert one["held"] < 0.3
