"""A contact environment for closed-loop simulation: stiff spring–damper walls (MR 11.5–11.7).

A :class:`Wall` is the plane {x : n·(x − p) ≥ 0 free} touched by one point of the robot, the
point ``offset`` of ``frame`` (default the end effector). With penetration d = −n·(x − p) > 0
it pushes on the robot with the unilateral spring–damper force

    f = n max(0, k d − b n·ẋ)            (world axes, applied at the contact point),

joint torque J_cᵀ f with J_c the (3, nv) Jacobian of the point's world velocity (the bottom
rows of the hybrid Jacobian, moved to the point). :func:`~mantis.control.simulate_control`
evaluates it inside the plant at every integrator stage (``environment=wall`` or a tuple of
walls); its force sensor reads the total contact force (plus optional noise).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import NONFINITE, fail, to_float
from ..errors import InvalidInputError, ShapeError

__all__ = ["Wall", "contact_force"]


def _vec3(x, name):
    a = to_float(x, name)
    if a.shape != (3,):
        raise ShapeError(name, "(3,)", a.shape)
    if not np.isfinite(a).all():
        fail(NONFINITE, name, a)
    a = a.copy()
    a.flags.writeable = False
    return a


def unit_normal(x, name="normal"):
    """(3,) unit vector; InvalidInputError for a zero or non-unit one (|n| − 1 > 1e-6)."""
    n = _vec3(x, name)
    r = float(np.linalg.norm(n))
    if not abs(r - 1.0) <= 1e-6:
        raise InvalidInputError(f"{name} must be a unit vector, got |{name}| = {r:.6g}")
    return n


def _scalar(x, name):
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {type(x).__name__}") from None
    if not (math.isfinite(v) and v >= 0.0):
        raise InvalidInputError(f"{name} must be finite and ≥ 0, got {v:g}")
    return v


@dataclass(frozen=True, eq=False)
class Wall:
    """A stiff unilateral wall {x : n·(x − p) ≥ 0 free} (MR 11.5 environment model).

    point : (3,) a point p of the plane (world); normal : (3,) unit n pointing to the free side;
    stiffness k ≥ 0 [N/m] (default 1e4); damping b ≥ 0 [N s/m] (default None: 2√k, critical
    for a unit mass); frame : the robot frame carrying the contact point (default the end
    effector); offset : (3,) the contact point in that frame.
    """

    point: np.ndarray
    normal: np.ndarray
    stiffness: float = 1e4
    damping: object = None
    frame: object = None
    offset: object = (0.0, 0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "point", _vec3(self.point, "point"))
        object.__setattr__(self, "normal", unit_normal(self.normal))
        k = _scalar(self.stiffness, "stiffness")
        object.__setattr__(self, "stiffness", k)
        b = 2.0 * math.sqrt(k) if self.damping is None else _scalar(self.damping, "damping")
        object.__setattr__(self, "damping", b)
        object.__setattr__(self, "offset", _vec3(self.offset, "offset"))
        if self.frame is not None and not isinstance(self.frame, str):
            raise InvalidInputError(f"frame must be a frame name or None, got "
                                    f"{type(self.frame).__name__}")

    def penetration(self, x):
        """d = −n·(x − p) for points x (..., 3) (positive inside the wall)."""
        return -(np.asarray(x, float) - self.point) @ self.normal

    def force(self, x, xd):
        """f (..., 3) on the robot at contact points x with velocities ẋ (..., 3), world axes."""
        x, xd = np.asarray(x, float), np.asarray(xd, float)
        d = self.penetration(x)
        s = np.where(d > 0, np.maximum(0.0, self.stiffness * d - self.damping * (xd @ self.normal)),
                     0.0)
        return s[..., None] * self.normal


def _walls(environment):
    if environment is None:
        return ()
    walls = (environment,) if isinstance(environment, Wall) else environment
    if not isinstance(walls, (tuple, list)) or not all(isinstance(w, Wall) for w in walls):
        raise InvalidInputError("environment must be a Wall, a tuple of Walls or None, got "
                                f"{type(environment).__name__}")
    return tuple(walls)


def contact_point(robot, q, wall):
    """(x (3,), J_c (3, nv)): the wall's contact point on ``robot`` at q and its Jacobian."""
    from ..kinematics.forward import fk
    from ..kinematics.jacobian import jacobian
    frame = robot.ee if wall.frame is None else wall.frame
    T = fk(robot, q, frame)
    J = jacobian(robot, q, frame, ref="hybrid")
    r = T[:3, :3] @ wall.offset
    Jc = J[3:] - np.cross(r, J[:3].T).T      # v + ω × r = v − r × ω
    return T[:3, 3] + r, Jc


def contact_force(robot, q, qd, environment):
    """Total force (3,) that ``environment`` (a Wall or a tuple) applies on ``robot`` at the
    state (q, q̇) (nv,), world axes, and the joint torque (nv,) it produces (Σ J_cᵀ f)."""
    from .laws import _fixed_base, _vector
    _fixed_base(robot, "contact_force")
    q, qd = _vector(q, robot.nv, "q"), _vector(qd, robot.nv, "qd")
    for name, a in (("q", q), ("qd", qd)):
        if not np.isfinite(a).all():
            fail(NONFINITE, name, a)
    f, tau = np.zeros(3), np.zeros(robot.nv)
    for w in _walls(environment):
        x, Jc = contact_point(robot, q, w)
        fw = w.force(x, Jc @ qd)
        f += fw
        tau += Jc.T @ fw
    return f, tau


def pack(robot, environment):
    """PE = (E, EI, fd, idd, T, J6, Jc, tt, f) for the closed-loop kernel (no walls: E (0, 11))."""
    from .._kernels import task_control as _t
    walls = _walls(environment)
    n = robot.nv
    E = np.zeros((len(walls), _t.EW))
    EI = np.zeros(len(walls), np.int64)
    for i, w in enumerate(walls):
        frame = robot.ee if w.frame is None else w.frame
        if frame not in robot.frame_names:
            raise InvalidInputError(f"environment[{i}].frame {frame!r} is not a frame of "
                                    f"{robot.name!r}")
        EI[i] = robot.frame_index(frame)
        E[i, _t.E_P:_t.E_P + 3] = w.point
        E[i, _t.E_N:_t.E_N + 3] = w.normal
        E[i, _t.E_K] = w.stiffness
        E[i, _t.E_B] = w.damping
        E[i, _t.E_O:_t.E_O + 3] = w.offset
    return (E, EI, robot._fdata, robot._idata, np.zeros((4, 4)), np.zeros((6, n)),
            np.zeros((3, n)), np.zeros(n), np.zeros(3))
