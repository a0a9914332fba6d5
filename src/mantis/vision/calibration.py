"""Camera calibration from views of a planar target (Zhang 2000): closed-form intrinsics from
the homographies (B = K⁻ᵀK⁻¹, §3.1 and App. B), each view's pose (§3.1), then
Levenberg–Marquardt on the reprojection error over intrinsics, OpenCV's distortion
(k1, k2, p1, p2, k3) and every view's pose (§3.2–3.3; Corke 13.2.1).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._result import Result, Status
from .._validate import NONFINITE, as_float, count, fail, flag, positive, to_float
from ..errors import InvalidInputError, ShapeError
from .camera import Camera
from .homography import (_finite, _pose_from_h, _se3_update, _transform, homography, point_jacobian,
                         pose_jacobian)

__all__ = ["calibrate_camera", "CalibrationResult", "CalibrationStatus", "intrinsics_from_homographies"]

#: the free intrinsics for each ``distortion=`` (indices into fx, fy, cx, cy, s, k1, k2, p1, p2, k3)
_DIST_FREE = {0: [], 2: [5, 6], 4: [5, 6, 7, 8], 5: [5, 6, 7, 8, 9]}


class CalibrationStatus(Status):
    """How :func:`calibrate_camera` ended."""

    SUCCESS = "success", "converged: the reprojection error is at a minimum"
    MAX_ITERATIONS = "max_iterations", "stopped at max_iters before converging"
    DEGENERATE = "degenerate", ("the views do not determine the intrinsics (parallel target "
                                "planes, or a plane through the camera centre)")


@dataclass(frozen=True, repr=False)
class CalibrationResult(Result):
    """Result of :func:`calibrate_camera` (Zhang 2000): ``camera`` (a :class:`Camera`), ``K``
    (3, 3), ``dist`` (5,) (k1, k2, p1, p2, k3), ``T_C_P`` (V, 4, 4) the target's pose in the
    camera per view, ``rms`` (pixels, OpenCV's definition: √(Σ‖e‖² / number of points)),
    ``view_rms`` (V,), ``iterations``. On DEGENERATE the arrays are NaN and camera is None."""

    camera: Camera | None
    K: np.ndarray
    dist: np.ndarray
    T_C_P: np.ndarray
    rms: float
    view_rms: np.ndarray
    iterations: int
    status: CalibrationStatus
    _status_type = CalibrationStatus
    _repr_fields = ("rms", "iterations")


def _v(H, i, j):
    h = H
    return np.stack([h[..., 0, i] * h[..., 0, j],
                     h[..., 0, i] * h[..., 1, j] + h[..., 1, i] * h[..., 0, j],
                     h[..., 1, i] * h[..., 1, j],
                     h[..., 2, i] * h[..., 0, j] + h[..., 0, i] * h[..., 2, j],
                     h[..., 2, i] * h[..., 1, j] + h[..., 1, i] * h[..., 2, j],
                     h[..., 2, i] * h[..., 2, j]], axis=-1)


def intrinsics_from_homographies(H, *, skew=False):
    """Zhang's closed form: K (3, 3) from the homographies H (V, 3, 3) of V ≥ 3 views of a
    plane (V ≥ 2 with ``skew=False``, which adds the constraint γ = 0); None when the views
    are degenerate (Zhang 2000 §3.1, App. B)."""
    H = as_float(H, "H", (3, 3))
    if H.ndim != 3:
        raise ShapeError("H", "(V, 3, 3)", H.shape)
    _finite(H, "H")
    sk = flag(skew, "skew")
    need = 3 if sk else 2
    if H.shape[0] < need:
        raise InvalidInputError(f"Zhang's method needs at least {need} views, got {H.shape[0]}")
    # condition: pixels scaled to about unit size around the centre of the principal points
    c = (H[:, :2, 2] / H[:, 2:, 2]).mean(0)
    s = np.abs(H[:, :2, :] / H[:, 2:, 2:]).max()
    N = np.array([[1 / s, 0, -c[0] / s], [0, 1 / s, -c[1] / s], [0, 0, 1.0]])
    Hn = N @ H
    Hn = Hn / np.linalg.norm(Hn, axis=(1, 2), keepdims=True)
    rows = [_v(Hn, 0, 1), _v(Hn, 0, 0) - _v(Hn, 1, 1)]
    V = np.concatenate(rows, axis=0)
    if not sk:
        V = np.vstack([V, np.array([0, 1.0, 0, 0, 0, 0]) * np.abs(V).max()])
    try:
        _, sv, Vt = np.linalg.svd(V)
    except np.linalg.LinAlgError:
        return None
    if sv.size < 6 or sv[4] <= 1e-9 * sv[0]:
        return None
    B11, B12, B22, B13, B23, B33 = Vt[-1]
    den = B11 * B22 - B12 * B12
    if den == 0 or B11 == 0:
        return None
    v0 = (B12 * B13 - B11 * B23) / den
    lam = B33 - (B13 * B13 + v0 * (B12 * B13 - B11 * B23)) / B11
    if not (lam / B11 > 0 and lam * B11 / den > 0):
        return None
    a = np.sqrt(lam / B11)
    b = np.sqrt(lam * B11 / den)
    g = -B12 * a * a * b / lam
    u0 = g * v0 / b - B13 * a * a / lam
    Kn = np.array([[a, g, u0], [0, b, v0], [0, 0, 1.0]])
    K = np.linalg.solve(N, Kn)
    return K / K[2, 2]


def _board(board):
    P = to_float(board, "board")
    if P.ndim != 2 or P.shape[1] not in (2, 3):
        raise ShapeError("board", "(n, 2) or (n, 3)", P.shape)
    if not np.isfinite(P).all():
        fail(NONFINITE, "board", P)
    if P.shape[1] == 3:
        if np.any(P[:, 2] != 0):
            raise InvalidInputError("board: a planar target's points must have z = 0 (pass "
                                    "(n, 2) plane coordinates or (n, 3) with z = 0)")
        P = P[:, :2]
    return np.ascontiguousarray(P)


def calibrate_camera(board, image_points, *, image_size=None, skew=False, distortion=5,
                     max_iters=100, tol=1e-12):
    """Calibrate a camera from V views of a planar target (Zhang 2000).

    Parameters
    ----------
    board : (n, 2) or (n, 3) target points in its plane (z = 0), e.g. checkerboard corners.
    image_points : (V, n, 2) the detected pixels of every point in each view.
    image_size : optional (width, height) for the returned camera.
    skew : estimate the skew γ (default False: γ = 0, as OpenCV).
    distortion : how many of (k1, k2, p1, p2, k3) to estimate: 0, 2, 4 or 5 (OpenCV's default
        model; the others are held at 0).
    max_iters, tol : Levenberg–Marquardt limits (tol on the step, relative for intrinsics,
        in rad and m for the poses).

    Returns a :class:`CalibrationResult`; DEGENERATE when the views do not determine K.
    """
    P = _board(board)
    q = as_float(image_points, "image_points", (2,))
    if q.ndim != 3 or q.shape[1] != P.shape[0]:
        raise ShapeError("image_points", f"(V, {P.shape[0]}, 2) (one pixel per board point)",
                         q.shape)
    _finite(q, "image_points")
    _finite(P, "board")
    if P.shape[0] < 4:
        raise InvalidInputError(f"board needs at least 4 points, got {P.shape[0]}")
    sk = flag(skew, "skew")
    if (isinstance(distortion, (bool, np.bool_)) or not isinstance(distortion, (int, np.integer))
            or int(distortion) not in _DIST_FREE):
        raise InvalidInputError(f"distortion must be 0, 2, 4 or 5, got {distortion!r}")
    iters = count(max_iters, "max_iters", 0, 100_000)
    tol = positive(tol, "tol")
    size = _size(image_size)
    V = q.shape[0]
    if V < (3 if sk else 2):
        raise InvalidInputError(f"calibration needs at least {3 if sk else 2} views, got {V}")
    try:
        H = homography(np.broadcast_to(P, (V,) + P.shape), q)
    except InvalidInputError as e:
        raise InvalidInputError(f"image_points: {e}") from None
    K = intrinsics_from_homographies(H, skew=sk)
    if K is None:
        return _degenerate(V)
    T = _pose_from_h(H, np.linalg.inv(K))
    prm = np.zeros(10)
    prm[:5] = K[0, 0], K[1, 1], K[0, 2], K[1, 2], K[0, 1] if sk else 0.0
    free = [0, 1, 2, 3] + ([4] if sk else []) + _DIST_FREE[int(distortion)]
    P3 = np.c_[P, np.zeros(len(P))]
    try:
        prm, T, status, it, r = _lm(prm, free, T, P3, q, iters, tol)
    except np.linalg.LinAlgError:
        status = None
    if status is None or not np.isfinite(prm).all():
        return _degenerate(V)
    e2 = (r ** 2).sum(-1)
    cam = Camera(prm[0], prm[1], prm[2], prm[3], skew=prm[4], dist=prm[5:],
                 width=size[0], height=size[1])
    return CalibrationResult(cam, cam.K, prm[5:].copy(), T, float(np.sqrt(e2.mean())),
                             np.sqrt(e2.mean(-1)), it, status)


def _size(image_size):
    if image_size is None:
        return None, None
    try:
        w, h = image_size
    except (TypeError, ValueError):
        raise InvalidInputError("image_size must be (width, height)") from None
    for v in (w, h):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or v <= 0:
            raise InvalidInputError(f"image_size must be two positive ints, got {image_size!r}")
    return int(w), int(h)


def _degenerate(V):
    nan = np.full((3, 3), np.nan)
    return CalibrationResult(None, nan, np.full(5, np.nan), np.full((V, 4, 4), np.nan),
                             float("nan"), np.full(V, np.nan), 0, CalibrationStatus.DEGENERATE)


def _project_all(prm, T, P3):
    """uv (V, n, 2) and camera-frame points (V, n, 3), or None when a point is behind."""
    pc = _transform(T, P3)
    if np.any(pc[..., 2] <= 0):
        return None, pc
    x, y = pc[..., 0] / pc[..., 2], pc[..., 1] / pc[..., 2]
    from .camera import _distort_jac
    xd, yd = _distort_jac(prm, x, y)[:2]
    return np.stack([prm[0] * xd + prm[4] * yd + prm[2], prm[1] * yd + prm[3]], -1), pc


def _lm(prm, free, T, P3, q, iters, tol):
    """Levenberg–Marquardt over (free intrinsics, V poses); dense normal equations."""
    V, n = q.shape[:2]
    m = len(free)
    uv, pc = _project_all(prm, T, P3)
    if uv is None:
        return prm, T, None, 0, None
    r = q - uv
    cost = (r ** 2).sum()
    lam = 1e-3
    status = CalibrationStatus.MAX_ITERATIONS
    it = 0
    for it in range(1, iters + 1):
        Jp, Ji = point_jacobian(prm, pc)                 # (V, n, 2, 3), (V, n, 2, 10)
        Jt = pose_jacobian(Jp, pc)                       # (V, n, 2, 6)
        Ji = Ji[..., free].reshape(V, 2 * n, m)
        Jt = Jt.reshape(V, 2 * n, 6)
        e = r.reshape(V, 2 * n)
        # normal equations with the block-diagonal pose part
        A = np.zeros((m + 6 * V, m + 6 * V))
        g = np.zeros(m + 6 * V)
        JiT = np.swapaxes(Ji, 1, 2)
        JtT = np.swapaxes(Jt, 1, 2)
        flat = Ji.reshape(-1, m)
        A[:m, :m] = flat.T @ flat
        g[:m] = flat.T @ e.reshape(-1)
        C = JiT @ Jt                                     # (V, m, 6)
        D = JtT @ Jt                                     # (V, 6, 6)
        for v in range(V):
            s = m + 6 * v
            A[:m, s:s + 6] = C[v]
            A[s:s + 6, :m] = C[v].T
            A[s:s + 6, s:s + 6] = D[v]
        g[m:] = (JtT @ e[..., None]).reshape(-1)
        dA = np.diag(A).copy()
        d = np.linalg.solve(A + lam * np.diag(dA), g)
        pn = prm.copy()
        pn[free] += d[:m]
        Tn = _se3_update(T, d[m:].reshape(V, 6))
        uvn, pcn = _project_all(pn, Tn, P3)
        cn = ((q - uvn) ** 2).sum() if uvn is not None else np.inf
        small = (np.abs(d[:m]) <= tol * (1e-3 + np.abs(prm[free]))).all() and \
            np.abs(d[m:]).max() <= tol
        # or the cost is flat: the step changes it by rounding only (relative 1e-13)
        small = small or abs(cost - cn) <= 1e-13 * cost
        if cn <= cost:
            prm, T, pc, r, cost = pn, Tn, pcn, q - uvn, cn
            lam = max(lam * 0.1, 1e-12)
        else:
            lam *= 10.0
        if small:   # the step is at rounding level: the minimum to machine precision
            status = CalibrationStatus.SUCCESS
            break
    return prm, T, status, it, r
