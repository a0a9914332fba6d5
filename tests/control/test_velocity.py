"""Velocity-input control (MR 11.3): MR's FeedbackControl numbers, the geodesic decay of the
task error, first/second-order joint error dynamics against the closed forms, feedforward
tracking, saturation and honest failures."""
from __future__ import annotations

import numpy as np
import pytest

import mantis as mt
from mantis.control import (JointVelocity, TaskSpaceVelocity, VelocityControlStatus, desired_twist,
                            error_dynamics, response_metrics, simulate_velocity_control)
from mantis.errors import InvalidInputError, ShapeError, SingularityError

mr = pytest.importorskip("modern_robotics")

PANDA_Q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5])
UR5_Q = np.array([0.3, -1.2, 1.5, -1.0, 1.2, 0.4])

# MR 13.5 (capstone, FeedbackControl test input): X is printed rounded to 3 digits, so it is
# not quite a rotation; Mantis requires a transform, so it is projected onto SE(3) first.
X_PRINTED = np.array([[0.170, 0, 0.985, 0.387], [0, 1, 0, 0], [-0.985, 0, 0.170, 0.570],
                      [0, 0, 0, 1]])
XD = np.array([[0, 0, 1, 0.5], [0, 1, 0, 0], [-1, 0, 0, 0.5], [0, 0, 0, 1.0]])
XD_NEXT = np.array([[0, 0, 1, 0.6], [0, 1, 0, 0], [-1, 0, 0, 0.3], [0, 0, 0, 1.0]])


@pytest.fixture(scope="module")
def panda():
    return mt.models.load("panda")


@pytest.fixture(scope="module")
def ur5():
    return mt.models.load("ur5")


def test_mr_feedback_control_numbers(panda):
    X = mt.project_to_se3(X_PRINTED)
    Vd = desired_twist(XD, XD_NEXT, 0.01)
    # oracle: modern_robotics on the same matrices
    Vd_mr = mr.se3ToVec(mr.MatrixLog6(mr.TransInv(XD) @ XD_NEXT)) / 0.01
    Xe_mr = mr.se3ToVec(mr.MatrixLog6(mr.TransInv(X) @ XD))
    AdVd_mr = mr.Adjoint(mr.TransInv(X) @ XD) @ Vd_mr
    np.testing.assert_allclose(Vd, Vd_mr, atol=1e-10)
    V0, Xe = TaskSpaceVelocity(panda, 0.0).twist(X, XD, Vd)
    V1, _ = TaskSpaceVelocity(panda, 1.0).twist(X, XD, Vd)
    np.testing.assert_allclose(V0, AdVd_mr, atol=1e-10)
    np.testing.assert_allclose(Xe, Xe_mr, atol=1e-10)
    np.testing.assert_allclose(V1, AdVd_mr + Xe_mr, atol=1e-10)
    # the book's printed numbers (computed from the unrounded X): agree to their rounding
    np.testing.assert_allclose(Vd, [0, 0, 0, 20, 0, 10], atol=1e-12)
    np.testing.assert_allclose(V0, [0, 0, 0, 21.409, 0, 6.455], atol=3e-3)
    np.testing.assert_allclose(Xe, [0, 0.171, 0, 0.080, 0, 0.107], atol=1e-3)
    np.testing.assert_allclose(V1, [0, 0.171, 0, 21.488, 0, 6.562], atol=3e-3)
    # batched: a stack of poses gives the stack of results
    Vb, Xeb = TaskSpaceVelocity(panda, 1.0).twist(np.stack([X, XD]), XD, Vd)
    np.testing.assert_allclose(Vb[0], V1, atol=1e-12)
    np.testing.assert_allclose(Xeb[1], 0, atol=1e-12)


@pytest.mark.parametrize("name, q0, kp", [("panda", PANDA_Q, 2.0), ("ur5", UR5_Q, 1.5)])
def test_task_error_decays_on_the_geodesic(name, q0, kp, request):
    robot = request.getfixturevalue(name)
    Xd = mt.fk(robot, q0 + 0.12)
    res = simulate_velocity_control(robot, q0, TaskSpaceVelocity(robot, kp), Xd, 1.0, dt=1e-2,
                                    hold=False, velocity_limit=np.inf)
    assert res.success
    # X_e(t) = e^{−K_p t} X_e(0) exactly (MR 11.3.2); X_e recomputed here with mr as oracle
    Xe = np.array([mr.se3ToVec(mr.MatrixLog6(mr.TransInv(mt.fk(robot, q)) @ Xd))
                   for q in res.q[::10]])
    expected = np.exp(-kp * res.t[::10])[:, None] * Xe[0]
    np.testing.assert_allclose(Xe, expected, atol=1e-8)
    np.testing.assert_allclose(res.X_e[::10], Xe, atol=1e-9)


