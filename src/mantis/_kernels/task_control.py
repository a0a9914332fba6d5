"""Kernels for contact with an environment and the task-space control laws (MR 11.4.4–11.7;
ETH 4.2–4.3), called by the closed loop of ``control.py``.

Environment: walls, one row of ``E`` each (layout ``E_*``): a plane {x : n·(x − p) ≥ 0 free}
touched at the point ``offset`` of a plant frame (node ``EI[i]``). With penetration
d = −n·(x − p) > 0 the wall pushes on the robot with f = n max(0, k d − b n·ẋ) (world axes),
joint torque J_cᵀ f, J_c (3, nv) the point's world-velocity Jacobian.

Task laws (code LI[0], task frame node LI[1] of the controller's model), with x, ẋ the task
point (the frame origin), J its (3, nv) Jacobian, Λ = (J M⁻¹ Jᵀ)⁻¹, f_s the sensed contact
force on the robot (world axes), F_tip = −f_s the force the robot exerts (MR's convention),
posture term Nᵀ M q̈₀ = M q̈₀ − Jᵀ Λ J q̈₀ with q̈₀ = K_p0 (q_post − q) − K_d0 q̇:

    OSC        τ = Jᵀ Λ (ẍ* − J̇ q̇) + h + Nᵀ M q̈₀,  ẍ* = ẍ_d + K_d ė_v + K_p e_x
    IMPEDANCE  ẍ* = ẍ_d + M_d⁻¹ (f_env − B (ẋ − ẋ_d) − K (x − x_d)), τ as OSC − Jᵀ f_s + J_bᵀ F_c
    FORCE      τ = g̃ + Jᵀ (F_d + K_fp F_e + K_fi ∫F_e − K_damp ẋ),  F_e = F_d − F_tip (MR eq. 11.50)
    HYBRID     τ = Jᵀ (P Λ (ẍ* − J̇ q̇) + (I − P)(F_d + K_fp F_e + K_fi ∫F_e)) + h + Nᵀ M q̈₀,
               P = I − Aᵀ (A Λ⁻¹ Aᵀ)⁻¹ A Λ⁻¹, A = nᵀ (MR eqs. 11.63–11.64), the motion
               errors of ẍ* taken along the free directions, S = I − n nᵀ
    ADMITTANCE M_d ẍ_a + B (ẋ_a − ẋ_d) + K (x_a − x_d) = f_s drives the reference x_a that an
               inner OSC loop tracks (MR 11.7.2)
    JOINT_IMP  q̈* = q̈_d + M_d⁻¹ (Jᵀ f_s − B (q̇ − q̇_d) − K (q − q_d)), τ = M̃ q̈* + h̃ − Jᵀ f_s

The law state ``zt`` (6,) (∫F_e, or x_a and ẋ_a) advances by ``dtc`` after each evaluation.
"""
import numpy as np

from ._jit import inline_kernel, kernel
from .crba import CW, crba_core
from .forward import fk_frame
from .jacobian import BODY, HYBRID, jac_dot_frame, jac_frame
from .minv import cholesky, cholesky_solve_factored
from .rnea import WW, rnea_core
from .status import SINGULAR

# one wall per row of E
E_P = 0      # a point of the plane (3)
E_N = 3      # its unit normal, pointing to the free side (3)
E_K = 6      # stiffness
E_B = 7      # damping
E_O = 8      # the contact point in its frame (3)
EW = 11

LAW_OSC = 3
LAW_IMPEDANCE = 4
LAW_FORCE = 5
LAW_HYBRID = 6
LAW_ADMITTANCE = 7
LAW_JOINT_IMPEDANCE = 8

# the (3, 3) gain slots of TK
K_P = 0      # task stiffness K_p / K
K_D = 1      # task damping K_d / B
K_MINV = 2   # M_d⁻¹ (impedance, admittance)
K_FP = 3
K_FI = 4
K_DAMP = 5
K_IP = 6     # admittance: inner-loop K_p, K_d
K_ID = 7
KN = 8

# TV layout
V_FD = 0     # F_d (3)
V_N = 3      # constraint normal (3)
V_FTIP = 6   # constant tip wrench [m, f] in the task frame (6)
VN = 12


