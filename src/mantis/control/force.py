"""Force control, hybrid motion–force control, admittance and joint impedance (MR 11.5–11.7).

Every law here senses the contact force f_s (3,) that the environment applies on the task point
(the origin of ``frame``), world axes — what :func:`~mantis.control.simulate_control` measures
with ``environment=`` (a :class:`~mantis.control.Wall`). Forces the robot *exerts* follow MR's
F_tip convention: F_tip = −f_s, the desired F_d is a force the robot applies to the environment,
and the force error is F_e = F_d − F_tip. Forces and the task point live in world axes and the
task Jacobian J (3, nv) is the bottom rows of the hybrid Jacobian of ``frame`` (MR's J_bᵀ F with
the wrench's force in world axes).

* :class:`ForceControl` — τ = g̃(θ) + Jᵀ (F_d + K_fp F_e + K_fi ∫F_e − K_damp ẋ) (MR eq. 11.50).
* :class:`HybridMotionForce` — natural constraint A = nᵀ (the wall normal: A ẋ = 0),
  P = I − Aᵀ (A Λ⁻¹ Aᵀ)⁻¹ A Λ⁻¹ (MR eq. 11.63) and τ = Jᵀ (P Λ (ẍ* − J̇ q̇) + (I − P)(F_d +
  K_fp F_e + K_fi ∫F_e)) + h + Nᵀ M q̈₀ (MR eq. 11.64; ẍ* = S ẍ_d + K_d S ė + K_p S e the
  motion law along the free directions, S = I − n nᵀ, Nᵀ M q̈₀ the posture task of
  :class:`OperationalSpace`).
* :class:`Admittance` — M_d ẍ_a + B (ẋ_a − ẋ_d) + K (x_a − x_d) = f_s turns the sensed force into
  a reference x_a that an inner operational-space loop tracks (MR 11.7.2).
* :class:`JointImpedance` — M_d ë + B ė + K e = τ_ext, e = q − q_d, τ_ext = Jᵀ f_s:
  τ = M̃ (q̈_d + M_d⁻¹ (τ_ext − B ė − K e)) + h̃ − τ_ext (MR 11.4, 11.7 in joint space).

All run inside the compiled loop of :func:`~mantis.control.simulate_control` (``compiled=False``
runs these numpy versions instead). ``eint`` of ``law(t, q, qd, ref, eint, force)`` is the law
state: ∫F_e (3,) for the force laws, [x_a, ẋ_a] (6,) for the admittance.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._kernels import task_control as _t
from .._validate import NONFINITE, fail
from ..errors import InvalidInputError
from ..model.robot import Robot as _Robot
from .environment import Wall, unit_normal
from .laws import _definite, _fixed_base, _gain, _gravity, _matrix, _reference, _vector
from .task_space import Impedance, OperationalSpace, _TaskLaw, _task_terms, sensed

__all__ = ["ForceControl", "HybridMotionForce", "Admittance", "JointImpedance"]


def _force(x, name):
    f = _vector(x, 3, name)
    if not np.isfinite(f).all():
        fail(NONFINITE, name, f)
    f = f.copy()
    f.flags.writeable = False
    return f


def _integral(eint, size):
    if eint is None:
        return np.zeros(size)
    z = _vector(eint, size, "eint")
    if not np.isfinite(z).all():
        fail(NONFINITE, "eint", z)
    return z


def _frame(model, frame):
    frame = model.ee if frame is None else frame
    if frame not in model.frame_names:
        raise InvalidInputError(f"frame {frame!r} is not a frame of {model.name!r}")
    return frame


@dataclass(frozen=True, eq=False)
class ForceControl(_TaskLaw):
    """Force control τ = g̃(θ) + Jᵀ (F_d + K_fp F_e + K_fi ∫F_e − K_damp ẋ) (MR 11.5, eq. 11.50).

    model : fixed-base Robot (g̃); f_d : (3,) the force F_d the task point exerts on the
    environment, world axes; kfp, kfi : scalar, (3,) or (3, 3) symmetric positive semi-definite
    force gains; damping : the same, the velocity damping K_damp (keeps free directions from
    drifting); frame : the task frame (default ``model.ee``); gravity : (3,) or None.
    ``law(t, q, qd, ref, eint=∫F_e, force=f_s)`` → τ (nv,).
    """

    model: _Robot
    f_d: np.ndarray
    kfp: np.ndarray = 0.0
    kfi: np.ndarray = 0.0
    damping: np.ndarray = 0.0
    frame: object = None
    gravity: object = None
    _code = _t.LAW_FORCE
    _state_size = 3
    target = None

    def __post_init__(self):
        _fixed_base(self.model, type(self).__name__)
        object.__setattr__(self, "f_d", _force(self.f_d, "f_d"))
        for name in ("kfp", "kfi", "damping"):
            object.__setattr__(self, name, _gain(getattr(self, name), name, 3))
            _definite(getattr(self, name), name, False)
        object.__setattr__(self, "frame", _frame(self.model, self.frame))
        object.__setattr__(self, "gravity", _gravity(self.gravity))

    def _gains(self, TK, TV):
        TK[_t.K_FP] = _matrix(self.kfp, 3, "kfp")
        TK[_t.K_FI] = _matrix(self.kfi, 3, "kfi")
        TK[_t.K_DAMP] = _matrix(self.damping, 3, "damping")
        TV[_t.V_FD:_t.V_FD + 3] = self.f_d

    def _joint_gains(self, n):
        return np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))

    def force_error(self, force):
        """F_e = F_d − F_tip = F_d + f_s (3,)."""
        return self.f_d + sensed(force)

    def _advance(self, zt, dt, t, q, qd, force):
        zt[:3] += dt * self.force_error(force)

    def _check(self, q, qd):
        n = self.model.nv
        q, qd = _vector(q, n, "q"), _vector(qd, n, "qd")
        for name, a in (("q", q), ("qd", qd)):
            if not np.isfinite(a).all():
                fail(NONFINITE, name, a)
        return q, qd

    def __call__(self, t, q, qd, ref=None, eint=None, force=None):
        """τ (nv,) at measured q, q̇ (nv,), force-error integral ``eint`` (3,) and sensed
        contact force ``force`` (3,) (``ref`` is not used)."""
        from ..dynamics import gravity_torques
        from ..kinematics.jacobian import jacobian
        q, qd = self._check(q, qd)
        z = _integral(eint, 3)
        J = jacobian(self.model, q, self.frame, ref="hybrid")[3:]
        F = (self.f_d + _matrix(self.kfp, 3, "kfp") @ self.force_error(force)
             + _matrix(self.kfi, 3, "kfi") @ z - _matrix(self.damping, 3, "damping") @ (J @ qd))
        return gravity_torques(self.model, q, gravity=self.gravity) + J.T @ F


def _normal(x):
    return x.normal if isinstance(x, Wall) else unit_normal(x)


@dataclass(frozen=True, eq=False)
class HybridMotionForce(OperationalSpace):
    """Hybrid motion–force control (MR 11.6, eqs. 11.61–11.64) at a wall: force along the
    constraint normal, motion along the free directions.

    model : fixed-base Robot; target : (3,) or a trajectory ``sample(t) -> (x, ẋ, ẍ)``, the
    motion reference (its normal component is ignored); normal : (3,) unit normal n of the
    natural constraint nᵀ ẋ = 0, or a :class:`Wall`; f_d : (3,) the force exerted on the
    environment (along −n to push into a wall); kp, kd : motion gains, scalar, (3,) or (3, 3)
    symmetric positive definite; kfp, kfi : force gains, positive semi-definite; kp_null,
    kd_null, frame, gravity as :class:`OperationalSpace`. ``law(t, q, qd, ref, eint=∫F_e,
    force=f_s)`` → τ (nv,), ref[0] = the posture.
    """

    normal: object = None
    f_d: object = None
    kfp: np.ndarray = 0.0
    kfi: np.ndarray = 0.0
    _code = _t.LAW_HYBRID
    _state_size = 3

    def __post_init__(self):
        super().__post_init__()
        if self.normal is None:
            raise InvalidInputError("normal is required: the constraint normal (3,) or a Wall")
        object.__setattr__(self, "normal", _normal(self.normal))
        object.__setattr__(self, "f_d", _force(np.zeros(3) if self.f_d is None else self.f_d,
                                               "f_d"))
        for name in ("kfp", "kfi"):
            object.__setattr__(self, name, _gain(getattr(self, name), name, 3))
            _definite(getattr(self, name), name, False)

    def _gains(self, TK, TV):
        super()._gains(TK, TV)
        TK[_t.K_FP] = _matrix(self.kfp, 3, "kfp")
        TK[_t.K_FI] = _matrix(self.kfi, 3, "kfi")
        TV[_t.V_FD:_t.V_FD + 3] = self.f_d
        TV[_t.V_N:_t.V_N + 3] = self.normal

    force_error = ForceControl.force_error
    _advance = ForceControl._advance

    def projection(self, q):
        """P(θ) (3, 3) = I − Aᵀ (A Λ⁻¹ Aᵀ)⁻¹ A Λ⁻¹ with A = nᵀ (MR eq. 11.63)."""
        q = _vector(q, self.model.nv, "q")
        _, _, _, _, Lam, _ = _task_terms(self.model, q, np.zeros(self.model.nv), self.frame,
                                         self.gravity)
        return _projection(np.linalg.inv(Lam), self.normal)

    def __call__(self, t, q, qd, ref, eint=None, force=None):
        """τ (nv,) at measured q, q̇ (nv,), posture ``ref``, ∫F_e ``eint`` (3,) and sensed
        contact force ``force`` (3,)."""
        r, n = self.model, self.model.nv
        q, qd, post = self._state(q, qd, ref)
        z = _integral(eint, 3)
        xd, vd, ad = self.desired(t)
        J, Jdqd, M, h, Lam, N = _task_terms(r, q, qd, self.frame, self.gravity)
        P = _projection(np.linalg.inv(Lam), self.normal)
        S = np.eye(3) - np.outer(self.normal, self.normal)    # the free directions
        acc = S @ ad + _matrix(self.kd, 3, "kd") @ (S @ (vd - J @ qd)) + \
            _matrix(self.kp, 3, "kp") @ (S @ (xd - self.position(q)))
        Ff = self.f_d + _matrix(self.kfp, 3, "kfp") @ self.force_error(force) + \
            _matrix(self.kfi, 3, "kfi") @ z
        a0 = _matrix(self.kp_null, n, "kp_null") @ (post - q) - \
            _matrix(self.kd_null, n, "kd_null") @ qd
        F = P @ (Lam @ (acc - Jdqd)) + (np.eye(3) - P) @ Ff
        return J.T @ F + h + N.T @ (M @ a0)


def _projection(Linv, n):
    A = n[None, :]
    return np.eye(3) - A.T @ np.linalg.solve(A @ Linv @ A.T, A @ Linv)


@dataclass(frozen=True, eq=False)
class Admittance(Impedance):
    """Admittance control (MR 11.7.2): the sensed force drives the reference x_a through
    M_d ẍ_a + B (ẋ_a − ẋ_d) + K (x_a − x_d) = f_s, and an inner operational-space loop
    ẍ* = ẍ_a + K_d,in (ẋ_a − ẋ) + K_p,in (x_a − x) tracks it (the sensed load is fed forward,
    −Jᵀ f_s). x_a starts where the task point is at the start of the run.

    model, target, posture gains, frame, gravity as :class:`Impedance`; kp = K, kd = B, mass =
    M_d : scalar, (3,) or (3, 3) symmetric positive definite; kp_inner, kd_inner : the inner
    loop's gains (the same shapes, positive definite; default 400 and 40).
    ``law(t, q, qd, ref, eint=[x_a, ẋ_a], force=f_s)`` → τ (nv,).
    """

    kp_inner: np.ndarray = 400.0
    kd_inner: np.ndarray = 40.0
    _code = _t.LAW_ADMITTANCE
    _state_size = 6

    def __post_init__(self):
        super().__post_init__()
        if np.any(self.f_tip):
            raise InvalidInputError("f_tip is not used by Admittance (it senses the force)")
        for name in ("kp_inner", "kd_inner"):
            object.__setattr__(self, name, _gain(getattr(self, name), name, 3))
            _definite(getattr(self, name), name, True)

    def _gains(self, TK, TV):
        super()._gains(TK, TV)
        TK[_t.K_IP] = _matrix(self.kp_inner, 3, "kp_inner")
        TK[_t.K_ID] = _matrix(self.kd_inner, 3, "kd_inner")

    def _start(self, q, qd):
        """[x_a, ẋ_a] (6,) at the start: the task point's position and velocity at (q, q̇)."""
        from ..kinematics.jacobian import jacobian
        J = jacobian(self.model, q, self.frame, ref="hybrid")[3:]
        return np.concatenate([self.position(q), J @ qd])

    def _initial_state(self, ZT, q0, qd0):
        ZT[:] = self._start(q0, qd0)

    def _reference_accel(self, t, state, force):
        xd, vd, _ = self.desired(t)
        xa, va = state[:3], state[3:]
        e = sensed(force) - self.damping @ (va - vd) - self.stiffness @ (xa - xd)
        return np.linalg.solve(_matrix(self.mass, 3, "mass"), e)

    def _advance(self, zt, dt, t, q, qd, force):
        aa = self._reference_accel(t, zt, force)
        zt[3:] += dt * aa
        zt[:3] += dt * zt[3:]

    def __call__(self, t, q, qd, ref, eint=None, force=None):
        """τ (nv,) at measured q, q̇ (nv,), posture ``ref``, admittance state ``eint`` =
        [x_a, ẋ_a] (6,) (default: the task point's at (q, q̇)) and sensed contact force
        ``force`` (3,)."""
        r, n = self.model, self.model.nv
        q, qd, post = self._state(q, qd, ref)
        fs = sensed(force)
        if eint is None:
            state = self._start(q, qd)
        else:
            state = _integral(eint, 6)
        J, Jdqd, M, h, Lam, N = _task_terms(r, q, qd, self.frame, self.gravity)
        aa = self._reference_accel(t, state, fs)
        acc = aa + _matrix(self.kd_inner, 3, "kd_inner") @ (state[3:] - J @ qd) + \
            _matrix(self.kp_inner, 3, "kp_inner") @ (state[:3] - self.position(q))
        a0 = _matrix(self.kp_null, n, "kp_null") @ (post - q) - \
            _matrix(self.kd_null, n, "kd_null") @ qd
        return J.T @ (Lam @ (acc - Jdqd)) + h - J.T @ fs + N.T @ (M @ a0)


