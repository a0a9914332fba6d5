"""Torque-level task hierarchy (Khatib; ETH 4.3): the primary task obeys its closed-form
second-order error dynamics, lower tasks converge in their freedom and make no acceleration of
higher ones (checked through the plant's forward dynamics), joint limits hold, singular tasks
raise."""
from __future__ import annotations

import numpy as np
import pytest

import mantis as mt
from mantis.control import (JointLimits, FrameOrientation, FramePosition, JointPosture,
                            TaskHierarchy, error_dynamics)
from mantis.errors import InvalidInputError, ShapeError, SingularityError

Q0 = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5])
STEP = np.array([0.05, -0.04, 0.03])


@pytest.fixture(scope="module")
def panda():
    return mt.models.load("panda")


def _run(robot, law, q0, t_final, dt, ref=None):
    """RK4 of the plant with the law evaluated at every stage (the continuous-time loop)."""
    n = robot.nv

    def f(t, x):
        q, qd = x[:n], x[n:]
        return np.concatenate([qd, mt.forward_dynamics(robot, q, qd, law(t, q, qd, ref))])

    x = np.concatenate([q0, np.zeros(n)])
    X = [x]
    for k in range(int(round(t_final / dt))):
        t = k * dt
        k1 = f(t, x)
        k2 = f(t + dt / 2, x + dt / 2 * k1)
        k3 = f(t + dt / 2, x + dt / 2 * k2)
        k4 = f(t + dt, x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        X.append(x)
    return dt * np.arange(len(X)), np.array(X)


def _free_response(kp, kd, t):
    """e(t)/e(0) of ë + kd ė + kp e = 0 from ė(0) = 0, from error_dynamics' roots."""
    r1, r2 = error_dynamics(kp, kd=kd).roots
    return np.real((r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r2 - r1))


def test_three_levels_primary_exact_lower_converge(panda):
    T0 = mt.fk(panda, Q0)
    target = T0[:3, 3] + STEP
    Rd = mt.exp3([0.15, -0.1, 0.05]) @ T0[:3, :3]
    q_post = Q0 + np.array([0.3, 0, -0.3, 0, 0.3, 0, 0.3])
    law = TaskHierarchy(panda, [FramePosition(panda.ee, target, 100.0, 12.0),
                                FrameOrientation(panda.ee, Rd, 64.0, 16.0),
                                JointPosture(q_post, 36.0, 12.0)])
    t, X = _run(panda, law, Q0, 1.5, 5e-3)
    e = target - mt.fk(panda, X[:, :7])[:, :3, 3]
    # ë + K_d ė + K_p e = 0 exactly: the closed form of error_dynamics, to RK4 accuracy
    np.testing.assert_allclose(e, _free_response(100.0, 12.0, t)[:, None] * STEP, atol=1e-8)
    # the orientation converges in the freedom the position leaves
    R_end = mt.fk(panda, X[-1, :7])[:3, :3]
    assert np.linalg.norm(mt.log3(Rd @ R_end.T)) < 1e-3
    # the posture converges in its remaining freedom: its torque vanishes, the arm is at rest
    terms = law.terms(0.0, X[-1, :7], X[-1, 7:])
    assert np.abs(X[-1, 7:]).max() < 1e-2
    start = law.terms(0.0, Q0, np.zeros(7)).tau_tasks[2]
    assert np.linalg.norm(terms.tau_tasks[2]) < 0.05 * np.linalg.norm(start)


def test_lower_tasks_make_no_higher_task_acceleration(panda):
    rng = np.random.default_rng(4)
    target = mt.fk(panda, Q0)[:3, 3] + STEP
    law = TaskHierarchy(panda, [FramePosition(panda.ee, target, 50.0, 10.0),
                                FrameOrientation("panda_link6", np.eye(3), 30.0, 8.0),
                                JointPosture(np.zeros(7), 10.0, 5.0)])
    for _ in range(3):
        q = Q0 + 0.2 * rng.standard_normal(7)
        qd = rng.standard_normal(7)
        terms = law.terms(0.0, q, qd)
        # oracle: the plant's forward dynamics with and without a lower task's torque
        qdd = mt.forward_dynamics(panda, q, qd, terms.tau)
        J1 = mt.jacobian(panda, q, panda.ee, ref="hybrid")[3:]
        J2 = mt.jacobian(panda, q, "panda_link6", ref="hybrid")[:3]
        for lower in (1, 2):
            qdd_wo = mt.forward_dynamics(panda, q, qd, terms.tau - terms.tau_tasks[lower])
            assert np.abs(J1 @ (qdd - qdd_wo)).max() < 1e-9 * max(1, np.abs(qdd).max())
        qdd_wo = mt.forward_dynamics(panda, q, qd, terms.tau - terms.tau_tasks[2])
        assert np.abs(J2 @ (qdd - qdd_wo)).max() < 1e-9 * max(1, np.abs(qdd).max())
        # the primary task acceleration is the commanded one
        Jdqd = mt.jacobian_dot(panda, q, qd, panda.ee, ref="hybrid")[3:] @ qd
        x = mt.fk(panda, q)[:3, 3]
        np.testing.assert_allclose(J1 @ qdd + Jdqd, 50.0 * (target - x) - 10.0 * (J1 @ qd),
                                   atol=1e-8)
        # the null-space projectors are dynamically consistent: N M⁻¹ = M⁻¹ Nᵀ
        Minv = np.linalg.inv(mt.mass_matrix(panda, q))
        for N in terms.null_spaces:
            np.testing.assert_allclose(N @ Minv, Minv @ N.T, atol=1e-10)


def test_joint_limit_task_keeps_joints_inside(panda):
    # the posture asks joint 7 (free: it does not move the flange origin) past its limit
    target = mt.fk(panda, Q0)[:3, 3]
    q_post = Q0.copy()
    q_post[6] = 3.6
    upper = panda.upper[6]
    plain = TaskHierarchy(panda, [FramePosition(panda.ee, target, 100.0, 20.0),
                                  JointPosture(q_post, 25.0, 10.0)])
    _, X = _run(panda, plain, Q0, 1.5, 5e-3)
    assert X[:, 6].max() > upper + 0.3           # a plain posture task crosses the limit
    guarded = TaskHierarchy(panda, [FramePosition(panda.ee, target, 100.0, 20.0),
                                    JointLimits(0.3, 400.0),
                                    JointPosture(q_post, 25.0, 10.0)])
    _, X = _run(panda, guarded, Q0, 1.5, 5e-3)
    assert X[:, 6].max() < upper
    assert ((X[:, :7] >= panda.lower) & (X[:, :7] <= panda.upper)).all()
    e = target - mt.fk(panda, X[:, :7])[:, :3, 3]
    assert np.abs(e).max() < 1e-6                 # the primary task is untouched


def test_runs_in_simulate_control_with_the_loop_posture(panda):
    target = mt.fk(panda, Q0)[:3, 3] + STEP
    law = TaskHierarchy(panda, [FramePosition(panda.ee, target, 100.0, 20.0),
                                JointPosture(None, 10.0, 5.0)])
    res = mt.simulate_control(panda, Q0, np.zeros(7), law, Q0, 0.3, dt=2e-3, saturate=False)
    assert res.success and not res.compiled
    e = target - mt.fk(panda, res.q)[:, :3, 3]
    assert np.abs(e[-1]).max() < 0.2 * np.abs(STEP).max()
    with pytest.raises(InvalidInputError, match="ref"):
        law(0.0, Q0, np.zeros(7))                 # the posture comes from ref


def test_singular_tasks_raise(panda):
    # the origin of panda_link1 lies on joint 1's axis: no joint moves it (J = 0)
    law = TaskHierarchy(panda, [FramePosition("panda_link1", np.zeros(3), 1.0, 1.0)])
    with pytest.raises(SingularityError, match="panda_link1"):
        law(0.0, Q0, np.zeros(7))
    law = TaskHierarchy(panda, [FramePosition(panda.ee, np.zeros(3), 1.0, 1.0),
                                FrameOrientation("panda_link0", np.eye(3), 1.0, 1.0)])
    with pytest.raises(SingularityError, match="panda_link0"):
        law(0.0, Q0, np.zeros(7))


def test_bad_input(panda):
    with pytest.raises(InvalidInputError, match="kp"):
        FramePosition(panda.ee, np.zeros(3), -1.0, 1.0)
    with pytest.raises(InvalidInputError, match="kd"):
        FrameOrientation(panda.ee, np.eye(3), 1.0, np.diag([1.0, -1.0, 1.0]))
    with pytest.raises(ShapeError, match="target"):
        FramePosition(panda.ee, np.zeros(4), 1.0, 1.0)
    with pytest.raises(InvalidInputError, match="target"):
        FrameOrientation(panda.ee, 2 * np.eye(3), 1.0, 1.0)
    with pytest.raises(ShapeError, match="q_post"):
        TaskHierarchy(panda, [JointPosture(np.zeros(3), 1.0, 1.0)])
    with pytest.raises(InvalidInputError, match="frame"):
        TaskHierarchy(panda, [FramePosition("nope", np.zeros(3), 1.0, 1.0)])
    with pytest.raises(InvalidInputError, match="tasks"):
        TaskHierarchy(panda, [])
    with pytest.raises(InvalidInputError, match="tasks"):
        TaskHierarchy(panda, [np.eye(3)])
    with pytest.raises(InvalidInputError, match="margin"):
        JointLimits(-0.1, 1.0)
    with pytest.raises(InvalidInputError, match="gain"):
        JointLimits(0.1, 0.0)
    law = TaskHierarchy(panda, [FramePosition(panda.ee, np.zeros(3), 1.0, 1.0)])
    with pytest.raises(InvalidInputError, match="q"):
        law(0.0, np.full(7, np.nan), np.zeros(7))
    with pytest.raises(ShapeError, match="qd"):
        law(0.0, Q0, np.zeros(3))
