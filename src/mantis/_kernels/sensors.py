"""Kernel for an inertial measurement unit on a robot (Corke 3.4; MR 5.1): one pass per sample.

Walking the frame's chain root first, each moving node c adds its space-Jacobian column(s)
J_c (``jacobian.add_columns``) to the space twist V = Σ J_c q̇_c and two parts of the space
acceleration V̇ = Σ J_c q̈_c + Σ ad_{V_{c−1}} J_c q̇_c (MR 8.1: J̇_c = ad_{V_{c−1}} J_c, with
V_{c−1} the twist of the link before joint c, as in ``jacobian.jac_dot_path``). The point p of the
sensor then has the classical acceleration (MR 5.1, 8.1: ``a = J q̈ + J̇ q̇``)

    tangential   a_t = v̇_t + α_t × p                   (the J q̈ part)
    velocity     a_v = v̇_v + α_v × p + ω × (v + ω × p)  (the J̇ q̇ part)
    centripetal  a_c = Σ_c q̇_c² ω_c × (ω_c × p + v_c)   (each joint alone about its own axis)
    Coriolis     a_v − a_c                              (the cross terms q̇_i q̇_j, i ≠ j)

with [α; v̇] = V̇ and [ω_c; v_c] = J_c. Nothing here is allocated per sample but two scratch
matrices for the batch.
"""
import numpy as np

from ._jit import inline_kernel, kernel
from .forward import chain, q_status, step
from .jacobian import add_columns
from .layout import (FIXED, FLOATING, FR_AXIS, FR_MULT, FR_PITCH, HELICAL, ID_W, ND_CODE, ND_VI,
                     PRISMATIC)
from .status import ARG2, NONFINITE

#: rows of the ``A`` output: the terms of the specific force, in the sensor frame
TANGENTIAL = 0
CENTRIPETAL = 1
CORIOLIS = 2
GRAVITY = 3


@inline_kernel
def _accumulate(x, y, c0, c1, c2, c3, c4, c5, V0, V1, V2, V3, V4, V5,
                t0, t1, t2, t3, t4, t5, u0, u1, u2, u3, u4, u5):
    """Add column c's J_c q̈_c to t and ad_V J_c q̇_c = [ω × ω_c, v × ω_c + ω × v_c] q̇_c to u."""
    return (t0 + c0 * y, t1 + c1 * y, t2 + c2 * y, t3 + c3 * y, t4 + c4 * y, t5 + c5 * y,
            u0 + (V1 * c2 - V2 * c1) * x,
            u1 + (V2 * c0 - V0 * c2) * x,
            u2 + (V0 * c1 - V1 * c0) * x,
            u3 + (V4 * c2 - V5 * c1 + V1 * c5 - V2 * c4) * x,
            u4 + (V5 * c0 - V3 * c2 + V2 * c3 - V0 * c5) * x,
            u5 + (V3 * c1 - V4 * c0 + V0 * c4 - V1 * c3) * x)


