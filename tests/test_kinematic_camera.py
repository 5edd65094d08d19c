"""The kinematic Dexter's stereo head: MuJoCo's pinhole model, the image Jacobian, triangulation."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cbl.kinematic.camera import HeadPose, image_jacobian, project, ray, triangulate
from cbl.kinematic.model import DexterModel

G = DexterModel().head()
pans = st.floats(-0.8, 0.8)
tilts = st.floats(0.3, 1.2)


def mujoco_projection(pose: HeadPose, origin, p):
    """The notes' formula on a camera matrix whose columns are the camera's x (image right),
    y (up) and z (backward) axes: u = W/2 + f x/-z, v = H/2 - f y/-z."""
    xmat = np.column_stack([-np.array(pose.l), np.array(pose.u), -np.array(pose.f)])
    x, y, z = xmat.T @ (np.asarray(p) - np.asarray(origin))
    F = 0.5 * G.height / np.tan(np.deg2rad(G.fovy) / 2)
    return G.width / 2 + F * x / -z, G.height / 2 - F * y / -z


def point_ahead(pose: HeadPose, depth: float, a: float, b: float):
    d = ray(G, pose, G.width / 2 + a, G.height / 2 + b)
    o = pose.left
    return tuple(o[i] + depth * d[i] for i in range(3))


def test_a_point_on_the_optical_axis_projects_to_the_centre():
    pose = HeadPose(G, 0.2, 0.7)
    p = tuple(pose.left[i] + 0.8 * pose.f[i] for i in range(3))
    assert np.allclose(project(G, pose, pose.left, p), (G.width / 2, G.height / 2))


@settings(max_examples=50, deadline=None)
@given(pan=pans, tilt=tilts, depth=st.floats(0.3, 1.5), a=st.floats(-150, 150), b=st.floats(-110, 110))
def test_projection_is_mujocos(pan, tilt, depth, a, b):
    pose = HeadPose(G, pan, tilt)
    p = point_ahead(pose, depth, a, b)
    got = project(G, pose, pose.left, p)
    assert got is not None
    assert np.allclose(got, mujoco_projection(pose, pose.left, p), atol=1e-9)
    assert np.allclose(got, (G.width / 2 + a, G.height / 2 + b), atol=1e-6)


def test_out_of_view_and_behind_are_none():
    pose = HeadPose(G, 0.0, 0.7)
    behind = tuple(pose.left[i] - 0.5 * pose.f[i] for i in range(3))
    assert project(G, pose, pose.left, behind) is None
    aside = point_ahead(pose, 0.8, 400.0, 0.0)
    assert project(G, pose, pose.left, aside) is None


def test_the_left_camera_sits_on_the_robots_left():
    pose = HeadPose(G, 0.0, 0.7)
    assert pose.left[1] < pose.right[1]
    assert np.isclose(np.linalg.norm(np.subtract(pose.left, pose.right)), G.baseline)


@settings(max_examples=50, deadline=None)
@given(pan=pans, tilt=tilts, depth=st.floats(0.3, 1.5), a=st.floats(-120, 120), b=st.floats(-90, 90))
def test_image_jacobian_matches_finite_differences(pan, tilt, depth, a, b):
    pose = HeadPose(G, pan, tilt)
    p = point_ahead(pose, depth, a, b)
    J = np.array(image_jacobian(G, pose, p)).reshape(2, 2)
    h = 1e-6
    num = np.zeros((2, 2))
    for k, (dp, dt) in enumerate(((h, 0.0), (0.0, h))):
        up = HeadPose(G, pan + dp, tilt + dt)
        dn = HeadPose(G, pan - dp, tilt - dt)
        num[:, k] = (np.array(project(G, up, up.left, p)) - np.array(project(G, dn, dn.left, p))) / (2 * h)
    assert np.allclose(J, num, rtol=1e-5, atol=1e-4)


@settings(max_examples=50, deadline=None)
@given(pan=pans, tilt=tilts, depth=st.floats(0.3, 1.5), a=st.floats(-100, 100), b=st.floats(-80, 80))
def test_triangulation_recovers_the_point(pan, tilt, depth, a, b):
    pose = HeadPose(G, pan, tilt)
    p = point_ahead(pose, depth, a, b)
    ql, qr = project(G, pose, pose.left, p), project(G, pose, pose.right, p)
    if ql is None or qr is None:
        return
    x = triangulate(pose.left, ray(G, pose, *ql), pose.right, ray(G, pose, *qr))
    assert x is not None and np.allclose(x, p, atol=1e-9)
