"""Contact with a stiff wall, force control, hybrid motion–force control, impedance, admittance
and joint impedance (MR 11.5–11.7) on the Panda, in the compiled closed loop.

Oracles: the wall force of the numpy environment model (``Wall.force`` on ``fk``/``jacobian``),
the numpy versions of every law (``compiled=False``), the closed forms of MR (steady-state force
= F_d; the commanded impedance M_d ë + B ė + K e = f identified back by least squares from the
simulated response, with ẍ from the plant's forward dynamics)."""
import numpy as np
import pytest

import mantis as mt
from mantis.control import (Admittance, ForceControl, HybridMotionForce, Impedance,
                            JointImpedance, OperationalSpace, Wall, contact_force,
                            simulate_control)
from mantis.dynamics import forward_dynamics
from mantis.errors import InvalidInputError, ShapeError
from mantis.kinematics.jacobian import jacobian, jacobian_dot

Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
FD = np.array([0.0, 0.0, -20.0])       # push 20 N down into the floor


@pytest.fixture(scope="module")
def panda():
    return mt.models.load("panda")


@pytest.fixture(scope="module")
def floor(panda):
    x0 = mt.fk(panda, Q0)[:3, 3]
    return x0, Wall(x0 - [0.0, 0.0, 0.001], [0.0, 0.0, 1.0], stiffness=1e4)


def _task_acc(r, res, wall, frame=None):
    """x, ẋ, ẍ (N+1, 3) of the task point from the samples, ẍ = J q̈ + J̇ q̇ with q̈ the plant's
    forward dynamics under τ and the wall's torque (numpy environment model)."""
    frame = r.ee if frame is None else frame
    X, V, A = [], [], []
    for q, v, tau in zip(res.q, res.qd, res.tau):
        J = jacobian(r, q, frame, ref="hybrid")[3:]
        _, tc = contact_force(r, q, v, wall)
        a = forward_dynamics(r, q, v, tau + tc)
        X.append(mt.fk(r, q, frame)[:3, 3])
        V.append(J @ v)
        A.append(J @ a + jacobian_dot(r, q, v, frame, ref="hybrid")[3:] @ v)
    return np.array(X), np.array(V), np.array(A)


def test_wall_force_in_the_loop_matches_the_environment_model(panda, floor):
    """The compiled loop's contact force at each sample equals the numpy wall model at that
    state; a wall out of reach gives zero force and the free-motion trajectory."""
    x0, wall = floor
    law = ForceControl(panda, FD, 1.0, 10.0, damping=20.0)
    res = simulate_control(panda, Q0, np.zeros(7), law, Q0, 0.2, environment=wall,
                           saturate=False)
    assert res.success
    ref = np.array([contact_force(panda, q, v, wall)[0] for q, v in zip(res.q, res.qd)])
    np.testing.assert_allclose(res.contact_force, ref, atol=1e-9)
    assert np.abs(ref[:, 2]).max() > 1.0 and np.abs(ref[:, :2]).max() == 0.0
    np.testing.assert_array_equal(res.sensed_force, res.contact_force)
    far = Wall(x0 - [0, 0, 1.0], [0, 0, 1.0])
    a = simulate_control(panda, Q0, np.zeros(7), law, Q0, 0.05, environment=far, saturate=False)
    b = simulate_control(panda, Q0, np.zeros(7), law, Q0, 0.05, saturate=False)
    assert not a.contact_force.any()
    np.testing.assert_array_equal(a.q, b.q)


def test_force_control_steady_state_equals_desired(panda, floor):
    """MR eq. 11.50 against a stiff wall: the force the robot exerts, −f, settles at F_d (1 %)."""
    _, wall = floor
    law = ForceControl(panda, FD, 1.0, 20.0, damping=30.0)
    res = simulate_control(panda, Q0, np.zeros(7), law, Q0, 2.0, environment=wall,
                           saturate=False)
    assert res.success
    np.testing.assert_allclose(-res.contact_force[-1], FD, atol=0.01 * 20.0)


def test_hybrid_force_error_to_zero_while_moving(panda, floor):
    """MR 11.6: pressing on the floor with F_d while tracking a line along the free y axis:
    the force error → 0 and the free-direction tracking error is small; the projection P has
    A Λ⁻¹ P = 0 (motion forces cause no constrained acceleration)."""
    x0, wall = floor

    class Line:
        def sample(self, t):
            t = np.asarray(t, float)
            s = 0.05 * np.sin(np.pi * t)[..., None]
            sd = 0.05 * np.pi * np.cos(np.pi * t)[..., None]
            sdd = -0.05 * np.pi ** 2 * np.sin(np.pi * t)[..., None]
            e = np.array([0.0, 1.0, 0.0])
            return x0 + s * e, sd * e, sdd * e

    law = HybridMotionForce(panda, Line(), 900.0, 60.0, kp_null=10.0, kd_null=5.0,
                            normal=wall, f_d=FD, kfp=1.0, kfi=20.0)
    res = simulate_control(panda, Q0, np.zeros(7), law, Q0, 2.0, environment=wall,
                           saturate=False)
    assert res.success
    late = res.t > 1.0
    fe = FD + res.contact_force[late]
    assert np.abs(fe).max() < 0.02 * 20.0
    x = np.array([mt.fk(panda, q)[:3, 3] for q in res.q[late]])
    xd = Line().sample(res.t[late])[0]
    assert np.abs((x - xd)[:, :2]).max() < 1e-3
    P = law.projection(Q0)
    from mantis.control.task_space import _task_terms
    Lam = _task_terms(panda, Q0, np.zeros(7), law.frame, law.gravity)[4]
    np.testing.assert_allclose(wall.normal @ np.linalg.inv(Lam) @ P, 0.0, atol=1e-12)


