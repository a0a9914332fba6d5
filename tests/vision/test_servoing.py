"""Visual servoing: the interaction matrix against finite differences of the projection, the
laws against their closed forms, and the closed loop on the Panda (convergence, the
exponential decay of the error, PBVS's straight line, honest failure statuses)."""
import types

import numpy as np
import pytest
from scipy.linalg import expm

import mantis as mt
from mantis.errors import InvalidInputError, ModelError, ShapeError
from mantis.vision import (ServoStatus, camera_jacobian, camera_to_joint_velocity, ibvs_law,
                           interaction_matrix, pbvs_law, simulate_servo)

K = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]])
CAM = types.SimpleNamespace(fx=500.0, fy=500.0, cx=320.0, cy=240.0, width=640, height=480)


def _hat(V):
    """se(3) matrix of a twist [ω, v] (written out here, independent of mantis)."""
    w, v = V[:3], V[3:]
    X = np.zeros((4, 4))
    X[:3, :3] = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
    X[:3, 3] = v
    return X


def _xy(P_C):
    return P_C[..., :2] / P_C[..., 2:3]


def test_interaction_matrix_by_finite_differences(rng):
    """Move the camera by exp([V] ε) (body twist): a static point's coordinates in the new
    camera frame are exp(−[V] ε) p; ds/dε at 0 must be L_s V."""
    P = np.c_[rng.uniform(-1, 1, (5, 2)), rng.uniform(1, 3, 5)]
    L = interaction_matrix(_xy(P), P[:, 2])
    assert L.shape == (5, 2, 6)
    for _ in range(3):
        V = rng.normal(size=6)
        h = 1e-6
        moved = [(expm(-_hat(V) * e) @ np.c_[P, np.ones(5)].T).T[:, :3] for e in (h, -h)]
        ds = (_xy(moved[0]) - _xy(moved[1])) / (2 * h)
        np.testing.assert_allclose(L @ V, ds, atol=1e-7)
    # one point: (2,) and a scalar depth
    np.testing.assert_allclose(interaction_matrix(_xy(P[0]), P[0, 2]), L[0])


def test_interaction_matrix_is_chaumettes_with_blocks_swapped():
    x, y, Z = 0.2, -0.3, 2.0
    L_vw = np.array([[-1 / Z, 0, x / Z, x * y, -(1 + x * x), y],          # C&H 2006, eq. 11
                     [0, -1 / Z, y / Z, 1 + y * y, -x * y, -x]])
    np.testing.assert_allclose(interaction_matrix([x, y], Z), np.c_[L_vw[:, 3:], L_vw[:, :3]])


def test_ibvs_law_closed_form(rng):
    s, ss = rng.uniform(-0.3, 0.3, (4, 2)), rng.uniform(-0.3, 0.3, (4, 2))
    Z, Zs = rng.uniform(1, 2, 4), rng.uniform(1, 2, 4)
    e = (s - ss).ravel()
    Lc = interaction_matrix(s, Z).reshape(-1, 6)
    Ld = interaction_matrix(ss, Zs).reshape(-1, 6)
    for choice, Lh in [("current", Lc), ("desired", Ld), ("mean", 0.5 * (Lc + Ld))]:
        V = ibvs_law(s, ss, Z, gain=0.7, L=choice, Z_star=Zs)
        np.testing.assert_allclose(V, -0.7 * np.linalg.pinv(Lh) @ e, atol=1e-12)
    # batched over leading axes
    Vb = ibvs_law(np.stack([s, ss]), np.stack([ss, s]), Z, gain=0.7)
    np.testing.assert_allclose(Vb[0], ibvs_law(s, ss, Z, gain=0.7), atol=1e-12)
    damped = ibvs_law(s, ss, Z, gain=0.7, damping=0.1)
    np.testing.assert_allclose(damped, -0.7 * Lc.T @ np.linalg.solve(Lc @ Lc.T + 0.01 * np.eye(8), e),
                               atol=1e-10)


def test_pbvs_law_closed_form_and_exponential_decay(rng):
    """ω = −λθu, v = −λRᵀt; integrating Ṫ = T[V] (fine steps of expm) shrinks t and θu by
    exp(−λ t) and keeps them on their initial directions."""
    T = mt.exp6(np.r_[rng.normal(size=3) * 0.5, rng.normal(size=3)])
    lam = 0.8
    V = pbvs_law(T, gain=lam)
    R, t = T[:3, :3], T[:3, 3]
    np.testing.assert_allclose(V, -lam * np.r_[mt.log3(R), R.T @ t], atol=1e-12)
    X, dt = T.copy(), 5e-3
    for _ in range(200):
        X = X @ expm(_hat(pbvs_law(X, gain=lam)) * dt)
    f = np.exp(-lam * 1.0)
    np.testing.assert_allclose(X[:3, 3], f * t, atol=5e-3 * np.linalg.norm(t))
    np.testing.assert_allclose(mt.log3(X[:3, :3]), f * mt.log3(R), atol=5e-3)
    assert pbvs_law(np.stack([T, np.eye(4)])).shape == (2, 6)


