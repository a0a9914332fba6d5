"""Attitude from IMU readings: gyro integration, a complementary filter and an EKF (Corke 3.4.4).

The attitude is the unit quaternion q (wxyz) of R_WS, the sensor's axes in the world. The
gyroscope gives the body rate ω (R_{k+1} = R_k exp3(ω_k dt), exact for ω constant over a step);
the accelerometer, at rest or in slow motion, reads f = R_WSᵀ (−g), the "up" direction in the
sensor frame, which corrects roll and pitch (yaw is not observable from gravity alone).

- :func:`complementary_filter` — Mahony's explicit complementary filter (Mahony 2008): the
  rate ω̃ − b̂ + k_P e with e = â × v̂ (â the measured, v̂ the predicted up direction) and the
  gyro bias learnt by b̂˙ = −k_I e.
- :func:`attitude_ekf` — the multiplicative (error-state) EKF (Markley 2003): state q (and the
  gyro bias b), covariance of the body-frame attitude error δθ (R = R̂ exp3(δθ)) and of δb;
  the gyro is the input, the accelerometer a measurement of R̂ᵀ (−g) with H = [[R̂ᵀ(−g)]×, 0].

Both are recursive filters and run one sample after another (no batch axis). Sample k's
estimate follows the prediction with ω_{k−1} and the correction with accelerometer sample k.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._result import Result, Status
from .._validate import NONFINITE, as_float, fail, positive
from ..dynamics._bodies import gravity_vector
from ..errors import InvalidInputError, ShapeError
from ..spatial import rotations as _rot
from ..spatial.so3 import is_so3, log3

__all__ = ["integrate_gyro", "complementary_filter", "attitude_ekf", "attitude_errors",
           "plot_attitude_error", "AttitudeResult", "AttitudeStatus"]


class AttitudeStatus(Status):
    """Outcome of an attitude filter."""
    SUCCESS = "success", "filtered every sample"
    DIVERGED = "diverged", "the estimate became non-finite (check the noise settings)"


@dataclass(repr=False)
class AttitudeResult(Result):
    """Attitude estimates at t_k = k dt (Corke 3.4.4): ``quat`` (N, 4) wxyz of R̂_WS, ``bias``
    (N, 3) the gyro-bias estimate, ``P`` (N, d, d) the EKF covariance of [δθ, δb] (None for the
    complementary filter). With a truth ``R_true``: ``error`` (N, 3) the body-frame attitude
    error log3(R̂ᵀ R), ``attitude_error`` (N,) its angle, ``tilt_error`` (N,) the angle between
    the true and estimated up directions (roll/pitch only), ``nees`` (N,) δθᵀ P_θθ⁻¹ δθ (EKF).
    """

    t: np.ndarray
    quat: np.ndarray
    bias: np.ndarray
    status: AttitudeStatus
    method: str
    P: np.ndarray | None = None
    error: np.ndarray | None = None
    attitude_error: np.ndarray | None = None
    tilt_error: np.ndarray | None = None
    nees: np.ndarray | None = None

    _status_type = AttitudeStatus
    _repr_fields = ("method", "t", "quat")

    @property
    def R(self) -> np.ndarray:
        """The estimates as rotation matrices R̂_WS, (N, 3, 3)."""
        return _rot.quat_to_matrix(self.quat, normalize=True)


# ------------------------------------------------------------------------------ helpers
_NAN4 = (math.nan,) * 4


def _qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def _qexp(x, y, z):
    """Quaternion of exp3([x, y, z])."""
    th = math.sqrt(x * x + y * y + z * z)
    if not th < math.inf:                # inf or NaN: the filter diverged (AttitudeStatus)
        return _NAN4
    if th < 1e-8:
        s = 0.5 - th * th / 48.0
        return (1.0 - th * th / 8.0, s * x, s * y, s * z)
    s = math.sin(0.5 * th) / th
    return (math.cos(0.5 * th), s * x, s * y, s * z)


def _qnorm(q):
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if not 0.0 < n < math.inf:
        return _NAN4
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def _rot_T_s(q, vx, vy, vz):
    """R(q)ᵀ v on scalars: v + 2w (u × v) + 2 u × (u × v) with u = −q_v (the conjugate)."""
    w, ux, uy, uz = q[0], -q[1], -q[2], -q[3]
    cx, cy, cz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    return (vx + 2 * (w * cx + uy * cz - uz * cy), vy + 2 * (w * cy + uz * cx - ux * cz),
            vz + 2 * (w * cz + ux * cy - uy * cx))


def _inv3(S):
    """Inverse of a symmetric positive definite (3, 3) matrix by its adjugate."""
    (a, b, c), (_, d, e), (_, _, f) = S.tolist()
    A, B, C = d * f - e * e, c * e - b * f, b * e - c * d
    det = a * A + b * B + c * C
    return np.array([[A, B, C], [B, a * f - c * c, b * c - a * e],
                     [C, b * c - a * e, a * d - b * b]]) / det


def _exp3_s(x, y, z):
    """exp3([x, y, z]) (Rodrigues, MR eq. 3.51) from scalars, (3, 3)."""
    t2 = x * x + y * y + z * z
    if not t2 < math.inf:
        return np.full((3, 3), math.nan)
    if t2 < 1e-16:
        a, c = 1.0 - t2 / 6.0, 0.5 - t2 / 24.0
    else:
        th = math.sqrt(t2)
        a, c = math.sin(th) / th, (1.0 - math.cos(th)) / t2
    return np.array([[1 - c * (y * y + z * z), c * x * y - a * z, c * x * z + a * y],
                     [c * x * y + a * z, 1 - c * (x * x + z * z), c * y * z - a * x],
                     [c * x * z - a * y, c * y * z + a * x, 1 - c * (x * x + y * y)]])


def _readings(gyro, accel, dt):
    w = as_float(gyro, "gyro", (3,))
    if w.ndim != 2 or w.shape[0] < 1:
        raise ShapeError("gyro", "(N, 3), N ≥ 1", w.shape)
    if not np.isfinite(w).all():
        fail(NONFINITE, "gyro", w)
    a = None
    if accel is not None:
        a = as_float(accel, "accel", (3,))
        if a.shape != w.shape:
            raise ShapeError("accel", f"{w.shape} (as gyro)", a.shape)
        if not np.isfinite(a).all():
            fail(NONFINITE, "accel", a)
    return w, a, positive(dt, "dt")


def _q0(q0):
    if q0 is None:
        return (1.0, 0.0, 0.0, 0.0)
    q = as_float(q0, "q0", (4,))
    if q.shape != (4,):
        raise ShapeError("q0", "(4,)", q.shape)
    if not np.isfinite(q).all():
        fail(NONFINITE, "q0", q)
    n = float(np.linalg.norm(q))
    if abs(n - 1.0) > 1e-6:
        raise InvalidInputError(f"q0 is not a unit quaternion [w, x, y, z] (norm {n:g})")
    return tuple(float(v) for v in q / n)


def _truth(R_true, n):
    if R_true is None:
        return None
    R = as_float(R_true, "R_true", (3, 3))
    if R.shape != (n, 3, 3):
        raise ShapeError("R_true", f"({n}, 3, 3)", R.shape)
    if not np.isfinite(R).all():
        fail(NONFINITE, "R_true", R)
    if not is_so3(R, tol=1e-6).all():
        raise InvalidInputError("R_true holds a matrix that is not a rotation")
    return R


def _gate(gate):
    if gate is None:
        return math.inf
    return positive(gate, "accel_gate")


def attitude_errors(quat, R_true, *, gravity=None):
    """(error (N, 3), attitude error (N,), tilt error (N,)) of estimates ``quat`` (N, 4) wxyz
    against the truth ``R_true`` (N, 3, 3) (Corke 3.4.4): error = log3(R̂ᵀ R) in the body frame,
    its angle, and the angle between the true and estimated up directions Rᵀ(−g)/|g|."""
    Q = as_float(quat, "quat", (4,))
    if Q.ndim != 2:
        raise ShapeError("quat", "(N, 4)", Q.shape)
    R = _truth(R_true, Q.shape[0])
    if R is None:
        raise InvalidInputError("R_true is required")
    Rh = _rot.quat_to_matrix(Q, normalize=True)
    e = log3(np.einsum("nji,njk->nik", Rh, R))
    g = gravity_vector(gravity)
    up = -g / np.linalg.norm(g)
    u_true = np.einsum("nji,j->ni", R, up)
    u_est = np.einsum("nji,j->ni", Rh, up)
    tilt = np.arctan2(np.linalg.norm(np.cross(u_true, u_est), axis=1),
                      np.einsum("ni,ni->n", u_true, u_est))
    return e, np.linalg.norm(e, axis=1), tilt


def _finish(method, w, dt, Q, B, P, R_true, gravity, ok):
    n = w.shape[0]
    res = AttitudeResult(np.arange(n) * dt, Q, B,
                         AttitudeStatus.SUCCESS if ok else AttitudeStatus.DIVERGED, method, P)
    if R_true is not None and ok:
        res.error, res.attitude_error, res.tilt_error = attitude_errors(Q, R_true, gravity=gravity)
        if P is not None:
            res.nees = np.einsum("ni,nij,nj->n", res.error, np.linalg.inv(P[:, :3, :3]), res.error)
    return res


# ------------------------------------------------------------------------------ the filters
def integrate_gyro(gyro, *, dt, q0=None) -> np.ndarray:
    """Dead reckoning q_{k+1} = q_k ⊗ exp(ω_k dt) from gyro readings ω (N, 3) (body rates,
    rad/s): (N, 4) wxyz, q_0 = ``q0`` (default identity) (Corke 3.4.1; MR 3.2.3: exact for a
    rate constant over each step). Sequential: no batch axis."""
    w, _, dt = _readings(gyro, None, dt)
    q = _q0(q0)
    out = [q]
    for x, y, z in w[:-1].tolist():
        q = _qnorm(_qmul(q, _qexp(x * dt, y * dt, z * dt)))
        out.append(q)
    out = np.array(out)
    if not np.isfinite(out[-1]).all():
        raise InvalidInputError("gyro × dt overflows: the rates or dt are too large to integrate")
    return out


def complementary_filter(gyro, accel, *, dt, q0=None, kp=1.0, ki=0.0, gravity=None,
                         accel_gate=None, R_true=None) -> AttitudeResult:
    """Mahony's explicit complementary filter (Mahony 2008; Corke 3.4.4) on gyro and
    accelerometer readings (N, 3) sampled every ``dt`` s.

    Correction e = â × v̂ between the measured up direction â = f/|f| and the predicted one
    v̂ = R̂ᵀ(−g)/|g|; rate ω̃ − b̂ + ``kp`` e (rad/s); gyro bias b̂˙ = −``ki`` e. ``accel_gate``
    (a fraction) skips the correction where ||f| − |g|| > gate·|g| (the arm accelerates).
    ``q0`` (4,) wxyz is the initial estimate, ``R_true`` (N, 3, 3) an optional truth for the
    errors. Returns an :class:`AttitudeResult`.
    """
    w, a, dt = _readings(gyro, accel, dt)
    if a is None:
        raise InvalidInputError("accel is required (use integrate_gyro for the gyro alone)")
    kp = positive(kp, "kp", zero=True)
    ki = positive(ki, "ki", zero=True)
    g = gravity_vector(gravity)
    gn = float(np.linalg.norm(g))
    if gn == 0:
        raise InvalidInputError("gravity must be non-zero (it is what the accelerometer sees)")
    up = -g / gn
    gate = _gate(accel_gate)
    R_true = _truth(R_true, w.shape[0])
    q = _q0(q0)
    ux, uy, uz = up.tolist()
    bx = by = bz = ex = ey = ez = 0.0
    W, A = w.tolist(), a.tolist()        # Python floats: the loop runs on scalars
    Q, B = [], []
    for k in range(len(W)):
        if k:
            wx, wy, wz = W[k - 1]
            q = _qnorm(_qmul(q, _qexp((wx - bx + kp * ex) * dt, (wy - by + kp * ey) * dt,
                                      (wz - bz + kp * ez) * dt)))
        ax, ay, az = A[k]
        fn = math.sqrt(ax * ax + ay * ay + az * az)
        ex = ey = ez = 0.0
        if fn > 0 and abs(fn - gn) <= gate * gn:
            vx, vy, vz = _rot_T_s(q, ux, uy, uz)
            ax, ay, az = ax / fn, ay / fn, az / fn
            ex, ey, ez = ay * vz - az * vy, az * vx - ax * vz, ax * vy - ay * vx
            bx, by, bz = bx - ki * ex * dt, by - ki * ey * dt, bz - ki * ez * dt
        Q.append(q)
        B.append((bx, by, bz))
    Q, B = np.array(Q), np.array(B)
    ok = bool(np.isfinite(Q).all())
    return _finish("complementary", w, dt, Q, B, None, R_true, g, ok)


def attitude_ekf(gyro, accel, *, dt, q0=None, P0=None, gyro_noise=1e-3, accel_noise=1e-2,
                 gyro_bias_walk=None, gravity=None, accel_gate=None, R_true=None) -> AttitudeResult:
    """Multiplicative EKF for attitude (Markley 2003; Kalman 1960; Corke 3.4.4) from gyro and
    accelerometer readings (N, 3) sampled every ``dt`` s.

    Prediction q ← q ⊗ exp((ω̃ − b̂) dt) (exact for constant rate), P ← F P Fᵀ + Q with
    F = [[exp3(ω dt)ᵀ, −dt I], [0, I]], Q = blkdiag(σ_g² dt I, σ_b² dt I); update with the
    accelerometer as gravity, h = R̂ᵀ(−g), H = [[h]×, 0], noise σ_a²/dt I (Joseph form), then
    q ← q ⊗ exp(δθ), b̂ ← b̂ + δb. Noise densities: ``gyro_noise`` σ_g (rad/s/√Hz),
    ``accel_noise`` σ_a (m/s²/√Hz), ``gyro_bias_walk`` σ_b (rad/s²/√Hz; None: no bias state).
    ``P0`` is the initial covariance (3, 3) or (6, 6), or a scalar std (rad) of the attitude
    error (default 0.5; the bias std 0.01 rad/s). ``accel_gate``, ``q0`` and ``R_true`` as in
    :func:`complementary_filter`. Returns an :class:`AttitudeResult` with ``P`` (N, d, d).
    """
    w, a, dt = _readings(gyro, accel, dt)
    if a is None:
        raise InvalidInputError("accel is required (use integrate_gyro for the gyro alone)")
    sg = positive(gyro_noise, "gyro_noise", zero=True)
    sa = positive(accel_noise, "accel_noise")
    sb = None if gyro_bias_walk is None else positive(gyro_bias_walk, "gyro_bias_walk", zero=True)
    d = 3 if sb is None else 6
    if P0 is None or np.ndim(P0) == 0:
        s0 = 0.5 if P0 is None else positive(P0, "P0")
        P = np.diag([s0 * s0] * 3 + [1e-4] * (d - 3))
    else:
        P = as_float(P0, "P0", (d, d))
        if P.shape != (d, d):
            raise ShapeError("P0", f"({d}, {d})", P.shape)
        if not np.isfinite(P).all():
            fail(NONFINITE, "P0", P)
        if not np.allclose(P, P.T) or np.linalg.eigvalsh(P).min() <= 0:
            raise InvalidInputError("P0 must be symmetric positive definite")
        P = P.copy()
    g = gravity_vector(gravity)
    gn = float(np.linalg.norm(g))
    if gn == 0:
        raise InvalidInputError("gravity must be non-zero (it is what the accelerometer sees)")
    gate = _gate(accel_gate)
    R_true = _truth(R_true, w.shape[0])
    q = _q0(q0)
    b = np.zeros(3)
    n = w.shape[0]
    Q = np.empty((n, 4))
    B = np.empty((n, 3))
    Ps = np.empty((n, d, d))
    Qn = np.diag([sg * sg * dt] * 3 + [(sb or 0.0) * (sb or 0.0) * dt] * (d - 3))
    r2 = sa * sa / dt                    # accelerometer noise variance per sample and axis
    F = np.eye(d)
    if d == 6:
        F[:3, 3:] = -dt * np.eye(3)
    hg = (-g).tolist()
    W, A = w.tolist(), a.tolist()
    Ps = np.empty((n, d, d))
    with np.errstate(all="ignore"):      # an overflow shows as DIVERGED, not as warnings
        Q, B = _ekf_loop(W, A, q, P, F, Qn, r2, hg, gn, gate, dt, d, Ps)
    good = np.isfinite(Ps).all(axis=(1, 2)) & np.isfinite(Q).all(axis=1)
    ok = bool(good.all())
    if not ok:
        m = int(np.argmin(good))
        Q, B, Ps, R_true = Q[:m], B[:m], Ps[:m], None
    return _finish("ekf", w[:Q.shape[0]], dt, Q, B, Ps, R_true, g, ok)


def _ekf_loop(W, A, q, P, F, Qn, r2, hg, gn, gate, dt, d, Ps):
    """The filter's recursion over the samples (see :func:`attitude_ekf`); fills Ps."""
    bx = by = bz = 0.0
    Q, B = [], []
    for k in range(len(W)):
        if k:
            wx, wy, wz = W[k - 1]
            wx, wy, wz = (wx - bx) * dt, (wy - by) * dt, (wz - bz) * dt
            q = _qnorm(_qmul(q, _qexp(wx, wy, wz)))
            F[:3, :3] = _exp3_s(-wx, -wy, -wz)          # exp3(ω dt)ᵀ
            P = F @ P @ F.T
            P += Qn
        ax, ay, az = A[k]
        fn = math.sqrt(ax * ax + ay * ay + az * az)
        if abs(fn - gn) <= gate * gn:
            hx, hy, hz = _rot_T_s(q, *hg)
            Hs = np.array([[0.0, -hz, hy], [hz, 0.0, -hx], [-hy, hx, 0.0]])
            PH = P[:, :3] @ Hs.T                        # P Hᵀ, (d, 3)
            S = Hs @ PH[:3]
            S.flat[::4] += r2
            K = PH @ _inv3(S)
            dx = K @ np.array([ax - hx, ay - hy, az - hz])
            P = P - K @ PH.T
            P = 0.5 * (P + P.T)
            q = _qnorm(_qmul(q, _qexp(dx[0], dx[1], dx[2])))
            if d == 6:
                bx, by, bz = bx + dx[3], by + dx[4], bz + dx[5]
        Q.append(q)
        B.append((bx, by, bz))
        Ps[k] = P
    return np.array(Q), np.array(B)