def test_joint_p_first_order_time_constant(panda):
    kp = 4.0
    q_d = PANDA_Q + 0.2
    res = simulate_velocity_control(panda, PANDA_Q, JointVelocity(kp), q_d, 2.0, dt=1e-3)
    ed = error_dynamics(kp)
    assert ed.time_constant == pytest.approx(1 / kp)
    m = response_metrics(res.t, res.error, steady_state=0.0)
    np.testing.assert_allclose(m.settling_time, ed.settling_time, rtol=0.02)
    # the fitted time constant of the logarithm of the error
    slope = np.polyfit(res.t[:1000], np.log(res.error[:1000, 0]), 1)[0]
    assert -1 / slope == pytest.approx(ed.time_constant, rel=0.02)
    assert not res.saturated.any()


def test_joint_pi_on_a_ramp(panda):
    b = np.linspace(0.05, 0.2, 7)        # ramp rates [rad/s], no feedforward given
    kp, ki = 3.0, 4.0
    e0 = b / kp                          # start on the P steady state: ė(0) = 0

    def ramp(t):
        return PANDA_Q + e0 + b * t      # θ_d only: the law has no θ̇_d

    p = simulate_velocity_control(panda, PANDA_Q, JointVelocity(kp), ramp, 3.0, dt=1e-2,
                                  hold=False)
    np.testing.assert_allclose(p.error[-1], b / kp, rtol=1e-8)    # P: e_ss = b/K_p
    pi = simulate_velocity_control(panda, PANDA_Q, JointVelocity(kp, ki), ramp, 8.0, dt=1e-2,
                                   hold=False)
    assert np.abs(pi.error[-1]).max() < 1e-4 * np.abs(e0).max()  # PI: e_ss → 0
    # ë + K_p ė + K_i e = 0 from e(0) = e0, ė(0) = 0 (MR 11.3.1.2)
    ed = error_dynamics(ki, kd=kp)
    r1, r2 = ed.roots
    free = np.real((r2 * np.exp(r1 * pi.t) - r1 * np.exp(r2 * pi.t)) / (r2 - r1))
    np.testing.assert_allclose(pi.error, free[:, None] * e0, atol=1e-8)
    m = response_metrics(pi.t, pi.error[:, 0], steady_state=0.0)
    assert m.overshoot == pytest.approx(ed.overshoot, rel=0.02)
    assert m.settling_time == pytest.approx(ed.settling_time, rel=0.02)


def test_feedforward_only_tracks_exactly(panda):
    traj = mt.quintic_trajectory(PANDA_Q, PANDA_Q + 0.4, 1.0)
    res = simulate_velocity_control(panda, PANDA_Q, JointVelocity(0.0), traj, 1.0, dt=1e-2,
                                    hold=False)
    assert np.abs(res.error).max() < 1e-8
    # a ramp sampled at the control instants: the held input is exact
    t = 1e-2 * np.arange(101)
    v = np.full(7, 0.3)
    res = simulate_velocity_control(panda, PANDA_Q, JointVelocity(0.0),
                                    (PANDA_Q + t[:, None] * v, v), 1.0, dt=1e-2)
    assert np.abs(res.error).max() < 1e-12

    # task space: X_d(t) = fk(θ_d(t)) with its body twist, K_p = 0
    def pose(t):
        q, qd, _ = traj.sample(t)
        return mt.fk(panda, q), mt.jacobian(panda, q, ref="body") @ qd

    res = simulate_velocity_control(panda, PANDA_Q, TaskSpaceVelocity(panda, 0.0), pose, 1.0,
                                    dt=1e-2, hold=False)
    assert res.success and np.abs(res.X_e).max() < 1e-7


