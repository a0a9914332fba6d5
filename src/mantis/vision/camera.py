"""The pinhole camera with OpenCV's radial/tangential distortion (Corke 13.1, Zhang 2000 §3.3).

Pixels follow OpenCV: ``u = fx·x_d + s·y_d + cx``, ``v = fy·y_d + cy`` for the distorted
normalized coordinates ``(x_d, y_d)`` of a point ``(X, Y, Z)`` in the camera frame (z forward,
x right, y down), ``x = X/Z``, ``y = Y/Z``, ``r² = x² + y²``::

    x_d = x (1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2x²)
    y_d = y (1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2y²) + 2 p2 x y

Undistortion (pixels back to ``(x, y)``) inverts this by Newton's method to machine precision.
A camera is eye-in-hand when mounted on a robot frame (:func:`camera_pose` by FK) and
eye-to-hand when fixed in the world; :func:`project_world` projects world points for both.
"""
from __future__ import annotations

import math
from dataclasses import KW_ONLY, dataclass, field

import numpy as np

from .._kernels import vision as _k
from .._validate import NONFINITE, as_float, fail, flag, positive, real, to_float
from ..errors import InvalidInputError, ShapeError
from ..conventions import ROTATION_TOL
from ..kinematics.forward import fk

__all__ = ["Camera", "project", "back_project", "camera_pose", "project_world"]

