"""The pinhole camera model against MuJoCo's own camprojection sensor and finite differences."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import cbl.sim
from cbl.sim import camera as cam


@pytest.fixture(scope="module")
def plant():
    return cbl.sim.load("dexter")


def _pose(plant, camera_name):
    c = next(c for c in plant.b.vision.cameras if plant.model.camera(c.id).name == camera_name)
    d = plant.data
    return c, d.cam_xpos[c.id].copy(), d.cam_xmat[c.id].copy()


@pytest.mark.parametrize("scene", ["small_front", "small_right", "large_center"])
def test_projection_equals_the_camprojection_sensor(plant, scene):
    plant.reset(scene, 4)
    m, d = plant.model, plant.data
    mujoco.mj_forward(m, d)  # sensors at this very state
    ob = plant.b.objects[plant.presentation.object]
    for side in ("left", "right"):
        c, pos, mat = _pose(plant, f"head_cam_{side}")
        u, v, s = cam.pixel(c.f, c.width, c.height, cam.to_camera(pos, mat, d.xpos[ob.body]))
        sensor = d.sensor(f"{ob.name}_{side}").data
        assert s > 0
        assert u == pytest.approx(sensor[0], abs=1e-6) and v == pytest.approx(sensor[1], abs=1e-6)


@settings(max_examples=40, deadline=None)
@given(st.floats(-0.3, 0.3), st.floats(-0.2, 0.2), st.floats(0.4, 1.5))
def test_a_ray_through_a_projection_passes_through_the_point(x, y, depth):
    f, w, h = 207.8, 320, 240
    mat = np.eye(3).ravel()
    p = (x, y, -depth)  # camera at the origin, looking along -z
    u, v, s = cam.pixel(f, w, h, cam.to_camera((0, 0, 0), mat, p))
    d = cam.ray(f, w, h, mat, u, v)
    t = s / -d[2]
    assert np.allclose(np.array(d) * t, p, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(0.5, 1.2))
def test_stereo_triangulation_recovers_the_point(x, y, z):
    f, w, h = 207.8, 320, 240
    rng = np.random.default_rng(0)
    mat = np.eye(3).ravel()
    o1, o2 = (-0.05, 0.0, 0.0), (0.05, 0.0, 0.0)
    p = (x, y, -z)
    rays = []
    for o in (o1, o2):
        u, v, _ = cam.pixel(f, w, h, cam.to_camera(o, mat, p))
        rays.append(cam.ray(f, w, h, mat, u, v))
    got = cam.triangulate(o1, rays[0], o2, rays[1])
    assert got is not None and math.dist(got, p) < 1e-9
    del rng


def test_parallel_rays_do_not_triangulate():
    assert cam.triangulate((0, 0, 0), (0, 0, -1), (0.1, 0, 0), (0, 0, -1)) is None


@settings(max_examples=60, deadline=None)
@given(st.floats(0.02, 0.2), st.floats(0.4, 2.0), st.floats(-0.5, 0.5), st.floats(-0.4, 0.4))
def test_apparent_radius_inverts_anywhere_in_the_image(r, dist, ax, ay):
    f, w, h = 207.8, 320, 240
    pc = np.array([ax, ay, -1.0])
    pc = pc / np.linalg.norm(pc) * dist
    u, v, _ = cam.pixel(f, w, h, pc)
    px = cam.apparent_radius(f, pc, r)
    assert cam.radius_from_image(f, w, h, u, v, px, dist) == pytest.approx(r, rel=1e-9)
    if ax == ay == 0.0:
        assert px == pytest.approx(f * r / np.sqrt(dist ** 2 - r ** 2))


_coord = st.floats(-2.0, 2.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.tuples(_coord, _coord, _coord), st.tuples(_coord, _coord, _coord),
       st.tuples(*[st.floats(-1.0, 1.0)] * 4), st.floats(0.02, 0.2))
def test_sphere_is_pixel_and_apparent_radius_bit_for_bit(pos, p, q, r):
    f, w, h = 207.8, 320, 240
    n = np.linalg.norm(q)
    mat = np.eye(3) if n < 1e-3 else _rotation(np.array(q) / n)
    mat = mat.ravel().tolist()
    u, v, s, px = cam.sphere(f, w, h, pos, mat, p, r)
    pc = cam.to_camera(pos, mat, p)
    assert s == -pc[2]
    if s <= r:  # behind the camera, or not wholly in front of it: nothing projected
        assert math.isnan(u) and math.isnan(v) and math.isnan(px)
        return
    assert (u, v, s) == cam.pixel(f, w, h, pc)
    assert px == cam.apparent_radius(f, pc, r)


def _rotation(q: np.ndarray) -> np.ndarray:
    a, b, c, d = q
    return np.array([[1 - 2 * (c * c + d * d), 2 * (b * c - a * d), 2 * (b * d + a * c)],
                     [2 * (b * c + a * d), 1 - 2 * (b * b + d * d), 2 * (c * d - a * b)],
                     [2 * (b * d - a * c), 2 * (c * d + a * b), 1 - 2 * (b * b + c * c)]])


def test_image_jacobian_matches_finite_differences(plant):
    plant.reset("small_front", 2)
    m, d = plant.model, plant.data
    head = plant.motor_indices("head")
    qadr = plant.b.motors.qadr[head]
    J = plant.signal_jacobian("q_sat", "head").copy()
    q0 = plant.signal("q_sat").copy()
    h = 1e-6
    fd = np.zeros((2, 2))
    for k in range(2):
        d.qpos[qadr[k]] += h
        mujoco.mj_kinematics(m, d)
        mujoco.mj_camlight(m, d)
        c, pos, mat = _pose(plant, "head_cam_left")
        ob = plant.b.objects[plant.presentation.object]
        u, v, _ = cam.pixel(c.f, c.width, c.height, cam.to_camera(pos, mat, d.xpos[ob.body]))
        fd[:, k] = (np.array([u, v]) - q0) / h
        d.qpos[qadr[k]] -= h
    mujoco.mj_forward(m, d)
    assert np.allclose(J, fd, rtol=1e-4, atol=1e-3)
    # looking left (pan +) moves a target toward the right of the image; down (tilt +): up
    assert J[0, 0] > 0 and J[1, 1] < 0


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 0.1),
       st.lists(st.floats(-0.5, 0.5), min_size=2, max_size=2), st.floats(0.3, 3.0),
       st.integers(0, 2**32 - 1))
def test_the_image_jacobians_scalar_form_is_the_written_out_formula(q, xy, depth, seed):
    """The hot path's M [jacr; jacp] against R^T-and-pinhole written out with numpy, at random
    camera poses, points in front of the camera and Jacobians."""
    rng = np.random.default_rng(seed)
    mat = _rotation(np.asarray(q) / np.linalg.norm(q))
    pos = rng.normal(size=3)
    p = pos + mat @ np.array([xy[0] * depth, xy[1] * depth, -depth])  # in front: z < 0
    jacp, jacr = rng.normal(size=(3, 2)), rng.normal(size=(3, 2))
    f = 207.8
    x, y, z = mat.T @ (p - pos)
    s, r = -z, p - pos
    skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    proj = np.array([[f / s, 0.0, f * x / (s * s)], [0.0, -f / s, -f * y / (s * s)]])
    expected = proj @ mat.T @ (skew @ jacr - jacp)
    assert np.allclose(cam.image_jacobian(f, pos, mat, p, jacp, jacr), expected, rtol=1e-9, atol=1e-9)