@pytest.fixture(scope="module")
def scene():
    r = mt.models.load("panda")
    qr = np.array(r.configurations["ready"])
    T_F_C = mt.exp6([0, 0, 0.3, 0, 0, 0.05])            # camera 5 cm along the flange's z
    T_W_Cs = mt.fk(r, qr) @ T_F_C
    c = T_W_Cs[:3, 3] + T_W_Cs[:3, 2] * 0.5             # a square 0.5 m ahead of the camera
    P = c + np.array([[-.06, -.06, 0], [.06, -.06, 0], [.06, .06, 0], [-.06, .06, 0]])
    return r, qr, T_F_C, T_W_Cs, P


def test_camera_jacobian_by_finite_differences(scene, rng):
    r, qr, T_F_C, _, _ = scene
    q = qr + rng.uniform(-0.2, 0.2, 7)
    J = camera_jacobian(r, q, T_F_C)
    T0 = mt.fk(r, q) @ T_F_C
    h = 1e-6
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = h
        Tp, Tm = mt.fk(r, q + dq) @ T_F_C, mt.fk(r, q - dq) @ T_F_C
        Vi = (mt.log6(mt.inv_transform(T0) @ Tp) - mt.log6(mt.inv_transform(T0) @ Tm)) / (2 * h)
        np.testing.assert_allclose(J[:, i], Vi, atol=1e-6)
    V = rng.normal(size=6)
    qd = camera_to_joint_velocity(r, q, T_F_C, V, damping=1e-9)
    np.testing.assert_allclose(J @ qd, V, atol=1e-7)


def _pose_close(res, T, tol):
    return np.abs(res.T_W_C[-1] - T).max() < tol


def test_ibvs_converges_from_random_starts(scene):
    r, qr, T_F_C, T_W_Cs, P = scene
    rng = np.random.default_rng(7)
    uv_star = simulate_servo(r, qr, K, T_F_C, P, T_W_Cs, steps=0).uv[0]
    for _ in range(3):
        q0 = qr + rng.uniform(-0.15, 0.15, 7)
        res = simulate_servo(r, q0, CAM, T_F_C, P, uv_star, gain=1.0, dt=0.1, steps=200)
        assert res.success and res.status is ServoStatus.SUCCESS, res
        assert res.error[-1] <= 1e-2 and res.error[0] > 10
        assert _pose_close(res, T_W_Cs, 1e-4)     # four coplanar points fix the pose
        assert len(res.t) == len(res.q) == len(res.V_C) + 1


@pytest.mark.parametrize("choice", ["desired", "mean"])
def test_ibvs_with_desired_or_mean_interaction_matrix(scene, choice):
    r, qr, T_F_C, T_W_Cs, P = scene
    q0 = qr + np.random.default_rng(3).uniform(-0.1, 0.1, 7)
    res = simulate_servo(r, q0, CAM, T_F_C, P, T_W_Cs, L=choice, gain=1.0, dt=0.1, steps=200)
    assert res.success and _pose_close(res, T_W_Cs, 1e-4), res


def test_ibvs_error_decays_exponentially_at_the_gain(scene):
    """Three points: L_s is square (6 × 6), so with L̂ = L_s, ė = −λ e exactly: e(t) =
    e(0) exp(−λt), on a straight line in feature space (Euler steps: O(dt) off)."""
    r, qr, T_F_C, T_W_Cs, P = scene
    q0 = qr + np.random.default_rng(5).uniform(-0.05, 0.05, 7)
    lam, dt = 1.0, 0.01
    res = simulate_servo(r, q0, CAM, T_F_C, P[:3], T_W_Cs, gain=lam, dt=dt, steps=150,
                         damping=1e-9)
    e = ((res.uv - res.desired) / 500.0).reshape(len(res.t), -1)     # normalized coordinates
    ratio = np.linalg.norm(e, axis=1) / np.linalg.norm(e[0])
    np.testing.assert_allclose(ratio, np.exp(-lam * res.t), atol=0.01)
    cos = e @ e[0] / (np.linalg.norm(e, axis=1) * np.linalg.norm(e[0]))
    assert cos.min() > 0.999


