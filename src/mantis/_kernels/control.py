"""Kernels for joint-space feedback control and the closed loop (MR 11.4, 11.8 SimulateControl).

``law_torque`` evaluates the library's torque laws, one form for all of them,

    u = q̈_d·[computed torque] + K_p e + K_i z + K_d ė,     e = q_d − q, ė = q̇_d − q̇,

    PID:              τ = u
    PD + gravity:     τ = u + g̃(q)                  (RNEA of the model at q̇ = q̈ = 0)
    computed torque:  τ = M̃(q) u + h̃(q, q̇)         (one RNEA of the model with q̈ = u)

with z the integral of the error. The model is a packed body array ``DM`` (see
``mantis.dynamics._bodies``) that may differ from the plant's. ``closed_loop`` runs the law at
the control rate and integrates the plant's forward dynamics (``simulate.builtin_fd``) over
``nsub`` sub-steps per control period with the torque held (MR's ``SimulateControl`` with
``intRes``). :func:`closed_loop_python` runs the very same loop interpreted, with
``law_torque`` bound to a Python callable.
"""
import math
import types

import numpy as np

from ._jit import inline_kernel, kernel
from .rnea import WW, rnea_core
from .simulate import (EULER, RK4, SEMI_IMPLICIT, ST_CTRL, ST_FD, ST_NONFINITE, ST_OK,  # noqa: F401
                       builtin_fd)
from .task_control import LAW_OSC, contact, task_law

LAW_PID = 0
LAW_PD_GRAVITY = 1
LAW_COMPUTED_TORQUE = 2

ST_MODEL = 5   # the controller's model reported an error (status in the second slot)


@inline_kernel
def _finite(x):
    s = 0.0
    for i in range(x.shape[0]):
        s += x[i] * 0.0
    return math.isfinite(s)


@kernel
def law_torque(LI, KP, KI, KD, DM, gm, W, t, q, qd, qr, vr, ar, z, u, zero, tau):
    """τ of the law LI[0] (LAW_*) at the measured (q, q̇), reference (q_d, q̇_d, q̈_d) and error
    integral z; ``u``, ``zero`` (nv,) and ``W`` (nb, WW) are scratch. Returns a dynamics status
    (0 = ok)."""
    n = q.shape[0]
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += KP[i, j] * (qr[j] - q[j]) + KI[i, j] * z[j] + KD[i, j] * (vr[j] - qd[j])
        u[i] = s
    code = LI[0]
    if code == LAW_COMPUTED_TORQUE:
        for i in range(n):
            u[i] += ar[i]
        return rnea_core(DM, q, qd, u, gm, W[:0, :6], tau, W)
    if code == LAW_PD_GRAVITY:
        for i in range(n):
            zero[i] = 0.0
        st = rnea_core(DM, q, zero, zero, gm, W[:0, :6], tau, W)
        for i in range(n):
            tau[i] += u[i]
        return st
    for i in range(n):
        tau[i] = u[i]
    return 0


@inline_kernel
def evaluate(LI, KP, KI, KD, DM, gm, W, t, q, qd, qr, vr, ar, z, u, zero, TP, j, fs, zt, dtc,
             tau):
    """τ of any library law: the joint-space ones (:func:`law_torque`) or the task-space and
    force laws (``task_control.task_law``, codes ≥ LAW_OSC). Returns a dynamics status."""
    if LI[0] >= LAW_OSC:
        return task_law(LI, KP, KI, KD, DM, gm, t, q, qd, qr, vr, ar, TP, j, fs, zt, dtc, tau)
    return law_torque(LI, KP, KI, KD, DM, gm, W, t, q, qd, qr, vr, ar, z, u, zero, tau)


@kernel
def law_one(LI, KP, KI, KD, DM, gm, q, qd, qr, vr, ar, z, tau):
    """:func:`law_torque` for one evaluation from Python (allocates its scratch)."""
    n = q.shape[0]
    W = np.zeros((max(DM.shape[0], 1), WW))
    return law_torque(LI, KP, KI, KD, DM, gm, W, 0.0, q, qd, qr, vr, ar, z, np.zeros(n),
                      np.zeros(n), tau)


@inline_kernel
def _plant(q, v, tau, P, IP, PE, a):
    """a = q̈ of the plant under τ plus the environment's contact torques (PE = (E, EI, fd,
    idd, T, J6, Jc, tt, f), see ``task_control.contact``). Returns a dynamics status."""
    E = PE[0]
    if E.shape[0] == 0:
        return builtin_fd(q, v, tau, P, IP, a)
    tt = PE[7]
    for i in range(q.shape[0]):
        tt[i] = tau[i]
    st = contact(q, v, E, PE[1], PE[2], PE[3], PE[4], PE[5], PE[6], tt, PE[8])
    if st:
        return st
    return builtin_fd(q, v, tt, P, IP, a)


