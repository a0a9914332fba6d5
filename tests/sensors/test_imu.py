"""IMU models against independent oracles: finite differences of FK along a smooth trajectory,
Pinocchio's classical acceleration, single-joint motions (centripetal terms), the Jacobian
identity a = J q̈ + J̇ q̇, and the statistics of seeded noise."""
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import mantis as mt
from mantis.sensors import (SensorErrors, angular_rate, imu_signals, simulate_imu,
                            simulate_imu_trajectory, specific_force)

G = np.array([0.0, 0.0, -9.81])
# the sensor 5 cm out and 2 cm up from the frame, turned by a fixed rotation
T_FS = mt.rp_to_transform(mt.exp3([0.3, -0.2, 0.5]), [0.05, 0.0, 0.02])

MIMIC = """<robot name="m"><link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/>
  <link name="l4"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0" rpy="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0.2 0" rpy="0 0.4 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="jm" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0.2 0 0.1"/>
    <axis xyz="1 0 0"/><mimic joint="j1" multiplier="-2" offset="0.3"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>"""


def erd(rel):
    for p in sys.path:
        d = Path(p) / "cmeel.prefix" / "share" / "example-robot-data" / "robots" / rel
        if d.is_file():
            return str(d)
    pytest.skip("example-robot-data not installed")


def motion(n, t):
    """A smooth joint motion q(t) = q0 + a sin(w t + φ) and its exact derivatives."""
    k = np.arange(n)
    q0, a, w, ph = 0.2 * np.cos(k), 0.4 + 0.05 * k, 1.0 + 0.3 * k, 0.7 * k
    s, c = np.sin(np.multiply.outer(t, w) + ph), np.cos(np.multiply.outer(t, w) + ph)
    return q0 + a * s, a * w * c, -a * w * w * s


def sensor_pose(robot, q, frame):
    return mt.fk(robot, q, frame) @ T_FS


@pytest.fixture(scope="module")
def mimic():
    return mt.Robot.from_urdf(MIMIC)


@pytest.mark.parametrize("name", ["ur5", "mimic"])
def test_signals_match_finite_differences_of_fk(name, mimic):
    robot = mt.models.load("ur5") if name == "ur5" else mimic
    frame = robot.ee
    t = np.linspace(0.0, 2.0, 7)
    h = 1e-4
    q, qd, qdd = motion(robot.nq, t)
    s = imu_signals(robot, q, qd, qdd, frame, T_frame_sensor=T_FS)
    Tm, T0, Tp = (sensor_pose(robot, motion(robot.nq, t + d)[0], frame) for d in (-h, 0.0, h))
    np.testing.assert_allclose(s.R_world_sensor, T0[:, :3, :3], atol=1e-12)
    np.testing.assert_allclose(s.p_world_sensor, T0[:, :3, 3], atol=1e-12)
    a = (Tp[:, :3, 3] - 2 * T0[:, :3, 3] + Tm[:, :3, 3]) / h**2
    f = np.einsum("nji,nj->ni", T0[:, :3, :3], a - G)
    np.testing.assert_allclose(s.specific_force, f, atol=2e-5)
    # body rate from the log of successive rotations (central: R(t−h)ᵀ R(t+h) = exp(2h ω_S))
    w = mt.log3(np.einsum("nji,njk->nik", Tm[:, :3, :3], Tp[:, :3, :3])) / (2 * h)
    np.testing.assert_allclose(s.angular_rate, w, atol=1e-6)
    np.testing.assert_allclose(angular_rate(robot, q, qd, frame, T_frame_sensor=T_FS), w, atol=1e-6)


def test_static_robot_reads_gravity_up():
    robot = mt.models.load("panda")
    q = robot.random_configuration(3, 5)
    z = np.zeros((5, robot.nv))
    s = imu_signals(robot, q, z, z, T_frame_sensor=T_FS)
    up = np.einsum("nij,nj->ni", s.R_world_sensor, s.specific_force)
    np.testing.assert_allclose(up, np.tile([0, 0, 9.81], (5, 1)), atol=1e-12)
    np.testing.assert_allclose(s.angular_rate, 0.0, atol=0)
    for term in (s.tangential, s.centripetal, s.coriolis):
        np.testing.assert_allclose(term, 0.0, atol=1e-15)


