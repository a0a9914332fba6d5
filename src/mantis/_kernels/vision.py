"""Kernel of the pinhole camera with OpenCV's radial/tangential distortion (Corke 13.1,
Zhang 2000): points in the camera frame to pixels, one pass over a batch.

The parameter vector ``prm`` is laid out as the names below (one layout shared with
``mantis.vision.camera``).
"""
import math

from ._jit import kernel
from .status import NONFINITE, OK

FX, FY, CX, CY, SKEW, K1, K2, P1, P2, K3 = range(10)
N_PARAMS = 10


@kernel
def project_batch(P, prm, width, height, uv, depth, visible, behind):
    """P (N, 3) camera-frame points → uv (N, 2), depth (N,), visible (N,) bool; behind[0] is
    set to the index of the first point with z ≤ 0 (−1 when there is none).

    A point with z ≤ 0 gets the principal point as uv and visible False; with width > 0 (and
    height > 0) a point must also land in [0, width) × [0, height). Returns NONFINITE when a
    point has NaN or inf, else OK.
    """
    fx, fy, cx, cy, s = prm[FX], prm[FY], prm[CX], prm[CY], prm[SKEW]
    k1, k2, p1, p2, k3 = prm[K1], prm[K2], prm[P1], prm[P2], prm[K3]
    bounds = width > 0.0
    behind[0] = -1
    for i in range(P.shape[0]):
        X = P[i, 0]
        Y = P[i, 1]
        Z = P[i, 2]
        if not math.isfinite(X * 0.0 + Y * 0.0 + Z * 0.0):
            return NONFINITE
        depth[i] = Z
        if Z <= 0.0:
            if behind[0] < 0:
                behind[0] = i
            uv[i, 0] = cx
            uv[i, 1] = cy
            visible[i] = False
            continue
        iz = 1.0 / Z
        x = X * iz
        y = Y * iz
        xx = x * x
        yy = y * y
        xy = x * y
        r2 = xx + yy
        rad = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        xd = x * rad + 2.0 * p1 * xy + p2 * (r2 + 2.0 * xx)
        yd = y * rad + p1 * (r2 + 2.0 * yy) + 2.0 * p2 * xy
        u = fx * xd + s * yd + cx
        v = fy * yd + cy
        if not math.isfinite(u * 0.0 + v * 0.0):
            return NONFINITE  # finite input whose projection overflows
        uv[i, 0] = u
        uv[i, 1] = v
        if bounds:
            visible[i] = 0.0 <= u < width and 0.0 <= v < height
        else:
            visible[i] = True
    return OK
