"""Visual servoing (Chaumette & Hutchinson 2006; Corke ch. 15): image-based (IBVS) and
position-based (PBVS) laws, composed with the robot Jacobian of an eye-in-hand camera.

Camera frame C: z forward along the optical axis, x right, y down (OpenCV, Corke). A point
p_C = (X, Y, Z) has normalized image coordinates (x, y) = (X/Z, Y/Z) and pixels
(u, v) = (f_x x + s y + c_x, f_y y + c_y). Camera twists follow Mantis' convention
V_C = [ω, v] (body twist of C, MR 3.3.2); Chaumette & Hutchinson order the columns [v, ω], so
the interaction matrix here is theirs with its two 3-column blocks swapped.

* :func:`interaction_matrix` — ṡ = L_s V_C for a point feature s = (x, y) at depth Z.
* :func:`ibvs_law` — V_C = −λ L̂⁺ (s − s*), with L̂ at the current features and depths, at the
  desired ones, or their mean.
* :func:`pbvs_law` — from the pose of the current camera in the desired one,
  T_C*_C = (R, t): ω = −λ θu, v = −λ Rᵀ t (the camera moves on a straight line).
* :func:`camera_jacobian` and :func:`camera_to_joint_velocity` — V_C = Ad_{T_C_F} J_b q̇ for a
  camera rigidly mounted on robot frame F, inverted by damped least squares.
* :func:`simulate_servo` — the closed loop on a robot: returns a :class:`ServoResult`.

A camera is any object with ``fx, fy, cx, cy`` (optional ``skew``, ``width``, ``height``, as
``mantis.vision.Camera``) or a 3×3 intrinsic matrix K. The simulation is the ideal pinhole:
lens distortion is ignored (the laws work on undistorted normalized coordinates).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._result import Result, Status
from .._validate import as_float, count, positive, real, to_float
from ..errors import InvalidInputError, ModelError, ShapeError
from ..kinematics.forward import fk
from ..kinematics.inverse.differential import pseudo_inverse
from ..kinematics.jacobian import jacobian
from ..model.robot import Robot as _Robot, not_robot as _not_robot
from ..spatial.se3 import adjoint, inv_transform, is_se3
from ..spatial.so3 import log3

__all__ = ["interaction_matrix", "ibvs_law", "pbvs_law", "camera_jacobian",
           "camera_to_joint_velocity", "simulate_servo", "ServoResult", "ServoStatus"]

_L_CHOICES = ("current", "desired", "mean")


# ------------------------------------------------------------------------------ helpers
def intrinsics(camera):
    """(K (3, 3), width or None, height or None) of a camera object or a K matrix."""
    if all(hasattr(camera, a) for a in ("fx", "fy", "cx", "cy")):
        fx, fy, cx, cy = (real(getattr(camera, a), f"camera.{a}") for a in ("fx", "fy", "cx", "cy"))
        sk = getattr(camera, "skew", 0.0)
        K = np.array([[fx, 0.0 if sk is None else real(sk, "camera.skew"), cx], [0, fy, cy],
                      [0, 0, 1.0]])
        w, h = getattr(camera, "width", None), getattr(camera, "height", None)
    else:
        K = as_float(camera, "camera", (3, 3))
        if K.shape != (3, 3):
            raise ShapeError("camera", "(3, 3) intrinsic matrix K or a Camera", K.shape)
        w = h = None
    if not np.isfinite(K).all():
        raise InvalidInputError("camera: the intrinsics contain NaN or inf")
    if not (K[0, 0] > 0 and K[1, 1] > 0) or np.any(K[1, 0] != 0) or np.any(K[2] != [0, 0, 1]):
        raise InvalidInputError("camera: K must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with "
                                "fx, fy > 0")
    w = None if w is None else positive(w, "camera.width")
    h = None if h is None else positive(h, "camera.height")
    return K, w, h


def _pose(T, name):
    T = as_float(T, name, (4, 4))
    if T.shape != (4, 4):
        raise ShapeError(name, "(4, 4)", T.shape)
    if not np.isfinite(T).all():
        raise InvalidInputError(f"{name} contains NaN or inf")
    if not is_se3(T):
        raise InvalidInputError(f"{name} is not a homogeneous transform (use "
                                "mantis.project_to_se3 on noisy input)")
    return T


def _features(s, name):
    s = as_float(s, name, (2,))
    if s.ndim < 2 or s.shape[-2] == 0:
        raise ShapeError(name, "(..., N, 2) with N ≥ 1", s.shape)
    if not np.isfinite(s).all():
        raise InvalidInputError(f"{name} contains NaN or inf")
    return s


def _depths(Z, lead, name):
    Z = to_float(Z, name)
    try:
        Z = np.broadcast_to(Z, lead)
    except ValueError:
        raise ShapeError(name, f"() or {lead} (one depth per point)", Z.shape) from None
    if not (np.isfinite(Z).all() and (Z > 0).all()):
        raise InvalidInputError(f"{name}: depths must be finite and > 0 (a point at or behind "
                                "the camera has no image)")
    return Z


def _gain(gain):
    return positive(gain, "gain")


# ------------------------------------------------------------------------------ laws
def interaction_matrix(xy, Z):
    """Point-feature interaction matrix L_s (..., 2, 6): ṡ = L_s V_C for s = (x, y)
    normalized image coordinates (..., 2) of a point at depth Z (...) and the camera's body
    twist V_C = [ω, v] (Chaumette & Hutchinson 2006, eq. 11; Corke 15.2.1)::

        L_s = [[ x y, −(1 + x²),  y, −1/Z,    0, x/Z],
               [1 + y²,   −x y,  −x,    0, −1/Z, y/Z]]

    Stack N points as ``L.reshape(-1, 6)`` (2N, 6), matching ``s.reshape(-1)``.
    """
    s = as_float(xy, "xy", (2,))
    if not np.isfinite(s).all():
        raise InvalidInputError("xy contains NaN or inf")
    Z = _depths(Z, s.shape[:-1], "Z")
    x, y = s[..., 0], s[..., 1]
    iz, zero = 1.0 / Z, np.zeros_like(x)
    row1 = np.stack([x * y, -(1 + x * x), y, -iz, zero, x * iz], axis=-1)
    row2 = np.stack([1 + y * y, -x * y, -x, zero, -iz, y * iz], axis=-1)
    return np.stack([row1, row2], axis=-2)


def ibvs_law(s, s_star, Z, *, gain=0.5, L="current", Z_star=None, damping=0.0):
    """Image-based visual servoing: the camera twist V_C = −λ L̂⁺ (s − s*) (6,) or (..., 6)
    (Chaumette & Hutchinson 2006, eq. 4; Corke 15.2).

    ``s``, ``s_star`` (..., N, 2) normalized coordinates of the current and desired features,
    ``Z`` (N,) current depths (estimates in practice). ``L`` chooses L̂: "current" L_s(s, Z),
    "desired" L_s(s*, Z*) or "mean" ½(L_s(s, Z) + L_s(s*, Z*)), with ``Z_star`` the desired
    depths (needed by those two). ``damping`` > 0 uses the damped pseudo-inverse. With
    L̂ = L_s and 2N ≤ 6 independent rows the error decays as e(t) = e(0) exp(−λ t).
    """
    s = _features(s, "s")
    ss = _features(s_star, "s_star")
    if ss.shape != s.shape:
        raise ShapeError("s_star", str(s.shape), ss.shape)
    lam = _gain(gain)
    if not isinstance(L, str) or L not in _L_CHOICES:
        raise InvalidInputError(f"L must be one of {_L_CHOICES}, got {L!r}")
    if L != "current" and Z_star is None:
        raise InvalidInputError(f'L="{L}" needs the desired depths Z_star')
    Lh = 0.0
    if L != "desired":
        Lh = interaction_matrix(s, Z)
    if L != "current":
        Ld = interaction_matrix(ss, Z_star)
        Lh = Ld if L == "desired" else 0.5 * (Lh + Ld)
    Lh = Lh.reshape(s.shape[:-2] + (-1, 6))
    e = (s - ss).reshape(s.shape[:-2] + (-1,))
    P = pseudo_inverse(Lh, damping=damping)
    return -lam * np.einsum("...ij,...j->...i", P, e)


def pbvs_law(T_Cstar_C, *, gain=0.5):
    """Position-based visual servoing: the camera twist V_C = [ω, v] (6,) or (..., 6) from
    the pose (..., 4, 4) of the current camera frame C in the desired one C*
    (Chaumette & Hutchinson 2006, Sec. III; Corke 15.1): with T_C*_C = (R, t),
    ω = −λ θu (θu = log R, MR 3.2.3.3) and v = −λ Rᵀ t; t and θu then decay as exp(−λ t).

    T_C*_C = T_W_C*⁻¹ T_W_C, or from the target: T_C*_O T_C_O⁻¹ (the pose of the target O
    seen from each camera, e.g. by PnP).
    """
    T = as_float(T_Cstar_C, "T_Cstar_C", (4, 4))
    if not np.isfinite(T).all():
        raise InvalidInputError("T_Cstar_C contains NaN or inf")
    if not np.all(is_se3(T)):
        raise InvalidInputError("T_Cstar_C is not a homogeneous transform")
    lam = _gain(gain)
    R, t = T[..., :3, :3], T[..., :3, 3]
    w = log3(R)
    v = np.einsum("...ji,...j->...i", R, t)
    return -lam * np.concatenate([w, v], axis=-1)


def _robot_q(robot, q):
    if not isinstance(robot, _Robot):
        _not_robot(robot)
    if robot.nq != robot.nv:
        raise ModelError("visual servoing integrates q̇ directly: a robot with nq ≠ nv "
                         "(floating base) is not supported")
    q = as_float(q, "q", (robot.nq,))
    if q.shape != (robot.nq,):
        raise ShapeError("q", f"({robot.nq},)", q.shape)
    if not np.isfinite(q).all():
        raise InvalidInputError("q contains NaN or inf")
    return q


def camera_jacobian(robot, q, T_F_C, *, frame=None):
    """Body Jacobian (6, nv) of a camera C rigidly mounted on robot frame F (default: the end
    effector) at pose ``T_F_C`` (4, 4): V_C = Ad_{T_C_F} J_b(q) q̇ (MR 5.1.3; Corke 15.2.2)."""
    q = _robot_q(robot, q)
    T = _pose(T_F_C, "T_F_C")
    return adjoint(inv_transform(T)) @ jacobian(robot, q, frame, ref="body")


def camera_to_joint_velocity(robot, q, T_F_C, V_C, *, frame=None, damping=1e-3):
    """Joint velocities q̇ (nv,) that give the eye-in-hand camera the body twist V_C (6,)
    [ω, v]: q̇ = J_C^λ V_C with J_C = :func:`camera_jacobian` and the damped least-squares
    inverse J^λ = J_Cᵀ (J_C J_Cᵀ + λ² I)⁻¹ (ETH 2.7.2; Corke 15.2.2), λ = ``damping``."""
    V = as_float(V_C, "V_C", (6,))
    if V.shape != (6,):
        raise ShapeError("V_C", "(6,)", V.shape)
    if not np.isfinite(V).all():
        raise InvalidInputError("V_C contains NaN or inf")
    J = camera_jacobian(robot, q, T_F_C, frame=frame)
    return pseudo_inverse(J, damping=damping) @ V


# ------------------------------------------------------------------------------ simulation
class ServoStatus(Status):
    """How :func:`simulate_servo` ended; the arrays stop at the last step reached."""

    SUCCESS = "converged", "converged: every feature is within tol of its desired pixel"
    LOST_FEATURES = "lost features", ("stopped: a target point went behind the camera or left "
                                      "the image")
    DIVERGED = "diverged", "stopped: the feature error grew 100-fold or became NaN or inf"
    MAX_STEPS = "max steps", "not converged within the given number of steps"


@dataclass(repr=False)
class ServoResult(Result):
    """A simulated visual-servo run, K + 1 samples (Chaumette & Hutchinson 2006; Corke 15).

    t (K+1,) times; q (K+1, nq); T_W_C (K+1, 4, 4) camera poses; uv (K+1, N, 2) feature
    pixels; desired (N, 2) their goal; error (K+1,) the largest pixel distance to the goal;
    V_C (K, 6) commanded camera twists [ω, v]; qd (K, nv); law "ibvs" or "pbvs"; status
    :class:`ServoStatus`.
    """

    t: np.ndarray
    q: np.ndarray
    T_W_C: np.ndarray
    uv: np.ndarray
    desired: np.ndarray
    error: np.ndarray
    V_C: np.ndarray
    qd: np.ndarray
    law: str
    status: ServoStatus

    _status_type = ServoStatus
    _repr_fields = ("law", "t", "uv")

    def plot(self, *, axes=None, width=None, height=None):
        """Feature trajectories in the image (start ○, goal ×) and the pixel error over time
        (log scale): two matplotlib axes (needs matplotlib, the ``viz`` extra)."""
        import matplotlib.pyplot as plt
        if axes is None:
            _, axes = plt.subplots(1, 2, figsize=(10, 4))
        ax = axes[0]
        for j in range(self.uv.shape[1]):
            ax.plot(self.uv[:, j, 0], self.uv[:, j, 1], "-", color=f"C{j % 10}")
            ax.plot(*self.uv[0, j], "o", color=f"C{j % 10}", mfc="none")
            ax.plot(*self.desired[j], "x", color=f"C{j % 10}", ms=9)
        if width is not None and height is not None:
            ax.set_xlim(0, width)
            ax.set_ylim(height, 0)
        else:
            ax.invert_yaxis()
        ax.set_aspect("equal")
        ax.set_xlabel("u [px]")
        ax.set_ylabel("v [px]")
        ax.set_title(f"{self.law.upper()}: features in the image")
        axes[1].semilogy(self.t, np.maximum(self.error, 1e-12))
        axes[1].set_xlabel("t [s]")
        axes[1].set_ylabel("max feature error [px]")
        axes[1].set_title(self.message, fontsize=8)
        return axes


def _view(K, T_W_C, P_W):
    """(uv (N, 2) pixels, xy (N, 2) normalized, Z (N,)) of world points seen from T_W_C."""
    T_C_W = inv_transform(T_W_C)
    p = P_W @ T_C_W[:3, :3].T + T_C_W[:3, 3]
    Z = p[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        xy = p[:, :2] / Z[:, None]
    uv = xy @ K[:2, :2].T + K[:2, 2]
    return uv, xy, Z


def _inside(uv, w, h):
    """Every pixel inside [−½, w − ½) × [−½, h − ½) (no bound where w or h is None)."""
    ok = np.isfinite(uv).all()
    if w is not None:
        ok = ok and bool(((uv[:, 0] >= -0.5) & (uv[:, 0] < w - 0.5)).all())
    if h is not None:
        ok = ok and bool(((uv[:, 1] >= -0.5) & (uv[:, 1] < h - 0.5)).all())
    return ok


def simulate_servo(robot, q0, camera, T_F_C, points, desired, *, law="ibvs", L="current",
                   gain=0.5, dt=0.05, steps=400, frame=None, damping=1e-3, tol=1e-2, Z_star=None,
                   width=None, height=None):
    """Simulate eye-in-hand visual servoing on a robot (Chaumette & Hutchinson 2006;
    Corke 15.2–15.3) → :class:`ServoResult`. Not batched: one run per call.

    Each step: view the world ``points`` from the camera T_W_C = fk(q) T_F_C, take the camera
    twist of the law, turn it into q̇ by :func:`camera_to_joint_velocity` and step
    q ← clip(q + q̇ dt, limits). Stops as converged when every feature is within ``tol``
    pixels of its goal, as lost when a point is at or behind the camera or outside the image.

    Parameters
    ----------
    robot, q0 : the robot (nq = nv) and its start (nq,).
    camera : intrinsics — an object with fx, fy, cx, cy (and width, height: the image bounds)
        or K (3, 3).
    T_F_C : (4, 4) pose of the camera in the robot frame ``frame`` (default the end effector).
    points : (N, 3) target points in the world.
    desired : (N, 2) desired feature pixels, or (4, 4) the desired camera pose T_W_C* (its
        features are the points' projections); PBVS needs the pose.
    law : "ibvs" (the features, :func:`ibvs_law` with true current depths) or "pbvs"
        (:func:`pbvs_law` on the true pose error; in practice it comes from PnP).
    L, Z_star : IBVS's choice of L̂ (see :func:`ibvs_law`); Z_star defaults to the depths at
        the desired pose when ``desired`` is a pose.
    gain, dt, steps : λ [1/s], the step [s] and the most steps.
    damping : λ of the damped least-squares inverse of the camera Jacobian.
    tol : convergence threshold in pixels.
    width, height : image bounds in pixels (default the camera's; None: unbounded).
    """
    q = _robot_q(robot, q0).copy()
    K, w, h = intrinsics(camera)
    w = w if width is None else positive(width, "width")
    h = h if height is None else positive(height, "height")
    T_F_C = _pose(T_F_C, "T_F_C")
    P = as_float(points, "points", (3,))
    if P.ndim != 2 or P.shape[0] == 0:
        raise ShapeError("points", "(N, 3) with N ≥ 1", P.shape)
    if not np.isfinite(P).all():
        raise InvalidInputError("points contains NaN or inf")
    if not isinstance(law, str) or law not in ("ibvs", "pbvs"):
        raise InvalidInputError(f'law must be "ibvs" or "pbvs", got {law!r}')
    lam, dt = _gain(gain), positive(dt, "dt")
    steps = count(steps, "steps", 0, 10**7)
    tol = positive(tol, "tol")
    damping = positive(damping, "damping", zero=True)
    if not isinstance(L, str) or L not in _L_CHOICES:
        raise InvalidInputError(f"L must be one of {_L_CHOICES}, got {L!r}")
    d = to_float(desired, "desired")
    T_W_Cs = None
    if d.shape == (4, 4):
        T_W_Cs = _pose(d, "desired")
        uv_s, xy_s, Zs = _view(K, T_W_Cs, P)
        if not (Zs > 0).all():
            raise InvalidInputError("desired: a target point is at or behind the desired camera")
        if Z_star is None:
            Z_star = Zs
    elif d.shape == P.shape[:1] + (2,):
        if law == "pbvs":
            raise InvalidInputError("desired: PBVS needs the desired camera pose T_W_C* (4, 4), "
                                    "not features (estimate it from them by PnP)")
        if not np.isfinite(d).all():
            raise InvalidInputError("desired contains NaN or inf")
        uv_s = d
        xy_s = (d - K[:2, 2]) @ np.linalg.inv(K[:2, :2]).T
    else:
        raise ShapeError("desired", f"({P.shape[0]}, 2) pixels or (4, 4) pose", d.shape)
    if Z_star is not None:
        Z_star = _depths(Z_star, (P.shape[0],), "Z_star")
    elif L != "current":
        raise InvalidInputError(f'L="{L}" needs Z_star (or desired as a pose)')

    lo, hi = robot.lower, robot.upper
    qs, Ts, uvs, errs, Vs, qds = [], [], [], [], [], []
    status = ServoStatus.MAX_STEPS
    for k in range(steps + 1):
        T_W_C = fk(robot, q, frame) @ T_F_C
        uv, xy, Z = _view(K, T_W_C, P)
        qs.append(q.copy())
        Ts.append(T_W_C)
        uvs.append(uv)
        err = float(np.max(np.linalg.norm(uv - uv_s, axis=1))) if (Z > 0).all() else np.inf
        errs.append(err)
        if not (Z > 1e-9).all() or not _inside(uv, w, h):
            status = ServoStatus.LOST_FEATURES
            break
        if not np.isfinite(err) or err > 100.0 * max(errs[0], tol):
            status = ServoStatus.DIVERGED
            break
        if err <= tol:
            status = ServoStatus.SUCCESS
            break
        if k == steps:
            break
        if law == "ibvs":
            V = ibvs_law(xy, xy_s, Z, gain=lam, L=L, Z_star=Z_star)
        else:
            V = pbvs_law(inv_transform(T_W_Cs) @ T_W_C, gain=lam)
        J = adjoint(inv_transform(T_F_C)) @ jacobian(robot, q, frame, ref="body")
        qd = pseudo_inverse(J, damping=damping) @ V
        if not np.isfinite(qd).all():
            status = ServoStatus.DIVERGED
            break
        Vs.append(V)
        qds.append(qd)
        q = np.clip(q + qd * dt, lo, hi)
    n = len(qs)
    return ServoResult(np.arange(n) * dt, np.array(qs), np.array(Ts), np.array(uvs),
                       np.array(uv_s, dtype=np.float64), np.array(errs),
                       np.array(Vs).reshape(-1, 6), np.array(qds).reshape(-1, robot.nv), law,
                       status)