def test_pbvs_converges_on_a_straight_line(scene):
    r, qr, T_F_C, T_W_Cs, P = scene
    rng = np.random.default_rng(11)
    for _ in range(2):
        q0 = qr + rng.uniform(-0.15, 0.15, 7)
        res = simulate_servo(r, q0, CAM, T_F_C, P, T_W_Cs, law="pbvs", gain=1.0, dt=0.05,
                             steps=300, damping=1e-6)
        assert res.success and _pose_close(res, T_W_Cs, 1e-4), res
        t = (mt.inv_transform(T_W_Cs) @ res.T_W_C)[:, :3, 3]     # camera in the desired frame
        d = t[0] / np.linalg.norm(t[0])
        off_line = np.linalg.norm(t - np.outer(t @ d, d), axis=1)
        assert off_line.max() < 0.02 * np.linalg.norm(t[0])


def test_failure_statuses_are_honest(scene):
    r, qr, T_F_C, T_W_Cs, P = scene
    behind = P + 2 * (T_W_Cs[:3, 3] - P.mean(axis=0))          # mirrored behind the camera
    res = simulate_servo(r, qr, K, T_F_C, behind, np.full((4, 2), 300.0))
    assert not res.success and res.status is ServoStatus.LOST_FEATURES and len(res.t) == 1
    res = simulate_servo(r, qr, CAM, T_F_C, P, T_W_Cs, width=330)  # u ≈ 380 is off-image
    assert res.status is ServoStatus.LOST_FEATURES and not res.success
    q0 = qr + np.r_[0, 0, 0, 0, 0, 0, 0.02]
    res = simulate_servo(r, q0, K, T_F_C, P, T_W_Cs, gain=50.0, dt=0.05, steps=100)
    assert res.status in (ServoStatus.DIVERGED, ServoStatus.LOST_FEATURES) and not res.success
    res = simulate_servo(r, q0, K, T_F_C, P, T_W_Cs, gain=1.0, dt=0.05, steps=3)
    assert res.status is ServoStatus.MAX_STEPS and not res.success and len(res.t) == 4
    assert "\n" not in repr(res) and len(repr(res)) < 300 and res.message


def test_plot(scene):
    pytest.importorskip("matplotlib")
    import matplotlib
    matplotlib.use("Agg")
    r, qr, T_F_C, T_W_Cs, P = scene
    res = simulate_servo(r, qr + 0.05, CAM, T_F_C, P, T_W_Cs, gain=1.0, dt=0.1, steps=100)
    axes = res.plot(width=640, height=480)
    assert len(axes) == 2 and len(axes[0].lines) == 3 * 4


def test_bad_input(scene):
    r, qr, T_F_C, T_W_Cs, P = scene
    uv = np.full((4, 2), 300.0)
    with pytest.raises(InvalidInputError, match="PBVS needs"):
        simulate_servo(r, qr, K, T_F_C, P, uv, law="pbvs")
    with pytest.raises(InvalidInputError, match="Z_star"):
        simulate_servo(r, qr, K, T_F_C, P, uv, L="mean")
    with pytest.raises(ShapeError):
        simulate_servo(r, qr, K, T_F_C, P, np.zeros((3, 2)))
    with pytest.raises(ShapeError):
        simulate_servo(r, qr, K, T_F_C, P[:, :2], uv)
    with pytest.raises(ShapeError):
        simulate_servo(r, qr[:6], K, T_F_C, P, uv)
    with pytest.raises(InvalidInputError):
        simulate_servo(r, qr, K, np.ones((4, 4)), P, uv)
    with pytest.raises(InvalidInputError):
        simulate_servo(r, qr, -K, T_F_C, P, uv)
    with pytest.raises(InvalidInputError):
        simulate_servo(r, qr, K, T_F_C, P, uv, law="magic")
    for kw in [dict(gain=0), dict(dt=-1), dict(steps=-1), dict(tol=np.nan), dict(L="x")]:
        with pytest.raises(InvalidInputError):
            simulate_servo(r, qr, K, T_F_C, P, uv, **kw)
    with pytest.raises(InvalidInputError):
        simulate_servo("panda", qr, K, T_F_C, P, uv)
    fb = mt.Robot.from_urdf('<robot name="b"><link name="a"/></robot>', floating_base=True)
    with pytest.raises(ModelError):                           # nq = 7 ≠ nv = 6
        camera_jacobian(fb, [0, 0, 0, 1.0, 0, 0, 0], np.eye(4))
    with pytest.raises(InvalidInputError):
        interaction_matrix([0.1, 0.2], -1.0)
    with pytest.raises(ShapeError):
        interaction_matrix([0.1, 0.2, 0.3], 1.0)
    with pytest.raises(ShapeError):
        ibvs_law(np.zeros((4, 2)), np.zeros((3, 2)), 1.0)
    with pytest.raises(InvalidInputError):
        ibvs_law(np.zeros((4, 2)), np.zeros((4, 2)), 1.0, L="desired")
    with pytest.raises(InvalidInputError):
        pbvs_law(np.ones((4, 4)))
    with pytest.raises(ShapeError):
        camera_to_joint_velocity(r, qr, T_F_C, np.zeros(5))
