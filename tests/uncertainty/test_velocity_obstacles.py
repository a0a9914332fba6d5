"""Velocity obstacles: membership against a brute-force forward simulation of constant
velocities, the chosen velocity against the VOs it must avoid, and crossing runs whose every
pair keeps apart at every instant (checked densely between samples and in closed form)."""
import numpy as np
import pytest

from mantis.errors import InvalidInputError, ShapeError
from mantis.uncertainty import choose_velocity, simulate_crossing, velocity_obstacle


def _brute_min_distance(pa, va, pb, vb, tau, n=4001):
    t = np.linspace(0, tau, n)[:, None]
    return np.linalg.norm((pb + t * vb) - (pa + t * va), axis=1).min()


@pytest.mark.parametrize("tau", [2.0, 6.0])
def test_vo_membership_matches_forward_simulation(tau):
    rng = np.random.default_rng(3)
    pa, pb, vb = np.array([0.0, 0]), np.array([3.0, 1.0]), np.array([-0.4, 0.1])
    ra, rb = 0.4, 0.6
    vo = velocity_obstacle(pa, ra, pb, rb, vb, tau=tau)
    V = rng.uniform(-3, 3, (600, 2))
    inside = vo.contains(V)
    checked = 0
    for v, c in zip(V, inside):
        d = _brute_min_distance(pa, v, pb, vb, tau)
        if abs(d - (ra + rb)) < 2e-3:       # too close to the boundary for the time grid
            continue
        assert c == (d < ra + rb), (v, d)
        checked += 1
    assert checked > 500 and 50 < inside.sum() < 550


def test_reciprocal_vo_is_the_vo_of_twice_the_velocity():
    pa, pb, va, vb = np.zeros(2), np.array([2.0, 0.5]), np.array([0.3, 0.1]), np.array([-0.2, 0.0])
    rvo = velocity_obstacle(pa, 0.3, pb, 0.3, vb, tau=4.0, v_a=va, reciprocal=True)
    vo = velocity_obstacle(pa, 0.3, pb, 0.3, vb, tau=4.0)
    V = np.random.default_rng(0).uniform(-2, 2, (400, 2))
    assert np.array_equal(rvo.contains(V), vo.contains(2 * V - va))


def test_vo_boundary_lies_on_the_boundary():
    vo = velocity_obstacle([0, 0], 0.5, [3, -1], 0.5, [0.2, 0.3], tau=3.0)
    B = vo.boundary(length=4.0)
    # every boundary point: the closest approach equals r (within the segment sampling)
    for w in B[1:-1]:
        d = _brute_min_distance(np.zeros(2), w, np.array([3.0, -1]), np.array([0.2, 0.3]), 3.0,
                                n=20001)
        assert abs(d - 1.0) < 1e-3


def test_choose_velocity_avoids_every_vo_and_keeps_free_preferences():
    vos = [velocity_obstacle([0, 0], 0.3, [2, 0], 0.3, [0, 0], tau=5.0),
           velocity_obstacle([0, 0], 0.3, [1.5, 1.5], 0.3, [0, -0.5], tau=5.0)]
    res = choose_velocity([1.0, 0.0], vos, v_max=1.2, seed=0)
    assert res.success and np.hypot(*res.velocity) <= 1.2 + 1e-12
    for vo in vos:
        assert not vo.contains(res.velocity)
        d = _brute_min_distance(np.zeros(2), res.velocity, vo.p, vo.apex, 5.0, n=20001)
        assert d >= 0.6 - 1e-6
    # a free preferred velocity is kept
    free = choose_velocity([-1.0, 0.0], vos, v_max=1.2, seed=0)
    assert free.success and np.allclose(free.velocity, [-1.0, 0.0]) and free.deviation == 0
    # brute force over a fine grid of the speed disc finds nothing much closer
    g = np.linspace(-1.2, 1.2, 241)
    G = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    G = G[np.hypot(*G.T) <= 1.2]
    ok = ~np.any([vo.contains(G) for vo in vos], axis=0)
    best = np.hypot(*(G[ok] - [1.0, 0]).T).min()
    assert res.deviation <= best + 1e-6


def _dense_min_separation(res, sub=40):
    """min over pairs and instants of distance − radii, sub-sampling each step linearly."""
    P = np.concatenate([res.positions, res.obstacles], axis=1)
    R = np.r_[res.radii, res.obstacle_radii]
    s = np.linspace(0, 1, sub)[:, None, None]
    worst = np.inf
    iu = np.triu_indices(len(R), 1)
    for a, b in zip(P[:-1], P[1:]):
        X = (1 - s) * a + s * b                           # (sub, K, 2)
        D = np.linalg.norm(X[:, :, None] - X[:, None, :], axis=-1)[:, iu[0], iu[1]]
        worst = min(worst, float((D - (R[iu[0]] + R[iu[1]])).min()))
    return worst


@pytest.mark.parametrize("scenario, n", [("circle", 6), ("stream", 2)])
def test_crossing_never_collides_and_reaches_the_goals(scenario, n):
    res = simulate_crossing(scenario, n_agents=n, seed=1, max_time=30.0)
    assert res.success, res.message
    assert res.reached.all()
    assert np.all(np.linalg.norm(res.positions[-1] - res.goals, axis=1) <= 0.05 + 1e-12)
    dense = _dense_min_separation(res)
    assert dense >= -1e-9 and res.min_separation >= -1e-9
    assert res.min_separation <= dense + 1e-9            # the closed form is the true minimum
    # held velocities respect the speed limit and reproduce the positions
    assert np.all(np.linalg.norm(res.velocities, axis=-1) <= 1.0 + 1e-9)
    assert np.allclose(res.positions[1:], res.positions[:-1] + 0.05 * res.velocities)


def test_bad_input():
    with pytest.raises(ShapeError, match="p_a"):
        velocity_obstacle([0, 0, 0], 1.0, [1, 1], 1.0, [0, 0])
    with pytest.raises(InvalidInputError, match="r_b"):
        velocity_obstacle([0, 0], 1.0, [1, 1], -1.0, [0, 0])
    with pytest.raises(InvalidInputError, match="v_a"):
        velocity_obstacle([0, 0], 1.0, [3, 1], 1.0, [0, 0], reciprocal=True)
    with pytest.raises(InvalidInputError, match="tau"):
        velocity_obstacle([0, 0], 1.0, [3, 1], 1.0, [0, 0], tau=np.nan)
    with pytest.raises(InvalidInputError, match="obstacles"):
        choose_velocity([1, 0], ["x"], v_max=1.0)
    with pytest.raises(InvalidInputError, match="v_max"):
        choose_velocity([1, 0], [], v_max=0.0)
    with pytest.raises(InvalidInputError, match="scenario"):
        simulate_crossing("square")
    with pytest.raises(InvalidInputError, match="dt"):
        simulate_crossing("circle", dt=5.0, tau=1.0)
