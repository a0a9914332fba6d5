"""Accelerometer and gyroscope on a robot frame along a joint trajectory (Corke 3.4; MR 5.1).

An IMU rigidly mounted at pose ``T_frame_sensor`` in a robot frame measures, in its own axes,

    angular rate    ω_S = R_WSᵀ ω                       (the gyroscope)
    specific force  f_S = R_WSᵀ (a_S − g)               (the accelerometer; +9.81 up at rest)

with a_S = J q̈ + J̇ q̇ the classical acceleration of the sensor point (MR 5.1, 8.1). The
accelerometer's terms are kept apart: tangential (J q̈), centripetal (each joint alone about its
own axis, q̇_i² ω_i × (ω_i × r_i)), Coriolis (the cross terms q̇_i q̇_j, i ≠ j, of J̇ q̇) and
gravity (−R_WSᵀ g). One compiled pass per sample, batched over the trajectory.

Sensor errors (Corke 3.4.1–3.4.2; the IEEE 952 model): y = (I + diag(s) + M) x + b + b_w(t) + n,
with white noise n of density σ (unit/√Hz, per-sample std σ/√dt), a constant bias b, a bias
random walk b_w of density σ_b (unit/s/√Hz, increments of std σ_b √dt), scale-factor errors s
and a cross-axis misalignment M (3 × 3, zero diagonal), clipped at the sensor's range.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._kernels import sensors as _k
from .._result import Result, Status
from .._validate import NONFINITE, as_float, fail, positive, rng, to_float
from ..dynamics._bodies import gravity_vector, states
from ..errors import InvalidInputError, ShapeError
from ..kinematics.forward import _bad
from ..model.robot import Robot as _Robot, not_robot as _not_robot
from ..spatial.so3 import is_so3

__all__ = ["imu_signals", "specific_force", "angular_rate", "SensorErrors", "simulate_imu",
           "simulate_imu_trajectory", "IMUSignals", "IMUData", "IMUStatus"]

_ARG2 = 16


@dataclass(frozen=True, repr=False)
class IMUSignals:
    """Ideal (error-free) IMU signals along a trajectory (Corke 3.4), each on the leading axes
    of q: ``R_world_sensor`` (..., 3, 3), ``p_world_sensor`` (..., 3), ``angular_rate`` ω_S and
    ``specific_force`` f_S (..., 3) in the sensor frame, and the terms of f_S (sensor frame):
    ``tangential`` (J q̈), ``centripetal``, ``coriolis`` (together J̇ q̇) and ``gravity`` (−R_WSᵀ g);
    ``specific_force`` is their sum."""

    R_world_sensor: np.ndarray
    p_world_sensor: np.ndarray
    angular_rate: np.ndarray
    tangential: np.ndarray
    centripetal: np.ndarray
    coriolis: np.ndarray
    gravity: np.ndarray

    @property
    def specific_force(self) -> np.ndarray:
        return self.tangential + self.centripetal + self.coriolis + self.gravity

    def __repr__(self):
        return f"IMUSignals(samples={self.angular_rate.shape[:-1]})"


def _sensor_pose(T):
    if T is None:
        return np.eye(4)
    X = as_float(T, "T_frame_sensor", (4, 4))
    if X.shape != (4, 4):
        raise ShapeError("T_frame_sensor", "(4, 4)", X.shape)
    if not np.isfinite(X).all():
        fail(NONFINITE, "T_frame_sensor", X)
    if not is_so3(X[:3, :3], tol=1e-6) or not np.allclose(X[3], [0, 0, 0, 1], atol=1e-9):
        raise InvalidInputError("T_frame_sensor is not a homogeneous transform (rotation block "
                                "not orthonormal or last row ≠ [0, 0, 0, 1])")
    return np.array(X, order="C")


def _run(robot, q, qd, qdd, frame, T_frame_sensor, gravity):
    """(lead, R, P, W, A) from the kernel: A (N, 4, 3) the terms in the sensor frame."""
    if not isinstance(robot, _Robot):
        _not_robot(robot)
    f = robot._ee_index if frame is None else robot.frame_index(frame)
    X = _sensor_pose(T_frame_sensor)
    g = np.array(gravity_vector(gravity))     # writable: one compiled signature
    single, lead, q, qd, qdd = states(robot, q, qd, qdd)
    if single:
        q, qd, qdd = (a.reshape(1, a.size) for a in (q, qd, qdd))
    # one compiled signature: C-contiguous, writable (a broadcast view is read-only)
    q, qd, qdd = (a if a.flags.writeable and a.flags.c_contiguous else np.array(a, order="C")
                  for a in (q, qd, qdd))
    N = q.shape[0]
    R = np.empty((N, 3, 3))
    P = np.empty((N, 3))
    W = np.empty((N, 3))
    A = np.empty((N, 4, 3))
    st = _k.imu_batch(q, qd, qdd, f, X, g, robot._fdata, robot._idata, R, P, W, A)
    if st:
        arg, code = divmod(st, _ARG2)
        if arg:
            name = ("qd", "qdd")[arg - 1]
            fail(code, name, (qd, qdd)[arg - 1])
        _bad(code, q)
    return lead, R, P, W, A


def imu_signals(robot, q, qd, qdd, frame=None, *, T_frame_sensor=None, gravity=None) -> IMUSignals:
    """Ideal gyroscope and accelerometer signals of an IMU on ``frame`` (Corke 3.4; MR 5.1).

    q (nq,) or (..., nq), qd and qdd (nv,) or (..., nv), broadcast on leading axes (one compiled
    call for the batch). ``frame`` defaults to ``robot.ee``; ``T_frame_sensor`` (4, 4) is the
    sensor's pose in that frame (default identity); ``gravity`` (3,) defaults to
    ``[0, 0, −9.81]``. Returns :class:`IMUSignals`: ω_S = R_WSᵀ ω and f_S = R_WSᵀ (a_S − g) with
    its tangential, centripetal, Coriolis and gravity terms, each (..., 3).

    >>> import mantis as mt
    >>> r = mt.models.load("planar2r")
    >>> s = imu_signals(r, [0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    >>> np.round(s.specific_force, 6) + 0.0   # at rest: 9.81 up
    array([0.  , 0.  , 9.81])
    """
    lead, R, P, W, A = _run(robot, q, qd, qdd, frame, T_frame_sensor, gravity)
    sh = lead + (3,)
    return IMUSignals(R.reshape(lead + (3, 3)), P.reshape(sh), W.reshape(sh),
                      A[:, _k.TANGENTIAL].reshape(sh), A[:, _k.CENTRIPETAL].reshape(sh),
                      A[:, _k.CORIOLIS].reshape(sh), A[:, _k.GRAVITY].reshape(sh))


def specific_force(robot, q, qd, qdd, frame=None, *, T_frame_sensor=None, gravity=None) -> np.ndarray:
    """Ideal accelerometer reading f_S = R_WSᵀ (a_S − g), (3,) or (..., 3) (Corke 3.4.2): the
    classical acceleration a_S = J q̈ + J̇ q̇ of the sensor point minus gravity, in the sensor
    frame. Arguments as :func:`imu_signals`."""
    lead, R, P, W, A = _run(robot, q, qd, qdd, frame, T_frame_sensor, gravity)
    return A.sum(axis=1).reshape(lead + (3,))


def angular_rate(robot, q, qd, frame=None, *, T_frame_sensor=None) -> np.ndarray:
    """Ideal gyroscope reading ω_S = R_WSᵀ ω_s, (3,) or (..., 3) (Corke 3.4.1): the angular
    velocity of ``frame`` (ω_s = J_ω q̇, MR 5.1) in the sensor's axes."""
    if not isinstance(robot, _Robot):
        _not_robot(robot)
    lead, R, P, W, A = _run(robot, q, qd, np.zeros(robot.nv), frame, T_frame_sensor, None)
    return W.reshape(lead + (3,))


# ------------------------------------------------------------------------------ sensor errors
def _triad(x, name, *, zero=True):
    if x is None:
        raise InvalidInputError(f"{name} must be a number or a (3,) array, got None")
    a = to_float(x, name)
    if a.shape not in ((), (3,)):
        raise ShapeError(name, "() or (3,)", a.shape)
    if not np.isfinite(a).all():
        fail(NONFINITE, name, a)
    return np.broadcast_to(a, (3,)).copy()


@dataclass(frozen=True)
class SensorErrors:
    """Errors of one 3-axis inertial sensor (Corke 3.4; IEEE 952): y = (I + diag(scale) + M) x
    + bias + b_w(t) + n, clipped to ±``range``.

    ``noise_density`` σ (unit/√Hz; a sample at rate 1/dt has std σ/√dt), ``bias`` (constant),
    ``bias_walk`` σ_b (unit/s/√Hz: the bias drifts by increments of std σ_b √dt), ``scale``
    (fractional scale-factor errors), each a scalar or (3,); ``misalignment`` M (3, 3) cross-axis
    coupling with zero diagonal; ``range`` the full scale (inf: no clipping).
    """

    noise_density: object = 0.0
    bias: object = 0.0
    bias_walk: object = 0.0
    scale: object = 0.0
    misalignment: object = None
    range: float = np.inf

    def __post_init__(self):
        for name in ("noise_density", "bias_walk"):
            v = _triad(getattr(self, name), name)
            if (v < 0).any():
                raise InvalidInputError(f"{name} must be non-negative, got {v}")
            object.__setattr__(self, name, v)
        for name in ("bias", "scale"):
            object.__setattr__(self, name, _triad(getattr(self, name), name))
        M = np.zeros((3, 3)) if self.misalignment is None else as_float(
            self.misalignment, "misalignment", (3, 3))
        if M.shape != (3, 3):
            raise ShapeError("misalignment", "(3, 3)", M.shape)
        if not np.isfinite(M).all():
            fail(NONFINITE, "misalignment", M)
        if np.any(np.diag(M) != 0):
            raise InvalidInputError("misalignment must have a zero diagonal (scale-factor "
                                    "errors go in scale=)")
        object.__setattr__(self, "misalignment", M.copy())
        r = self.range
        if not (isinstance(r, (int, float, np.floating, np.integer)) and not isinstance(r, bool)
                and float(r) > 0 and not np.isnan(r)):
            raise InvalidInputError(f"range must be a positive number (inf: no clipping), got {r!r}")
        object.__setattr__(self, "range", float(r))

    @property
    def gain(self) -> np.ndarray:
        """The (3, 3) matrix I + diag(scale) + misalignment."""
        return np.eye(3) + np.diag(self.scale) + self.misalignment

    def apply(self, x, *, dt, seed=None):
        """(measured (N, 3), bias history (N, 3), clipped: bool) for a true signal x (N, 3)
        sampled every ``dt`` s; ``seed`` as everywhere (``mantis.conventions``)."""
        x = as_float(x, "signal", (3,))
        if x.ndim != 2:
            raise ShapeError("signal", "(N, 3)", x.shape)
        if not np.isfinite(x).all():
            fail(NONFINITE, "signal", x)
        dt = positive(dt, "dt")
        g = rng(seed)
        N = x.shape[0]
        walk = np.zeros((N, 3))
        if N > 1 and self.bias_walk.any():
            walk[1:] = np.cumsum(g.standard_normal((N - 1, 3)) * (self.bias_walk * np.sqrt(dt)), axis=0)
        b = walk + self.bias
        y = x @ self.gain.T if (self.scale.any() or self.misalignment.any()) else x.copy()
        y += b
        if self.noise_density.any():
            y += g.standard_normal((N, 3)) * (self.noise_density / np.sqrt(dt))
        clipped = bool(np.isfinite(self.range) and (np.abs(y) > self.range).any())
        if clipped:
            np.clip(y, -self.range, self.range, out=y)
        return y, b, clipped


# ------------------------------------------------------------------------------ simulation
class IMUStatus(Status):
    """Outcome of an IMU simulation."""
    SUCCESS = "success", "simulated every sample within the sensors' range"
    SATURATED = "saturated", "a reading exceeded a sensor's range and was clipped"


@dataclass(repr=False)
class IMUData(Result):
    """Simulated IMU samples at t_k = k dt (Corke 3.4): ``accel`` f̃ and ``gyro`` ω̃ (N, 3) as
    measured, the true ``signals`` (:class:`IMUSignals`, (N, …)), the bias histories
    ``accel_bias`` and ``gyro_bias`` (N, 3); ``status`` an :class:`IMUStatus` (SATURATED when a
    reading was clipped at a sensor's range)."""

    t: np.ndarray
    accel: np.ndarray
    gyro: np.ndarray
    signals: IMUSignals
    accel_bias: np.ndarray
    gyro_bias: np.ndarray
    dt: float
    status: IMUStatus = IMUStatus.SUCCESS

    _status_type = IMUStatus
    _repr_fields = ("t", "accel", "gyro", "dt")

    @property
    def R_world_sensor(self) -> np.ndarray:
        """True attitude (N, 3, 3) of the sensor."""
        return self.signals.R_world_sensor


def _errors(e, name):
    if e is None:
        return SensorErrors()
    if not isinstance(e, SensorErrors):
        raise InvalidInputError(f"{name} must be a SensorErrors or None, got {type(e).__name__}")
    return e


def simulate_imu(robot, q, qd, qdd, frame=None, *, dt, T_frame_sensor=None, gravity=None,
                 accel_errors=None, gyro_errors=None, seed=None) -> IMUData:
    """Simulate an IMU on ``frame`` along sampled joint states (Corke 3.4; MR 5.1).

    q (N, nq), qd and qdd (N, nv) are the states at t_k = k ``dt``. The true signals come from
    :func:`imu_signals` (one compiled call); ``accel_errors`` and ``gyro_errors`` are
    :class:`SensorErrors` (default: none), drawn from ``seed``. Returns :class:`IMUData`.
    """
    accel_errors = _errors(accel_errors, "accel_errors")
    gyro_errors = _errors(gyro_errors, "gyro_errors")
    dt = positive(dt, "dt")
    s = imu_signals(robot, q, qd, qdd, frame, T_frame_sensor=T_frame_sensor, gravity=gravity)
    if s.angular_rate.ndim != 2:
        raise ShapeError("q", "(N, nq): one trajectory of N samples", np.shape(q))
    g = rng(seed)
    gyro, gb, c1 = gyro_errors.apply(s.angular_rate, dt=dt, seed=g)
    accel, ab, c2 = accel_errors.apply(s.specific_force, dt=dt, seed=g)
    N = gyro.shape[0]
    return IMUData(np.arange(N) * dt, accel, gyro, s, ab, gb, dt,
                   IMUStatus.SATURATED if (c1 or c2) else IMUStatus.SUCCESS)


def simulate_imu_trajectory(robot, trajectory, frame=None, *, rate=1000.0, T_frame_sensor=None,
                            gravity=None, accel_errors=None, gyro_errors=None,
                            seed=None) -> IMUData:
    """:func:`simulate_imu` along a :class:`mantis.trajectory.Trajectory` (MR 9; Corke 3.4),
    sampled at ``rate`` Hz over [0, duration]: (N, 3) readings, N = ⌊duration · rate⌋ + 1."""
    if not (hasattr(trajectory, "sample") and hasattr(trajectory, "duration")):
        raise InvalidInputError(f"trajectory must be a Trajectory (with .sample and .duration), "
                                f"got {type(trajectory).__name__}")
    rate = positive(rate, "rate")
    T = float(trajectory.duration)
    m = T * rate
    if not m <= 1e8:
        raise InvalidInputError(f"rate × duration = {m:g} samples: more than 1e8")
    n = int(np.floor(m + 1e-9)) + 1
    q, qd, qdd = trajectory.sample(np.arange(n) / rate)
    return simulate_imu(robot, q, qd, qdd, frame, dt=1.0 / rate, T_frame_sensor=T_frame_sensor,
                        gravity=gravity, accel_errors=accel_errors, gyro_errors=gyro_errors,
                        seed=seed)
