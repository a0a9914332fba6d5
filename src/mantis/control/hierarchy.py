"""Torque-level task hierarchy: prioritized operational-space control with dynamically
consistent recursive null spaces (Khatib 1987; ETH 4.3; Siciliano 11.x).

Tasks i = 1 … k in priority order each give a Jacobian J_i (m_i, nv), the drift J̇_i q̇ and a
desired task acceleration ẍ*_i = ẍ_d + K_d (ẋ_d − ẋ) + K_p (x_d − x). With N_0 = 1,
J̃_i = J_i N_{i−1} (the task seen through the freedom the tasks above leave) and
Λ̃_i = (J̃_i M⁻¹ J̃_iᵀ)⁻¹ (a pseudo-inverse below the primary task),

    τ_i = J̃_iᵀ Λ̃_i (ẍ*_i − J̇_i q̇ − J_i q̈_{<i}),   q̈_{<i} = M⁻¹ Σ_{k<i} τ_k,
    N_i = N_{i−1} − M⁻¹ J̃_iᵀ Λ̃_i J̃_i,              τ = Σ_i τ_i + h(q, q̇).

Each N_i is dynamically consistent (N_i M⁻¹ = M⁻¹ N_iᵀ) and J_k N_i = 0 for k ≤ i, so a
lower task's torque makes no acceleration of any higher one (J_k M⁻¹ τ_i = 0, k < i) and, with
an exact model, J_1 q̈ = ẍ*_1 − J̇_1 q̇: the primary error obeys ë + K_d ė + K_p e = 0.
A lower task that conflicts with the tasks above is met in the least-squares sense in what
freedom remains.

Tasks: :class:`FramePosition` (a frame's origin, world axes), :class:`FrameOrientation` (a
frame's rotation, error log(R_d Rᵀ) in world axes), :class:`JointPosture` (joint positions)
and :class:`JointLimits` (a repulsive task on the joints within ``margin`` of a limit).
:class:`TaskHierarchy` is a law ``law(t, q, qd, ref)`` → τ (nv,) that
:func:`~mantis.control.simulate_control` runs in its interpreted loop. (The velocity-level IK
tasks of :mod:`mantis.kinematics.inverse`, ``PositionTask`` … ``PostureTask``, are another
thing: a task velocity for a kinematic solve; these carry K_p, K_d and a reference acceleration.)
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .._validate import NONFINITE, fail, positive, to_float
from ..errors import InvalidInputError, ShapeError, SingularityError
from ..model.robot import Robot as _Robot
from .laws import _definite, _fixed_base, _gain, _gravity, _matrix, _vector

__all__ = ["TaskHierarchy", "FramePosition", "FrameOrientation", "JointPosture", "JointLimits",
           "HierarchyTerms"]

#: relative eigenvalue cut-off of J M⁻¹ Jᵀ: below it a task direction counts as lost
RTOL = 1e-9


def _pd_gains(task, m):
    for name in ("kp", "kd"):
        object.__setattr__(task, name, _gain(getattr(task, name), name, m))
    _definite(task.kp, "kp", True)
    _definite(task.kd, "kd", False)


def _desired(target, t, m, name):
    """(x_d, ẋ_d, ẍ_d), each (m,), from a constant, ``sample(t)`` or a callable of t."""
    if isinstance(target, np.ndarray):
        z = np.zeros(m)
        return target, z, z
    out = target.sample(float(t)) if hasattr(target, "sample") else target(float(t))
    parts = list(out)[:3] if isinstance(out, (tuple, list)) else [out]
    vals = [_vector(np.asarray(p, float).reshape(-1), m, f"{name}(t)") for p in parts]
    while len(vals) < 3:
        vals.append(np.zeros(m))
    for v in vals:
        if not np.isfinite(v).all():
            fail(NONFINITE, f"{name}(t)", v)
    return vals


class _Frame:
    """Kinematics of one frame at (q, q̇), computed once per law evaluation."""

    def __init__(self, model, q, qd, frame):
        from ..kinematics.forward import fk
        from ..kinematics.jacobian import jacobian, jacobian_dot
        self.T = fk(model, q, frame)
        self.J = jacobian(model, q, frame, ref="hybrid")
        self.Jdqd = jacobian_dot(model, q, qd, frame, ref="hybrid") @ qd


def _check_frame(model, frame):
    if not isinstance(frame, str) or frame not in model.frame_names:
        raise InvalidInputError(f"frame {frame!r} is not a frame of {model.name!r}")


@dataclass(frozen=True, eq=False)
class FramePosition:
    """The world position of ``frame``'s origin (ETH 4.3): J = rows v of the hybrid Jacobian.

    target : (3,), an object with ``sample(t) -> (x, ẋ, ẍ)`` or a callable t -> x or
    (x, ẋ[, ẍ]); kp : scalar, (3,) or (3, 3) symmetric positive definite; kd : the same,
    positive semi-definite.
    """

    frame: str
    target: object
    kp: np.ndarray
    kd: np.ndarray
    dim = 3

    def __post_init__(self):
        _pd_gains(self, 3)
        if not (hasattr(self.target, "sample") or callable(self.target)):
            x = to_float(self.target, "target")
            if x.shape != (3,):
                raise ShapeError("target", "(3,), a trajectory or a callable of t", x.shape)
            if not np.isfinite(x).all():
                fail(NONFINITE, "target", x)
            object.__setattr__(self, "target", x)

    def _check(self, model):
        _check_frame(model, self.frame)
        return _matrix(self.kp, 3, "kp"), _matrix(self.kd, 3, "kd")

    def _terms(self, model, t, q, qd, ref, frames, K):
        f = frames(self.frame)
        xd, vd, ad = _desired(self.target, t, 3, "target")
        J = f.J[3:]
        e = xd - f.T[:3, 3]
        acc = ad + K[1] @ (vd - J @ qd) + K[0] @ e
        return J, f.Jdqd[3:], acc, e


@dataclass(frozen=True, eq=False)
class FrameOrientation:
    """The rotation of ``frame`` (ETH 4.3; MR 11.4.4): J = rows ω of the hybrid Jacobian,
    error e = log3(R_d Rᵀ) (3,) in world axes, ω̇* = ω̇_d + K_d (ω_d − ω) + K_p e.

    target : a rotation (3, 3), or a callable t -> R_d or (R_d, ω_d[, ω̇_d]) (world axes);
    kp : scalar, (3,) or (3, 3) symmetric positive definite; kd : positive semi-definite.
    """

    frame: str
    target: object
    kp: np.ndarray
    kd: np.ndarray
    dim = 3

    def __post_init__(self):
        _pd_gains(self, 3)
        if not callable(self.target):
            object.__setattr__(self, "target", _rotation(self.target, "target"))

    def _check(self, model):
        _check_frame(model, self.frame)
        return _matrix(self.kp, 3, "kp"), _matrix(self.kd, 3, "kd")

    def _desired(self, t):
        if isinstance(self.target, np.ndarray):
            return self.target, np.zeros(3), np.zeros(3)
        out = self.target(float(t))
        parts = list(out) if isinstance(out, (tuple, list)) else [out]
        R = _rotation(parts[0], "target(t)")
        rest = [_vector(np.asarray(p, float).reshape(-1), 3, "target(t)") for p in parts[1:3]]
        for v in rest:
            if not np.isfinite(v).all():
                fail(NONFINITE, "target(t)", v)
        while len(rest) < 2:
            rest.append(np.zeros(3))
        return R, rest[0], rest[1]

    def _terms(self, model, t, q, qd, ref, frames, K):
        from ..spatial import log3
        f = frames(self.frame)
        Rd, wd, ad = self._desired(t)
        J = f.J[:3]
        e = log3(Rd @ f.T[:3, :3].T)
        acc = ad + K[1] @ (wd - J @ qd) + K[0] @ e
        return J, f.Jdqd[:3], acc, e


def _rotation(R, name):
    from ..spatial import log3
    a = to_float(R, name)
    if a.shape != (3, 3):
        raise ShapeError(name, "(3, 3)", a.shape)
    if not np.isfinite(a).all():
        fail(NONFINITE, name, a)
    try:
        log3(a)
    except InvalidInputError:
        raise InvalidInputError(f"{name} is not a rotation matrix (RᵀR ≠ I or det R ≠ 1); use "
                                "mantis.project_to_so3 on noisy input") from None
    return a


@dataclass(frozen=True, eq=False)
class JointPosture:
    """Joint positions (ETH 4.3, the null-space posture): J = 1 (nv, nv),
    q̈* = K_p (q_post − q) − K_d q̇.

    q_post : (nv,), or None for the reference the law is called with (``ref`` or ref[0]:
    the joint reference of :func:`~mantis.control.simulate_control`); kp : scalar, (nv,) or
    (nv, nv) symmetric positive definite; kd : positive semi-definite.
    """

    q_post: object
    kp: np.ndarray
    kd: np.ndarray

    def __post_init__(self):
        if self.q_post is not None:
            x = to_float(self.q_post, "q_post")
            if x.ndim != 1:
                raise ShapeError("q_post", "(nv,) or None", x.shape)
            if not np.isfinite(x).all():
                fail(NONFINITE, "q_post", x)
            object.__setattr__(self, "q_post", x)
        _pd_gains(self, None if self.q_post is None else self.q_post.shape[0])

    def _check(self, model):
        n = model.nv
        if self.q_post is not None and self.q_post.shape != (n,):
            raise ShapeError("q_post", f"({n},)", self.q_post.shape)
        return _matrix(self.kp, n, "kp"), _matrix(self.kd, n, "kd")

    def _terms(self, model, t, q, qd, ref, frames, K):
        n = model.nv
        if self.q_post is None:
            if ref is None:
                raise InvalidInputError("JointPosture(q_post=None) takes the posture from ref; "
                                        "call the law with ref = q_post (nv,)")
            post = ref[0] if isinstance(ref, (tuple, list)) else ref
            post = _vector(post, n, "ref")
            if not np.isfinite(post).all():
                fail(NONFINITE, "ref", post)
        else:
            post = self.q_post
        e = post - q
        acc = K[0] @ e - K[1] @ qd
        return np.eye(n), np.zeros(n), acc, e


@dataclass(frozen=True, eq=False)
class JointLimits:
    """A repulsive task on every joint closer than ``margin`` to a position limit (ETH 4.3):
    for d the distance to the limit, q̈*_i = ± gain (margin − d) − damping q̇_i, pushing away
    (J = the rows of 1 of the active joints; no row while all joints are clear).

    margin : scalar or (nv,) > 0 [rad or m]; gain : > 0 [1/s²]; damping : ≥ 0 [1/s]
    (default 2 √gain, critical). Joints without limits (±inf) are never active.
    """

    margin: object
    gain: float
    _: dataclasses.KW_ONLY
    damping: object = None

    def __post_init__(self):
        m = to_float(self.margin, "margin")
        if m.ndim > 1 or not np.isfinite(m).all() or (m <= 0).any():
            raise InvalidInputError("margin must be a positive finite scalar or (nv,) vector")
        object.__setattr__(self, "margin", m)
        object.__setattr__(self, "gain", positive(self.gain, "gain"))
        d = 2.0 * math.sqrt(self.gain) if self.damping is None else \
            positive(self.damping, "damping", zero=True)
        object.__setattr__(self, "damping", d)

    def _check(self, model):
        n = model.nv
        if self.margin.ndim == 1 and self.margin.shape != (n,):
            raise ShapeError("margin", f"a scalar or ({n},)", self.margin.shape)

    def _terms(self, model, t, q, qd, ref, frames, K):
        n = model.nv
        m = np.broadcast_to(self.margin, (n,))
        lo = q - np.asarray(model.lower, float)
        hi = np.asarray(model.upper, float) - q
        push = np.where(lo < m, m - lo, 0.0) - np.where(hi < m, m - hi, 0.0)
        active = np.flatnonzero((lo < m) | (hi < m))
        acc = self.gain * push[active] - self.damping * qd[active]
        return np.eye(n)[active], np.zeros(active.size), acc, push[active]


_TASKS = (FramePosition, FrameOrientation, JointPosture, JointLimits)


class HierarchyTerms(NamedTuple):
    """One evaluation of a :class:`TaskHierarchy` (ETH 4.3): tau (nv,) = Σ tau_tasks + h;
    per task (in priority order) tau_tasks (nv,), jacobians J_i (m_i, nv), null_spaces the
    projector N_{i−1} (nv, nv) it acts through, errors e_i (m_i,); and M, h."""

    tau: np.ndarray
    tau_tasks: list
    jacobians: list
    null_spaces: list
    errors: list
    M: np.ndarray
    h: np.ndarray


def _inverse(A, name, exact):
    """A⁻¹ of the symmetric PSD task-space matrix A (SingularityError when ``exact`` and A
    loses rank), else its pseudo-inverse with the relative cut-off RTOL."""
    w, V = np.linalg.eigh(0.5 * (A + A.T))
    top = float(w[-1]) if w.size else 0.0
    keep = w > RTOL * top
    if exact and not (top > 0.0 and keep.all()):
        raise SingularityError(f"the Jacobian of {name} is singular at q: its task-space "
                               f"inertia Λ does not exist (J M⁻¹ Jᵀ has eigenvalue "
                               f"{float(w[0]) if w.size else 0.0:.3g})")
    inv = np.where(keep, 1.0 / np.where(keep, w, 1.0), 0.0)
    return (V * inv) @ V.T


@dataclass(frozen=True, eq=False)
class TaskHierarchy:
    """Prioritized operational-space control (Khatib; ETH 4.3; see the module docstring):
    τ = Σ_i J̃_iᵀ Λ̃_i (ẍ*_i − J̇_i q̇ − J_i q̈_{<i}) + h with dynamically consistent recursive
    null spaces; the first task is met exactly, each lower one in the freedom left to it.

    model : fixed-base Robot (M, h of the controller; may differ from the plant); tasks : a
    sequence of :class:`FramePosition`, :class:`FrameOrientation`, :class:`JointPosture`,
    :class:`JointLimits`, highest priority first; gravity : (3,) or None. Called as
    ``law(t, q, qd, ref=None)`` → τ (nv,); :meth:`terms` gives the parts. A task whose own
    Jacobian loses rank raises SingularityError.
    """

    model: _Robot
    tasks: tuple
    _: dataclasses.KW_ONLY
    gravity: object = None

    def __post_init__(self):
        _fixed_base(self.model, "TaskHierarchy")
        tasks = self.tasks
        if isinstance(tasks, _TASKS):
            tasks = (tasks,)
        if not isinstance(tasks, (tuple, list)) or not tasks:
            raise InvalidInputError("tasks must be a non-empty sequence of task objects "
                                    "(FramePosition, FrameOrientation, JointPosture, JointLimits)")
        for i, task in enumerate(tasks):
            if not isinstance(task, _TASKS):
                raise InvalidInputError(f"tasks[{i}] is a {type(task).__name__}, not a task "
                                        "(FramePosition, FrameOrientation, JointPosture, "
                                        "JointLimits)")
        gains = tuple(task._check(self.model) for task in tasks)
        object.__setattr__(self, "tasks", tuple(tasks))
        object.__setattr__(self, "_gains", gains)
        object.__setattr__(self, "gravity", _gravity(self.gravity))

    @property
    def nv(self):
        return self.model.nv

    def terms(self, t, q, qd, ref=None) -> HierarchyTerms:
        """:class:`HierarchyTerms` at time t, measured q, q̇ (nv,) and ``ref`` (the posture of
        a ``JointPosture(None, ...)``)."""
        from ..dynamics import mass_matrix, nonlinear_effects
        r, n = self.model, self.model.nv
        q, qd = _vector(q, n, "q"), _vector(qd, n, "qd")
        for name, a in (("q", q), ("qd", qd)):
            if not np.isfinite(a).all():
                fail(NONFINITE, name, a)
        M = mass_matrix(r, q)
        h = nonlinear_effects(r, q, qd, gravity=self.gravity)
        Minv = np.linalg.inv(M)
        Minv = 0.5 * (Minv + Minv.T)
        cache = {}

        def frames(name):
            if name not in cache:
                cache[name] = _Frame(r, q, qd, name)
            return cache[name]

        N = np.eye(n)
        acc_tau = np.zeros(n)
        out = ([], [], [], [])
        for i, (task, K) in enumerate(zip(self.tasks, self._gains)):
            J, Jdqd, acc, e = task._terms(r, t, q, qd, ref, frames, K)
            out[1].append(J)
            out[2].append(N.copy())
            out[3].append(e)
            if J.shape[0] == 0:
                out[0].append(np.zeros(n))
                continue
            label = f"tasks[{i}] ({type(task).__name__}" + \
                (f" of {task.frame!r})" if hasattr(task, "frame") else ")")
            if i > 0 and isinstance(task, (FramePosition, FrameOrientation)):
                _inverse(J @ Minv @ J.T, label, True)     # the task itself must be regular
            Jt = J @ N
            Lam = _inverse(Jt @ Minv @ Jt.T, label, i == 0)
            tau_i = Jt.T @ (Lam @ (acc - Jdqd - J @ (Minv @ acc_tau)))
            acc_tau = acc_tau + tau_i
            out[0].append(tau_i)
            N = N - Minv @ Jt.T @ Lam @ Jt
        return HierarchyTerms(acc_tau + h, *out, M, h)

    def __call__(self, t, q, qd, ref=None, eint=None):
        """τ (nv,) at measured q, q̇ (nv,) (``ref``: the posture of a JointPosture(None, ...))."""
        return self.terms(t, q, qd, ref).tau