@dataclass(frozen=True, eq=False)
class JointImpedance(_TaskLaw):
    """Joint impedance regulation M_d ë + B ė + K e = τ_ext, e = q − q_d (MR 11.4, 11.7 in
    joint space): τ = M̃ (q̈_d + M_d⁻¹ (τ_ext − B ė − K e)) + h̃ − τ_ext, τ_ext = Jᵀ f_s the joint
    torque of the sensed contact force at ``frame``'s origin.

    model : fixed-base Robot (M̃, h̃); stiffness K, damping B, mass M_d : scalar, (nv,) or
    (nv, nv) symmetric positive definite (mass default 1); frame, gravity as
    :class:`OperationalSpace`. The reference is the joint one, ref = (q_d, q̇_d, q̈_d).
    ``law(t, q, qd, ref, force=f_s)`` → τ (nv,).
    """

    model: _Robot
    stiffness: np.ndarray
    damping: np.ndarray
    mass: np.ndarray = 1.0
    frame: object = None
    gravity: object = None
    _code = _t.LAW_JOINT_IMPEDANCE
    target = None

    def __post_init__(self):
        _fixed_base(self.model, type(self).__name__)
        n = self.model.nv
        for name in ("stiffness", "damping", "mass"):
            object.__setattr__(self, name, _gain(getattr(self, name), name, n))
            _definite(getattr(self, name), name, True)
        object.__setattr__(self, "frame", _frame(self.model, self.frame))
        object.__setattr__(self, "gravity", _gravity(self.gravity))

    def _gains(self, TK, TV):
        pass

    def _joint_gains(self, n):
        return (_matrix(self.stiffness, n, "stiffness"),
                np.linalg.inv(_matrix(self.mass, n, "mass")),
                _matrix(self.damping, n, "damping"))

    def external_torque(self, q, force):
        """τ_ext (nv,) = Jᵀ f_s at q."""
        from ..kinematics.jacobian import jacobian
        return jacobian(self.model, q, self.frame, ref="hybrid")[3:].T @ sensed(force)

    def __call__(self, t, q, qd, ref, eint=None, force=None):
        """τ (nv,) at measured q, q̇ (nv,), joint reference ``ref`` and sensed ``force`` (3,)."""
        from ..dynamics import mass_matrix, nonlinear_effects
        n = self.model.nv
        q, qd = _vector(q, n, "q"), _vector(qd, n, "qd")
        qr, vr, ar = _reference(ref, n)
        for name, a in (("q", q), ("qd", qd), ("ref", np.concatenate([qr, vr, ar]))):
            if not np.isfinite(a).all():
                fail(NONFINITE, name, a)
        te = self.external_torque(q, force)
        b = te - _matrix(self.damping, n, "damping") @ (qd - vr) - \
            _matrix(self.stiffness, n, "stiffness") @ (q - qr)
        qdd = ar + np.linalg.solve(_matrix(self.mass, n, "mass"), b)
        return (mass_matrix(self.model, q) @ qdd + nonlinear_effects(self.model, q, qd,
                                                                     gravity=self.gravity) - te)