def _laws(panda, x0, wall):
    K, B = np.diag([300.0, 400.0, 500.0]), np.diag([30.0, 40.0, 50.0])
    xt = x0 + [0.01, -0.01, -0.01]
    return [
        OperationalSpace(panda, xt, 100.0, 20.0, kp_null=5.0, kd_null=2.0),
        Impedance(panda, xt, K, B, kp_null=5.0, kd_null=2.0, f_tip=[0, 0, 0, 1.0, 0, 0]),
        ForceControl(panda, FD, 1.0, 20.0, damping=30.0),
        HybridMotionForce(panda, xt, 400.0, 40.0, kp_null=5.0, kd_null=2.0, normal=wall,
                          f_d=FD, kfp=1.0, kfi=20.0),
        Admittance(panda, xt, K, B, mass=2.0, kp_null=5.0, kd_null=2.0),
        JointImpedance(panda, 50.0, 10.0, mass=0.5),
    ]


def test_compiled_equals_interpreted(panda, floor):
    """Each task-space and force law runs inside the compiled loop and gives the trajectory of
    its numpy version in the interpreted loop (force-sensor noise and delay included)."""
    x0, _ = floor
    wall = Wall(x0 + [0.0, 0.0, 0.001], [0.0, 0.0, 1.0], stiffness=1e4)   # 1 mm inside
    for law in _laws(panda, x0, wall):
        kw = dict(environment=wall, saturate=False, noise_force=0.5, seed=3, delay=1)
        a = simulate_control(panda, Q0, np.zeros(7), law, Q0, 0.03, **kw)
        b = simulate_control(panda, Q0, np.zeros(7), law, Q0, 0.03, compiled=False, **kw)
        assert a.compiled and not b.compiled and a.success and b.success
        assert np.abs(a.contact_force[:, 2]).max() > 1.0
        np.testing.assert_allclose(a.q, b.q, atol=1e-11, err_msg=type(law).__name__)
        np.testing.assert_allclose(a.tau, b.tau, atol=1e-7 * (1 + np.abs(b.tau).max()),
                                   err_msg=type(law).__name__)
        np.testing.assert_allclose(a.sensed_force, b.sensed_force, rtol=1e-12, atol=1e-12)


def _identify(e, ed, rhs):
    """Least squares rhs = K e + B ė per axis: (K (3, 3), B (3, 3))."""
    coef, *_ = np.linalg.lstsq(np.hstack([e, ed]), rhs, rcond=None)
    return coef[:3].T, coef[3:].T


def test_impedance_identified_against_the_wall(panda, floor):
    """Impedance control sensing the wall (MR 11.7.1): the stiffness and damping identified
    from the simulated response, f − M_d ẍ = K e + B ė, match the commanded ones within 2 %."""
    x0, wall = floor
    K, B = np.diag([400.0, 600.0, 800.0]), np.diag([30.0, 40.0, 50.0])
    xt = x0 + [0.01, -0.01, -0.01]
    law = Impedance(panda, xt, K, B, kp_null=25.0, kd_null=10.0)
    res = simulate_control(panda, Q0, np.zeros(7), law, Q0, 1.0, dt=5e-4, environment=wall,
                           saturate=False)
    assert res.success and np.abs(res.contact_force[:, 2]).max() > 1.0
    x, xd, xdd = _task_acc(panda, res, wall)
    K_id, B_id = _identify(x - xt, xd, res.contact_force - xdd)
    assert np.abs(np.diag(K_id) / np.diag(K) - 1).max() < 0.02
    assert np.abs(np.diag(B_id) / np.diag(B) - 1).max() < 0.02