def test_terms_are_the_jacobian_parts():
    """tangential = Rᵀ J q̈, centripetal + Coriolis = Rᵀ J̇ q̇ (hybrid Jacobian of the sensor point),
    centripetal = Σ_i of the single-joint motions, each a second difference of FK."""
    robot = mt.models.load("ur5")
    rng = np.random.default_rng(1)
    q, qd, qdd = rng.uniform(-1, 1, (3, robot.nv))
    f = robot.ee
    s = imu_signals(robot, q, qd, qdd, f, T_frame_sensor=T_FS)
    T = sensor_pose(robot, q, f)
    R, r = T[:3, :3], T[:3, 3] - mt.fk(robot, q, f)[:3, 3]
    J, Jd = mt.jacobian(robot, q, f, "hybrid"), mt.jacobian_dot(robot, q, qd, f, "hybrid")
    Jp = J[3:] - mt.skew(r) @ J[:3]                      # v_S = v_F + ω × r
    w = J[:3] @ qd
    ap = Jd[3:] @ qd + np.cross(Jd[:3] @ qd, r) + np.cross(w, np.cross(w, r))
    np.testing.assert_allclose(s.tangential, R.T @ (Jp @ qdd), atol=1e-12)
    np.testing.assert_allclose(s.centripetal + s.coriolis, R.T @ ap, atol=1e-12)
    h, cent = 1e-4, np.zeros(3)
    for i in range(robot.nv):
        e = np.eye(robot.nv)[i] * qd[i]
        pm, p0, pp = (sensor_pose(robot, q + d * e, f)[:3, 3] for d in (-h, 0.0, h))
        cent += (pp - 2 * p0 + pm) / h**2
    np.testing.assert_allclose(s.centripetal, R.T @ cent, atol=2e-6)
    # one joint moving: no Coriolis term
    e = np.zeros(robot.nv)
    e[2] = 1.5
    np.testing.assert_allclose(imu_signals(robot, q, e, qdd, f).coriolis, 0.0, atol=1e-13)


@pytest.mark.parametrize("rel, frame", [("ur_description/urdf/ur5_robot.urdf", "tool0"),
                                        ("panda_description/urdf/panda.urdf", "panda_hand_tcp")])
def test_against_pinocchio_classical_acceleration(rel, frame):
    pin = pytest.importorskip("pinocchio")
    path = erd(rel)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = mt.Robot.from_urdf(path)
    model = pin.buildModelFromUrdf(path)
    data = model.createData()
    fid = model.getFrameId(frame)
    rng = np.random.default_rng(2)
    q, qd, qdd = (rng.uniform(-1, 1, (4, robot.nv)) for _ in range(3))
    s = imu_signals(robot, q, qd, qdd, frame)
    pad = model.nq - robot.nq                            # panda: the mimic finger, q = q_finger1
    for n in range(4):
        x = [np.r_[a[n], a[n][-1:]] if pad else a[n] for a in (q, qd, qdd)]
        pin.forwardKinematics(model, data, *x)
        pin.updateFramePlacements(model, data)
        acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL).linear
        Rp = data.oMf[fid].rotation
        w = pin.getFrameVelocity(model, data, fid, pin.LOCAL).angular
        np.testing.assert_allclose(s.specific_force[n], acc - Rp.T @ G, atol=1e-10)
        np.testing.assert_allclose(s.angular_rate[n], w, atol=1e-12)


def test_floating_base_against_pinocchio():
    pin = pytest.importorskip("pinocchio")
    path = erd("solo_description/robots/solo12.urdf")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = mt.Robot.from_urdf(path, floating_base=True)
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    data = model.createData()
    frame = "FL_FOOT"
    fid = model.getFrameId(frame)
    rng = np.random.default_rng(4)
    quat = mt.spatial.quat_normalize(rng.normal(size=4))
    q = np.r_[0.1, -0.2, 0.3, quat, rng.uniform(-1, 1, 12)]
    qd, qdd = rng.uniform(-1, 1, (2, 18))
    s = imu_signals(robot, q, qd, qdd, frame)
    qp = np.r_[q[:3], q[4:7], q[3], q[7:]]               # pin: [x, y, z, qx, qy, qz, qw]
    swap = lambda a: np.r_[a[3:6], a[:3], a[6:]]          # noqa: E731 pin base twist [v, ω]
    pin.forwardKinematics(model, data, qp, swap(qd), swap(qdd))
    pin.updateFramePlacements(model, data)
    acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL).linear
    np.testing.assert_allclose(s.specific_force, acc - data.oMf[fid].rotation.T @ G, atol=1e-10)


