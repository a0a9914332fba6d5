"""Inertial sensing (Corke 3.4; ETH 2.7): accelerometer and gyroscope models at any robot frame
along a joint trajectory, and attitude filters (complementary, Mahony 2008; multiplicative EKF,
Markley 2003) on their readings."""
from .imu import (IMUData, IMUSignals, IMUStatus, SensorErrors, angular_rate, imu_signals,
                  simulate_imu, simulate_imu_trajectory, specific_force)

__all__ = ["IMUData", "IMUSignals", "IMUStatus", "SensorErrors", "angular_rate", "imu_signals",
           "simulate_imu", "simulate_imu_trajectory", "specific_force"]
