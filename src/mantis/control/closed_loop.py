"""Closed-loop simulation of a joint-space controller on a robot (MR 11.4, 11.8 ``SimulateControl``).

:func:`simulate_control` runs a controller at its own rate 1/dt and integrates the plant over
``substeps`` integrator steps per control period with the torque held (MR's ``intRes``). The
library's laws (:class:`~mantis.control.PID`, :class:`~mantis.control.PDGravity`,
:class:`~mantis.control.ComputedTorque`) run inside one compiled kernel
(:func:`mantis._kernels.control.closed_loop`: no Python call per step; their model may differ
from the plant); any Python callable ``controller(t, q, qd, ref) -> tau (nv,)`` runs the same
loop interpreted (so do the task-space laws :class:`~mantis.control.OperationalSpace` and
:class:`~mantis.control.Impedance`, whose ``ref`` is the null-space posture). Per control step j:

1. measurement (q̃, q̃̇) = the state of step max(j − delay, 0) plus seeded Gaussian noise;
2. τ_cmd = law(t_j, q̃, q̃̇, r_j) with the reference r_j = (q_d, q̇_d, q̈_d)(t_j);
3. τ = clip(τ_cmd, −τ_max, τ_max) (the effort limits; ``saturated`` flags clipped joints);
4. the error integral z += dt (q_d − q̃), clamped to ±``i_limit`` and frozen on a saturated
   joint (anti-windup);
5. ``substeps`` steps of the integrator with τ held.

A run whose state or torque becomes NaN/inf stops with status ``DIVERGED`` and arrays cut at
the last sample reached (no NaNs past it). Position limits are not enforced here (use
:func:`mantis.dynamics.simulate` for end stops).

Name mapping to MR's code: ``SimulateControl(θ, θ̇, g, 0, Mlist, Glist, Slist, θ_d, θ̇_d,
θ̈_d, g̃, M̃list, G̃list, Kp, Ki, Kd, dt, intRes)`` = ``simulate_control(plant, θ, θ̇,
ComputedTorque(model, Kp, Kd, ki=Ki), (θ_d, θ̇_d, θ̈_d), N dt, dt=dt, substeps=intRes,
method="euler", saturate=False)`` (MR's θ_mat is ``q[1:]``; its integral term differs: K_i
(eint + e)); ``EulerStep`` = ``method="euler"``; ``ComputedTorque`` =
:class:`~mantis.control.ComputedTorque`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._kernels import control as _k
from .._result import Result, Status
from .._validate import NONFINITE, count, fail, positive, to_float
from ..errors import InvalidInputError, MantisError, ShapeError
from .laws import _Law, _fixed_base
from .task_space import _TaskLaw

__all__ = ["simulate_control", "ControlResult", "ControlStatus", "SaturationEvent"]

_METHODS = {"euler": _k.EULER, "semi_implicit": _k.SEMI_IMPLICIT, "rk4": _k.RK4}


class ControlStatus(Status):
    """How :func:`simulate_control` ended; arrays stop at the last sample reached."""

    SUCCESS = "completed", "completed: the run reached t_final"
    DIVERGED = "diverged", "stopped: the state or the torque became NaN or inf"
    DYNAMICS_FAILED = "dynamics failed", "stopped: the plant's forward dynamics reported an error"
    MODEL_FAILED = "model failed", "stopped: the controller's model reported an error"
    CONTROLLER_FAILED = "controller failed", "stopped: the controller returned NaN or inf"


@dataclass(frozen=True)
class SaturationEvent:
    """A joint's commanded torque reaching its limit: time, joint name, coordinate, side."""

    t: float
    joint: str
    coordinate: int
    side: str