@inline_kernel
def _step(method, q, v, tau, h, P, IP, PE, S):
    """One integrator step of a fixed-base plant (q̇ = v), τ held, the environment acting at
    every stage; S (8, nv) scratch rows a1 a2 a3 a4 v2 v3 v4 qs. Returns a dynamics status."""
    n = q.shape[0]
    a1 = S[0]
    st = _plant(q, v, tau, P, IP, PE, a1)
    if st:
        return st
    if method == RK4:
        a2 = S[1]
        a3 = S[2]
        a4 = S[3]
        v2 = S[4]
        v3 = S[5]
        v4 = S[6]
        qs = S[7]
        h2 = 0.5 * h
        for i in range(n):
            qs[i] = q[i] + h2 * v[i]
            v2[i] = v[i] + h2 * a1[i]
        st = _plant(qs, v2, tau, P, IP, PE, a2)
        if st:
            return st
        for i in range(n):
            qs[i] = q[i] + h2 * v2[i]
            v3[i] = v[i] + h2 * a2[i]
        st = _plant(qs, v3, tau, P, IP, PE, a3)
        if st:
            return st
        for i in range(n):
            qs[i] = q[i] + h * v3[i]
            v4[i] = v[i] + h * a3[i]
        st = _plant(qs, v4, tau, P, IP, PE, a4)
        if st:
            return st
        h6 = h / 6.0
        for i in range(n):
            q[i] += h6 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i])
            v[i] += h6 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
    elif method == SEMI_IMPLICIT:
        for i in range(n):
            v[i] += h * a1[i]
            q[i] += h * v[i]
    else:   # explicit Euler (MR's EulerStep)
        for i in range(n):
            q[i] += h * v[i]
            v[i] += h * a1[i]
    return 0


@kernel
def closed_loop(P, IP, LI, KP, KI, KD, ZL, DM, gm, q0, qd0, t0, dtc, nsub, method, R, NZ,
                delay, TL, Q, QD, TAU, TCMD, SAT, ST, TP, PE, NF, ZT, FE, FS):
    """Run N = Q.shape[0] − 1 control periods of length dtc from (q0, qd0).

    At control step j the law sees the measurement of step max(j − delay, 0) (stored state +
    noise row NZ[·] = [δq, δq̇]) and the reference R[j] = (q_d, q̇_d, q̈_d) (3, nv); its torque is
    clipped to ±TL (SAT flags the clipped joints) and held over ``nsub`` integrator steps of
    dtc / nsub. The error integral z advances by dtc · e after each step, clamped to ±ZL, and
    stops on a joint while that joint saturates (conditional integration: anti-windup).
    The environment PE (walls, see :func:`_plant`) acts inside the plant at every integrator
    stage; FE[j] is its force on the robot at sample j and the law senses FS[j] = FE[m] +
    NF[m]. Task-space laws read TP (``task_control.task_law``) and keep their state in ZT.
    Fills Q, QD (state at each control instant), TCMD (law), TAU (applied); ST[0] = the
    dynamics status behind a failure. Returns (status, samples filled).
    """
    n = q0.shape[0]
    q = q0.copy()
    v = qd0.copy()
    z = np.zeros(n)
    qm = np.zeros(n)
    vm = np.zeros(n)
    tc = np.zeros(n)
    ta = np.zeros(n)
    u = np.zeros(n)
    zero = np.zeros(n)
    W = np.zeros((max(DM.shape[0], 1), WW))
    S = np.zeros((8, n))
    fc = np.zeros(3)
    N = Q.shape[0] - 1
    h = dtc / nsub
    for j in range(N + 1):
        for i in range(n):
            Q[j, i] = q[i]
            QD[j, i] = v[i]
        if PE[0].shape[0] > 0:
            st = contact(q, v, PE[0], PE[1], PE[2], PE[3], PE[4], PE[5], PE[6], PE[7], fc)
            if st != 0:
                ST[0] = st
                return ST_FD, j + 1
            for i in range(3):
                FE[j, i] = fc[i]
        m = j - delay
        if m < 0:
            m = 0
        for i in range(n):
            qm[i] = Q[m, i] + NZ[m, i]
            vm[i] = QD[m, i] + NZ[m, n + i]
        for i in range(3):
            FS[j, i] = FE[m, i] + NF[m, i]
        st = evaluate(LI, KP, KI, KD, DM, gm, W, t0 + j * dtc, qm, vm, R[j, 0], R[j, 1],
                      R[j, 2], z, u, zero, TP, j, FS[j], ZT, dtc, tc)
        if st != 0:
            ST[0] = st
            return ST_MODEL, j
        if not _finite(tc):
            return ST_CTRL, j
        for i in range(n):
            x = tc[i]
            s = False
            if x > TL[i]:
                x = TL[i]
                s = True
            elif x < -TL[i]:
                x = -TL[i]
                s = True
            ta[i] = x
            TCMD[j, i] = tc[i]
            TAU[j, i] = x
            SAT[j, i] = s
            if not s:
                zi = z[i] + dtc * (R[j, 0, i] - qm[i])
                if zi > ZL[i]:
                    zi = ZL[i]
                elif zi < -ZL[i]:
                    zi = -ZL[i]
                z[i] = zi
        if j == N:
            break
        for s in range(nsub):
            st = _step(method, q, v, ta, h, P, IP, PE, S)
            if st != 0:
                ST[0] = st
                return ST_FD, j + 1
            if not (_finite(q) and _finite(v)):
                for i in range(n):
                    Q[j + 1, i] = q[i]
                    QD[j + 1, i] = v[i]
                return ST_NONFINITE, j + 2
    return ST_OK, N + 1


def closed_loop_python(law, *args):
    """:func:`closed_loop` interpreted, with ``evaluate`` bound to the Python ``law``."""
    f = getattr(closed_loop, "py_func", closed_loop)
    g = dict(f.__globals__)
    g["evaluate"] = law
    g["_step"] = getattr(_step, "py_func", _step)
    g["_step"] = types.FunctionType(g["_step"].__code__, dict(g["_step"].__globals__,
                                    _plant=getattr(_plant, "py_func", _plant)), "_step")
    return types.FunctionType(f.__code__, g, f.__name__)(*args)