@kernel
def contact(q, v, E, EI, fd, idd, T, J6, Jc, tt, f):
    """f (3,) = the total wall force on the robot at (q, q̇); tt (nv,) += Σ J_cᵀ f_i. Status."""
    n = q.shape[0]
    for i in range(3):
        f[i] = 0.0
    for w in range(E.shape[0]):
        st = fk_frame(q, EI[w], fd, idd, T)
        if st:
            return st
        st = jac_frame(q, EI[w], HYBRID, fd, idd, J6)
        if st:
            return st
        o0 = E[w, E_O]
        o1 = E[w, E_O + 1]
        o2 = E[w, E_O + 2]
        r0 = T[0, 0] * o0 + T[0, 1] * o1 + T[0, 2] * o2
        r1 = T[1, 0] * o0 + T[1, 1] * o1 + T[1, 2] * o2
        r2 = T[2, 0] * o0 + T[2, 1] * o1 + T[2, 2] * o2
        n0 = E[w, E_N]
        n1 = E[w, E_N + 1]
        n2 = E[w, E_N + 2]
        d = -(n0 * (T[0, 3] + r0 - E[w, E_P]) + n1 * (T[1, 3] + r1 - E[w, E_P + 1])
              + n2 * (T[2, 3] + r2 - E[w, E_P + 2]))
        if not d > 0.0:
            continue
        vn = 0.0
        for c in range(n):
            a0 = J6[3, c] + J6[1, c] * r2 - J6[2, c] * r1
            a1 = J6[4, c] + J6[2, c] * r0 - J6[0, c] * r2
            a2 = J6[5, c] + J6[0, c] * r1 - J6[1, c] * r0
            Jc[0, c] = a0
            Jc[1, c] = a1
            Jc[2, c] = a2
            vn += (n0 * a0 + n1 * a1 + n2 * a2) * v[c]
        s = E[w, E_K] * d - E[w, E_B] * vn
        if not s > 0.0:
            continue
        f[0] += s * n0
        f[1] += s * n1
        f[2] += s * n2
        for c in range(n):
            tt[c] += s * (n0 * Jc[0, c] + n1 * Jc[1, c] + n2 * Jc[2, c])
    return 0


@inline_kernel
def _mv3(A, x, out, acc):
    """out (3,) = A x (acc = False) or out += A x."""
    for i in range(3):
        s = A[i, 0] * x[0] + A[i, 1] * x[1] + A[i, 2] * x[2]
        out[i] = out[i] + s if acc else s


@inline_kernel
def _inv3(A, out):
    """out = A⁻¹ for a 3×3 A; returns False when A is (near) singular."""
    c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
    c01 = A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]
    c02 = A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]
    det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
    scale = 0.0
    for i in range(3):
        for j in range(3):
            scale = max(scale, abs(A[i, j]))
    if not abs(det) > 1e-12 * scale * scale * scale:
        return False
    out[0, 0] = c00 / det
    out[1, 0] = c01 / det
    out[2, 0] = c02 / det
    out[0, 1] = (A[0, 2] * A[2, 1] - A[0, 1] * A[2, 2]) / det
    out[1, 1] = (A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]) / det
    out[2, 1] = (A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]) / det
    out[0, 2] = (A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]) / det
    out[1, 2] = (A[0, 2] * A[1, 0] - A[0, 0] * A[1, 2]) / det
    out[2, 2] = (A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]) / det
    return True


