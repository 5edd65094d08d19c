"""Rendered eyes (render=True): segmenting saturated pixels gives the geometric percept."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from cbl.sim.render import saturated, segment

CHECK = r"""
import json, numpy as np, cbl.sim
eyes = cbl.sim.load("dexter", render=True)
geom = cbl.sim.load("dexter")
out = []
for scene in ("small_front", "small_right", "large_center"):
    for seed in (1, 2):
        eyes.reset(scene, seed); geom.reset(scene, seed)
        r = (3 * eyes.context()["volume"][0] / (4 * np.pi)) ** (1 / 3)
        out.append([scene, float(np.linalg.norm(eyes.signal("x_sat") - geom.signal("x_sat"))),
                    float(np.linalg.norm(eyes.signal("q_sat") - geom.signal("q_sat"))),
                    float(r / geom.presentation.radius)])
eyes.reset("small_hidden", 0)
out.append(["hidden", eyes.signal("x_sat") is None])
print(json.dumps(out))
"""


def test_segmentation_finds_a_saturated_disc():
    img = np.full((240, 320, 3), 120, dtype=np.uint8)  # grey
    img[..., 0] = 150  # a brownish tint is not saturated
    rows, cols = np.mgrid[0:240, 0:320]
    disc = (cols + 0.5 - 100.0) ** 2 + (rows + 0.5 - 60.0) ** 2 < 12.0 ** 2
    img[disc] = (200, 10, 10)
    blob = segment(img, rows, cols)
    assert blob.u == pytest.approx(100.0, abs=0.05) and blob.v == pytest.approx(60.0, abs=0.05)
    assert blob.r_px == pytest.approx(12.0, rel=0.02)
    assert saturated(img).sum() == disc.sum()
    assert segment(np.full((240, 320, 3), 90, dtype=np.uint8), rows, cols) is None


def test_rendered_percepts_agree_with_the_camera_model():
    env = dict(os.environ, MUJOCO_GL="egl")
    done = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True,
                          timeout=180, env=env)
    if done.returncode != 0 and "OpenGL" in done.stderr:
        pytest.skip(f"no OpenGL context here: {done.stderr.strip().splitlines()[-1]}")
    assert done.returncode == 0, done.stderr
    rows = json.loads(done.stdout.strip().splitlines()[-1])
    assert rows[-1] == ["hidden", True]
    for scene, dx, dq, ratio in rows[:-1]:
        small = scene.startswith("small")
        assert dx < (0.01 if small else 0.03), (scene, dx)  # a big ball's centroid is biased
        assert dq < (1.0 if small else 3.0), (scene, dq)
        assert abs(ratio - 1.0) < 0.06, (scene, ratio)
