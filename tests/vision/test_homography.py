"""Homography (normalized DLT + refinement) against cv2.findHomography (method 0) and the truth;
the planar-target pose H = K[r1 r2 t] (Zhang 2000); PnP against cv2.solvePnP and the truth."""
from __future__ import annotations

import numpy as np
import pytest

import mantis as mt
from mantis.errors import InvalidInputError, ShapeError
from mantis.vision import (Camera, apply_homography, homography, homography_to_pose, project,
                           solve_pnp)

cv2 = pytest.importorskip("cv2")

H0 = np.array([[1.1, 0.1, 30.0], [0.05, 0.9, -20.0], [1e-4, 2e-4, 1.0]])


def _cost(H, src, dst):
    return float(((dst - apply_homography(H, src)) ** 2).sum())


def test_homography_exact_matches_truth_and_opencv(rng):
    src = rng.uniform(0, 640, (20, 2))
    dst = apply_homography(H0, src)
    H = homography(src, dst)
    Hc, _ = cv2.findHomography(src, dst, 0)
    np.testing.assert_allclose(H, H0, rtol=1e-9, atol=1e-12)
    # findHomography converts the points to float32: it is the truth only to ~1e-6
    np.testing.assert_allclose(H, Hc, rtol=1e-5, atol=1e-8)
    np.testing.assert_allclose(homography(src, dst, refine=False), H0, rtol=1e-8, atol=1e-11)


def test_homography_noisy_is_the_least_squares_minimum(rng):
    src = rng.uniform(0, 640, (30, 2))
    dst = apply_homography(H0, src) + rng.normal(0, 0.5, (30, 2))
    H = homography(src, dst)
    Hc, _ = cv2.findHomography(src, dst, 0)
    # OpenCV stops its refinement early; ours reaches the minimum: never a higher cost
    assert _cost(H, src, dst) <= _cost(Hc, src, dst) * (1 + 1e-12)
    np.testing.assert_allclose(H, Hc, rtol=1e-4, atol=1e-7)
    # the minimum, found independently by scipy's least_squares from OpenCV's answer
    from scipy.optimize import least_squares
    res = least_squares(lambda h: (dst - apply_homography(np.r_[h, 1.0].reshape(3, 3), src)).ravel(),
                        Hc.ravel()[:8], xtol=1e-15, ftol=1e-15, gtol=1e-15, x_scale="jac")
    np.testing.assert_allclose(H.ravel()[:8], res.x, rtol=1e-7, atol=1e-10)


def test_homography_batched(rng):
    src = rng.uniform(0, 1, (3, 10, 2))
    Hs = np.stack([H0, np.eye(3), np.diag([2.0, 0.5, 1.0])])
    dst = apply_homography(Hs, src)
    np.testing.assert_allclose(homography(src, dst), Hs, rtol=1e-9, atol=1e-9)


def test_pose_from_homography(rng):
    K = np.array([[800.0, 0, 320], [0, 790, 240], [0, 0, 1]])
    T = mt.rp_to_transform(mt.exp3([0.3, -0.2, 0.1]), [0.05, -0.02, 0.6])
    H = K @ T[:3][:, [0, 1, 3]]
    np.testing.assert_allclose(homography_to_pose(H * -3.0, K), T, atol=1e-12)


@pytest.mark.parametrize("planar", [True, False])
def test_pnp_truth_and_opencv(rng, planar):
    cam = Camera(800.0, 780.0, 320.0, 240.0, dist=(-0.2, 0.05, 1e-3, -2e-3, 0.01))
    T = mt.rp_to_transform(mt.exp3([0.2, -0.3, 0.1]), [0.1, -0.05, 2.0])
    P = rng.uniform(-0.5, 0.5, (20, 3))
    if planar:
        P[:, 2] = 0.0
    uv, _ = project(cam, P @ T[:3, :3].T + T[:3, 3])
    r = solve_pnp(cam, P, uv)
    assert r.success and r.rms < 1e-9
    np.testing.assert_allclose(r.T_C_W, T, atol=1e-9)
    uvn = uv + rng.normal(0, 0.5, uv.shape)
    r = solve_pnp(cam, P, uvn)
    ok, rv, tv = cv2.solvePnP(P, uvn, cam.K, cam.dist_coeffs, flags=cv2.SOLVEPNP_ITERATIVE)
    assert r.success and ok
    np.testing.assert_allclose(r.T_C_W[:3, :3], cv2.Rodrigues(rv)[0], atol=1e-5)
    np.testing.assert_allclose(r.T_C_W[:3, 3], tv[:, 0], atol=1e-5)
    # ours is the reprojection minimum: no worse than OpenCV's
    Tc = mt.rp_to_transform(cv2.Rodrigues(rv)[0], tv[:, 0])
    e_cv = ((uvn - project(cam, P @ Tc[:3, :3].T + Tc[:3, 3])[0]) ** 2).mean(0).sum()
    assert r.rms ** 2 <= e_cv * (1 + 1e-9)


def test_bad_input(rng):
    with pytest.raises(InvalidInputError, match="at least 4"):
        homography(np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(ShapeError):
        homography(np.zeros((5, 2)), np.zeros((6, 2)))
    with pytest.raises(InvalidInputError):
        homography(np.zeros((5, 2)), np.ones((5, 2)))          # all points coincide
    line = np.c_[np.arange(6.0), np.arange(6.0)]
    with pytest.raises(InvalidInputError):
        homography(line, line * 2)                             # collinear
    cam = Camera(800.0, 800.0, 320.0, 240.0)
    with pytest.raises(InvalidInputError, match="collinear"):
        solve_pnp(cam, np.c_[np.arange(6.0), np.zeros(6), np.zeros(6)], rng.random((6, 2)))
    with pytest.raises(ShapeError):
        solve_pnp(cam, rng.random((6, 3)), rng.random((5, 2)))
    with pytest.raises(InvalidInputError):
        solve_pnp(cam, rng.random((6, 3)), np.full((6, 2), np.nan))