@kernel
def task_law(LI, KP, KI, KD, DM, gm, t, q, qd, qr, vr, ar, TP, j, fs, zt, dtc, tau):
    """τ (nv,) of the task law LI[0] (module docstring) at the measured (q, q̇), posture or joint
    reference (q_r, q̇_r, q̈_r), control step j (the task reference XR[j] of TP = (fd, idd, XR,
    TK, TV)) and sensed force fs (3,); advances zt by dtc. Returns a dynamics status."""
    fd = TP[0]
    idd = TP[1]
    XR = TP[2]
    TK = TP[3]
    TV = TP[4]
    code = LI[0]
    node = LI[1]
    n = q.shape[0]
    nb = max(DM.shape[0], 1)
    W = np.empty((nb + 2, max(CW, WW)))
    J6 = np.empty((6, n))
    Jd = np.empty((6, n))
    T = np.empty((4, 4))
    h = np.empty(n)
    zero = np.zeros(n)
    st = jac_dot_frame(q, qd, node, HYBRID, fd, idd, J6, Jd)
    if st:
        return st
    st = fk_frame(q, node, fd, idd, T)
    if st:
        return st
    J = J6[3:]
    x = np.empty(3)
    xv = np.zeros(3)
    jdqd = np.zeros(3)
    for i in range(3):
        x[i] = T[i, 3]
        for c in range(n):
            xv[i] += J[i, c] * qd[c]
            jdqd[i] += Jd[3 + i, c] * qd[c]
    xd = XR[j, 0]
    vd = XR[j, 1]
    ad = XR[j, 2]
    F = np.zeros(3)
    if code == LAW_FORCE:
        st = rnea_core(DM, q, zero, zero, gm, W[:0, :6], tau, W)
        if st:
            return st
        fe = np.empty(3)
        for i in range(3):
            fe[i] = TV[V_FD + i] + fs[i]        # F_e = F_d − F_tip, F_tip = −f_s
        for i in range(3):
            s = TV[V_FD + i]
            for k in range(3):
                s += TK[K_FP, i, k] * fe[k] + TK[K_FI, i, k] * zt[k] - TK[K_DAMP, i, k] * xv[k]
            F[i] = s
        for c in range(n):
            tau[c] += J[0, c] * F[0] + J[1, c] * F[1] + J[2, c] * F[2]
        for i in range(3):
            zt[i] += dtc * fe[i]
        return 0
    # the model's M (Cholesky factor kept apart) and h = c + g
    M = np.empty((n, n))
    st = crba_core(DM, q, M, W, W[nb:, :6])
    if st:
        return st
    st = rnea_core(DM, q, qd, zero, gm, W[:0, :6], h, W)
    if st:
        return st
    L = M.copy()
    if cholesky(L):
        return SINGULAR
    MJ = np.empty((3, n))           # rows: M⁻¹ Jᵀ columns
    for i in range(3):
        for c in range(n):
            MJ[i, c] = J[i, c]
        cholesky_solve_factored(L, MJ[i])
    Li = np.empty((3, 3))           # Λ⁻¹ = J M⁻¹ Jᵀ
    for i in range(3):
        for k in range(3):
            s = 0.0
            for c in range(n):
                s += J[i, c] * MJ[k, c]
            Li[i, k] = s
    Lam = np.empty((3, 3))
    if not _inv3(Li, Lam):
        return SINGULAR
    if code == LAW_JOINT_IMPEDANCE:
        te = np.zeros(n)            # τ_ext = Jᵀ f_s
        for c in range(n):
            te[c] = J[0, c] * fs[0] + J[1, c] * fs[1] + J[2, c] * fs[2]
        b = np.empty(n)
        for i in range(n):
            s = te[i]
            for k in range(n):
                s -= KD[i, k] * (qd[k] - vr[k]) + KP[i, k] * (q[k] - qr[k])
            b[i] = s
        for i in range(n):
            s = ar[i]
            for k in range(n):
                s += KI[i, k] * b[k]
            zero[i] = s             # q̈*
        for i in range(n):
            s = h[i] - te[i]
            for k in range(n):
                s += M[i, k] * zero[k]
            tau[i] = s
        return 0
    acc = np.empty(3)
    e = np.empty(3)
    if code == LAW_ADMITTANCE:
        # ẍ_a from the admittance, then the inner loop tracks x_a
        for i in range(3):
            e[i] = fs[i]
            for k in range(3):
                e[i] -= TK[K_D, i, k] * (zt[3 + k] - vd[k]) + TK[K_P, i, k] * (zt[k] - xd[k])
        aa = np.empty(3)
        _mv3(TK[K_MINV], e, aa, False)
        for i in range(3):
            s = aa[i]
            for k in range(3):
                s += TK[K_ID, i, k] * (zt[3 + k] - xv[k]) + TK[K_IP, i, k] * (zt[k] - x[k])
            acc[i] = s
        for i in range(3):
            zt[3 + i] += dtc * aa[i]
            zt[i] += dtc * zt[3 + i]
    elif code == LAW_IMPEDANCE:
        Ft = TV[V_FTIP:V_FTIP + 6]
        for i in range(3):
            s = fs[i] - (T[i, 0] * Ft[3] + T[i, 1] * Ft[4] + T[i, 2] * Ft[5])
            for k in range(3):
                s -= TK[K_D, i, k] * (xv[k] - vd[k]) + TK[K_P, i, k] * (x[k] - xd[k])
            e[i] = s
        _mv3(TK[K_MINV], e, acc, False)
        for i in range(3):
            acc[i] += ad[i]
    else:
        ex = np.empty(3)
        ev = np.empty(3)
        ea = np.empty(3)
        for i in range(3):
            ex[i] = xd[i] - x[i]
            ev[i] = vd[i] - xv[i]
            ea[i] = ad[i]
        if code == LAW_HYBRID:      # motion errors along the free directions only: (I − n nᵀ)
            nn = TV[V_N:V_N + 3]
            px = nn[0] * ex[0] + nn[1] * ex[1] + nn[2] * ex[2]
            pv = nn[0] * ev[0] + nn[1] * ev[1] + nn[2] * ev[2]
            pa = nn[0] * ea[0] + nn[1] * ea[1] + nn[2] * ea[2]
            for i in range(3):
                ex[i] -= px * nn[i]
                ev[i] -= pv * nn[i]
                ea[i] -= pa * nn[i]
        for i in range(3):
            s = ea[i]
            for k in range(3):
                s += TK[K_D, i, k] * ev[k] + TK[K_P, i, k] * ex[k]
            acc[i] = s
    for i in range(3):
        e[i] = acc[i] - jdqd[i]
    _mv3(Lam, e, F, False)          # F = Λ (ẍ* − J̇ q̇)
    if code == LAW_HYBRID:
        nn = TV[V_N:V_N + 3]
        u = np.empty(3)             # u = Λ⁻¹ n, s = nᵀ Λ⁻¹ n;  P = I − n uᵀ / s
        _mv3(Li, nn, u, False)
        sn = nn[0] * u[0] + nn[1] * u[1] + nn[2] * u[2]
        if not sn > 0.0:
            return SINGULAR
        fe = np.empty(3)
        ff = np.empty(3)
        for i in range(3):
            fe[i] = TV[V_FD + i] + fs[i]
        for i in range(3):
            s = TV[V_FD + i]
            for k in range(3):
                s += TK[K_FP, i, k] * fe[k] + TK[K_FI, i, k] * zt[k]
            ff[i] = s
        pm = (u[0] * F[0] + u[1] * F[1] + u[2] * F[2]) / sn
        pf = (u[0] * ff[0] + u[1] * ff[1] + u[2] * ff[2]) / sn
        for i in range(3):
            F[i] = F[i] - nn[i] * pm + nn[i] * pf
        for i in range(3):
            zt[i] += dtc * fe[i]
    # posture: Nᵀ M q̈₀ = M q̈₀ − Jᵀ Λ J q̈₀
    a0 = np.empty(n)
    for i in range(n):
        s = 0.0
        for k in range(n):
            s += KP[i, k] * (qr[k] - q[k]) - KD[i, k] * qd[k]
        a0[i] = s
    ja = np.zeros(3)
    for i in range(3):
        for c in range(n):
            ja[i] += J[i, c] * a0[c]
    _mv3(Lam, ja, e, False)
    for i in range(3):
        F[i] -= e[i]
    for i in range(n):
        s = h[i] + J[0, i] * F[0] + J[1, i] * F[1] + J[2, i] * F[2]
        for k in range(n):
            s += M[i, k] * a0[k]
        tau[i] = s
    if code == LAW_IMPEDANCE or code == LAW_ADMITTANCE:
        for c in range(n):
            tau[c] -= J[0, c] * fs[0] + J[1, c] * fs[1] + J[2, c] * fs[2]
    if code == LAW_IMPEDANCE:
        Jb = np.empty((6, n))
        st = jac_frame(q, node, BODY, fd, idd, Jb)
        if st:
            return st
        for c in range(n):
            s = 0.0
            for r in range(6):
                s += Jb[r, c] * TV[V_FTIP + r]
            tau[c] += s
    return 0