#: coordinates beyond this magnitude overflow the squares the algorithms form
BIG = 1e100


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: intrinsics ``fx, fy, cx, cy`` (pixels), ``skew`` and OpenCV's
    distortion ``dist = (k1, k2, p1, p2[, k3])`` (None: no distortion); optional image size
    ``width × height`` in pixels for the visibility test (Corke 13.1, Zhang 2000).

    ``cam.K`` is the (3, 3) intrinsic matrix ``[[fx, s, cx], [0, fy, cy], [0, 0, 1]]``;
    ``cam.dist`` is stored as a 5-tuple (k3 = 0 when four are given) or None.

    >>> cam = Camera(800.0, 800.0, 320.0, 240.0, width=640, height=480)
    >>> uv, depth = project(cam, [0.1, -0.05, 2.0])
    >>> [round(float(c), 6) for c in uv], float(depth)
    ([360.0, 220.0], 2.0)
    """

    fx: float
    fy: float
    cx: float
    cy: float
    _: KW_ONLY
    skew: float = 0.0
    dist: tuple | None = None
    width: int | None = None
    height: int | None = None
    _prm: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "fx", positive(self.fx, "fx"))
        set_(self, "fy", positive(self.fy, "fy"))
        for name in ("cx", "cy", "skew"):
            v = real(getattr(self, name), name)
            if not math.isfinite(v):
                raise InvalidInputError(f"{name} must be finite, got {v:g}")
            set_(self, name, v)
        if self.dist is not None:
            d = to_float(self.dist, "dist")
            if d.shape not in ((4,), (5,)):
                raise ShapeError("dist", "(4,) or (5,): (k1, k2, p1, p2[, k3])", d.shape)
            if not np.isfinite(d).all():
                fail(NONFINITE, "dist", d)
            set_(self, "dist", tuple(float(v) for v in np.r_[d, 0.0][:5]))
        for name in ("width", "height"):
            v = getattr(self, name)
            if v is not None:
                if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or v <= 0:
                    raise InvalidInputError(f"{name} must be a positive int (pixels), got {v!r}")
                set_(self, name, int(v))
        if (self.width is None) != (self.height is None):
            raise InvalidInputError("give both width and height, or neither")
        prm = np.zeros(_k.N_PARAMS)
        prm[:5] = self.fx, self.fy, self.cx, self.cy, self.skew
        if self.dist is not None:
            prm[5:] = self.dist
        prm.flags.writeable = False
        set_(self, "_prm", prm)

    @classmethod
    def from_K(cls, K, dist=None, *, width=None, height=None) -> "Camera":
        """The camera of a (3, 3) intrinsic matrix ``K`` (upper triangular, K[2, 2] = 1)."""
        K = as_float(K, "K", (3, 3))
        if K.shape != (3, 3):
            raise ShapeError("K", "(3, 3)", K.shape)
        if not np.isfinite(K).all():
            fail(NONFINITE, "K", K)
        if K[1, 0] != 0 or K[2, 0] != 0 or K[2, 1] != 0 or K[2, 2] != 1:
            raise InvalidInputError("K must be upper triangular with K[2, 2] = 1")
        return cls(K[0, 0], K[1, 1], K[0, 2], K[1, 2], skew=K[0, 1], dist=dist, width=width,
                   height=height)

    @property
    def K(self) -> np.ndarray:
        """The (3, 3) intrinsic matrix."""
        return np.array([[self.fx, self.skew, self.cx], [0.0, self.fy, self.cy], [0, 0, 1.0]])

    @property
    def dist_coeffs(self) -> np.ndarray:
        """(5,) distortion (k1, k2, p1, p2, k3), zeros when there is none (OpenCV's distCoeffs)."""
        return self._prm[5:].copy()

    def normalize(self, uv) -> np.ndarray:
        """Pixels (..., 2) → undistorted normalized image coordinates (x, y) (..., 2)."""
        return _undistort(self, _points(uv, "uv", 2))

    def pixel(self, xy) -> np.ndarray:
        """Undistorted normalized coordinates (x, y) (..., 2) → pixels (..., 2) (distorts)."""
        xy = _points(xy, "xy", 2)
        P = np.concatenate([xy, np.ones(xy.shape[:-1] + (1,))], axis=-1)
        return _run(self, P, "xy")[0]

    def T_W_C(self, robot, q, frame, T_frame_C) -> np.ndarray:
        """(4, 4) (or (N, 4, 4)) world pose of this camera mounted on ``frame``: :func:`camera_pose`."""
        return camera_pose(robot, q, frame, T_frame_C)


def _points(x, name, n):
    a = as_float(x, name, (n,))
    if not np.isfinite(a).all():
        fail(NONFINITE, name, a)
    return a


def _run(cam, P, name):
    """(uv, depth, visible) of camera-frame points P (..., 3) through the kernel."""
    return _run_first(cam, P, name)[:3]


def _run_first(cam, P, name):
    """:func:`_run` and the flat index of the first point behind the camera (−1: none)."""
    lead = P.shape[:-1]
    flat = np.ascontiguousarray(P, dtype=np.float64).reshape(-1, 3)
    n = flat.shape[0]
    uv = np.empty((n, 2))
    depth = np.empty(n)
    vis = np.empty(n, dtype=np.bool_)
    w = float(cam.width) if cam.width is not None else 0.0
    h = float(cam.height) if cam.height is not None else 0.0
    first = np.empty(1, dtype=np.int64)
    st = _k.project_batch(flat, cam._prm, w, h, uv, depth, vis, first)
    if st:
        fail(st, name, P)
    return uv.reshape(lead + (2,)), depth.reshape(lead), vis.reshape(lead), int(first[0])


def poses(T, name, *, batch=True) -> np.ndarray:
    """``T`` as float (..., 4, 4) homogeneous transforms (a single (4, 4) unless ``batch``);
    ShapeError/InvalidInputError naming ``name`` otherwise."""
    a = as_float(T, name, (4, 4))
    if not batch and a.shape != (4, 4):
        raise ShapeError(name, "(4, 4)", a.shape)
    if not np.isfinite(a).all():
        fail(NONFINITE, name, a)
    if a.size and np.abs(a).max() > BIG:
        raise InvalidInputError(f"{name} is finite but too large to compute with")
    R = a[..., :3, :3]
    err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(initial=0.0)
    if (err > ROTATION_TOL or np.any(np.linalg.det(R) < 0)
            or np.any(a[..., 3, :] != np.array([0.0, 0.0, 0.0, 1.0]))):
        raise InvalidInputError(f"{name} is not a homogeneous transform (rotation block not "
                                "orthonormal or last row ≠ [0, 0, 0, 1])")
    return a


def inverse(T) -> np.ndarray:
    """T⁻¹ of (..., 4, 4) transforms (MR eq. 3.64), no checks."""
    R = np.swapaxes(T[..., :3, :3], -1, -2)
    out = np.zeros(T.shape)
    out[..., :3, :3] = R
    out[..., :3, 3] = -(R @ T[..., :3, 3:])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def _check_camera(cam):
    if not isinstance(cam, Camera):
        raise InvalidInputError(f"cam must be a mantis.vision.Camera, got {type(cam).__name__}")


def project(cam, p_C, *, return_visible=False):
    """Project camera-frame points ``p_C`` (..., 3) to pixels (Corke 13.1, Zhang 2000 eq. 1).

    Returns ``(uv, depth)``: uv (..., 2) pixels (distortion applied) and depth (...,) the z
    coordinate. Points behind the camera (z ≤ 0) raise InvalidInputError, unless
    ``return_visible=True``: then ``(uv, depth, visible)`` is returned, where visible (...,)
    is False for z ≤ 0 (their uv is the principal point, never NaN) and, when the camera has
    an image size, for pixels outside [0, width) × [0, height).
    """
    _check_camera(cam)
    ret = flag(return_visible, "return_visible")
    P = as_float(p_C, "p_C", (3,))
    uv, depth, vis, first = _run_first(cam, P, "p_C")
    if ret:
        return uv, depth, vis
    if first >= 0:
        idx = np.unravel_index(first, P.shape[:-1]) if P.ndim > 1 else (0,)
        raise InvalidInputError(f"p_C has points behind the camera (z ≤ 0, first at index "
                                f"{tuple(int(i) for i in idx)}); pass return_visible=True to "
                                "get a visibility mask instead")
    return uv, depth


def _distort_jac(prm, x, y):
    """Distorted (xd, yd) and the 2×2 Jacobian ∂(xd, yd)/∂(x, y), elementwise over arrays."""
    k1, k2, p1, p2, k3 = prm[5:]
    xx, yy, xy = x * x, y * y, x * y
    r2 = xx + yy
    rad = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    drad = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2)
    xd = x * rad + 2.0 * p1 * xy + p2 * (r2 + 2.0 * xx)
    yd = y * rad + p1 * (r2 + 2.0 * yy) + 2.0 * p2 * xy
    a = rad + 2.0 * xx * drad + 2.0 * p1 * y + 6.0 * p2 * x
    b = 2.0 * xy * drad + 2.0 * p1 * x + 2.0 * p2 * y
    d = rad + 2.0 * yy * drad + 6.0 * p1 * y + 2.0 * p2 * x
    return xd, yd, a, b, d