def test_saturation_noise_and_delay(panda):
    q_d = PANDA_Q + 1.0
    res = simulate_velocity_control(panda, PANDA_Q, JointVelocity(10.0), q_d, 0.2, dt=1e-2,
                                    velocity_limit=0.5)
    assert res.saturated[0].all() and np.abs(res.u).max() <= 0.5
    np.testing.assert_allclose(res.u_command[0], 10.0)
    np.testing.assert_allclose(np.diff(res.q, axis=0), 1e-2 * res.u[:-1], atol=1e-15)
    a = simulate_velocity_control(panda, PANDA_Q, JointVelocity(2.0), q_d, 0.1, noise=1e-3,
                                  seed=3)
    b = simulate_velocity_control(panda, PANDA_Q, JointVelocity(2.0), q_d, 0.1, noise=1e-3,
                                  seed=3)
    np.testing.assert_array_equal(a.q, b.q)
    d = simulate_velocity_control(panda, PANDA_Q, JointVelocity(2.0), q_d, 0.05, delay=2,
                                  dt=1e-2)
    np.testing.assert_allclose(d.u[:3], [2.0 * (q_d - PANDA_Q)] * 3)   # sees θ(0) thrice


def test_honest_failures(panda, ur5):
    # gains too high for the sampling period, no limits: blows up, stops with finite arrays
    res = simulate_velocity_control(panda, PANDA_Q, JointVelocity(1000.0), PANDA_Q + 0.1, 5.0,
                                    dt=1e-2, velocity_limit=np.inf)
    assert res.status is VelocityControlStatus.DIVERGED and not res.success
    assert np.isfinite(res.q).all() and res.t[-1] < 5.0
    res = simulate_velocity_control(panda, PANDA_Q, lambda t, q, ref: np.full(7, np.nan),
                                    PANDA_Q, 0.1)
    assert res.status is VelocityControlStatus.CONTROLLER_FAILED
    # UR5 wrist singularity (θ5 = 0): the undamped inverse does not exist
    qs = UR5_Q.copy()
    qs[4] = 0.0
    Xd = mt.fk(ur5, UR5_Q)
    with pytest.raises(SingularityError):
        TaskSpaceVelocity(ur5, 1.0)(0.0, qs, Xd)
    res = simulate_velocity_control(ur5, qs, TaskSpaceVelocity(ur5, 1.0), Xd, 0.1, dt=1e-2)
    assert res.status is VelocityControlStatus.SINGULAR and not res.success
    res = simulate_velocity_control(ur5, qs, TaskSpaceVelocity(ur5, 1.0, damping=0.05), Xd, 0.1,
                                    dt=1e-2)
    assert res.success and np.isfinite(res.u).all()


def test_bad_input(panda):
    with pytest.raises(InvalidInputError, match="kp"):
        JointVelocity(np.diag([1.0, -1.0]))
    with pytest.raises(InvalidInputError, match="ki"):
        TaskSpaceVelocity(panda, 1.0, -0.5)
    with pytest.raises(InvalidInputError, match="kp"):
        TaskSpaceVelocity(panda, np.eye(6) + np.eye(6, k=1))
    with pytest.raises(ShapeError, match="kp"):
        TaskSpaceVelocity(panda, np.ones(5))
    with pytest.raises(ShapeError, match="kp"):
        JointVelocity(np.ones(3))(0.0, PANDA_Q, PANDA_Q)
    with pytest.raises(InvalidInputError, match="frame"):
        TaskSpaceVelocity(panda, 1.0, frame="nope")
    with pytest.raises(ShapeError, match="q0"):
        simulate_velocity_control(panda, np.zeros(3), JointVelocity(1.0), PANDA_Q, 1.0)
    with pytest.raises(InvalidInputError, match="q0"):
        simulate_velocity_control(panda, np.full(7, np.nan), JointVelocity(1.0), PANDA_Q, 1.0)
    with pytest.raises(ShapeError, match="reference"):
        simulate_velocity_control(panda, PANDA_Q, JointVelocity(1.0), np.zeros(3), 1.0)
    with pytest.raises(ShapeError, match="reference"):
        simulate_velocity_control(panda, PANDA_Q, TaskSpaceVelocity(panda, 1.0), np.eye(3), 1.0)
    with pytest.raises(InvalidInputError, match="reference"):
        simulate_velocity_control(panda, PANDA_Q, TaskSpaceVelocity(panda, 1.0), 2 * np.eye(4), 1.0)
    with pytest.raises(InvalidInputError, match="delay"):
        simulate_velocity_control(panda, PANDA_Q, JointVelocity(1.0), PANDA_Q, 1.0, delay=1,
                                  hold=False)
    with pytest.raises(InvalidInputError, match="X_d"):
        desired_twist(2 * np.eye(4), np.eye(4), 0.1)
    with pytest.raises(InvalidInputError, match="dt"):
        desired_twist(np.eye(4), np.eye(4), 0.0)
    with pytest.raises(ShapeError, match="controller"):
        simulate_velocity_control(panda, PANDA_Q, lambda t, q, ref: np.zeros(3), PANDA_Q, 0.1)