def test_admittance_identified_apparent_impedance(panda, floor):
    """Admittance control (MR 11.7.2): the apparent impedance of the real end effector,
    identified per axis as for impedance control, matches M_d, B, K of the admittance law
    (2 %; the inner loop's lag is the difference)."""
    x0, wall = floor
    K, B, Md = np.diag([400.0, 600.0, 800.0]), np.diag([60.0, 80.0, 100.0]), 2.0
    xt = x0 + [0.01, -0.01, -0.01]
    law = Admittance(panda, xt, K, B, mass=Md, kp_inner=2500.0, kd_inner=100.0,
                     kp_null=25.0, kd_null=10.0)
    res = simulate_control(panda, Q0, np.zeros(7), law, Q0, 1.0, dt=5e-4, environment=wall,
                           saturate=False)
    assert res.success and np.abs(res.contact_force[:, 2]).max() > 1.0
    x, xd, xdd = _task_acc(panda, res, wall)
    rhs = res.contact_force - Md * xdd
    for i in range(3):      # per axis: e_x and e_y move alike, a joint fit is ill-conditioned
        A = np.stack([x[:, i] - xt[i], xd[:, i]], axis=1)
        (k, b), *_ = np.linalg.lstsq(A, rhs[:, i], rcond=None)
        assert abs(k / K[i, i] - 1) < 0.02 and abs(b / B[i, i] - 1) < 0.02, (i, k, b)


def test_joint_impedance_identified(panda, floor):
    """Joint impedance regulation: M_d ë + B ė + K e = τ_ext with τ_ext = Jᵀ f of the wall;
    per joint the identified K and B match the commanded (2 %)."""
    x0, _ = floor
    wall = Wall(x0 - [0.0, 0.0, -0.01], [0.0, 0.0, 1.0], stiffness=2e3)   # 1 cm into it
    K, B, Md = np.linspace(40.0, 100.0, 7), np.linspace(8.0, 20.0, 7), 0.5
    law = JointImpedance(panda, K, B, mass=Md)
    res = simulate_control(panda, Q0, np.zeros(7), law, Q0, 1.0, dt=5e-4, environment=wall,
                           saturate=False)
    assert res.success
    qdd = np.array([forward_dynamics(panda, q, v, t + contact_force(panda, q, v, wall)[1])
                    for q, v, t in zip(res.q, res.qd, res.tau)])
    te = np.array([jacobian(panda, q, ref="hybrid")[3:].T @ f
                   for q, f in zip(res.q, res.contact_force)])
    for i in (0, 1, 3, 5):
        A = np.stack([res.q[:, i] - Q0[i], res.qd[:, i]], axis=1)
        (k, b), *_ = np.linalg.lstsq(A, te[:, i] - Md * qdd[:, i], rcond=None)
        assert abs(k / K[i] - 1) < 0.02 and abs(b / B[i] - 1) < 0.02, (i, k, b)


def test_bad_input(panda, floor):
    x0, wall = floor
    with pytest.raises(InvalidInputError, match="normal must be a unit vector"):
        Wall(x0, [0, 0, 0.0])
    with pytest.raises(InvalidInputError, match="normal must be a unit vector"):
        Wall(x0, [0, 0, 2.0])
    with pytest.raises(InvalidInputError, match="stiffness"):
        Wall(x0, [0, 0, 1.0], stiffness=-1.0)
    with pytest.raises(InvalidInputError, match="damping"):
        Wall(x0, [0, 0, 1.0], damping=-1.0)
    with pytest.raises(ShapeError, match="point"):
        Wall(x0[:2], [0, 0, 1.0])
    with pytest.raises(ShapeError, match="f_d"):
        ForceControl(panda, [0, 0.0], 1.0, 1.0)
    with pytest.raises(InvalidInputError, match="kfp must be positive semi-definite"):
        ForceControl(panda, FD, -1.0, 1.0)
    with pytest.raises(InvalidInputError, match="kfi must be symmetric"):
        HybridMotionForce(panda, x0, 1.0, 1.0, normal=wall, f_d=FD,
                          kfi=[[1, 2, 0], [0, 1, 0], [0, 0, 1.0]])
    with pytest.raises(InvalidInputError, match="normal"):
        HybridMotionForce(panda, x0, 1.0, 1.0, f_d=FD)
    with pytest.raises(InvalidInputError, match="kp_inner must be positive definite"):
        Admittance(panda, x0, 1.0, 1.0, kp_inner=0.0)
    with pytest.raises(ShapeError, match="stiffness"):
        JointImpedance(panda, np.ones(3), 1.0)
    with pytest.raises(InvalidInputError, match="environment"):
        simulate_control(panda, Q0, np.zeros(7), ForceControl(panda, FD), Q0, 0.01,
                         environment="wall")
    with pytest.raises(InvalidInputError, match="frame"):
        simulate_control(panda, Q0, np.zeros(7), ForceControl(panda, FD), Q0, 0.01,
                         environment=Wall(x0, [0, 0, 1.0], frame="nope"))
    with pytest.raises(ShapeError, match="noise_force"):
        simulate_control(panda, Q0, np.zeros(7), ForceControl(panda, FD), Q0, 0.01,
                         environment=wall, noise_force=[1.0, 2.0])
    with pytest.raises(ShapeError, match="force"):
        ForceControl(panda, FD)(0.0, Q0, np.zeros(7), force=np.zeros(2))