def _undistort(cam, uv, iters=50):
    """Newton's method on the distortion map from the distorted coordinates (the start)."""
    with np.errstate(all="ignore"):
        xy = _newton(cam, uv, iters)
    if not np.isfinite(xy).all():
        raise InvalidInputError("uv: pixels too far outside the image to undistort (the "
                                "distortion model overflows there)")
    return xy


def _newton(cam, uv, iters):
    prm = cam._prm
    yd0 = (uv[..., 1] - cam.cy) / cam.fy
    xd0 = (uv[..., 0] - cam.cx - cam.skew * yd0) / cam.fx
    if cam.dist is None or not np.any(prm[5:]):
        return np.stack([xd0, yd0], axis=-1)
    x, y = xd0.copy(), yd0.copy()
    for _ in range(iters):
        xd, yd, a, b, d = _distort_jac(prm, x, y)
        ex, ey = xd - xd0, yd - yd0
        det = a * d - b * b
        det = np.where(det == 0.0, 1.0, det)
        dx = (d * ex - b * ey) / det
        dy = (a * ey - b * ex) / det
        x -= dx
        y -= dy
        if not np.any(np.abs(dx) + np.abs(dy) > 1e-15 * (1.0 + np.abs(x) + np.abs(y))):
            break
    return np.stack([x, y], axis=-1)


def back_project(cam, uv, depth=None):
    """Pixels uv (..., 2) → unit rays (..., 3) in the camera frame, or with ``depth`` (...,)
    (the z coordinate, as :func:`project` returns it) the points (..., 3) (Corke 13.1).

    Distortion is removed by Newton iteration (the exact inverse of :func:`project`).
    """
    _check_camera(cam)
    xy = _undistort(cam, _points(uv, "uv", 2))
    ray = np.concatenate([xy, np.ones(xy.shape[:-1] + (1,))], axis=-1)
    if depth is None:
        return ray / np.linalg.norm(ray, axis=-1, keepdims=True)
    d = to_float(depth, "depth")
    if not np.isfinite(d).all():
        fail(NONFINITE, "depth", d)
    try:
        return ray * d[..., None]
    except ValueError:
        raise ShapeError("depth", f"broadcastable with {xy.shape[:-1]}", d.shape) from None


def camera_pose(robot, q, frame, T_frame_C) -> np.ndarray:
    """World pose T_W_C (4, 4) of a camera mounted on robot ``frame`` at ``T_frame_C`` (4, 4)
    (eye-in-hand): ``fk(robot, q, frame) @ T_frame_C``; q (n,) or (N, n) → (N, 4, 4) (MR 4.1).
    """
    T = poses(T_frame_C, "T_frame_C", batch=False)
    return fk(robot, q, frame) @ T


def project_world(cam, T_W_C, p_W, *, return_visible=False):
    """Project world points p_W (..., 3) with a camera at pose T_W_C (4, 4) or (N, 4, 4)
    (eye-to-hand: fixed; eye-in-hand: from :func:`camera_pose`); p_C = T_W_C⁻¹ p_W, then
    :func:`project` (Corke 13.1). A batch of poses (N, 4, 4) with p_W (M, 3) gives (N, M, 2).
    """
    _check_camera(cam)
    T_W_C = poses(T_W_C, "T_W_C")
    if T_W_C.ndim > 3:
        raise ShapeError("T_W_C", "(4, 4) or (N, 4, 4)", T_W_C.shape)
    T_C_W = inverse(T_W_C)
    P = as_float(p_W, "p_W", (3,))
    if T_C_W.ndim == 3:
        p_C = (np.einsum("nij,mj->nmi", T_C_W[:, :3, :3], P.reshape(-1, 3))
               + T_C_W[:, None, :3, 3]).reshape((T_C_W.shape[0],) + P.shape)
    else:
        p_C = P @ T_C_W[:3, :3].T + T_C_W[:3, 3]
    return project(cam, p_C, return_visible=return_visible)
