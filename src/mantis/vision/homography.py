"""Homographies and camera pose from point correspondences (Hartley–Zisserman 4.1, 4.4;
Zhang 2000 §2–3; Corke 13.2).

:func:`homography` is the normalized DLT (HZ Alg. 4.2) with an optional Gauss–Newton
refinement of the transfer error in the second image (what OpenCV's ``findHomography`` with
method 0 minimizes); :func:`homography_to_pose` decomposes the homography of a planar target
``H ∝ K [r1 r2 t]`` (Zhang 2000 §3.1); :func:`solve_pnp` finds a camera pose from n ≥ 4 known
points (planar: through the homography; general: DLT of the projection matrix) refined by
Levenberg–Marquardt on the reprojection error, distortion included.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._result import Result, Status
from .._validate import NONFINITE, as_float, count, fail, positive
from ..errors import InvalidInputError, ShapeError
from .camera import BIG, _check_camera, _distort_jac, _run, poses

__all__ = ["homography", "apply_homography", "homography_to_pose", "solve_pnp", "PnPResult",
           "PnPStatus"]


def _finite(a, name):
    if not np.isfinite(a).all():
        fail(NONFINITE, name, a)
    if a.size and np.abs(a).max() > BIG:
        raise InvalidInputError(f"{name} is finite but too large to compute with (largest "
                                f"magnitude {np.abs(a).max():g})")
    return a


def _normalizer(p):
    """Hartley's similarity (..., 3, 3): centroid to 0, mean distance √2 (HZ 4.4.4)."""
    c = p.mean(axis=-2)
    d = np.linalg.norm(p - c[..., None, :], axis=-1).mean(axis=-1)
    if np.any(d == 0.0):
        raise InvalidInputError("the points of a view all coincide: no homography")
    s = np.sqrt(2.0) / d
    T = np.zeros(p.shape[:-2] + (3, 3))
    T[..., 0, 0] = T[..., 1, 1] = s
    T[..., :2, 2] = -s[..., None] * c
    T[..., 2, 2] = 1.0
    return T


def _h(T, p):
    """Apply (..., 3, 3) to points (..., N, 2) (no checks)."""
    q = p @ np.swapaxes(T[..., :2, :2], -1, -2) + T[..., None, :2, 2]
    w = p @ T[..., 2, :2][..., :, None] + T[..., None, 2:, 2]
    return q / w


def _dlt(src, dst):
    Ts, Td = _normalizer(src), _normalizer(dst)
    a, b = _h(Ts, src), _h(Td, dst)
    n = a.shape[-2]
    x, y, u, v = a[..., 0], a[..., 1], b[..., 0], b[..., 1]
    one, zero = np.ones_like(x), np.zeros_like(x)
    r1 = np.stack([-x, -y, -one, zero, zero, zero, u * x, u * y, u], axis=-1)
    r2 = np.stack([zero, zero, zero, -x, -y, -one, v * x, v * y, v], axis=-1)
    A = np.concatenate([r1, r2], axis=-2).reshape(a.shape[:-2] + (2 * n, 9))
    _, s, Vt = np.linalg.svd(A, full_matrices=False)
    if np.any(s[..., 7] <= 1e-10 * s[..., 0]):
        raise InvalidInputError("degenerate correspondences (three or more of four points "
                                "collinear?): the homography is not determined")
    Hn = Vt[..., -1, :].reshape(a.shape[:-2] + (3, 3))
    H = np.linalg.solve(Td, Hn @ Ts)
    return H / H[..., 2:, 2:]