@kernel
def imu_batch(Q, QD, QDD, f, X, g, fd, idd, R, P, W, A):
    """Sensor at pose X (4, 4) in node f, per sample n of Q (N, nq), QD, QDD (N, nv):
    R[n] R_WS (3, 3), P[n] p_WS (3,), W[n] ω in the sensor frame (3,), A[n] (4, 3) the terms of
    the specific force R_WSᵀ (a − g) in the sensor frame (rows TANGENTIAL … GRAVITY = −R_WSᵀ g).
    Status NONFINITE (+ ARG2 · k for QD, QDD) at the first non-finite sample."""
    path = chain(f, idd)
    nv = QD.shape[1]
    J = np.empty((6, nv))
    C = np.empty((6, 6))
    for n in range(Q.shape[0]):
        q = Q[n]
        qd = QD[n]
        qdd = QDD[n]
        if q_status(q):
            return NONFINITE
        if q_status(qd):
            return NONFINITE + ARG2
        if q_status(qdd):
            return NONFINITE + 2 * ARG2
        for r in range(6):
            for c in range(nv):
                J[r, c] = 0.0
        s00 = 1.0; s01 = 0.0; s02 = 0.0; s03 = 0.0  # noqa: E702
        s10 = 0.0; s11 = 1.0; s12 = 0.0; s13 = 0.0  # noqa: E702
        s20 = 0.0; s21 = 0.0; s22 = 1.0; s23 = 0.0  # noqa: E702
        V0 = 0.0; V1 = 0.0; V2 = 0.0; V3 = 0.0; V4 = 0.0; V5 = 0.0  # noqa: E702
        # V̇ split: t (J q̈) and u (J̇ q̇), each [α; v̇] in the space frame
        t0 = 0.0; t1 = 0.0; t2 = 0.0; t3 = 0.0; t4 = 0.0; t5 = 0.0  # noqa: E702
        u0 = 0.0; u1 = 0.0; u2 = 0.0; u3 = 0.0; u4 = 0.0; u5 = 0.0  # noqa: E702
        st = 0
        for j in range(path.shape[0]):
            k = path[j]
            s00, s01, s02, s10, s11, s12, s20, s21, s22, s03, s13, s23, e = step(
                k, q, fd, idd, s00, s01, s02, s10, s11, s12, s20, s21, s22, s03, s13, s23)
            st |= e
            code = idd[ID_W * k + ND_CODE]
            if code == FIXED:
                continue
            vi = idd[ID_W * k + ND_VI]
            if code == FLOATING:
                # its six columns move with its own q: V includes its twist first (jac_dot_path)
                for c in range(6):
                    for r in range(6):
                        C[r, c] = -J[r, vi + c]
                add_columns(J, k, fd, idd, s00, s01, s02, s10, s11, s12, s20, s21, s22,
                            s03, s13, s23)
                for c in range(6):
                    for r in range(6):
                        C[r, c] += J[r, vi + c]
                for c in range(6):
                    x = qd[vi + c]
                    V0 += C[0, c] * x
                    V1 += C[1, c] * x
                    V2 += C[2, c] * x
                    V3 += C[3, c] * x
                    V4 += C[4, c] * x
                    V5 += C[5, c] * x
                for c in range(6):
                    t0, t1, t2, t3, t4, t5, u0, u1, u2, u3, u4, u5 = _accumulate(
                        qd[vi + c], qdd[vi + c], C[0, c], C[1, c], C[2, c], C[3, c], C[4, c],
                        C[5, c], V0, V1, V2, V3, V4, V5,
                        t0, t1, t2, t3, t4, t5, u0, u1, u2, u3, u4, u5)
                continue
            # a one-dof joint's space column [w, p × w + h w] (prismatic [0, w]), w = m R u;
            # a mimic joint adds it into its source's column (add_columns)
            xk = fd[k]
            m = xk[FR_MULT]
            a0 = xk[FR_AXIS]
            a1 = xk[FR_AXIS + 1]
            a2 = xk[FR_AXIS + 2]
            w0 = m * (s00 * a0 + s01 * a1 + s02 * a2)
            w1 = m * (s10 * a0 + s11 * a1 + s12 * a2)
            w2 = m * (s20 * a0 + s21 * a1 + s22 * a2)
            if code == PRISMATIC:
                c0 = 0.0; c1 = 0.0; c2 = 0.0; c3 = w0; c4 = w1; c5 = w2  # noqa: E702
            else:
                h = xk[FR_PITCH] if code == HELICAL else 0.0
                c0 = w0; c1 = w1; c2 = w2  # noqa: E702
                c3 = s13 * w2 - s23 * w1 + h * w0
                c4 = s23 * w0 - s03 * w2 + h * w1
                c5 = s03 * w1 - s13 * w0 + h * w2
            J[0, vi] += c0
            J[1, vi] += c1
            J[2, vi] += c2
            J[3, vi] += c3
            J[4, vi] += c4
            J[5, vi] += c5
            x = qd[vi]
            t0, t1, t2, t3, t4, t5, u0, u1, u2, u3, u4, u5 = _accumulate(
                x, qdd[vi], c0, c1, c2, c3, c4, c5, V0, V1, V2, V3, V4, V5,
                t0, t1, t2, t3, t4, t5, u0, u1, u2, u3, u4, u5)
            V0 += c0 * x
            V1 += c1 * x
            V2 += c2 * x
            V3 += c3 * x
            V4 += c4 * x
            V5 += c5 * x
        if st:
            return st
        # the sensor: R_WS = R_WF X_R, p = p_WF + R_WF X_p
        r00 = s00 * X[0, 0] + s01 * X[1, 0] + s02 * X[2, 0]
        r01 = s00 * X[0, 1] + s01 * X[1, 1] + s02 * X[2, 1]
        r02 = s00 * X[0, 2] + s01 * X[1, 2] + s02 * X[2, 2]
        r10 = s10 * X[0, 0] + s11 * X[1, 0] + s12 * X[2, 0]
        r11 = s10 * X[0, 1] + s11 * X[1, 1] + s12 * X[2, 1]
        r12 = s10 * X[0, 2] + s11 * X[1, 2] + s12 * X[2, 2]
        r20 = s20 * X[0, 0] + s21 * X[1, 0] + s22 * X[2, 0]
        r21 = s20 * X[0, 1] + s21 * X[1, 1] + s22 * X[2, 1]
        r22 = s20 * X[0, 2] + s21 * X[1, 2] + s22 * X[2, 2]
        p0 = s03 + s00 * X[0, 3] + s01 * X[1, 3] + s02 * X[2, 3]
        p1 = s13 + s10 * X[0, 3] + s11 * X[1, 3] + s12 * X[2, 3]
        p2 = s23 + s20 * X[0, 3] + s21 * X[1, 3] + s22 * X[2, 3]
        Rn = R[n]
        Rn[0, 0] = r00
        Rn[0, 1] = r01
        Rn[0, 2] = r02
        Rn[1, 0] = r10
        Rn[1, 1] = r11
        Rn[1, 2] = r12
        Rn[2, 0] = r20
        Rn[2, 1] = r21
        Rn[2, 2] = r22
        P[n, 0] = p0
        P[n, 1] = p1
        P[n, 2] = p2
        # ṗ = v + ω × p
        d0 = V3 + V1 * p2 - V2 * p1
        d1 = V4 + V2 * p0 - V0 * p2
        d2 = V5 + V0 * p1 - V1 * p0
        # world-frame terms: tangential, velocity product, centripetal
        a0 = t3 + t1 * p2 - t2 * p1
        a1 = t4 + t2 * p0 - t0 * p2
        a2 = t5 + t0 * p1 - t1 * p0
        b0 = u3 + u1 * p2 - u2 * p1 + V1 * d2 - V2 * d1
        b1 = u4 + u2 * p0 - u0 * p2 + V2 * d0 - V0 * d2
        b2 = u5 + u0 * p1 - u1 * p0 + V0 * d1 - V1 * d0
        e0 = 0.0
        e1 = 0.0
        e2 = 0.0
        for c in range(nv):
            w0 = J[0, c]
            w1 = J[1, c]
            w2 = J[2, c]
            x = qd[c] * qd[c]
            h0 = J[3, c] + w1 * p2 - w2 * p1
            h1 = J[4, c] + w2 * p0 - w0 * p2
            h2 = J[5, c] + w0 * p1 - w1 * p0
            e0 += (w1 * h2 - w2 * h1) * x
            e1 += (w2 * h0 - w0 * h2) * x
            e2 += (w0 * h1 - w1 * h0) * x
        An = A[n]
        for row in range(4):
            if row == TANGENTIAL:
                x0 = a0; x1 = a1; x2 = a2  # noqa: E702
            elif row == CENTRIPETAL:
                x0 = e0; x1 = e1; x2 = e2  # noqa: E702
            elif row == CORIOLIS:
                x0 = b0 - e0; x1 = b1 - e1; x2 = b2 - e2  # noqa: E702
            else:
                x0 = -g[0]; x1 = -g[1]; x2 = -g[2]  # noqa: E702
            An[row, 0] = r00 * x0 + r10 * x1 + r20 * x2
            An[row, 1] = r01 * x0 + r11 * x1 + r21 * x2
            An[row, 2] = r02 * x0 + r12 * x1 + r22 * x2
        W[n, 0] = r00 * V0 + r10 * V1 + r20 * V2
        W[n, 1] = r01 * V0 + r11 * V1 + r21 * V2
        W[n, 2] = r02 * V0 + r12 * V1 + r22 * V2
    return 0
