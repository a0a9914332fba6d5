"""Benchmark: velocity-input task-space control (MR 11.3.2) of the Panda, 10 s at 1 kHz.

mantis.simulate_velocity_control with TaskSpaceVelocity (a Python loop over compiled fk,
jacobian, log6, adjoint and one SVD per step) next to the same sampled-data loop written with
modern_robotics (FKinBody, JacobianBody, MatrixLog6, Adjoint, numpy pinv), in the same process;
both runs must end in the same configuration. The first call (Numba cache load) is reported apart.

Run: .venv/bin/python bench/control_velocity.py   Writes nothing.
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import first_call, fmt, table  # noqa: E402

import modern_robotics as mr  # noqa: E402

import mantis as mt  # noqa: E402


def mr_loop(M, Blist, q0, X_d, kp, dt, steps, vmax):
    q = q0.copy()
    for _ in range(steps):
        T = mr.FKinBody(M, Blist, q)
        Jb = mr.JacobianBody(Blist, q)
        T_err = mr.TransInv(T) @ X_d
        Xe = mr.se3ToVec(mr.MatrixLog6(T_err))
        V = mr.Adjoint(T_err) @ np.zeros(6) + kp * Xe
        q = q + dt * np.clip(np.linalg.pinv(Jb) @ V, -vmax, vmax)
    return q


def main():
    robot = mt.models.load("panda")
    n = robot.nv
    q0 = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5])
    X_d = mt.fk(robot, q0 + 0.3)
    law = mt.TaskSpaceVelocity(robot, 2.0)
    dt, t_final = 1e-3, 10.0
    # MR's body screw list at q = 0 and home pose M: the body Jacobian's columns there
    M, Blist = mt.fk(robot, np.zeros(n)), mt.jacobian(robot, np.zeros(n), ref="body")
    vmax = np.array(robot.velocity_limit)
    compile_s = first_call(lambda: mt.simulate_velocity_control(robot, q0, law, X_d, 0.01, dt=dt))
    t = time.perf_counter()
    res = mt.simulate_velocity_control(robot, q0, law, X_d, t_final, dt=dt)
    t_mantis = time.perf_counter() - t
    steps = 2000                              # the reference loop on a shorter run, per step
    t = time.perf_counter()
    q_mr = mr_loop(M, Blist, q0, X_d, 2.0, dt, steps, vmax)
    t_mr = (time.perf_counter() - t) / steps * (t_final / dt)
    agree = np.abs(q_mr - res.q[steps]).max()
    rows = [["Panda TaskSpaceVelocity, 10 s at 1 kHz", fmt(t_mantis), fmt(t_mr),
             f"{t_mr / t_mantis:.1f}x", f"{t_final / t_mantis:.1f}x real time; "
             f"|q − q_mr| = {agree:.1e} after {steps} steps; first call {compile_s:.2f} s"]]
    print(table(rows, ["what", "mantis", "modern_robotics loop", "ratio", "note"]))
    assert res.success and agree < 1e-9


if __name__ == "__main__":
    main()
