"""Velocity-input control (MR 11.3): feedforward plus PI feedback for robots whose joints take
velocity commands, in joint space and in task space, and its kinematic closed loop.

* :class:`JointVelocity` — θ̇ = θ̇_d + K_p θ_e + K_i ∫θ_e, θ_e = θ_d − θ (MR eqs. 11.11–11.13);
  with K_i = 0 the error obeys θ̇_e + K_p θ_e = 0 (time constant 1/K_p), with K_i it obeys
  θ̈_e + K_p θ̇_e + K_i θ_e = 0 (MR 11.3.1.2).
* :class:`TaskSpaceVelocity` — V_b = [Ad_{X⁻¹X_d}] V_d + K_p X_e + K_i ∫X_e, [X_e] = log(X⁻¹X_d)
  (MR eq. 11.16, MR 13.5's ``FeedbackControl``), then θ̇ = J_b† V_b. For a constant X_d,
  K_i = 0 and a scalar K_p, X_e(t) = e^{−K_p t} X_e(0): the frame moves along the geodesic
  (MR 11.3.2). :func:`desired_twist` gives V_d from (X_d, X_d,next, Δt).
* :func:`simulate_velocity_control` — the kinematic plant θ̇ = u under either law (or a
  Python callable), with velocity saturation, seeded measurement noise and a delay.

Name mapping to MR's code: ``FeedbackControl(X, Xd, Xd_next, Kp, Ki, dt)`` =
``TaskSpaceVelocity(model, Kp, Ki).twist(X, Xd, desired_twist(Xd, Xd_next, dt),
eint=eint + X_e dt)`` (MR's integral term is K_i (eint + X_e Δt)). The task-space law is named
apart from :class:`mantis.kinematics.inverse.TaskVelocity` (a multi-task IK result).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .._result import Result, Status
from .._validate import NONFINITE, count, fail, positive, to_float
from ..errors import InvalidInputError, MantisError, ShapeError, SingularityError
from ..model.robot import Robot as _Robot, not_robot as _not_robot
from .closed_loop import _joint_limits, _noise_std
from .laws import _definite, _fixed_base, _gain, _matrix, _vector

__all__ = ["JointVelocity", "TaskSpaceVelocity", "desired_twist", "simulate_velocity_control",
           "VelocityControlResult", "VelocityControlStatus"]

#: an undamped J_b† needs σ_min > RTOL σ_max (otherwise SingularityError)
RTOL = 1e-8


def _psd(K, name, n):
    a = _gain(K, name, n)
    _definite(a, name, False)
    return a


def _finite(a, name):
    if not np.isfinite(a).all():
        fail(NONFINITE, name, a)
    return a


def _poses(x, name):
    """x as a finite (..., 4, 4) float array (the transform check is done by the spatial calls)."""
    a = to_float(x, name)
    if a.ndim < 2 or a.shape[-2:] != (4, 4):
        raise ShapeError(name, "(..., 4, 4)", a.shape)
    return _finite(a, name)


def _spatial(f, name, *args):
    """f(*args) with a non-transform reported under ``name``."""
    try:
        return f(*args)
    except InvalidInputError as e:
        raise InvalidInputError(f"{name}: {e}") from None


def _transform(X, name):
    """InvalidInputError naming ``name`` unless X (..., 4, 4) is a homogeneous transform."""
    from ..spatial import log6
    _spatial(log6, name, X)
    return X


def desired_twist(X_d, X_d_next, dt):
    """V_d (..., 6): the constant body twist that carries X_d (..., 4, 4) to X_d,next in Δt,
    [V_d] = log(X_d⁻¹ X_d,next) / Δt (MR 13.5, ``FeedbackControl``; MR eq. 11.16's
    [V_d] = X_d⁻¹ Ẋ_d as Δt → 0). Leading axes broadcast."""
    from ..spatial import inv_transform, log6
    a, b = _poses(X_d, "X_d"), _poses(X_d_next, "X_d_next")
    dt = positive(dt, "dt")
    try:
        lead = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    except ValueError:
        raise ShapeError("X_d_next", f"leading axes broadcastable with {a.shape[:-2]}",
                         b.shape) from None
    a, b = np.broadcast_to(a, lead + (4, 4)), np.broadcast_to(b, lead + (4, 4))
    _transform(a, "X_d")
    _transform(b, "X_d_next")
    return log6(inv_transform(a) @ b) / dt


class TaskCommand(NamedTuple):
    """What :meth:`TaskSpaceVelocity.command` computes: joint velocities qd (nv,), the commanded
    body twist V_b (6,), the error X_e (6,) and σ_min, the smallest singular value of J_b."""

    qd: np.ndarray
    V_b: np.ndarray
    X_e: np.ndarray
    sigma_min: float


@dataclass(frozen=True, eq=False)
class JointVelocity:
    """Joint velocity control θ̇ = θ̇_d + K_p θ_e + K_i ∫θ_e, θ_e = θ_d − θ (MR 11.3.1,
    eqs. 11.11–11.13): feedforward-only (K_p = 0), P (error time constant 1/K_p) or PI.

    kp, ki : scalar, (n,) or (n, n) symmetric positive semi-definite (default ki = 0). Called as
    ``law(t, q, ref, eint=None)`` → θ̇ (n,) with ref = θ_d (n,) or (θ_d, θ̇_d) and eint = ∫θ_e.
    """

    kp: np.ndarray
    ki: np.ndarray = 0.0
    model = None

    def __post_init__(self):
        object.__setattr__(self, "kp", _psd(self.kp, "kp", None))
        object.__setattr__(self, "ki", _psd(self.ki, "ki", None))

    def _gains(self, n):
        return _matrix(self.kp, n, "kp"), _matrix(self.ki, n, "ki")

    def __call__(self, t, q, ref, eint=None):
        """θ̇ (n,) at measured θ = q (n,), reference ref = θ_d or (θ_d, θ̇_d), eint (n,)."""
        q = to_float(q, "q")
        if q.ndim != 1:
            raise ShapeError("q", "(n,)", q.shape)
        n = q.shape[0]
        qr, vr = _joint_ref(ref, n)
        z = np.zeros(n) if eint is None else _vector(eint, n, "eint")
        for name, a in (("q", q), ("ref", qr), ("ref", vr), ("eint", z)):
            _finite(a, name)
        Kp, Ki = self._gains(n)
        return vr + Kp @ (qr - q) + Ki @ z


def _joint_ref(ref, n):
    if isinstance(ref, (tuple, list)) and len(ref) in (1, 2, 3) and np.ndim(ref[0]) >= 1:
        parts = [_vector(r, n, f"ref[{i}]") for i, r in enumerate(ref[:2])]
    else:
        parts = [_vector(ref, n, "ref")]
    if len(parts) == 1:
        parts.append(np.zeros(n))
    return parts


@dataclass(frozen=True, eq=False)
class TaskSpaceVelocity:
    """Task-space velocity control (MR 11.3.2, eq. 11.16; MR 13.5 ``FeedbackControl``):
    V_b = [Ad_{X⁻¹X_d}] V_d + K_p X_e + K_i ∫X_e, [X_e] = log(X⁻¹X_d), θ̇ = J_b† V_b.

    model : fixed-base Robot; kp, ki : scalar, (6,) or (6, 6) symmetric positive
    semi-definite (rows [ω; v]); frame : name (default ``model.ee``); damping : λ ≥ 0 of the
    damped least-squares inverse J_bᵀ(J_b J_bᵀ + λ²)⁻¹ (0: the pseudo-inverse, and
    SingularityError when J_b loses rank, σ_min ≤ 1e-8 σ_max). Called as
    ``law(t, q, ref, eint=None)`` → θ̇ (nv,) with ref = X_d (4, 4) or (X_d, V_d (6,)).
    """

    model: _Robot
    kp: np.ndarray
    ki: np.ndarray = 0.0
    _: dataclasses.KW_ONLY
    frame: object = None
    damping: float = 0.0

    def __post_init__(self):
        if not isinstance(self.model, _Robot):
            _not_robot(self.model)
        _fixed_base(self.model, "TaskSpaceVelocity")
        object.__setattr__(self, "kp", _psd(self.kp, "kp", 6))
        object.__setattr__(self, "ki", _psd(self.ki, "ki", 6))
        object.__setattr__(self, "damping", positive(self.damping, "damping", zero=True))
        frame = self.model.ee if self.frame is None else self.frame
        if not isinstance(frame, str) or frame not in self.model.frame_names:
            raise InvalidInputError(f"frame {frame!r} is not a frame of {self.model.name!r}")
        object.__setattr__(self, "frame", frame)
        object.__setattr__(self, "_Kp", _matrix(self.kp, 6, "kp"))
        object.__setattr__(self, "_Ki", _matrix(self.ki, 6, "ki"))

    @property
    def nv(self):
        return self.model.nv

    def twist(self, X, X_d, V_d=None, eint=None):
        """(V_b, X_e), each (..., 6): the commanded body twist and the error of the pose X
        (..., 4, 4) towards X_d (..., 4, 4), with the desired body twist V_d (..., 6)
        (default 0) and eint = ∫X_e (..., 6) (default 0) (MR eq. 11.16)."""
        from ..spatial import adjoint, inv_transform, log6
        X, X_d = _poses(X, "X"), _poses(X_d, "X_d")
        try:
            lead = np.broadcast_shapes(X.shape[:-2], X_d.shape[:-2])
        except ValueError:
            raise ShapeError("X_d", f"leading axes broadcastable with {X.shape[:-2]}",
                             X_d.shape) from None
        vecs = []
        for name, v in (("V_d", V_d), ("eint", eint)):
            v = np.zeros(6) if v is None else to_float(v, name)
            if v.ndim < 1 or v.shape[-1] != 6:
                raise ShapeError(name, "(..., 6)", v.shape)
            vecs.append(_finite(v, name))
        _transform(X, "X")
        _transform(X_d, "X_d")
        T_err = inv_transform(X) @ X_d
        X_e = log6(T_err)
        AdVd = np.einsum("...ij,...j->...i", adjoint(T_err), vecs[0])
        V = AdVd + np.einsum("ij,...j->...i", self._Kp, X_e) + \
            np.einsum("ij,...j->...i", self._Ki, vecs[1])
        return V, np.broadcast_to(X_e, np.broadcast_shapes(lead + (6,), V.shape)).copy()

    def _solve(self, J, V):
        """θ̇ = J† V (damped or not) and σ_min of J."""
        U, s, Vt = np.linalg.svd(J, full_matrices=False)
        lam = self.damping
        smin = float(s[-1]) if s.size else 0.0
        if lam > 0.0:
            inv = s / (s * s + lam * lam)
        else:
            if not smin > RTOL * float(s[0]):
                raise SingularityError(
                    f"the body Jacobian of {self.frame!r} is singular at q (σ_min = {smin:.3g}): "
                    "J_b† does not exist; pass damping > 0 for a damped least-squares inverse")
            inv = 1.0 / s
        return Vt.T @ (inv * (U.T @ V)), smin

    def _command(self, q, X_d, V_d, z):
        """The unchecked core: (θ̇, V_b, X_e, σ_min) at q for (X_d, V_d), ∫X_e = z."""
        from ..kinematics.forward import fk
        from ..kinematics.jacobian import jacobian
        from ..spatial import adjoint, inv_transform, log6
        X = fk(self.model, q, self.frame)
        T_err = inv_transform(X) @ X_d
        X_e = log6(T_err)
        V = adjoint(T_err) @ V_d + self._Kp @ X_e + self._Ki @ z
        qd, smin = self._solve(jacobian(self.model, q, self.frame, ref="body"), V)
        return TaskCommand(qd, V, X_e, smin)

    def command(self, t, q, ref, eint=None) -> TaskCommand:
        """:class:`TaskCommand` (θ̇ (nv,), V_b (6,), X_e (6,), σ_min) at measured q (nv,), with
        ref = X_d (4, 4) or (X_d, V_d (6,)) and eint = ∫X_e (6,) (default 0)."""
        n = self.model.nv
        q = _finite(_vector(q, n, "q"), "q")
        X_d, V_d = _task_ref(ref)
        z = np.zeros(6) if eint is None else _finite(_vector(eint, 6, "eint"), "eint")
        _transform(X_d, "ref X_d")
        return self._command(q, X_d, V_d, z)

    def __call__(self, t, q, ref, eint=None):
        """θ̇ (nv,) = J_b† V_b at measured q (nv,) (see :meth:`command`)."""
        return self.command(t, q, ref, eint).qd


def _task_ref(ref):
    if isinstance(ref, (tuple, list)) and len(ref) == 2:
        X_d = _poses(ref[0], "ref X_d")
        V_d = _finite(_vector(ref[1], 6, "ref V_d"), "ref V_d")
    else:
        X_d, V_d = _poses(ref, "ref X_d"), np.zeros(6)
    if X_d.shape != (4, 4):
        raise ShapeError("ref X_d", "(4, 4)", X_d.shape)
    return np.ascontiguousarray(X_d), V_d


# ------------------------------------------------------------------------ closed loop
class VelocityControlStatus(Status):
    """How :func:`simulate_velocity_control` ended; arrays stop at the last sample reached."""

    SUCCESS = "completed", "completed: the run reached t_final"
    DIVERGED = "diverged", "stopped: the state or the command became NaN or inf"
    SINGULAR = "singular", ("stopped: the task Jacobian lost rank (the undamped inverse does "
                            "not exist; use damping > 0)")
    CONTROLLER_FAILED = "controller failed", "stopped: the controller returned NaN or inf"


@dataclass(repr=False)
class VelocityControlResult(Result):
    """Samples at t_j = j dt, j = 0 … N of a velocity-controlled run (MR 11.3).

    t (N+1,); q (N+1, nv) the true configuration; u (N+1, nv) the applied (saturated) joint
    velocity held over step j, u_command the law's; saturated (N+1, nv) bool; for a joint law
    q_ref and error = q_ref − q (N+1, nv) (X_d, X_e None); for :class:`TaskSpaceVelocity` X_d
    (N+1, 4, 4), X_e (N+1, 6) and sigma_min (N+1,) of J_b (q_ref, error None); status
    :class:`VelocityControlStatus`.
    """

    t: np.ndarray
    q: np.ndarray
    u: np.ndarray
    u_command: np.ndarray
    saturated: np.ndarray
    status: VelocityControlStatus
    q_ref: np.ndarray | None = None
    error: np.ndarray | None = None
    X_d: np.ndarray | None = None
    X_e: np.ndarray | None = None
    sigma_min: np.ndarray | None = None

    _status_type = VelocityControlStatus
    _repr_fields = ("t", "q", "u")


def _joint_reference(reference, n, tj, dt):
    """ref(j, t) -> (θ_d, θ̇_d) from a trajectory, a callable, arrays or a setpoint."""
    N1 = tj.shape[0]
    if hasattr(reference, "sample") and callable(reference.sample):
        def sample(t):
            parts = reference.sample(t)
            return [to_float(parts[i], "reference.sample(t)") for i in range(2)]
        Q, V = sample(tj)
        for a in (Q, V):
            if a.shape != (N1, n):
                raise ShapeError("reference.sample(t)", f"({N1}, {n})", a.shape)
            _finite(a, "reference.sample(t)")

        def at(j, t):
            if t == tj[j]:
                return Q[j], V[j]
            qr, vr = sample(t)
            return _finite(_vector(qr, n, "reference.sample(t)"), "reference"), \
                _finite(_vector(vr, n, "reference.sample(t)"), "reference")
        return at, Q
    if callable(reference):
        def at(j, t):
            out = reference(t)
            qr, vr = _joint_ref(out, n)
            return _finite(qr, "reference(t)"), _finite(vr, "reference(t)")
        return at, np.array([at(j, t)[0] for j, t in enumerate(tj)])
    R = np.zeros((2, N1, n))
    parts = reference if isinstance(reference, (tuple, list)) and 1 <= len(reference) <= 2 and \
        all(np.ndim(r) >= 1 for r in reference) else [reference]
    for i, r in enumerate(parts):
        a = to_float(r, "reference" if len(parts) == 1 else f"reference[{i}]")
        if a.shape not in ((n,), (N1, n)):
            raise ShapeError("reference", f"({n},) or ({N1}, {n}), a tuple of those, a "
                             "trajectory or a callable", a.shape)
        R[i] = _finite(a, "reference")
    return (lambda j, t: (R[0, j], R[1, j])), R[0]


def _task_reference(reference, tj, dt, hold):
    """ref(j, t) -> (X_d, V_d) from a callable t -> X_d or (X_d, V_d), (N+1, 4, 4) or (4, 4)."""
    from ..spatial import inv_transform, log6
    N1 = tj.shape[0]
    if callable(reference):
        def pose(t):
            out = reference(t)
            two = isinstance(out, (tuple, list)) and len(out) == 2
            X, V = _task_ref(out)
            _transform(X, "reference(t)")
            return X, (V if two else None)

        def at(j, t):
            X, V = pose(t)
            if V is None:       # MR 13.5: the twist that reaches X_d(t + δ) in δ
                d = dt if hold else 1e-6
                V = log6(inv_transform(X) @ pose(t + d)[0]) / d
            return X, V
        return at, np.array([pose(t)[0] for t in tj])
    X = _poses(reference, "reference")
    if X.shape == (4, 4):
        _transform(X, "reference")
        return (lambda j, t: (X, np.zeros(6))), np.broadcast_to(X, (N1, 4, 4))
    if X.shape != (N1, 4, 4):
        raise ShapeError("reference", f"(4, 4), ({N1}, 4, 4) or a callable t -> X_d", X.shape)
    V = np.zeros((N1, 6))
    if N1 > 1:
        _transform(X, "reference")
        V[:-1] = desired_twist(X[:-1], X[1:], dt)
        V[-1] = V[-2]
    return (lambda j, t: (X[j], V[j])), X


def simulate_velocity_control(robot, q0, law, reference, t_final, *, dt=1e-3, substeps=1,
                              method="rk4", hold=True, velocity_limit=None, noise=0.0, seed=None,
                              delay=0, max_steps=10**7) -> VelocityControlResult:
    """Simulate the kinematic plant θ̇ = u under a velocity-input law (MR 11.3) over
    [0, t_final]; a Python loop (one law evaluation per step or stage), not batched.

    Per control step j: the law sees θ of step max(j − delay, 0) plus seeded Gaussian noise,
    u = clip(u_cmd, ±velocity_limit) (``saturated`` flags clipped joints), the error integral
    z += dt e (frozen on saturated joints; for a task law while any joint saturates), then
    θ advances with u held over the period. A held u makes θ̇ constant, so every ``method``
    integrates it exactly. With ``hold=False`` the law is instead evaluated at every
    integrator stage (the continuous-time loop θ̇ = u(t, θ), integrated with ``method`` in
    ``substeps`` steps per period; needs delay = 0): this is what MR 11.3's closed forms describe.

    Parameters
    ----------
    robot : fixed-base Robot. q0 : (nv,) finite.
    law : :class:`JointVelocity`, :class:`TaskSpaceVelocity` or a callable ``law(t, q, ref) ->
        u (nv,)`` with ref = (θ_d, θ̇_d) (nv,) each.
    reference : joint laws: a trajectory (``sample(t) -> (q, qd, ...)``), a callable
        t -> θ_d or (θ_d, θ̇_d), a (nv,) setpoint or (N+1, nv) samples, or a tuple
        (θ_d, θ̇_d) of those; :class:`TaskSpaceVelocity`: a callable t -> X_d (4, 4) or (X_d, V_d),
        an (N+1, 4, 4) array (V_d from consecutive samples, :func:`desired_twist`) or a
        constant (4, 4).
    t_final : > 0; N = ceil(t_final / dt − 1e-9). dt : control period > 0.
    substeps : ≥ 1; method : "rk4" | "euler"; hold : see above.
    velocity_limit : scalar or (nv,) (default the robot's velocity limits; ≤ 0 or inf: none).
    noise : std of the measurement noise on θ (scalar or (nv,)); seed : its generator.
    delay : control periods of measurement delay (int ≥ 0). max_steps : bound on N.

    Returns
    -------
    VelocityControlResult; a run that blows up stops with status DIVERGED, an undamped task
    law at a singularity with SINGULAR (arrays cut at the last good sample, no NaNs).
    """
    _fixed_base(robot, "simulate_velocity_control")
    n = robot.nv
    q0 = _finite(_vector(q0, n, "q0"), "q0")
    if method not in ("rk4", "euler"):
        raise InvalidInputError(f"method must be 'rk4' or 'euler', got {method!r}")
    if hold not in (True, False):
        raise InvalidInputError(f"hold must be True or False, got {hold!r}")
    dt = positive(dt, "dt")
    t_final = positive(t_final, "t_final")
    max_steps = count(max_steps, "max_steps", 1, 2**62)
    if not t_final / dt <= max_steps:
        raise InvalidInputError(f"t_final / dt = {t_final / dt:g} control steps, more than "
                                f"max_steps = {max_steps}")
    N = max(1, int(math.ceil(t_final / dt - 1e-9)))
    substeps = count(substeps, "substeps", 1, 10**6)
    delay = count(delay, "delay", 0, 10**9)
    if delay and not hold:
        raise InvalidInputError("delay needs hold=True (a delayed continuous-time law is not "
                                "defined at the integrator stages)")
    task = isinstance(law, TaskSpaceVelocity)
    if task:
        if law.model.nv != n:
            raise ShapeError("law.model", f"a robot with nv = {n}", (law.model.nv,))
    elif not isinstance(law, JointVelocity) and not callable(law):
        raise InvalidInputError("law must be JointVelocity, TaskSpaceVelocity or a callable "
                                "law(t, q, ref) -> u (nv,)")
    VL = _joint_limits(velocity_limit, robot.velocity_limit, n, "velocity_limit")
    sd = _noise_std(noise, n, "noise")
    tj = dt * np.arange(N + 1)
    NZ = np.zeros((N + 1, n))
    if (sd > 0).any():
        from .._validate import rng
        NZ = rng(seed).standard_normal((N + 1, n)) * sd
    if task:
        ref_at, REF = _task_reference(reference, tj, dt, hold)
        nz = 6
    else:
        ref_at, REF = _joint_reference(reference, n, tj, dt)
        nz = n
        if isinstance(law, JointVelocity):
            Kp, Ki = law._gains(n)
    name = getattr(law, "__name__", type(law).__name__)

    def evaluate(t, j, qm, z):
        """(u_cmd, e, σ_min) at measured qm; raises _Stop on a blown-up state or command."""
        if not (np.isfinite(qm).all() and np.isfinite(z).all()):
            raise _Stop(VelocityControlStatus.DIVERGED)
        r = ref_at(j, t)
        if task:
            c = law._command(qm, r[0], r[1], z)
            if not np.isfinite(c.qd).all():
                raise _Stop(VelocityControlStatus.DIVERGED)
            return c.qd, c.X_e, c.sigma_min
        e = r[0] - qm
        if isinstance(law, JointVelocity):
            u = r[1] + Kp @ e + Ki @ z
            if not np.isfinite(u).all():
                raise _Stop(VelocityControlStatus.DIVERGED)
            return u, e, None
        try:
            out = law(t, qm.copy(), (r[0].copy(), r[1].copy()))
        except MantisError:
            raise
        except Exception as ex:
            raise InvalidInputError(f"the controller {name} raised {type(ex).__name__} at "
                                    f"t = {t:g}: {ex}") from ex
        a = to_float(out, f"controller {name}(t, q, ref)")
        if a.shape != (n,):
            raise ShapeError(f"controller {name}(t, q, ref)", f"({n},)", a.shape)
        if not np.isfinite(a).all():
            raise _Stop(VelocityControlStatus.CONTROLLER_FAILED)
        return a, e, None

    def rate(t, j, qm, z):
        """(u, ż) of the continuous loop at a stage."""
        u_cmd, e, _ = evaluate(t, j, qm, z)
        return np.clip(u_cmd, -VL, VL), _freeze(e, np.abs(u_cmd) > VL, task)

    Q, U, UC = np.zeros((N + 1, n)), np.zeros((N + 1, n)), np.zeros((N + 1, n))
    SAT = np.zeros((N + 1, n), dtype=bool)
    E = np.zeros((N + 1, nz))
    SM = np.zeros(N + 1) if task else None
    Q[0] = q0
    q, z = q0.copy(), np.zeros(nz)
    status, k = VelocityControlStatus.SUCCESS, N + 1
    exact = delay == 0 and not NZ.any()
    with np.errstate(over="ignore", invalid="ignore"):   # a blow-up ends as DIVERGED
        for j in range(N + 1):
            t = tj[j]
            try:
                u_cmd, e, smin = evaluate(t, j, Q[max(j - delay, 0)] + NZ[j], z)
                UC[j] = u_cmd
                SAT[j] = np.abs(u_cmd) > VL
                U[j] = np.clip(u_cmd, -VL, VL)
                if task:
                    SM[j] = smin
                    E[j] = e if exact else law._command(q, *ref_at(j, t), z).X_e
                else:
                    E[j] = ref_at(j, t)[0] - q
                if j == N:
                    break
                if hold:
                    q = q + dt * U[j]
                    z = z + dt * _freeze(e, SAT[j], task)
                else:
                    q, z = _integrate(rate, t, j, q, z, dt / substeps, substeps, method, NZ[j])
                if not (np.isfinite(q).all() and np.isfinite(z).all()):
                    status, k = VelocityControlStatus.DIVERGED, j + 1   # sample j is good
                    break
                Q[j + 1] = q
            except _Stop as s:      # no command at step j: keep the samples before it
                status, k = s.status, j
                break
            except SingularityError:
                status, k = VelocityControlStatus.SINGULAR, j
                break
    k = max(k, 1)
    out = dict(t=tj[:k], q=Q[:k], u=U[:k], u_command=UC[:k], saturated=SAT[:k], status=status)
    if task:
        out.update(X_d=np.array(REF[:k]), X_e=E[:k], sigma_min=SM[:k])
    else:
        out.update(q_ref=np.array(REF[:k]), error=E[:k])
    return VelocityControlResult(**out)


def _freeze(e, sat, task):
    """The integrand with saturated joints frozen (for a task law: all, while any saturates)."""
    if not sat.any():
        return e
    return np.zeros_like(e) if task else np.where(sat, 0.0, e)


class _Stop(Exception):
    def __init__(self, status):
        self.status = status


def _integrate(rate, t, j, q, z, h, substeps, method, nz):
    """``substeps`` steps of RK4 or Euler of (θ̇, ż) = rate(t, θ + noise, z)."""
    for i in range(substeps):
        s = t + i * h
        k1q, k1z = rate(s, j, q + nz, z)
        if method == "euler":
            q, z = q + h * k1q, z + h * k1z
            continue
        k2q, k2z = rate(s + h / 2, j, q + h / 2 * k1q + nz, z + h / 2 * k1z)
        k3q, k3z = rate(s + h / 2, j, q + h / 2 * k2q + nz, z + h / 2 * k2z)
        k4q, k4z = rate(s + h, j, q + h * k3q + nz, z + h * k3z)
        q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        z = z + h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
    return q, z