def plot_attitude_error(*results, ax=None, labels=None):
    """Plot the attitude and tilt errors (degrees, log scale) over time, the (N,) arrays
    ``attitude_error`` and ``tilt_error`` of one or more :class:`AttitudeResult` run with a
    truth (Corke 3.4.4). Needs matplotlib; returns the axes."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover
        raise ImportError("plot_attitude_error needs matplotlib: "
                          "pip install 'mantis-robotics[viz]'") from e
    if not results or not all(isinstance(r, AttitudeResult) for r in results):
        raise InvalidInputError("plot_attitude_error takes AttitudeResult objects")
    if any(r.attitude_error is None for r in results):
        raise InvalidInputError("a result has no errors: run the filter with R_true=")
    if labels is not None and len(labels) != len(results):
        raise InvalidInputError(f"labels must name each of the {len(results)} results")
    if ax is None:
        _, ax = plt.subplots()
    for i, r in enumerate(results):
        name = labels[i] if labels is not None else r.method
        ax.plot(r.t, np.degrees(r.attitude_error), f"C{i}-", lw=1, label=f"{name}: attitude")
        ax.plot(r.t, np.degrees(r.tilt_error), f"C{i}--", lw=1, label=f"{name}: tilt")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("error [deg]")
    ax.set_yscale("log")
    ax.legend(loc="best")
    return ax
