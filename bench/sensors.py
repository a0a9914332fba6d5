"""Benchmark: IMU synthesis along a 10 s Panda trajectory at 1 kHz (10⁴ samples) against a loop
over Pinocchio in the same process (issue 18: ≤ 10 ms).

Run: .venv/bin/python bench/sensors.py

Mantis: ``imu_signals`` (one compiled pass per sample: pose, twist, J q̈ and J̇ q̇ of the sensor
point) and ``simulate_imu`` (the same plus white noise, bias random walk, scale and
misalignment on both sensors). Pinocchio: per sample ``forwardKinematics(q, v, a)``,
``updateFramePlacement``, ``getFrameClassicalAcceleration`` and ``getFrameVelocity`` (LOCAL) at a
frame added at the sensor's pose; the specific force is then aₗ − Rᵀ g. Both read the same URDF.
The first call (compile or cache load) is reported apart; best of repeats (shared machines:
rerun and report ranges). Also times the attitude filters on the result. Writes nothing.
"""
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import first_call, fmt, per_call, table  # noqa: E402

import mantis as mt  # noqa: E402
from mantis.sensors import (SensorErrors, attitude_ekf, complementary_filter,  # noqa: E402
                            imu_signals, simulate_imu)

import pinocchio as pin  # noqa: E402

G = np.array([0.0, 0.0, -9.81])


def erd(rel):
    for p in sys.path:
        d = Path(p) / "cmeel.prefix" / "share" / "example-robot-data" / "robots" / rel
        if d.exists():
            return str(d)
    raise SystemExit(f"example-robot-data not found ({rel})")


def cpu_time(fn, repeat):
    """Best CPU time of this process for one call (time.process_time: excludes the time the
    process waited for a core on a shared machine)."""
    best = float("inf")
    for _ in range(repeat):
        t = time.process_time()
        fn()
        best = min(best, time.process_time() - t)
    return best


