"""Attitude filters: exact gyro integration (exp3), convergence from a wrong attitude with seeded
noise, EKF covariance consistency (NEES against chi-square bounds over seeds), bad input."""
import numpy as np
import pytest

import mantis as mt
from mantis.sensors import (attitude_ekf, attitude_errors, complementary_filter, integrate_gyro,
                            plot_attitude_error)

G = np.array([0.0, 0.0, -9.81])


def rotating_imu(n, dt, *, seed, gyro_noise=0.0, accel_noise=0.0, bias=(0, 0, 0), R0=None):
    """A sensor turning about its own origin with a varying body rate (held over each step), so
    its truth is R_{k+1} = R_k exp3(ω_k dt) and the accelerometer reads R_kᵀ(−g) + noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    w = np.c_[0.4 * np.sin(0.5 * t), 0.3 * np.cos(0.3 * t), 0.2 + 0.1 * np.sin(0.2 * t)]
    steps = mt.exp3(w * dt)
    R = np.empty((n, 3, 3))
    R[0] = np.eye(3) if R0 is None else R0
    for k in range(1, n):
        R[k] = R[k - 1] @ steps[k - 1]
    gyro = w + np.asarray(bias) + rng.standard_normal((n, 3)) * gyro_noise / np.sqrt(dt)
    accel = np.einsum("nji,j->ni", R, -G) + rng.standard_normal((n, 3)) * accel_noise / np.sqrt(dt)
    return gyro, accel, R


def test_integration_is_exact_for_constant_rate():
    w, dt, n = np.array([0.7, -1.1, 2.3]), 0.01, 400
    q0 = mt.matrix_to_quat(mt.exp3([0.2, 0.1, -0.4]))
    Q = integrate_gyro(np.tile(w, (n, 1)), dt=dt, q0=q0)
    R = mt.exp3([0.2, 0.1, -0.4]) @ mt.exp3(np.multiply.outer(np.arange(n) * dt, w))
    np.testing.assert_allclose(mt.quat_to_matrix(Q), R, atol=1e-12)
    # and the filters' prediction is the same step: an EKF whose gate rejects every reading
    ekf = attitude_ekf(np.tile(w, (n, 1)), np.zeros((n, 3)), dt=dt, q0=q0, accel_gate=0.5)
    np.testing.assert_allclose(mt.quat_to_matrix(ekf.quat), R, atol=1e-12)


@pytest.mark.parametrize("method", ["complementary", "ekf"])
def test_filters_converge_from_a_wrong_attitude(method):
    dt, n = 0.01, 2000
    bias = [0.02, -0.01, 0.015]
    gyro, accel, R = rotating_imu(n, dt, seed=1, gyro_noise=2e-3, accel_noise=4e-3, bias=bias)
    q0 = mt.matrix_to_quat(mt.exp3([0.5, -0.4, 0.3]))      # 40° off, tilt included
    if method == "complementary":
        res = complementary_filter(gyro, accel, dt=dt, q0=q0, kp=3.0, ki=1.0, R_true=R)
    else:
        res = attitude_ekf(gyro, accel, dt=dt, q0=q0, P0=0.8, gyro_noise=2e-3, accel_noise=4e-3,
                           gyro_bias_walk=1e-4, R_true=R)
    assert res.success and res.quat.shape == (n, 4) and res.tilt_error.shape == (n,)
    assert np.degrees(attitude_errors(q0[None], R[:1])[1][0]) > 35
    assert np.degrees(res.tilt_error[3 * n // 4:]).max() < 0.5
    # the rotation makes the whole bias observable; in the end the estimate is near the truth
    np.testing.assert_allclose(res.bias[-200:].mean(axis=0), bias,
                               atol=5e-3 if method == "complementary" else 2e-3)
    # and the error angles agree with an independent evaluation
    e, ang, tilt = attitude_errors(res.quat, R)
    np.testing.assert_allclose(ang, np.linalg.norm(mt.log3(np.swapaxes(res.R, 1, 2) @ R), axis=1))


def test_ekf_covariance_is_consistent():
    """Initial errors drawn from P0, mean NEES over seeds within the χ²(3M)/M bounds (loosely)."""
    dt, n, M, s0 = 0.02, 500, 16, 0.02
    nees = []
    for seed in range(M):
        rng = np.random.default_rng(100 + seed)
        R0 = mt.exp3(rng.normal(size=3) * s0)                # truth = identity ⊗ exp(δθ), δθ ~ P0
        gyro, accel, R = rotating_imu(n, dt, seed=seed, gyro_noise=3e-3, accel_noise=2e-2, R0=R0)
        res = attitude_ekf(gyro, accel, dt=dt, P0=s0, gyro_noise=3e-3, accel_noise=2e-2,
                           R_true=R)
        nees.append(res.nees)
    avg = np.mean(nees, axis=0)                              # (n,) NEES averaged over seeds
    # χ²(3M)/M two-sided 99 % for M = 16: [1.75, 4.53]; the mean over time is tighter
    assert 1.75 < avg.mean() < 4.53, avg.mean()
    assert np.mean((avg > 1.5) & (avg < 5.0)) > 0.9


def test_plot_attitude_error(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib
    matplotlib.use("Agg")
    gyro, accel, R = rotating_imu(100, 0.01, seed=2, gyro_noise=1e-3, accel_noise=1e-2)
    a = complementary_filter(gyro, accel, dt=0.01, R_true=R)
    b = attitude_ekf(gyro, accel, dt=0.01, R_true=R)
    ax = plot_attitude_error(a, b)
    assert len(ax.lines) == 4
    ax.figure.savefig(tmp_path / "err.png")
    with pytest.raises(mt.InvalidInputError, match="R_true"):
        plot_attitude_error(complementary_filter(gyro, accel, dt=0.01))


def test_bad_input():
    gyro, accel, R = rotating_imu(20, 0.01, seed=0)
    with pytest.raises(mt.ShapeError, match="gyro"):
        integrate_gyro(np.zeros((5, 2)), dt=0.01)
    with pytest.raises(mt.ShapeError, match="accel"):
        complementary_filter(gyro, accel[:-1], dt=0.01)
    with pytest.raises(mt.InvalidInputError, match="gyro"):
        attitude_ekf(np.r_[gyro[:-1], [[np.nan, 0, 0]]], accel, dt=0.01)
    with pytest.raises(mt.InvalidInputError, match="dt"):
        integrate_gyro(gyro, dt=-1.0)
    with pytest.raises(mt.InvalidInputError, match="q0"):
        complementary_filter(gyro, accel, dt=0.01, q0=[0, 0, 0, 2.0])
    with pytest.raises(mt.InvalidInputError, match="kp"):
        complementary_filter(gyro, accel, dt=0.01, kp=-1.0)
    with pytest.raises(mt.ShapeError, match="P0"):
        attitude_ekf(gyro, accel, dt=0.01, P0=np.eye(6))
    with pytest.raises(mt.InvalidInputError, match="P0"):
        attitude_ekf(gyro, accel, dt=0.01, P0=-np.eye(3))
    with pytest.raises(mt.ShapeError, match="R_true"):
        attitude_ekf(gyro, accel, dt=0.01, R_true=R[:-1])
    with pytest.raises(mt.InvalidInputError, match="R_true"):
        complementary_filter(gyro, accel, dt=0.01, R_true=2 * R)
    with pytest.raises(mt.InvalidInputError, match="gravity"):
        attitude_ekf(gyro, accel, dt=0.01, gravity=[0, 0, 0])