@dataclass(repr=False)
class ControlResult(Result):
    """Samples at the control instants t_j = t0 + j dt, j = 0 … N (MR 11.8).

    t (N+1,); q, qd (N+1, nv) the true state; q_ref, qd_ref, qdd_ref the reference; error =
    q_ref − q; tau the applied (saturated) torque held over step j, tau_command the law's;
    saturated (N+1, nv) bool; events: :class:`SaturationEvent` list; status
    :class:`ControlStatus`; compiled: whether the law ran inside the compiled loop;
    contact_force (N+1, 3) the environment's force on the robot at each sample (world axes,
    zeros without an environment); sensed_force (N+1, 3) what the laws saw (the force of
    the delayed sample plus the sensor noise).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    error: np.ndarray
    tau: np.ndarray
    tau_command: np.ndarray
    saturated: np.ndarray
    status: ControlStatus
    events: list = field(default_factory=list)
    compiled: bool = True
    contact_force: np.ndarray = None
    sensed_force: np.ndarray = None

    _status_type = ControlStatus
    _repr_fields = ("t", "q", "tau", "events")

    def plot(self, *, axes=None):
        """Tracking error and torques against their limits (two matplotlib axes)."""
        import matplotlib.pyplot as plt
        if axes is None:
            _, axes = plt.subplots(2, 1, sharex=True)
        axes[0].plot(self.t, self.error)
        axes[0].set_ylabel("q_ref − q [rad]")
        axes[1].plot(self.t, self.tau)
        if self._limit is not None:
            for lim in np.unique(self._limit[np.isfinite(self._limit)]):
                axes[1].axhline(lim, ls=":", c="k")
                axes[1].axhline(-lim, ls=":", c="k")
        axes[1].set_ylabel("τ [N m]")
        axes[1].set_xlabel("t [s]")
        return axes

    _limit = None


def _references(reference, n, tj):
    """R (N+1, 3, n) from a trajectory (``.sample``), a (n,) setpoint or a tuple of arrays."""
    N1 = tj.shape[0]
    R = np.zeros((N1, 3, n))
    if hasattr(reference, "sample") and callable(reference.sample):
        parts = reference.sample(tj)
        for i in range(3):
            a = to_float(parts[i], "reference.sample(t)")
            if a.shape != (N1, n):
                raise ShapeError("reference.sample(t)", f"({N1}, {n})", a.shape)
            R[:, i] = a
    elif isinstance(reference, (tuple, list)) and 1 <= len(reference) <= 3 and all(
            np.ndim(r) >= 1 for r in reference):
        for i, r in enumerate(reference):
            a = to_float(r, f"reference[{i}]")
            if a.shape not in ((n,), (N1, n)):
                raise ShapeError(f"reference[{i}]", f"({n},) or ({N1}, {n})", a.shape)
            R[:, i] = a
    else:
        a = to_float(reference, "reference")
        if a.shape != (n,):
            raise ShapeError("reference", f"({n},) setpoint, a tuple of arrays or a trajectory",
                             a.shape)
        R[:, 0] = a
    if not np.isfinite(R).all():
        fail(NONFINITE, "reference", R)
    return R


def _joint_limits(x, default, n, name):
    """(n,) bounds from a scalar or (n,) ``x`` (None: ``default``, the robot's limits); a bound
    ≤ 0 or inf means none (inf)."""
    if x is None:
        a = np.array(default, dtype=float)
    else:
        a = to_float(x, name)
        if a.ndim > 1 or (a.ndim == 1 and a.shape != (n,)):
            raise ShapeError(name, f"a scalar or ({n},)", a.shape)
        if np.isnan(a).any():
            fail(NONFINITE, name, a)
        a = np.array(np.broadcast_to(a, (n,)), dtype=float)
    a[~(a > 0)] = np.inf
    return a


def _noise_std(x, n, name):
    a = to_float(x, name)
    if a.ndim > 1 or (a.ndim == 1 and a.shape != (n,)):
        raise ShapeError(name, f"a scalar or ({n},)", a.shape)
    if not np.isfinite(a).all() or (a < 0).any():
        raise InvalidInputError(f"{name} must be finite and ≥ 0")
    return np.broadcast_to(a, (n,))


def _takes_force(controller):
    import inspect
    try:
        p = inspect.signature(controller).parameters
    except (TypeError, ValueError):
        return False
    return "force" in p or any(a.kind is a.VAR_KEYWORD for a in p.values())


def _python_law(controller, n, law_obj):
    name = getattr(controller, "__name__", type(controller).__name__)
    task = isinstance(controller, _TaskLaw)
    force = task or _takes_force(controller)

    def law(LI, KP, KI, KD, DM, gm, W, t, q, qd, qr, vr, ar, z, u, zero, TP, j, fs, zt, dtc,
            tau):
        ref = (qr.copy(), vr.copy(), ar.copy())
        try:
            if task:
                k = controller._state_size
                out = controller(t, q.copy(), qd.copy(), ref,
                                 eint=zt[:k].copy() if k else None, force=fs.copy())
                controller._advance(zt, dtc, t, q, qd, fs.copy())
            elif law_obj:
                out = controller(t, q.copy(), qd.copy(), ref, eint=z.copy())
            elif force:
                out = controller(t, q.copy(), qd.copy(), ref, force=fs.copy())
            else:
                out = controller(t, q.copy(), qd.copy(), ref)
        except MantisError:
            raise
        except Exception as e:
            raise InvalidInputError(f"the controller {name} raised {type(e).__name__} at "
                                    f"t = {t:g}: {e}") from e
        a = to_float(out, f"controller {name}(t, q, qd, ref)")
        if a.shape != (n,):
            raise ShapeError(f"controller {name}(t, q, qd, ref)", f"({n},)", a.shape)
        tau[:] = a
        return 0
    return law


def simulate_control(robot, q0, qd0, controller, reference, t_final, *, dt=1e-3, substeps=1,
                     method="rk4", gravity=None, f_ext=None, saturate=True, tau_limit=None,
                     noise_q=0.0, noise_qd=0.0, seed=None, delay=0, compiled=True, t0=0.0,
                     max_steps=10**7, environment=None, noise_force=0.0) -> ControlResult:
    """Simulate ``robot`` under ``controller`` tracking ``reference`` from (q0, q̇0) over
    [t0, t0 + t_final] (MR 11.4, 11.8; MR's ``SimulateControl``; see the module docstring).

    Parameters
    ----------
    robot : fixed-base Robot, the plant (nq = nv).
    q0, qd0 : (nv,) finite.
    controller : a library law (PID, PDGravity, ComputedTorque; compiled loop) or a callable
        ``controller(t, q, qd, ref) -> tau (nv,)`` with ref = (q_d, q̇_d, q̈_d).
    reference : a Trajectory (anything with ``sample(t) -> (q, qd, qdd)``), sampled at the
        control instants; a (nv,) setpoint; or a tuple (q_d[, q̇_d[, q̈_d]]) of (nv,) or
        (N+1, nv) arrays.
    t_final : float > 0; N = ceil(t_final / dt − 1e-9) control steps.
    dt : control period > 0; substeps : integrator steps per period (MR's intRes, ≥ 1).
    method : "rk4" | "euler" (MR's EulerStep) | "semi_implicit".
    gravity : (3,) or None, the plant's gravity (the law's model has its own).
    f_ext : {frame: wrench [m, f] in that frame} constant, the wrench the robot exerts (MR's
        F_tip; the convention of :func:`~mantis.dynamics.simulate`).
    saturate : clip torques at ``tau_limit`` (default the robot's effort limits; a limit ≤ 0
        or inf means none). noise_q, noise_qd : standard deviations (scalar or (nv,)) of the
        Gaussian measurement noise, ``seed`` for its generator. delay : the law sees the state
        ``delay`` control periods old (an int ≥ 0).
    compiled : False runs a library law through the interpreted loop (for comparisons).
    max_steps : bound on N.
    environment : a :class:`~mantis.control.Wall`, a tuple of walls, or None: contact forces
        evaluated inside the plant at every integrator stage (MR 11.5–11.7); the laws that
        sense force (Impedance, ForceControl, HybridMotionForce, Admittance, JointImpedance, a
        callable with a ``force`` keyword) get the sensed contact force (3,) on the robot.
    noise_force : standard deviation (scalar or (3,)) of the force sensor's Gaussian noise.

    Returns
    -------
    ControlResult (arrays (N+1, nv), status, saturation events).
    """
    _fixed_base(robot, "simulate_control")
    n = robot.nv
    m = _METHODS.get(method) if isinstance(method, str) else None
    if m is None:
        raise InvalidInputError(f"method must be one of {sorted(_METHODS)}, got {method!r}")
    q0 = to_float(q0, "q0")
    qd0 = to_float(qd0, "qd0")
    for name, a in (("q0", q0), ("qd0", qd0)):
        if a.shape != (n,):
            raise ShapeError(name, f"({n},)", a.shape)
        if not np.isfinite(a).all():
            fail(NONFINITE, name, a)
    dt = positive(dt, "dt")
    t_final = positive(t_final, "t_final")
    N = t_final / dt
    max_steps = count(max_steps, "max_steps", 1, 2**62)
    if not N <= max_steps:
        raise InvalidInputError(f"t_final / dt = {N:g} control steps, more than max_steps = "
                                f"{max_steps}")
    N = max(1, int(math.ceil(N - 1e-9)))
    substeps = count(substeps, "substeps", 1, 10**6)
    delay = count(delay, "delay", 0, 10**9)
    try:
        t0 = float(t0)
    except (TypeError, ValueError):
        raise InvalidInputError(f"t0 must be a finite number, got {type(t0).__name__}") from None
    if not math.isfinite(t0):
        raise InvalidInputError(f"t0 must be a finite number, got {t0:g}")
    is_task = isinstance(controller, _TaskLaw)
    is_law = isinstance(controller, _Law) or is_task
    if not is_law and not callable(controller):
        raise InvalidInputError("controller must be a control law (PID, PDGravity, "
                                "ComputedTorque) or a callable controller(t, q, qd, ref) -> tau")
    tj = t0 + dt * np.arange(N + 1)
    R = np.ascontiguousarray(_references(reference, n, tj - t0))
    if saturate not in (True, False):
        raise InvalidInputError(f"saturate must be True or False, got {saturate!r}")
    TL = _joint_limits(tau_limit, robot.effort_limit, n, "tau_limit")
    if not saturate:
        TL[:] = np.inf
    sq = _noise_std(noise_q, n, "noise_q")
    sv = _noise_std(noise_qd, n, "noise_qd")
    sf = _noise_std(noise_force, 3, "noise_force")
    NZ = np.zeros((N + 1, 2 * n))
    NF = np.zeros((N + 1, 3))
    gen = None
    if (sq > 0).any() or (sv > 0).any() or (sf > 0).any():
        from .._validate import rng
        gen = rng(seed)
    if (sq > 0).any() or (sv > 0).any():
        NZ = gen.standard_normal((N + 1, 2 * n)) * np.concatenate([sq, sv])
    if (sf > 0).any():
        NF = gen.standard_normal((N + 1, 3)) * sf
    from ..dynamics.simulate import compiled_fd
    from .environment import pack as _pack_environment
    P, IP = compiled_fd(robot, gravity, f_ext)
    PE = _pack_environment(robot, environment)
    TP = (robot._fdata, robot._idata, np.zeros((1, 3, 3)), np.zeros((8, 3, 3)), np.zeros(12))
    ZT = np.zeros(6)
    if is_task:
        LI, KP, KI, KD, ZL, DM, gm, TP, ZT = controller._pack_task(n, tj, q0, qd0)
    elif is_law:
        LI, KP, KI, KD, ZL, DM, gm = controller._pack(n)
    else:
        LI, KP, KI, KD, ZL = (np.array([_k.LAW_PID], np.int64), np.zeros((n, n)),
                              np.zeros((n, n)), np.zeros((n, n)), np.full(n, np.inf))
        DM, gm = np.zeros((1, 32)), np.zeros(3)
    Q = np.zeros((N + 1, n))
    QD = np.zeros((N + 1, n))
    TAU = np.zeros((N + 1, n))
    TC = np.zeros((N + 1, n))
    SAT = np.zeros((N + 1, n), dtype=np.bool_)
    ST = np.zeros(1, np.int64)
    FE = np.zeros((N + 1, 3))
    FS = np.zeros((N + 1, 3))
    args = (P, IP, LI, KP, KI, KD, ZL, DM, gm, np.ascontiguousarray(q0), np.ascontiguousarray(qd0),
            t0, dt, substeps, m, R, NZ, delay, TL, Q, QD, TAU, TC, SAT, ST, TP, PE, NF, ZT, FE,
            FS)
    use_kernel = is_law and compiled is True
    if compiled not in (True, False):
        raise InvalidInputError(f"compiled must be True or False, got {compiled!r}")
    if use_kernel:
        st, k = _k.closed_loop(*args)
    else:
        st, k = _k.closed_loop_python(_python_law(controller, n, is_law), *args)
    st, k = int(st), int(k)
    status = {_k.ST_OK: ControlStatus.SUCCESS, _k.ST_NONFINITE: ControlStatus.DIVERGED,
              _k.ST_FD: ControlStatus.DYNAMICS_FAILED, _k.ST_MODEL: ControlStatus.MODEL_FAILED,
              _k.ST_CTRL: ControlStatus.CONTROLLER_FAILED}[st]
    if status is ControlStatus.DIVERGED:
        k -= 1          # the sample that went non-finite is not kept
    elif status is ControlStatus.CONTROLLER_FAILED and is_law:
        status = ControlStatus.DIVERGED   # a library law returns NaN/inf only on a blown-up state
    if status in (ControlStatus.DYNAMICS_FAILED, ControlStatus.MODEL_FAILED) and k > 0 and \
            not (np.isfinite(Q[k - 1]).all() and np.isfinite(QD[k - 1]).all()):
        status = ControlStatus.DIVERGED
    k = max(k, 1)
    names = list(robot.joint_names)
    events = []
    S = SAT[:k]
    start = S & ~np.vstack([np.zeros((1, n), bool), S[:-1]])
    for j, i in zip(*np.nonzero(start)):
        events.append(SaturationEvent(float(tj[j]), names[i] if i < len(names) else f"q{i}",
                                      int(i), "upper" if TC[j, i] > 0 else "lower"))
    res = ControlResult(t=tj[:k], q=Q[:k], qd=QD[:k], q_ref=R[:k, 0], qd_ref=R[:k, 1],
                        qdd_ref=R[:k, 2], error=R[:k, 0] - Q[:k], tau=TAU[:k],
                        tau_command=TC[:k], saturated=S, status=status, events=events,
                        compiled=use_kernel, contact_force=FE[:k], sensed_force=FS[:k])
    res._limit = TL
    return res