def main():
    path = erd("panda_description/urdf/panda.urdf")
    frame = "panda_hand_tcp"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = mt.Robot.from_urdf(path)
    T_FS = mt.rp_to_transform(mt.exp3([0.1, -0.2, 0.3]), [0.03, 0.0, -0.05])
    model = pin.buildModelFromUrdf(path)
    fr = model.frames[model.getFrameId(frame)]
    fid = model.addFrame(pin.Frame("imu", fr.parentJoint, model.getFrameId(frame),
                                   fr.placement * pin.SE3(T_FS), pin.FrameType.OP_FRAME))
    data = model.createData()

    rate, duration = 1000.0, 10.0
    t = np.arange(int(rate * duration) + 1) / rate
    k = np.arange(robot.nq)
    a, w, ph = 0.3 + 0.02 * k, 0.5 + 0.15 * k, 0.7 * k
    arg = np.multiply.outer(t, w) + ph
    q, qd, qdd = 0.1 * np.cos(k) + a * np.sin(arg), a * w * np.cos(arg), -a * w * w * np.sin(arg)
    q[:, -1] = qd[:, -1] = qdd[:, -1] = 0.0                      # the finger does not move
    N = t.size
    errs = dict(accel_errors=SensorErrors(noise_density=2e-3, bias=[0.05, -0.02, 0.03],
                                          bias_walk=1e-4, scale=[1e-3, -2e-3, 5e-4]),
                gyro_errors=SensorErrors(noise_density=1e-4, bias=[1e-3, 2e-3, -1e-3],
                                         bias_walk=1e-5, misalignment=[[0, 1e-3, 0], [0, 0, 0],
                                                                       [-1e-3, 0, 0]]))

    def mantis_signals():
        return imu_signals(robot, q, qd, qdd, frame, T_frame_sensor=T_FS)

    def mantis_sim():
        return simulate_imu(robot, q, qd, qdd, frame, dt=1 / rate, T_frame_sensor=T_FS, seed=0,
                            **errs)

    pq = np.c_[q, q[:, -1:]]                                     # pin: both fingers in q
    pv, pa = np.c_[qd, qd[:, -1:]], np.c_[qdd, qdd[:, -1:]]
    LOCAL = pin.ReferenceFrame.LOCAL

    def pinocchio_loop():
        f = np.empty((N, 3))
        om = np.empty((N, 3))
        for n in range(N):
            pin.forwardKinematics(model, data, pq[n], pv[n], pa[n])
            pin.updateFramePlacement(model, data, fid)
            acc = pin.getFrameClassicalAcceleration(model, data, fid, LOCAL).linear
            f[n] = acc - data.oMf[fid].rotation.T @ G
            om[n] = pin.getFrameVelocity(model, data, fid, LOCAL).angular
        return f, om

    c1 = first_call(mantis_signals)
    c2 = first_call(mantis_sim)
    s = mantis_signals()
    f_pin, w_pin = pinocchio_loop()
    err_f = np.abs(s.specific_force - f_pin).max()
    err_w = np.abs(s.angular_rate - w_pin).max()

    t_sig = per_call(mantis_signals, number=1, repeat=40)   # best of many: shared machines
    t_sim = per_call(mantis_sim, number=1, repeat=40)
    t_pin = per_call(pinocchio_loop, number=1, repeat=3)
    c_sig, c_sim = cpu_time(mantis_signals, 40), cpu_time(mantis_sim, 40)
    c_pin = cpu_time(pinocchio_loop, 3)
    rows = [["imu_signals (ideal, with the term split)", fmt(t_sig), f"{t_pin / t_sig:6.1f}×"],
            ["simulate_imu (+ noise, bias walk, scale, misalignment)", fmt(t_sim),
             f"{t_pin / t_sim:6.1f}×"],
            ["Pinocchio loop (fk(q, v, a) + classical acc. + velocity)", fmt(t_pin), "1.0×"]]
    print(f"IMU synthesis, Panda ({robot.nq} q, frame {frame} + sensor offset), "
          f"{N} samples = {duration:g} s at {rate:g} Hz")
    print(table(rows, ["", "time", "speed-up vs Pinocchio"]))
    print(f"target ≤ 10 ms: imu_signals {t_sig * 1e3:.2f} ms, simulate_imu {t_sim * 1e3:.2f} ms "
          f"(wall); CPU time of this process (robust to a loaded machine): imu_signals "
          f"{c_sig * 1e3:.2f} ms, simulate_imu {c_sim * 1e3:.2f} ms, Pinocchio loop "
          f"{c_pin * 1e3:.1f} ms ({c_pin / c_sig:.1f}×, {c_pin / c_sim:.1f}×)")
    print(f"first call (compile or cache load): imu_signals {c1:.2f} s, simulate_imu {c2:.2f} s")
    print(f"agreement with Pinocchio: specific force {err_f:.2e} m/s², angular rate "
          f"{err_w:.2e} rad/s")

    d = mantis_sim()
    t0 = time.perf_counter()
    cf = complementary_filter(d.gyro, d.accel, dt=d.dt, kp=2.0, ki=0.2, R_true=d.R_world_sensor)
    t_cf = time.perf_counter() - t0
    t0 = time.perf_counter()
    ekf = attitude_ekf(d.gyro, d.accel, dt=d.dt, gyro_noise=1e-4, accel_noise=0.05,
                       gyro_bias_walk=1e-5, R_true=d.R_world_sensor)
    t_ekf = time.perf_counter() - t0
    print(f"attitude filters on the {N} readings (Python loops, one sample after another): "
          f"complementary {fmt(t_cf).strip()} (final tilt error "
          f"{np.degrees(cf.tilt_error[-1]):.2f}°), EKF {fmt(t_ekf).strip()} (final tilt error "
          f"{np.degrees(ekf.tilt_error[-1]):.2f}°)")


if __name__ == "__main__":
    main()