def _refine(H, src, dst, iters):
    """Gauss–Newton (damped) on Σ‖dst − H(src)‖² with H[2, 2] = 1, batched over views."""
    h = H.reshape(H.shape[:-2] + (9,))[..., :8].copy()
    x, y = src[..., 0], src[..., 1]

    def resid(h):
        Hm = np.concatenate([h, np.ones(h.shape[:-1] + (1,))], axis=-1).reshape(h.shape[:-1] + (3, 3))
        return dst - _h(Hm, src)

    r = resid(h)
    cost = (r ** 2).sum(axis=(-1, -2))
    lam = np.full(cost.shape, 1e-6)
    for _ in range(iters):
        w = h[..., 6, None] * x + h[..., 7, None] * y + 1.0
        q = dst - r
        u, v = q[..., 0], q[..., 1]
        z = np.zeros_like(x)
        Ju = np.stack([x / w, y / w, 1 / w, z, z, z, -u * x / w, -u * y / w], axis=-1)
        Jv = np.stack([z, z, z, x / w, y / w, 1 / w, -v * x / w, -v * y / w], axis=-1)
        J = np.concatenate([Ju, Jv], axis=-2)
        e = np.concatenate([r[..., 0], r[..., 1]], axis=-1)
        A = np.swapaxes(J, -1, -2) @ J
        g = (np.swapaxes(J, -1, -2) @ e[..., None])[..., 0]
        A = A + (lam * np.diagonal(A, axis1=-2, axis2=-1).mean(-1))[..., None, None] * np.eye(8)
        dh = np.linalg.solve(A, g[..., None])[..., 0]
        hn = h + dh
        rn = resid(hn)
        cn = (rn ** 2).sum(axis=(-1, -2))
        ok = cn <= cost
        h = np.where(ok[..., None], hn, h)
        r = np.where(ok[..., None, None], rn, r)
        small = np.abs(dh).max(axis=-1) <= 1e-15 * (1 + np.abs(h).max(axis=-1))
        cost = np.where(ok, cn, cost)
        lam = np.where(ok, lam * 0.1, lam * 10.0)
        if np.all(small | (lam > 1e10)):
            break
    return np.concatenate([h, np.ones(h.shape[:-1] + (1,))], axis=-1).reshape(H.shape)


def homography(src, dst, *, refine=True, max_iters=50):
    """The homography H (3, 3) with dst ∝ H src, from n ≥ 4 point pairs src, dst (..., n, 2)
    (batched over leading axes: one H per view, (..., 3, 3)); H[2, 2] = 1.

    Normalized DLT (Hartley–Zisserman Alg. 4.2), then, with ``refine``, Gauss–Newton on the
    transfer error Σ‖dst − H(src)‖² (HZ 4.2.3; the cost of OpenCV's findHomography, method 0).
    """
    a = _finite(as_float(src, "src", (2,)), "src")
    b = _finite(as_float(dst, "dst", (2,)), "dst")
    if a.ndim < 2:
        raise ShapeError("src", "(..., n, 2) with n ≥ 4", a.shape)
    if b.shape != a.shape:
        raise ShapeError("dst", f"{a.shape} (as src)", b.shape)
    if a.shape[-2] < 4:
        raise InvalidInputError(f"a homography needs at least 4 point pairs, got {a.shape[-2]}")
    iters = count(max_iters, "max_iters", 0, 10_000)
    H = _dlt(a, b)
    if refine and iters:
        H = _refine(H, a, b, iters)
    return H


def apply_homography(H, p):
    """Map points p (..., n, 2) by H (..., 3, 3): (H [p; 1]) dehomogenized (HZ 2.3)."""
    H = _finite(as_float(H, "H", (3, 3)), "H")
    p = _finite(as_float(p, "p", (2,)), "p")
    if p.ndim == 1:
        return _h(H, p[None])[0]
    return _h(H, p)


def _rotation(M):
    """The nearest rotation (..., 3, 3) to M (SVD, Zhang 2000 App. C)."""
    U, _, Vt = np.linalg.svd(M)
    D = np.ones(M.shape[:-1])
    D[..., 2] = np.sign(np.linalg.det(U @ Vt))
    return (U * D[..., None, :]) @ Vt


