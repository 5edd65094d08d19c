"""Synthetic contexts from Dexter's scenes and the paper's handedness rule."""

from __future__ import annotations

import numpy as np
import pytest

from cbl.errors import CblResourceError
from cbl.learn.synthetic import paper_effector, scene_context
from cbl.robot import robot_by_name

DEXTER = robot_by_name("dexter")


@pytest.mark.parametrize("scene", list(DEXTER.scenes))
def test_contexts_lie_in_the_scene_ranges(scene):
    s = DEXTER.scenes[scene]
    rng = np.random.default_rng(0)
    for _ in range(50):
        c = scene_context(DEXTER, scene, rng)
        assert np.all(c["position"] >= s.position.low) and np.all(c["position"] <= s.position.high)
        assert np.all(c["velocity"] >= s.velocity.low) and np.all(c["velocity"] <= s.velocity.high)
        r = (c["volume"][0] * 3 / (4 * np.pi)) ** (1 / 3)
        assert s.radius.low[0] - 1e-12 <= r <= s.radius.high[0] + 1e-12
        assert c["locale"] == ("left" if c["position"][1] < 0 else "right")


def test_the_papers_rule():
    rng = np.random.default_rng(1)
    want = {"large_center": "arm_both", "small_left": "arm_left", "small_right": "arm_right",
            "small_left_moving_right": "arm_right", "small_right_moving_left": "arm_left",
            "small_front": "arm_left"}
    for scene, arm in want.items():
        assert paper_effector(scene_context(DEXTER, scene, rng)) == arm, scene


def test_unknown_scene():
    with pytest.raises(CblResourceError, match="unknown scene 'small_middle'"):
        scene_context(DEXTER, "small_middle", np.random.default_rng(0))
