"""Operational-space control (Khatib; ETH 4.2–4.3) on the Panda: the primary task follows its
closed-form error dynamics exactly while the null-space posture task converges."""
import numpy as np
import pytest

import mantis as mt
from mantis.control import OperationalSpace, simulate_control
from mantis.dynamics import mass_matrix
from mantis.errors import InvalidInputError, ShapeError
from mantis.kinematics.jacobian import jacobian

Q0 = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8])


@pytest.fixture(scope="module")
def panda():
    return mt.models.load("panda")


def test_primary_exact_null_space_converges(panda):
    wn = 10.0
    law0 = OperationalSpace(panda, np.zeros(3), wn * wn, 2 * wn)
    x0 = law0.position(Q0)
    e0 = np.array([0.05, -0.05, 0.05])
    law = OperationalSpace(panda, x0 + e0, wn * wn, 2 * wn, kp_null=25.0, kd_null=10.0)
    post = Q0 + np.array([0.4, 0.0, -0.4, 0.0, 0.4, 0.0, -0.4])
    res = simulate_control(panda, Q0, np.zeros(7), law, post, 2.0, dt=5e-4, saturate=False)
    assert res.success and res.compiled        # the law runs inside the compiled loop
    x = np.array([law.position(q) for q in res.q])
    # critically damped task error from rest: e(t) = e0 (1 + ω_n t) exp(−ω_n t)
    want = e0 * ((1 + wn * res.t) * np.exp(-wn * res.t))[:, None]
    assert np.abs((law.target - x) - want).max() < 1e-3 * np.abs(e0).max()
    # the posture moved (the null space was used) and its projected error went to zero
    def n_err(q):
        J = jacobian(panda, q, law.frame, ref="hybrid")[3:]
        M = mass_matrix(panda, q)
        MiJt = np.linalg.solve(M, J.T)
        N = np.eye(7) - MiJt @ np.linalg.solve(J @ MiJt, J)
        return np.linalg.norm(N @ (post - q))
    assert n_err(res.q[-1]) < 1e-2 * n_err(Q0)
    assert np.abs(res.q[-1] - Q0).max() > 0.1


def test_validation(panda):
    with pytest.raises(ShapeError, match="kp"):
        OperationalSpace(panda, np.zeros(3), np.ones(7), 1.0)
    with pytest.raises(InvalidInputError, match="kd must be positive definite"):
        OperationalSpace(panda, np.zeros(3), 1.0, -1.0)
    with pytest.raises(ShapeError, match="target"):
        OperationalSpace(panda, np.zeros(6), 1.0, 1.0)
    with pytest.raises(InvalidInputError, match="frame"):
        OperationalSpace(panda, np.zeros(3), 1.0, 1.0, frame="nope")
    with pytest.raises(ShapeError, match="ref"):
        OperationalSpace(panda, np.zeros(3), 1.0, 1.0)(0.0, Q0, np.zeros(7), np.zeros(6))


def test_impedance_identified_stiffness_and_damping(panda):
    """A constant tip force (MR's F_tip, sensed): the stiffness and damping identified by least
    squares from the simulated response, f_env − M_d ẍ = K e + B ė, match the commanded ones
    within 2 %; the static displacement is K⁻¹ f_env."""
    from mantis.control import Impedance
    from mantis.dynamics import forward_dynamics
    from mantis.kinematics.jacobian import jacobian_dot
    K, B = np.diag([400.0, 600.0, 800.0]), np.diag([30.0, 40.0, 50.0])
    f_tip = np.array([0, 0, 0, 5.0, -3.0, 4.0])
    probe = OperationalSpace(panda, np.zeros(3), 1.0, 1.0)
    x0 = probe.position(Q0)
    law = Impedance(panda, x0, K, B, kp_null=25.0, kd_null=10.0, f_tip=f_tip)
    fe = {law.frame: f_tip}
    res = simulate_control(panda, Q0, np.zeros(7), law, Q0, 1.5, dt=5e-4, saturate=False,
                           f_ext=fe)
    assert res.success
    x = np.array([law.position(q) for q in res.q])
    J = [jacobian(panda, q, law.frame, ref="hybrid")[3:] for q in res.q]
    xd = np.array([j @ v for j, v in zip(J, res.qd)])
    qdd = np.array([forward_dynamics(panda, q, v, t, f_ext=fe)
                    for q, v, t in zip(res.q, res.qd, res.tau)])
    xdd = np.array([j @ a + jacobian_dot(panda, q, v, law.frame, ref="hybrid")[3:] @ v
                    for j, a, q, v in zip(J, qdd, res.q, res.qd)])
    f = np.array([law.environment_force(q) for q in res.q])
    e = x - x0
    A = np.hstack([e, xd])                       # rows: [e, ė]; unknowns [K | B] per axis
    coef, *_ = np.linalg.lstsq(A, f - xdd, rcond=None)
    K_id, B_id = coef[:3].T, coef[3:].T
    assert np.abs(np.diag(K_id) / np.diag(K) - 1).max() < 0.02
    assert np.abs(np.diag(B_id) / np.diag(B) - 1).max() < 0.02
    assert np.abs(K_id - np.diag(np.diag(K_id))).max() < 0.02 * np.diag(K).min()
    np.testing.assert_allclose(e[-1], np.linalg.solve(K, f[-1]), rtol=0.02, atol=1e-5)


def test_impedance_validation(panda):
    from mantis.control import Impedance
    with pytest.raises(ShapeError, match="f_tip"):
        Impedance(panda, np.zeros(3), 100.0, 10.0, f_tip=np.zeros(3))
    with pytest.raises(InvalidInputError, match="mass must be positive definite"):
        Impedance(panda, np.zeros(3), 100.0, 10.0, mass=0.0)
    with pytest.raises(InvalidInputError, match="kp must be symmetric"):
        Impedance(panda, np.zeros(3), [[1, 2, 0], [0, 1, 0], [0, 0, 1.0]], 10.0)


def test_singular_task_jacobian_is_a_singularity_error():
    """A planar 2R arm cannot move its tip out of the plane: Λ = (J M⁻¹ Jᵀ)⁻¹ of the 3-D
    position task does not exist, and the law says so instead of raising numpy's LinAlgError."""
    r = mt.models.load("planar2r")
    law = OperationalSpace(r, np.zeros(3), 1.0, 1.0)
    with pytest.raises(mt.SingularityError, match="singular"):
        law(0.0, [0.3, 0.4], [0.0, 0.0], [0.3, 0.4])
