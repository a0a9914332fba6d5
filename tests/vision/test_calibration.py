"""Zhang's calibration on synthetic checkerboard views with noise: the truth within a stated
tolerance and cv2.calibrateCamera on the same detections within 1e-6 relative; too few and
degenerate views."""
from __future__ import annotations

import numpy as np
import pytest

import mantis as mt
from mantis.errors import InvalidInputError, ShapeError
from mantis.vision import Camera, calibrate_camera, intrinsics_from_homographies, project

cv2 = pytest.importorskip("cv2")

TRUE = Camera(800.0, 790.0, 318.0, 243.0, dist=(-0.15, 0.08, 1e-3, -5e-4, -0.02),
              width=640, height=480)


def board():
    gx, gy = np.meshgrid(np.arange(9), np.arange(6))
    b = np.c_[gx.ravel(), gy.ravel()] * 0.025
    return b - b.mean(0)


def views(rng, cam=TRUE, V=12, noise=0.1, tilt=0.5):
    b = board()
    T, q = [], []
    for _ in range(V):
        R = mt.exp3(rng.uniform(-tilt, tilt, 3))
        t = np.r_[rng.uniform(-0.05, 0.05, 2), rng.uniform(0.35, 0.6)]
        uv, _ = project(cam, np.c_[b, np.zeros(len(b))] @ R.T + t)
        T.append(mt.rp_to_transform(R, t))
        q.append(uv + rng.normal(0, noise, uv.shape))
    return b, np.array(q), np.array(T)


def _opencv(b, q, flags=0):
    obj = [np.c_[b, np.zeros(len(b))].reshape(-1, 1, 3)] * len(q)
    img = [v.reshape(-1, 1, 2) for v in q]
    crit = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 1000, 1e-16)
    return cv2.calibrateCamera(obj, img, (640, 480), None, None, flags=flags, criteria=crit)


@pytest.mark.parametrize("distortion, flags", [
    (5, 0), (2, cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K3)])
def test_matches_opencv_and_the_truth(rng, distortion, flags):
    b, q, T = views(rng)
    r = calibrate_camera(b, q, image_size=(640, 480), distortion=distortion)
    assert r.success, r.message
    rms, K, d, rv, tv = _opencv(b, q, flags)
    np.testing.assert_allclose(r.K, K, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(r.dist, d.ravel(), rtol=1e-6, atol=1e-7)
    assert abs(r.rms - rms) <= 1e-6 * rms
    for k in range(len(q)):
        np.testing.assert_allclose(r.T_C_P[k, :3, :3], cv2.Rodrigues(rv[k])[0], atol=1e-7)
        np.testing.assert_allclose(r.T_C_P[k, :3, 3], tv[k].ravel(), atol=1e-7)
    if distortion == 5:
        # 0.1 px noise, 12 views of 54 corners: focal lengths and principal point within 1 %
        np.testing.assert_allclose(r.K, TRUE.K, rtol=1e-2, atol=3.0)
        np.testing.assert_allclose(r.T_C_P[:, :3, 3], T[:, :3, 3], atol=5e-3)
        assert r.camera.width == 640 and 0.05 < r.rms < 0.2


def test_noise_free_recovers_the_truth(rng):
    b, q, T = views(rng, noise=0.0)
    r = calibrate_camera(b, q)
    np.testing.assert_allclose(r.K, TRUE.K, rtol=1e-8)
    np.testing.assert_allclose(r.dist, TRUE.dist, atol=1e-7)
    np.testing.assert_allclose(r.T_C_P, T, atol=1e-9)


def test_closed_form_with_skew(rng):
    cam = Camera(700.0, 650.0, 300.0, 220.0, skew=2.0)
    b, q, _ = views(rng, cam=cam, V=6, noise=0.0)
    from mantis.vision import homography
    H = homography(np.broadcast_to(b, (6,) + b.shape), q)
    np.testing.assert_allclose(intrinsics_from_homographies(H, skew=True), cam.K, rtol=1e-7,
                               atol=1e-6)
    r = calibrate_camera(b, q, skew=True, distortion=0)
    np.testing.assert_allclose(r.K, cam.K, rtol=1e-9, atol=1e-7)


def test_too_few_and_degenerate_views(rng):
    b, q, _ = views(rng, V=3)
    with pytest.raises(InvalidInputError, match="at least 2 views"):
        calibrate_camera(b, q[:1])
    with pytest.raises(InvalidInputError, match="at least 3 views"):
        calibrate_camera(b, q[:2], skew=True)
    # parallel target planes (pure translations): K is not determined
    V = []
    for z in (0.4, 0.5, 0.6, 0.7):
        V.append(project(TRUE, np.c_[b + [0.01 * z, 0], np.full(len(b), z)])[0])
    r = calibrate_camera(b, np.array(V))
    assert not r.success and r.status.name == "DEGENERATE" and r.camera is None
    with pytest.raises(InvalidInputError, match="z = 0"):
        calibrate_camera(np.c_[b, np.ones(len(b))], q)
    with pytest.raises(ShapeError):
        calibrate_camera(b, q[:, :10])
    with pytest.raises(InvalidInputError):
        calibrate_camera(b, q, distortion=3)
    with pytest.raises(InvalidInputError):
        calibrate_camera(b, np.where(q > 300, np.nan, q))
