"""Inertial sensing (Corke 3.4; MR 5.1): an IMU on the Panda's flange, and attitude filters.

The accelerometer and gyroscope signals along a joint trajectory are checked against finite
differences of forward kinematics (second differences of the sensor position, the log of
successive rotations); the accelerometer's terms (tangential, centripetal, Coriolis, gravity)
against the Jacobian identity a = J q̈ + J̇ q̇. Then noisy, biased readings feed Mahony's
complementary filter and a multiplicative EKF with a gyro-bias state, both started 25° off.
"""
import os
import tempfile

import numpy as np

import mantis as mt

robot = mt.models.load("panda")
T_fs = mt.rp_to_transform(mt.exp3([0.0, 0.0, np.pi / 4]), [0.0, 0.03, 0.06])
q0 = robot.random_configuration(1)
traj = mt.joint_trajectory(q0, q0 + np.array([0.6, -0.4, 0.5, 0.4, -0.6, 0.5, 0.8]), 3.0)

# 1. Signals against finite differences of FK (h = 1e-4 s).
t, h = np.array([0.7, 1.5, 2.2]), 1e-4
q, qd, qdd = traj.sample(t)
s = mt.imu_signals(robot, q, qd, qdd, T_frame_sensor=T_fs)
Tm, T0, Tp = (mt.fk(robot, traj.sample(t + d)[0]) @ T_fs for d in (-h, 0.0, h))
a_fd = (Tp[:, :3, 3] - 2 * T0[:, :3, 3] + Tm[:, :3, 3]) / h**2
f_fd = np.einsum("nji,nj->ni", T0[:, :3, :3], a_fd - [0, 0, -9.81])
w_fd = mt.log3(np.einsum("nji,njk->nik", Tm[:, :3, :3], Tp[:, :3, :3])) / (2 * h)
ef, ew = np.abs(s.specific_force - f_fd).max(), np.abs(s.angular_rate - w_fd).max()
assert ef < 1e-4 and ew < 1e-6, (ef, ew)
print(f"specific force vs FD of FK: {ef:.1e} m/s²; angular rate vs log of rotations: {ew:.1e} rad/s")

# 2. The terms: tangential = Rᵀ J_S q̈, centripetal + Coriolis = Rᵀ J̇_S q̇ (hybrid Jacobians,
#    shifted from the flange to the sensor point r), gravity = −Rᵀ g.
n = 0
r = T0[n, :3, 3] - mt.fk(robot, q[n])[:3, 3]
J, Jd = mt.jacobian(robot, q[n], ref="hybrid"), mt.jacobian_dot(robot, q[n], qd[n], ref="hybrid")
w = J[:3] @ qd[n]
R = T0[n, :3, :3]
tang = R.T @ (J[3:] @ qdd[n] + np.cross(J[:3] @ qdd[n], r))
vel = R.T @ (Jd[3:] @ qd[n] + np.cross(Jd[:3] @ qd[n], r) + np.cross(w, np.cross(w, r)))
assert np.allclose(s.tangential[n], tang, atol=1e-12)
assert np.allclose(s.centripetal[n] + s.coriolis[n], vel, atol=1e-12)
assert np.allclose(s.gravity[n], R.T @ [0, 0, 9.81])
print("terms at t = 0.7 s [m/s²]: " + ", ".join(
    f"{k} {np.linalg.norm(getattr(s, k)[n]):.3f}"
    for k in ("tangential", "centripetal", "coriolis", "gravity")))

# 3. A noisy, biased IMU at 200 Hz along a longer back-and-forth motion, then 3 s at rest.
back = mt.joint_trajectory(traj(3.0), q0, 3.0)
move = mt.concatenate([traj, back] * 3 + [mt.joint_trajectory(q0, q0, 3.0)])
data = mt.simulate_imu_trajectory(
    robot, move, rate=200.0, T_frame_sensor=T_fs, seed=7,
    accel_errors=mt.SensorErrors(noise_density=3e-3, bias=[0.03, -0.02, 0.05], scale=1e-3),
    gyro_errors=mt.SensorErrors(noise_density=2e-4, bias=[4e-3, -3e-3, 2e-3], bias_walk=1e-5))
assert data.success
print(f"simulated {data.gyro.shape[0]} samples over {move.duration:.0f} s")

# 4. Both filters from 25° off (tilt and yaw), with a gyro-bias estimate.
Rt = data.R_world_sensor
q_start = mt.matrix_to_quat(Rt[0] @ mt.exp3(np.radians([15.0, -15.0, 12.0])))
cf = mt.complementary_filter(data.gyro, data.accel, dt=data.dt, q0=q_start, kp=2.0, ki=0.3,
                             R_true=Rt)
ekf = mt.attitude_ekf(data.gyro, data.accel, dt=data.dt, q0=q_start, P0=0.5, gyro_noise=2e-4,
                      accel_noise=0.08, gyro_bias_walk=1e-5, R_true=Rt)
last = slice(-400, None)                                 # the final 2 s, at rest
for res in (cf, ekf):
    tilt = np.degrees(res.tilt_error[last]).max()
    print(f"{res.method:>13}: tilt error {np.degrees(res.tilt_error[0]):5.2f}° at start, "
          f"≤ {tilt:.2f}° in the final 2 s; left about the vertical (gravity does not see "
          f"it): {np.degrees(res.attitude_error[-1]):.1f}°")
    assert res.success and tilt < 1.0
# the EKF's 3σ bound covers its tilt error (the x, y body axes near level)
assert (ekf.nees[last] < 30).all()

try:  # the error plot, when the optional matplotlib is installed
    import matplotlib
    matplotlib.use("Agg")
    ax = mt.plot_attitude_error(cf, ekf)
    path = os.path.join(tempfile.gettempdir(), "mantis_attitude_error.png")
    ax.figure.savefig(path)
    print(f"attitude-error plot: {path}")
except ImportError:
    print("(matplotlib not installed: no plots)")
