"""The pinhole camera against OpenCV's projectPoints/undistortPoints (1e-9 relative), round trips,
finite differences of the distortion Jacobian, and points behind the camera."""
from __future__ import annotations

import numpy as np
import pytest

import mantis as mt
from mantis.errors import InvalidInputError, ShapeError
from mantis.vision import Camera, back_project, camera_pose, project, project_world
from mantis.vision.camera import _distort_jac

cv2 = pytest.importorskip("cv2")

DIST = (-0.21, 0.06, 1.2e-3, -8e-4, 0.012)


@pytest.fixture
def cam():
    return Camera(812.0, 798.0, 322.5, 241.0, dist=DIST, width=640, height=480)


def _points(rng, n=500):
    return rng.uniform([-1.2, -0.9, 1.5], [1.2, 0.9, 4.0], (n, 3))


@pytest.mark.parametrize("dist", [None, DIST[:4], DIST])
def test_project_matches_opencv(rng, dist):
    c = Camera(812.0, 798.0, 322.5, 241.0, dist=dist)
    P = _points(rng)
    uv, depth = project(c, P)
    ref, _ = cv2.projectPoints(P, np.zeros(3), np.zeros(3), c.K,
                               None if dist is None else np.array(dist))
    np.testing.assert_allclose(uv, ref[:, 0], rtol=1e-9, atol=0)
    np.testing.assert_allclose(depth, P[:, 2], rtol=0, atol=0)


def test_undistort_matches_opencv_and_round_trips(rng, cam):
    P = _points(rng)
    uv, depth = project(cam, P)
    xy = cam.normalize(uv)
    # OpenCV runs 5 fixed-point iterations by default: iterate it to convergence for the oracle
    ref = cv2.undistortPoints(uv.reshape(-1, 1, 2), cam.K, np.array(DIST),
                              criteria=(cv2.TERM_CRITERIA_COUNT, 300, 0))[:, 0]
    np.testing.assert_allclose(xy, ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(xy, P[:, :2] / P[:, 2:], atol=1e-12)
    np.testing.assert_allclose(cam.pixel(xy), uv, atol=1e-9)
    np.testing.assert_allclose(back_project(cam, uv, depth), P, rtol=1e-11)
    rays = back_project(cam, uv)
    np.testing.assert_allclose(rays, P / np.linalg.norm(P, axis=1, keepdims=True), atol=1e-12)


def test_skew_round_trip(rng):
    c = Camera(700.0, 650.0, 300.0, 200.0, skew=3.5, dist=DIST)
    P = _points(rng, 50)
    uv, depth = project(c, P)
    np.testing.assert_allclose(back_project(c, uv, depth), P, rtol=1e-11)
    # with no distortion the projection is K p / z
    c0 = Camera(700.0, 650.0, 300.0, 200.0, skew=3.5)
    h = P @ c0.K.T
    np.testing.assert_allclose(project(c0, P)[0], h[:, :2] / h[:, 2:], rtol=1e-13)


def test_distortion_jacobian_by_finite_differences(rng, cam):
    x, y = rng.uniform(-0.6, 0.6, (2, 20))
    _, _, a, b, d = _distort_jac(cam._prm, x, y)
    e = 1e-6
    fx = (np.array(_distort_jac(cam._prm, x + e, y)[:2]) - _distort_jac(cam._prm, x - e, y)[:2]) / (2 * e)
    fy = (np.array(_distort_jac(cam._prm, x, y + e)[:2]) - _distort_jac(cam._prm, x, y - e)[:2]) / (2 * e)
    np.testing.assert_allclose(fx, [a, b], atol=1e-8)
    np.testing.assert_allclose(fy, [b, d], atol=1e-8)


def test_batched_shapes(rng, cam):
    P = _points(rng, 24).reshape(2, 3, 4, 3)
    uv, depth = project(cam, P)
    assert uv.shape == (2, 3, 4, 2) and depth.shape == (2, 3, 4)
    np.testing.assert_allclose(uv.reshape(-1, 2), project(cam, P.reshape(-1, 3))[0])
    assert back_project(cam, uv, depth).shape == (2, 3, 4, 3)
    u1, d1 = project(cam, P[0, 0, 0])
    assert u1.shape == (2,) and d1.shape == ()


def test_behind_the_camera_and_image_bounds(cam):
    P = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, -1.0], [0.0, 0.0, 0.0], [5.0, 0.0, 1.0]])
    with pytest.raises(InvalidInputError, match="behind the camera"):
        project(cam, P)
    uv, depth, vis = project(cam, P, return_visible=True)
    assert vis.tolist() == [True, False, False, False]
    assert np.isfinite(uv).all()
    np.testing.assert_allclose(uv[1], [cam.cx, cam.cy])
    # without an image size only depth decides
    c = Camera(cam.fx, cam.fy, cam.cx, cam.cy)
    assert project(c, P, return_visible=True)[2].tolist() == [True, False, False, True]


def test_eye_in_hand_and_eye_to_hand():
    robot = mt.models.load("panda")
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.7])
    T_F_C = mt.rp_to_transform(mt.exp3([0, 0, 0.3]), [0.05, 0.0, 0.04])
    T_W_C = camera_pose(robot, q, None, T_F_C)
    np.testing.assert_allclose(T_W_C, mt.fk(robot, q) @ T_F_C, atol=1e-14)
    cam = Camera(600.0, 600.0, 320.0, 240.0)
    assert np.allclose(cam.T_W_C(robot, q, None, T_F_C), T_W_C)
    p_W = (T_W_C @ np.array([0.02, -0.01, 0.5, 1.0]))[:3]
    uv, depth = project_world(cam, T_W_C, p_W)
    np.testing.assert_allclose(depth, 0.5, atol=1e-12)
    np.testing.assert_allclose(uv, [320 + 600 * 0.04, 240 - 600 * 0.02], atol=1e-9)
    Q = np.stack([q, q + 0.05])
    Ts = camera_pose(robot, Q, None, T_F_C)
    uvs, ds = project_world(cam, Ts, np.stack([p_W, p_W, p_W]))
    assert uvs.shape == (2, 3, 2) and ds.shape == (2, 3)
    np.testing.assert_allclose(uvs[0, 1], uv, atol=1e-9)


def test_bad_input(cam):
    with pytest.raises(InvalidInputError):
        Camera(-1.0, 1.0, 0.0, 0.0)
    with pytest.raises(ShapeError):
        Camera(1.0, 1.0, 0.0, 0.0, dist=(0.1, 0.2, 0.3))
    with pytest.raises(InvalidInputError):
        Camera(1.0, 1.0, np.nan, 0.0)
    with pytest.raises(InvalidInputError):
        Camera(1.0, 1.0, 0.0, 0.0, width=640)
    with pytest.raises(ShapeError):
        project(cam, np.ones((4, 2)))
    with pytest.raises(InvalidInputError):
        project(cam, [0.0, np.nan, 1.0])
    with pytest.raises(InvalidInputError):
        project("camera", [0.0, 0.0, 1.0])
    with pytest.raises(ShapeError):
        back_project(cam, np.ones(3))
    with pytest.raises(InvalidInputError):
        project_world(cam, np.ones((4, 4)), [0.0, 0.0, 1.0])
    with pytest.raises(InvalidInputError):
        project(cam, [0.0, 0.0, 1.0], return_visible="yes")