def _pose_from_h(H, Kinv):
    M = Kinv @ H
    lam = 1.0 / np.linalg.norm(M[..., :, 0], axis=-1)
    lam = lam * np.sign(M[..., 2, 2])        # the target in front: t_z > 0
    r1, r2, t = (lam[..., None] * M[..., :, i] for i in range(3))
    R = _rotation(np.stack([r1, r2, np.cross(r1, r2)], axis=-1))
    T = np.zeros(H.shape[:-2] + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = t
    T[..., 3, 3] = 1.0
    return T


def homography_to_pose(H, K):
    """Pose T_C_P (4, 4) of a planar target (its points (X, Y, 0)) from the homography H
    (..., 3, 3) of plane coordinates to pixels and the intrinsics K (3, 3): H ∝ K [r1 r2 t],
    with r3 = r1 × r2 and R projected onto SO(3) (Zhang 2000 §3.1, App. C). Batched (..., 4, 4).
    """
    H = _finite(as_float(H, "H", (3, 3)), "H")
    K = _finite(as_float(K, "K", (3, 3)), "K")
    if K.shape != (3, 3):
        raise ShapeError("K", "(3, 3)", K.shape)
    if abs(np.linalg.det(K)) < 1e-300:
        raise InvalidInputError("K is singular")
    if np.any(np.linalg.norm(H[..., :, 0], axis=-1) == 0):
        raise InvalidInputError("H has a zero first column: no pose")
    return _pose_from_h(H, np.linalg.inv(K))


class PnPStatus(Status):
    """How :func:`solve_pnp` ended."""

    SUCCESS = "success", "converged: the reprojection error is at a minimum"
    MAX_ITERATIONS = "max_iterations", "stopped at max_iters before converging"
    BEHIND_CAMERA = "behind_camera", "the pose found puts points behind the camera"
    DEGENERATE = "degenerate", "the points do not determine the pose (a singular system)"


@dataclass(frozen=True, repr=False)
class PnPResult(Result):
    """Result of :func:`solve_pnp`: T_C_W (4, 4), the pose of the points' frame in the camera;
    rms reprojection error (pixels) and the iterations (Hartley–Zisserman 7, Corke 13.2)."""

    T_C_W: np.ndarray
    status: PnPStatus
    rms: float
    iterations: int
    _status_type = PnPStatus
    _repr_fields = ("rms", "iterations")


def _se3_update(T, d):
    """exp([ω, v]) T (left, in the camera frame), batched over a leading axis of T (..., 4, 4)."""
    from scipy.spatial.transform import Rotation
    w, v = d[..., :3], d[..., 3:]
    R = Rotation.from_rotvec(w.reshape(-1, 3)).as_matrix().reshape(w.shape[:-1] + (3, 3))
    out = T.copy()
    out[..., :3, :3] = R @ T[..., :3, :3]
    out[..., :3, 3] = (R @ T[..., :3, 3:])[..., 0] + v
    return out


def point_jacobian(cam_prm, p_C):
    """∂uv/∂p_C (..., 2, 3) and ∂uv/∂(fx, fy, cx, cy, s, k1, k2, p1, p2, k3) (..., 2, 10)."""
    fx, fy, s = cam_prm[0], cam_prm[1], cam_prm[4]
    X, Y, Z = p_C[..., 0], p_C[..., 1], p_C[..., 2]
    x, y = X / Z, Y / Z
    xd, yd, a, b, d = _distort_jac(cam_prm, x, y)
    # ∂uv/∂(x, y) = [[fx, s], [0, fy]] · [[a, b], [b, d]]
    Jxy = np.stack([np.stack([fx * a + s * b, fx * b + s * d], -1),
                    np.stack([fy * b, fy * d], -1)], -2)
    iz = 1.0 / Z
    zero = np.zeros_like(x)
    Jp_xy = np.stack([np.stack([iz, zero, -x * iz], -1), np.stack([zero, iz, -y * iz], -1)], -2)
    Jp = Jxy @ Jp_xy
    r2 = x * x + y * y
    one = np.ones_like(x)
    # ∂(xd, yd)/∂(k1, k2, p1, p2, k3)
    Dx = np.stack([x * r2, x * r2 ** 2, 2 * x * y, r2 + 2 * x * x, x * r2 ** 3], -1)
    Dy = np.stack([y * r2, y * r2 ** 2, r2 + 2 * y * y, 2 * x * y, y * r2 ** 3], -1)
    Ju = np.concatenate([np.stack([xd, zero, one, zero, yd], -1), fx * Dx + s * Dy], -1)
    Jv = np.concatenate([np.stack([zero, yd, zero, one, zero], -1), fy * Dy], -1)
    return Jp, np.stack([Ju, Jv], -2)


def pose_jacobian(Jp, p_C):
    """∂uv/∂[ω, v] (..., 2, 6) of the left update p_C → exp([ω, v]) p_C (MR 3.3)."""
    X, Y, Z = p_C[..., 0], p_C[..., 1], p_C[..., 2]
    zero = np.zeros_like(X)
    # ∂p/∂ω = −[p]×
    Sx = np.stack([np.stack([zero, Z, -Y], -1), np.stack([-Z, zero, X], -1),
                   np.stack([Y, -X, zero], -1)], -2)
    return np.concatenate([Jp @ Sx, Jp], -1)


def _transform(T, p):
    return p @ np.swapaxes(T[..., :3, :3], -1, -2) + T[..., None, :3, 3]


def _linear_pose(cam, p_W, xy):
    """Initial pose: plane → homography (Zhang §3.1), else DLT of [R t] (HZ 7.1)."""
    c = p_W.mean(0)
    U, s, Vt = np.linalg.svd(p_W - c)
    if s[2] <= 1e-9 * s[0]:                       # planar points: a homography in the plane
        if s[1] <= 1e-9 * s[0]:
            raise InvalidInputError("p_W: the points are collinear; the pose is not determined")
        R_WP = Vt.T.copy()
        if np.linalg.det(R_WP) < 0:
            R_WP[:, 2] *= -1
        plane = (p_W - c) @ R_WP[:, :2]
        H = _dlt(plane, xy)
        T_C_P = _pose_from_h(H, np.eye(3))
        T_P_W = np.eye(4)
        T_P_W[:3, :3] = R_WP.T
        T_P_W[:3, 3] = -R_WP.T @ c
        return T_C_P @ T_P_W
    if p_W.shape[0] < 6:
        raise InvalidInputError("solve_pnp needs at least 6 points that are not coplanar (or 4 "
                                f"coplanar ones), got {p_W.shape[0]}")
    n = p_W.shape[0]
    Xh = np.c_[p_W, np.ones(n)]
    A = np.zeros((2 * n, 12))
    A[0::2, 0:4] = Xh
    A[0::2, 8:12] = -xy[:, :1] * Xh
    A[1::2, 4:8] = Xh
    A[1::2, 8:12] = -xy[:, 1:] * Xh
    P = np.linalg.svd(A)[2][-1].reshape(3, 4)
    scale = np.cbrt(np.linalg.det(P[:, :3]))
    P = P / scale
    T = np.eye(4)
    T[:3, :3] = _rotation(P[:, :3])
    T[:3, 3] = P[:, 3]
    return T


def solve_pnp(cam, p_W, uv, *, T0=None, max_iters=100, tol=1e-12):
    """Camera pose T_C_W from n points p_W (n, 3) and their pixels uv (n, 2) (PnP; HZ 7.1–7.2,
    Corke 13.2.1): a linear start (4+ coplanar points through the homography, else the DLT of
    [R | t] on 6+ points) or ``T0`` (4, 4), then Levenberg–Marquardt on the reprojection error
    with the camera's distortion. Returns a :class:`PnPResult` (one problem per call)."""
    _check_camera(cam)
    P = _finite(as_float(p_W, "p_W", (3,)), "p_W")
    q = _finite(as_float(uv, "uv", (2,)), "uv")
    if P.ndim != 2:
        raise ShapeError("p_W", "(n, 3)", P.shape)
    if q.shape != (P.shape[0], 2):
        raise ShapeError("uv", f"({P.shape[0]}, 2) (one pixel per point)", q.shape)
    if P.shape[0] < 4:
        raise InvalidInputError(f"solve_pnp needs at least 4 points, got {P.shape[0]}")
    iters = count(max_iters, "max_iters", 1, 100_000)
    tol = positive(tol, "tol")
    if T0 is None:
        xy = cam.normalize(q)
        try:
            T = _linear_pose(cam, P, xy)
        except np.linalg.LinAlgError:
            return PnPResult(np.full((4, 4), np.nan), PnPStatus.DEGENERATE, float("nan"), 0)
    else:
        T = poses(T0, "T0", batch=False).copy()
    try:
        T, status, rms, it = _lm_pose(cam, T, P, q, iters, tol)
    except np.linalg.LinAlgError:
        return PnPResult(np.full((4, 4), np.nan), PnPStatus.DEGENERATE, float("nan"), 0)
    return PnPResult(T, status, rms, it)


def _lm_pose(cam, T, P, q, iters, tol):
    prm = cam._prm
    n = P.shape[0]

    def residual(T):
        pc = _transform(T, P)
        if np.any(pc[:, 2] <= 0):
            return pc, None
        return pc, (q - _run(cam, pc, "p_W")[0]).reshape(-1)

    pc, r = residual(T)
    if r is None:
        return T, PnPStatus.BEHIND_CAMERA, float("inf"), 0
    cost = r @ r
    lam = 1e-3
    status = PnPStatus.MAX_ITERATIONS
    it = 0
    for it in range(1, iters + 1):
        Jp, _ = point_jacobian(prm, pc)
        J = pose_jacobian(Jp, pc).reshape(2 * n, 6)
        A, g = J.T @ J, J.T @ r
        d = np.linalg.solve(A + lam * np.diag(np.diag(A)), g)
        Tn = _se3_update(T, d)
        pcn, rn = residual(Tn)
        if rn is not None and rn @ rn <= cost:
            T, pc, r, cost = Tn, pcn, rn, rn @ rn
            lam = max(lam * 0.1, 1e-12)
            if np.abs(d).max() < tol:
                status = PnPStatus.SUCCESS
                break
        else:
            lam *= 10.0
            if lam > 1e12:
                status = PnPStatus.SUCCESS if np.abs(g).max() < 1e-6 * (1 + cost) else status
                break
    if np.any(pc[:, 2] <= 0):
        status = PnPStatus.BEHIND_CAMERA
    return T, status, float(np.sqrt(cost / n)), it
