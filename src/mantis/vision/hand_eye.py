"""Hand–eye calibration AX = XB (Park & Martin 1994; Tsai & Lenz 1989; Corke 13.2.3).

Eye-in-hand: a camera on the gripper looks at a fixed target; X = T_G_C, the camera in the
gripper frame. Eye-to-hand: a fixed camera looks at a target on the gripper; X = T_B_C, the
camera in the robot base frame. Inputs are the gripper poses T_B_G (from FK, ``mt.fk``) and the
target poses T_C_P seen by the camera (e.g. ``CalibrationResult.T_C_P`` or ``solve_pnp``), one
per station. Every pair of stations i < j gives one motion pair (A, B):
A = T_B_Gj⁻¹ T_B_Gi, B = T_C_Pj T_C_Pi⁻¹ (eye-to-hand: the gripper poses inverted).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._result import Result, Status
from ..errors import InvalidInputError, ShapeError
from .camera import inverse, poses

__all__ = ["hand_eye", "HandEyeResult", "HandEyeStatus"]


class HandEyeStatus(Status):
    """How :func:`hand_eye` ended."""

    SUCCESS = "success", "solved"
    DEGENERATE = "degenerate", ("the motions do not determine X (their rotation axes do not "
                                "span three directions: rotate about more, different axes)")


@dataclass(frozen=True, repr=False)
class HandEyeResult(Result):
    """Result of :func:`hand_eye` (Park 1994, Tsai 1989): ``X`` (4, 4) (T_G_C eye-in-hand,
    T_B_C eye-to-hand), ``rotation_error`` (rad) and ``translation_error`` (m), the RMS of the
    residuals of AX = XB over the motion pairs, and ``pairs``."""

    X: np.ndarray
    status: HandEyeStatus
    rotation_error: float
    translation_error: float
    pairs: int
    _status_type = HandEyeStatus
    _repr_fields = ("rotation_error", "translation_error", "pairs")


def _log_rot(R):
    """Rotation vectors (..., 3) of rotations (..., 3, 3) (MR 3.2.3.3), θ in [0, π]."""
    from scipy.spatial.transform import Rotation
    return Rotation.from_matrix(R.reshape(-1, 3, 3)).as_rotvec().reshape(R.shape[:-2] + (3,))


def _skew(w):
    z = np.zeros(w.shape[:-1])
    return np.stack([np.stack([z, -w[..., 2], w[..., 1]], -1),
                     np.stack([w[..., 2], z, -w[..., 0]], -1),
                     np.stack([-w[..., 1], w[..., 0], z], -1)], -2)


def _park_rotation(a, b):
    """R_X from α = R_X β (Park & Martin 1994): R = (MᵀM)^(−1/2) Mᵀ, M = Σ β αᵀ."""
    M = np.einsum("ki,kj->ij", b, a)
    w, U = np.linalg.eigh(M.T @ M)
    if w[0] <= 1e-12 * w[-1]:
        return None
    return (U / np.sqrt(w)) @ U.T @ M.T


def _tsai_rotation(a, b):
    """R_X by Tsai & Lenz 1989: modified Rodrigues P = 2 sin(θ/2) n of A and B,
    [P_A + P_B]× P′ = P_B − P_A by least squares, P_X = 2P′/√(1 + |P′|²)."""
    def mrod(w):
        th = np.linalg.norm(w, axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            n = np.where(th > 0, w / th, 0.0)
        return 2.0 * np.sin(th / 2.0) * n
    pa, pb = mrod(a), mrod(b)
    S = _skew(pa + pb).reshape(-1, 3)
    rhs = (pb - pa).reshape(-1)
    sol, _, rank, _ = np.linalg.lstsq(S, rhs, rcond=None)
    if rank < 3:
        return None
    p = 2.0 * sol / np.sqrt(1.0 + sol @ sol)
    n2 = p @ p
    return ((1.0 - n2 / 2.0) * np.eye(3)
            + 0.5 * (np.outer(p, p) + np.sqrt(4.0 - n2) * _skew(p)))


def hand_eye(T_B_G, T_C_P, *, method="park", setup="eye-in-hand"):
    """Solve AX = XB for the camera pose X from M ≥ 3 stations (Park 1994, Tsai 1989).

    T_B_G (M, 4, 4): gripper poses in the base (FK); T_C_P (M, 4, 4): target poses in the
    camera. ``method`` "park" (Park–Martin: rotation by least squares on so(3) logs) or
    "tsai" (Tsai–Lenz: modified Rodrigues parameters); the translation is then linear least
    squares (R_A − I) t_X = R_X t_B − t_A over all pairs. ``setup`` "eye-in-hand" (X = T_G_C)
    or "eye-to-hand" (X = T_B_C). Returns a :class:`HandEyeResult`.
    """
    Tg = poses(T_B_G, "T_B_G")
    Tc = poses(T_C_P, "T_C_P")
    if Tg.ndim != 3:
        raise ShapeError("T_B_G", "(M, 4, 4)", Tg.shape)
    if Tc.shape != Tg.shape:
        raise ShapeError("T_C_P", f"{Tg.shape} (one per gripper pose)", Tc.shape)
    if method not in ("park", "tsai"):
        raise InvalidInputError(f"method must be 'park' or 'tsai', got {method!r}")
    if setup not in ("eye-in-hand", "eye-to-hand"):
        raise InvalidInputError(f"setup must be 'eye-in-hand' or 'eye-to-hand', got {setup!r}")
    M = Tg.shape[0]
    if M < 3:
        raise InvalidInputError(f"hand–eye calibration needs at least 3 stations, got {M}")
    if setup == "eye-to-hand":
        Tg = inverse(Tg)
    i, j = np.triu_indices(M, 1)
    A = inverse(Tg[j]) @ Tg[i]
    B = Tc[j] @ inverse(Tc[i])
    a, b = _log_rot(A[:, :3, :3]), _log_rot(B[:, :3, :3])
    R = (_park_rotation if method == "park" else _tsai_rotation)(a, b)
    if R is None:
        return _degenerate(len(i))
    C = (A[:, :3, :3] - np.eye(3)).reshape(-1, 3)
    d = (np.einsum("ij,kj->ki", R, B[:, :3, 3]) - A[:, :3, 3]).reshape(-1)
    t, _, rank, sv = np.linalg.lstsq(C, d, rcond=None)
    if rank < 3 or sv[-1] <= 1e-9 * sv[0]:
        return _degenerate(len(i))
    X = np.eye(4)
    X[:3, :3] = R
    X[:3, 3] = t
    AX, XB = A @ X, X @ B
    er = _log_rot(np.swapaxes(AX[:, :3, :3], -1, -2) @ XB[:, :3, :3])
    rot = float(np.sqrt((er ** 2).sum(-1).mean()))
    tr = float(np.sqrt(((AX[:, :3, 3] - XB[:, :3, 3]) ** 2).sum(-1).mean()))
    return HandEyeResult(X, HandEyeStatus.SUCCESS, rot, tr, len(i))


def _degenerate(pairs):
    return HandEyeResult(np.full((4, 4), np.nan), HandEyeStatus.DEGENERATE, float("nan"),
                         float("nan"), pairs)