def test_noise_bias_scale_statistics():
    dt, N = 1e-3, 40000
    x = np.tile([1.0, -2.0, 9.81], (N, 1))
    # white noise of density σ has per-sample std σ/√dt
    e = SensorErrors(noise_density=[1e-3, 2e-3, 4e-3])
    y, b, clipped = e.apply(x, dt=dt, seed=0)
    std = (y - x).std(axis=0)
    np.testing.assert_allclose(std, np.array([1e-3, 2e-3, 4e-3]) / np.sqrt(dt), rtol=0.03)
    assert not clipped and np.all(b == 0)
    # bias random walk: increments of std σ_b √dt, starting from the constant bias
    e = SensorErrors(bias=[0.1, 0, -0.1], bias_walk=0.02)
    y, b, _ = e.apply(x, dt=dt, seed=1)
    np.testing.assert_allclose(b[0], [0.1, 0, -0.1])
    np.testing.assert_allclose(np.diff(b, axis=0).std(axis=0), 0.02 * np.sqrt(dt), rtol=0.03)
    np.testing.assert_allclose(y - x, b, atol=1e-12)
    # scale and misalignment: y = (I + diag(s) + M) x exactly
    M = np.array([[0, 1e-3, 0], [-2e-3, 0, 0], [0, 5e-4, 0]])
    e = SensorErrors(scale=[0.01, -0.02, 0.0], misalignment=M)
    y, _, _ = e.apply(x[:3], dt=dt)
    np.testing.assert_allclose(y, x[:3] @ (np.eye(3) + np.diag([0.01, -0.02, 0]) + M).T)
    # the same seed gives the same draws; range clips
    a1 = SensorErrors(noise_density=1e-3).apply(x[:10], dt=dt, seed=5)[0]
    a2 = SensorErrors(noise_density=1e-3).apply(x[:10], dt=dt, seed=5)[0]
    np.testing.assert_array_equal(a1, a2)
    y, _, clipped = SensorErrors(range=8.0).apply(x[:10], dt=dt)
    assert clipped and y.max() == 8.0


def test_simulate_imu_along_a_trajectory():
    robot = mt.models.load("panda")
    q0 = robot.random_configuration(0)
    traj = mt.trajectory.quintic_trajectory(q0, q0 + 0.3, 1.0)
    gyro = SensorErrors(noise_density=1e-4, bias=[1e-3, 0, 0])
    d = simulate_imu_trajectory(robot, traj, rate=200.0, gyro_errors=gyro, seed=3)
    assert d.success and d.accel.shape == (201, 3) and d.t[-1] == pytest.approx(1.0)
    q, qd, qdd = traj.sample(d.t)
    np.testing.assert_allclose(d.accel, specific_force(robot, q, qd, qdd), atol=1e-12)
    assert 0 < np.abs(d.gyro - d.signals.angular_rate - [1e-3, 0, 0]).max() < 0.05
    d2 = simulate_imu(robot, q, qd, qdd, dt=0.005, accel_errors=SensorErrors(range=5.0))
    assert not d2.success and d2.status.name == "SATURATED" and "clipped" in d2.message


def test_bad_input():
    robot = mt.models.load("ur5")
    z = np.zeros(6)
    with pytest.raises(mt.ShapeError, match="qd"):
        imu_signals(robot, z, np.zeros(5), z)
    with pytest.raises(mt.InvalidInputError, match="qdd"):
        imu_signals(robot, z, z, np.r_[np.nan, z[1:]])
    with pytest.raises(mt.InvalidInputError, match="T_frame_sensor"):
        imu_signals(robot, z, z, z, T_frame_sensor=2 * np.eye(4))
    with pytest.raises(mt.ShapeError, match="T_frame_sensor"):
        imu_signals(robot, z, z, z, T_frame_sensor=np.eye(3))
    with pytest.raises(mt.ShapeError, match="gravity"):
        imu_signals(robot, z, z, z, gravity=[0, 9.81])
    with pytest.raises(mt.InvalidInputError, match="noise_density"):
        SensorErrors(noise_density=-1.0)
    with pytest.raises(mt.InvalidInputError, match="diagonal"):
        SensorErrors(misalignment=np.eye(3))
    with pytest.raises(mt.InvalidInputError, match="dt"):
        simulate_imu(robot, np.zeros((3, 6)), np.zeros((3, 6)), np.zeros((3, 6)), dt=0.0)
    with pytest.raises(mt.InvalidInputError, match="accel_errors"):
        simulate_imu(robot, np.zeros((3, 6)), np.zeros((3, 6)), np.zeros((3, 6)), dt=0.1,
                     accel_errors={"bias": 1})
    with pytest.raises(mt.ShapeError, match="q"):
        simulate_imu(robot, z, z, z, dt=0.1)
    with pytest.raises(mt.InvalidInputError, match="trajectory"):
        simulate_imu_trajectory(robot, [1, 2, 3])
