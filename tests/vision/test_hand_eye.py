"""Hand–eye AX = XB against cv2.calibrateHandEye (PARK, TSAI) and the ground truth, with robot
poses from FK of the Panda, noise-free and noisy, eye-in-hand and eye-to-hand."""
from __future__ import annotations

import numpy as np
import pytest

import mantis as mt
from mantis.errors import InvalidInputError, ShapeError
from mantis.vision import hand_eye

cv2 = pytest.importorskip("cv2")

X_G_C = mt.rp_to_transform(mt.exp3([0.1, -0.2, 1.4]), [0.03, -0.02, 0.08])
T_B_P = mt.rp_to_transform(mt.exp3([3.0, 0.1, 0.0]), [0.6, 0.1, 0.0])
X_B_C = mt.rp_to_transform(mt.exp3([2.0, 0.3, -0.5]), [1.2, 0.2, 0.8])
T_G_P = mt.rp_to_transform(mt.exp3([0.0, 0.2, 0.0]), [0.0, 0.0, 0.1])
METHODS = {"park": cv2.CALIB_HAND_EYE_PARK, "tsai": cv2.CALIB_HAND_EYE_TSAI}


@pytest.fixture(scope="module")
def stations():
    rng = np.random.default_rng(7)
    robot = mt.models.load("panda")
    Q = robot.lower + (robot.upper - robot.lower) * rng.uniform(0.3, 0.7, (10, robot.nq))
    return mt.fk(robot, Q)


def _noisy(T, s, rng):
    out = T.copy()
    out[:, :3, :3] = mt.exp3(rng.normal(0, s, (len(T), 3))) @ T[:, :3, :3]
    out[:, :3, 3] += rng.normal(0, s, (len(T), 3))
    return out


def _cv(Tg, Tc, method):
    R, t = cv2.calibrateHandEye(Tg[:, :3, :3], Tg[:, :3, 3], Tc[:, :3, :3], Tc[:, :3, 3],
                                method=METHODS[method])
    return mt.rp_to_transform(R, t[:, 0])


@pytest.mark.parametrize("method", ["park", "tsai"])
def test_eye_in_hand_noise_free(stations, method):
    Tc = np.linalg.inv(stations @ X_G_C) @ T_B_P
    r = hand_eye(stations, Tc, method=method)
    assert r.success and r.pairs == 45 and r.rotation_error < 1e-12
    np.testing.assert_allclose(r.X, X_G_C, atol=1e-12)
    np.testing.assert_allclose(r.X, _cv(stations, Tc, method), atol=1e-12)


@pytest.mark.parametrize("method", ["park", "tsai"])
def test_eye_in_hand_noisy(stations, method, rng):
    Tc = _noisy(np.linalg.inv(stations @ X_G_C) @ T_B_P, 1e-3, rng)
    r = hand_eye(stations, Tc, method=method)
    np.testing.assert_allclose(r.X, X_G_C, atol=3e-3)
    ref = _cv(stations, Tc, method)
    if method == "park":        # the same estimator: equal to rounding
        np.testing.assert_allclose(r.X, ref, atol=1e-12)
    else:                       # OpenCV 5.1's Tsai weights the pairs differently (see report)
        np.testing.assert_allclose(r.X, ref, atol=3e-3)


@pytest.mark.parametrize("method", ["park", "tsai"])
def test_eye_to_hand(stations, method, rng):
    Tc = np.linalg.inv(X_B_C) @ stations @ T_G_P
    r = hand_eye(stations, Tc, method=method, setup="eye-to-hand")
    np.testing.assert_allclose(r.X, X_B_C, atol=1e-11)
    # OpenCV's recipe for eye-to-hand: pass the inverted gripper poses
    np.testing.assert_allclose(r.X, _cv(np.linalg.inv(stations), Tc, method), atol=1e-11)


def test_degenerate_and_bad_input(stations):
    # rotations about one axis only: the rotation is not determined
    Tg = np.stack([mt.rp_to_transform(mt.exp3([0, 0, a]), [a, 0, 0]) for a in (0.1, 0.5, 0.9, 1.3)])
    Tc = np.linalg.inv(Tg @ X_G_C) @ T_B_P
    r = hand_eye(Tg, Tc)
    assert not r.success and r.status.name == "DEGENERATE"
    assert not hand_eye(Tg, Tc, method="tsai").success
    with pytest.raises(InvalidInputError, match="at least 3"):
        hand_eye(stations[:2], stations[:2])
    with pytest.raises(ShapeError):
        hand_eye(stations, stations[:4])
    with pytest.raises(InvalidInputError):
        hand_eye(stations, stations, method="daniilidis")
    with pytest.raises(InvalidInputError):
        hand_eye(stations, stations, setup="eye-on-head")
    bad = stations.copy()
    bad[0, 0, 0] = 3.0
    with pytest.raises(InvalidInputError, match="homogeneous"):
        hand_eye(bad, stations)
