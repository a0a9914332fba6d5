"""Inertial sensing (Corke 3.4; MR 5.1): accelerometer and gyroscope models at any robot frame
along a joint trajectory (:mod:`.imu`), and attitude from their readings (:mod:`.attitude`):
gyro integration, Mahony's complementary filter (Mahony 2008) and a multiplicative EKF
(Markley 2003)."""
from .attitude import (AttitudeResult, AttitudeStatus, attitude_ekf, attitude_errors,
                       complementary_filter, integrate_gyro, plot_attitude_error)
from .imu import (IMUData, IMUSignals, IMUStatus, SensorErrors, angular_rate, imu_signals,
                  simulate_imu, simulate_imu_trajectory, specific_force)

__all__ = ["IMUData", "IMUSignals", "IMUStatus", "SensorErrors", "angular_rate", "imu_signals",
           "simulate_imu", "simulate_imu_trajectory", "specific_force", "AttitudeResult",
           "AttitudeStatus", "attitude_ekf", "attitude_errors", "complementary_filter",
           "integrate_gyro", "plot_attitude_error"]
