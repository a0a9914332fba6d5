"""Operational-space control of a frame's position with a null-space posture task (Khatib;
ETH 4.2–4.3; MR 11.4.4).

With J the (3, nv) Jacobian of the frame origin's world velocity (the bottom rows of the hybrid
Jacobian), Λ = (J M⁻¹ Jᵀ)⁻¹ the task-space inertia, J̄ = M⁻¹ Jᵀ Λ the dynamically consistent
inverse and N = 1 − J̄ J its null-space projector, the law

    τ = Jᵀ Λ (ẍ_d + K_d (ẋ_d − ẋ) + K_p (x_d − x) − J̇ q̇) + h(q, q̇) + Nᵀ M q̈₀,
    q̈₀ = K_p0 (q_post − q) − K_d0 q̇,

is M q̈ + h with q̈ = J̄ (ẍ* − J̇ q̇) + N q̈₀: with an exact model J q̈ = ẍ* − J̇ q̇, so the task
error obeys ë + K_d ė + K_p e = 0 whatever the posture task does (the secondary torque Nᵀ M q̈₀
is dynamically consistent: it produces no task acceleration), and at rest N (q_post − q) = 0.

:class:`OperationalSpace` is evaluated in Python (the mantis dynamics calls are compiled);
passed to :func:`~mantis.control.simulate_control` it runs in the interpreted loop, with the
loop's joint reference as the posture q_post.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._kernels import task_control as _t
from .._validate import NONFINITE, fail, to_float
from ..errors import InvalidInputError, ShapeError, SingularityError
from ..model.robot import Robot as _Robot
from .laws import _definite, _fixed_base, _gain, _gravity, _matrix, _reference, _vector

__all__ = ["OperationalSpace", "Impedance"]


class _TaskLaw:
    """What the task-space and force laws share: the compiled loop's packed arguments
    (``mantis._kernels.task_control.task_law``) and the law state of the interpreted loop."""

    _code = _t.LAW_OSC
    _state_size = 0

    def _gains(self, TK, TV):
        """Fill the (KN, 3, 3) gain slots and the TV vector (the law's own)."""
        TK[_t.K_P] = _matrix(self.kp, 3, "kp")
        TK[_t.K_D] = _matrix(self.kd, 3, "kd")

    def _joint_gains(self, n):
        return (_matrix(self.kp_null, n, "kp_null"), np.zeros((n, n)),
                _matrix(self.kd_null, n, "kd_null"))

    def _pack_task(self, n, tj, q0, qd0):
        """(LI, KP, KI, KD, ZL, DM, gm, TP, ZT) for the compiled loop at the instants tj."""
        from ..dynamics._bodies import bodies
        r = self.model
        if r.nv != n:
            raise ShapeError(f"{type(self).__name__} model", f"a robot with nv = {n}", (r.nv,))
        XR = np.zeros((tj.shape[0], 3, 3))
        if getattr(self, "target", None) is not None:
            XR[:] = _desired_grid(self, tj)
        TK = np.zeros((_t.KN, 3, 3))
        TV = np.zeros(_t.VN)
        self._gains(TK, TV)
        KP, KI, KD = self._joint_gains(n)
        ZT = np.zeros(6)
        self._initial_state(ZT, q0, qd0)
        return (np.array([self._code, r.frame_index(self.frame)], np.int64), KP, KI, KD,
                np.full(n, np.inf), np.array(bodies(r).D), self.gravity,
                (r._fdata, r._idata, XR, TK, TV), ZT)

    def _initial_state(self, ZT, q0, qd0):
        pass

    def _advance(self, zt, dt, t, q, qd, force):
        """Advance the law state zt (6,) by dt after an evaluation (interpreted loop)."""


def _desired_grid(law, tj):
    """(N+1, 3, 3): (x_d, ẋ_d, ẍ_d) of ``law`` at the instants tj (one sample call if it takes
    an array of times)."""
    out = np.zeros((tj.shape[0], 3, 3))
    if isinstance(law.target, np.ndarray):
        out[:, 0] = law.target
        return out
    try:
        parts = law.target.sample(tj)[:3]
        arr = [np.asarray(p, float) for p in parts]
        if all(a.shape == (tj.shape[0], 3) for a in arr):
            for i in range(3):
                out[:, i] = arr[i]
            if np.isfinite(out).all():
                return out
    except Exception:   # noqa: BLE001 — a scalar-only sample(t): one call per instant below
        pass
    for k, t in enumerate(tj):
        out[k] = np.array(law.desired(t))
    if not np.isfinite(out).all():
        fail(NONFINITE, "target.sample(t)", out)
    return out


@dataclass(frozen=True, eq=False)
class OperationalSpace(_TaskLaw):
    """Operational-space position control with a null-space posture task (ETH 4.2–4.3).

    model : fixed-base Robot; target : (3,) position x_d of ``frame``'s origin in the world, or
    an object with ``sample(t) -> (x, ẋ, ẍ)`` each (3,); kp, kd : scalar, (3,) or (3, 3)
    symmetric positive definite (task gains); kp_null, kd_null : scalar, (nv,) or (nv, nv),
    positive semi-definite (posture gains); frame : name (default ``model.ee``); gravity : (3,)
    or None. ``law(t, q, qd, ref)`` → τ (nv,), ref[0] = the posture q_post (nv,).
    """

    model: _Robot
    target: object
    kp: np.ndarray
    kd: np.ndarray
    kp_null: np.ndarray = 0.0
    kd_null: np.ndarray = 0.0
    frame: object = None
    gravity: object = None

    def __post_init__(self):
        _fixed_base(self.model, type(self).__name__)
        n = self.model.nv
        for name, size in (("kp", 3), ("kd", 3), ("kp_null", n), ("kd_null", n)):
            object.__setattr__(self, name, _gain(getattr(self, name), name, size))
        _definite(self.kp, "kp", True)
        _definite(self.kd, "kd", True)
        _definite(self.kp_null, "kp_null", False)
        _definite(self.kd_null, "kd_null", False)
        if not hasattr(self.target, "sample"):
            x = to_float(self.target, "target")
            if x.shape != (3,):
                raise ShapeError("target", "(3,) or a trajectory with sample(t)", x.shape)
            if not np.isfinite(x).all():
                fail(NONFINITE, "target", x)
            object.__setattr__(self, "target", x)
        frame = self.model.ee if self.frame is None else self.frame
        if frame not in self.model.frame_names:
            raise InvalidInputError(f"frame {frame!r} is not a frame of {self.model.name!r}")
        object.__setattr__(self, "frame", frame)
        object.__setattr__(self, "gravity", _gravity(self.gravity))

    def desired(self, t):
        """(x_d, ẋ_d, ẍ_d) at time t, each (3,)."""
        if isinstance(self.target, np.ndarray):
            return self.target, np.zeros(3), np.zeros(3)
        x, v, a = self.target.sample(float(t))[:3]
        return tuple(_vector(np.asarray(p, float).reshape(-1), 3, "target.sample(t)")
                     for p in (x, v, a))

    def _state(self, q, qd, ref):
        """The measured q, q̇ (nv,) and the posture q_post of ``ref``, checked finite."""
        n = self.model.nv
        q, qd, post = _vector(q, n, "q"), _vector(qd, n, "qd"), _reference(ref, n)[0]
        for name, a in (("q", q), ("qd", qd), ("ref", post)):
            if not np.isfinite(a).all():
                fail(NONFINITE, name, a)
        return q, qd, post

    def position(self, q):
        """x (3,): the frame origin in the world at q (nv,)."""
        from ..kinematics.forward import fk
        return fk(self.model, q, self.frame)[:3, 3]

    def __call__(self, t, q, qd, ref, eint=None, force=None):
        """τ (nv,) at measured q, q̇ (nv,), posture ref (q_post (nv,) or a tuple led by it);
        ``force`` (the sensed contact force) is not used."""
        r, n = self.model, self.model.nv
        q, qd, post = self._state(q, qd, ref)
        xd, vd, ad = self.desired(t)
        J, Jdqd, M, h, Lam, N = _task_terms(r, q, qd, self.frame, self.gravity)
        x = self.position(q)
        acc = ad + _matrix(self.kd, 3, "kd") @ (vd - J @ qd) + _matrix(self.kp, 3, "kp") @ (xd - x)
        a0 = _matrix(self.kp_null, n, "kp_null") @ (post - q) - _matrix(self.kd_null, n, "kd_null") @ qd
        return J.T @ (Lam @ (acc - Jdqd)) + h + N.T @ (M @ a0)


def _task_terms(r, q, qd, frame, gravity):
    """J (3, nv) of the frame origin's world velocity, J̇ q̇ (3,), M, h, Λ (3, 3), N (nv, nv)."""
    from ..dynamics import mass_matrix, nonlinear_effects
    from ..kinematics.jacobian import jacobian, jacobian_dot
    J = jacobian(r, q, frame, ref="hybrid")[3:]
    Jdqd = jacobian_dot(r, q, qd, frame, ref="hybrid")[3:] @ qd
    M = mass_matrix(r, q)
    h = nonlinear_effects(r, q, qd, gravity=gravity)
    Minv_Jt = np.linalg.solve(M, J.T)
    try:
        Lam = np.linalg.inv(J @ Minv_Jt)
    except np.linalg.LinAlgError:
        raise SingularityError(f"the task Jacobian of {frame!r} is singular at q: the "
                               "operational-space inertia Λ does not exist") from None
    N = np.eye(r.nv) - Minv_Jt @ Lam @ J
    return J, Jdqd, M, h, Lam, N


@dataclass(frozen=True, eq=False)
class Impedance(OperationalSpace):
    """Task-space impedance control with force sensing (MR 11.7.1; ETH 4.3): the frame origin
    behaves as M_d ë + B ė + K e = f_env, e = x − x_d, f_env the force the environment applies.

    τ = Jᵀ Λ (ẍ* − J̇ q̇) + h + J_bᵀ F_tip + Nᵀ M q̈₀ with ẍ* = ẍ_d + M_d⁻¹ (f_env − B (ẋ − ẋ_d)
    − K (x − x_d)) and f_env = −R F_tip[3:] (F_tip = ``f_tip``, the wrench [m, f] the robot
    exerts, in ``frame``'s coordinates: the sensor reading, MR's convention; the J_bᵀ F_tip term
    cancels its joint torques, MR eq. 8.1). model, target, frame, posture gains and gravity as
    :class:`OperationalSpace`; kp = the stiffness K, kd = the damping B : scalar, (3,) or
    (3, 3) symmetric positive definite; mass M_d : the same (default 1: unit apparent mass); f_tip : (6,) or None
    (no contact). ``law(t, q, qd, ref)`` → τ (nv,), ref[0] = the posture q_post (nv,).
    """

    kp: np.ndarray = 1.0        # the stiffness K
    kd: np.ndarray = 1.0        # the damping B
    mass: np.ndarray = 1.0
    f_tip: object = None
    _code = _t.LAW_IMPEDANCE

    def _gains(self, TK, TV):
        super()._gains(TK, TV)
        TK[_t.K_MINV] = np.linalg.inv(_matrix(self.mass, 3, "mass"))
        TV[_t.V_FTIP:_t.V_FTIP + 6] = self.f_tip

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "mass", _gain(self.mass, "mass", 3))
        _definite(self.mass, "mass", True)
        f = np.zeros(6) if self.f_tip is None else to_float(self.f_tip, "f_tip")
        if f.shape != (6,):
            raise ShapeError("f_tip", "(6,)", f.shape)
        if not np.isfinite(f).all():
            fail(NONFINITE, "f_tip", f)
        object.__setattr__(self, "f_tip", f)

    @property
    def stiffness(self):
        return _matrix(self.kp, 3, "stiffness")

    @property
    def damping(self):
        return _matrix(self.kd, 3, "damping")

    def environment_force(self, q):
        """f_env (3,): the force the environment applies on the frame origin, world axes."""
        from ..kinematics.forward import fk
        return -fk(self.model, q, self.frame)[:3, :3] @ self.f_tip[3:]

    def __call__(self, t, q, qd, ref, eint=None, force=None):
        """τ (nv,) at measured q, q̇ (nv,), posture ref (q_post (nv,) or a tuple led by it) and
        sensed contact force ``force`` (3,) on the frame origin, world axes (default 0)."""
        from ..kinematics.jacobian import jacobian
        r, n = self.model, self.model.nv
        q, qd, post = self._state(q, qd, ref)
        fs = sensed(force)
        xd, vd, ad = self.desired(t)
        J, Jdqd, M, h, Lam, N = _task_terms(r, q, qd, self.frame, self.gravity)
        x = self.position(q)
        Md = _matrix(self.mass, 3, "mass")
        acc = ad + np.linalg.solve(Md, self.environment_force(q) + fs
                                   - self.damping @ (J @ qd - vd) - self.stiffness @ (x - xd))
        a0 = _matrix(self.kp_null, n, "kp_null") @ (post - q) - _matrix(self.kd_null, n, "kd_null") @ qd
        Jb = jacobian(r, q, self.frame, ref="body")
        return (J.T @ (Lam @ (acc - Jdqd)) + h + Jb.T @ self.f_tip - J.T @ fs
                + N.T @ (M @ a0))


def sensed(force):
    """The sensed contact force (3,) (None: no contact), checked."""
    if force is None:
        return np.zeros(3)
    f = _vector(force, 3, "force")
    if not np.isfinite(f).all():
        fail(NONFINITE, "force", f)
    return f
