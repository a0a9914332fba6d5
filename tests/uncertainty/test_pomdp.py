"""POMDPs against independent oracles: brute-force enumeration of every policy tree (the
unpruned alpha vectors of Kaelbling, Littman & Cassandra 1998 sec. 4.1), pomdp_py's exact
recursive belief value on its own tiger model, explicit Bayes sums, the published tiger
policy (listen until one side leads by two hearings) and value 19.37 at b = 0.5 (Cassandra's
tiger.95, discount 0.95), Monte-Carlo returns of the seeded simulator."""
import numpy as np
import pytest

import mantis as mt
from mantis.uncertainty import (POMDP, belief_update, corridor_pomdp, exact_value_iteration,
                                pbvi, prune_alphas, sample_beliefs, simulate_policy, tiger)


def all_policy_trees(m, h):
    """Every horizon-h policy tree's alpha vector, unpruned (|A|^(|O|^h − 1)/(|O| − 1) trees)."""
    G = np.zeros((1, m.n_states))
    T = np.asarray([t.toarray() if hasattr(t, "toarray") else t for t in m.T])
    for _ in range(h):
        new = []
        for a in range(m.n_actions):
            proj = [m.discount * (T[a] @ (m.Z[a, :, o][:, None] * G.T)).T
                    for o in range(m.n_observations)]
            combos = proj[0]
            for P in proj[1:]:
                combos = (combos[:, None, :] + P[None, :, :]).reshape(-1, m.n_states)
            new.append(m.R[a] + combos)
        G = np.vstack(new)
    return G


@pytest.fixture(scope="module")
def tiger95():
    """The discounted tiger solved to a bound of 1e-6 (shared: ~300 exact backups)."""
    return exact_value_iteration(tiger(), tol=1e-6)


def random_beliefs(S, n, seed=0):
    return np.random.default_rng(seed).dirichlet(np.ones(S) * 0.5, size=n)


def line_beliefs(n=401):
    x = np.linspace(0, 1, n)
    return np.c_[x, 1 - x]


@pytest.mark.parametrize("h", [1, 2, 3])
def test_tiger_finite_horizons_match_all_policy_trees(h):
    m = tiger()
    res = exact_value_iteration(m, horizon=h)
    assert res.success and res.iterations == h and res.bound == 0
    B = line_beliefs()
    np.testing.assert_allclose(res.value(B), (B @ all_policy_trees(m, h).T).max(axis=1),
                               atol=1e-9)
    if h == 1:   # horizon 1 at b = 0.5: listen, value −1 (opening: −45)
        assert res.value([0.5, 0.5]) == pytest.approx(-1.0)
        assert res.policy.action([0.5, 0.5]) == 0


def test_tiger_matches_pomdp_py_exact_value():
    """pomdp_py's recursive value over its own tiger model (which leaks 1e-9 per listen)."""
    from pomdp_py import Histogram
    from pomdp_py.algorithms.value_function import value
    from pomdp_py.problems.tiger.tiger_problem import (ObservationModel, RewardModel,
                                                       TigerAction, TigerObservation,
                                                       TigerState, TransitionModel)
    S = [TigerState("tiger-left"), TigerState("tiger-right")]
    A = [TigerAction(a) for a in ("listen", "open-left", "open-right")]
    Z = [TigerObservation(o) for o in ("tiger-left", "tiger-right")]
    m = tiger()
    for h in (1, 2, 3):
        ours = exact_value_iteration(m, horizon=h)
        for p in (0.5, 0.97):
            b = Histogram({S[0]: p, S[1]: 1 - p})
            ref = value(b, S, A, Z, TransitionModel(), ObservationModel(0.15), RewardModel(),
                        0.95, horizon=h)
            assert ours.value([p, 1 - p]) == pytest.approx(ref, abs=1e-5)


def test_tiger_discounted_value_and_published_policy(tiger95):
    from mantis.uncertainty.incremental_pruning import _backup
    m, res = tiger(), tiger95
    assert res.success and res.bound <= 1e-6
    # Cassandra's tiger.95 solution: V(0.5) ≈ 19.37 (pomdp-solve)
    assert res.value([0.5, 0.5]) == pytest.approx(19.3713, abs=1e-3)
    # a fixed point of the Bellman operator: one more exact backup moves it by ≤ the residual
    B = line_beliefs()
    G, _ = _backup(m, res.alphas, 1e-9)
    assert np.max(np.abs((B @ G.T).max(1) - res.value(B))) <= res.residual + 1e-12
    # Kaelbling et al. 1998 sec. 5.1: listen until one door leads by two hearings, then open
    # the other door (beliefs after k net hearings of the tiger on the left)
    post = lambda k: 0.85 ** k / (0.85 ** k + 0.15 ** k)
    for k, a in [(0, 0), (1, 0), (2, 2), (3, 2)]:
        assert res.policy.action([post(k), 1 - post(k)]) == a
        assert res.policy.action([1 - post(k), post(k)]) == (a if a == 0 else 1)


def test_lp_pruning_path_matches_all_policy_trees():
    m = corridor_pomdp(3, doors=[0], goal=1)            # 4 states: the LP filter runs
    for h in (1, 2, 3):
        res = exact_value_iteration(m, horizon=h)
        B = np.vstack([random_beliefs(4, 300, seed=h), np.eye(4)])
        full = all_policy_trees(m, h)
        np.testing.assert_allclose(res.value(B), (B @ full.T).max(axis=1), atol=1e-9)
        assert res.n_vectors < full.shape[0]


def test_prune_alphas_keeps_the_upper_surface():
    g = np.random.default_rng(5)
    for S in (2, 3, 5):
        V = g.normal(size=(60, S))
        V = np.vstack([V, V[:5], V[:3] - 1.0])            # duplicates and dominated copies
        keep = prune_alphas(V)
        B = np.vstack([random_beliefs(S, 2000, seed=S), np.eye(S)])
        np.testing.assert_allclose((B @ V[keep].T).max(1), (B @ V.T).max(1), atol=1e-12)
        assert len(set(map(tuple, V[keep]))) == keep.size       # no duplicates kept
        # every kept vector is needed: without it some belief loses value (an LP witness)
        for k in keep[:8]:
            rest = np.setdiff1d(keep, [k])
            from mantis.uncertainty.incremental_pruning import _lp_witness
            delta, _ = _lp_witness(V[k], V[rest])
            assert delta > 0
    assert prune_alphas([[1.0, 2.0]]).tolist() == [0]


def test_pbvi_is_a_lower_bound_and_exact_at_its_beliefs(tiger95):
    for m, S in ((tiger(), 2), (corridor_pomdp(3, doors=[0], goal=1), 4)):
        b0 = np.full(S, 1.0 / S) if S == 2 else np.r_[np.full(3, 1 / 3), 0]
        B = sample_beliefs(m, b0, 40, seed=1)
        h = 3
        ex, pb = exact_value_iteration(m, horizon=h), pbvi(m, B, horizon=h)
        assert pb.success
        Bt = np.vstack([random_beliefs(S, 500, seed=2), np.eye(S), B])
        assert np.all(pb.value(Bt) <= ex.value(Bt) + 1e-9)
        # one backup from V_0 = 0 is exact at the belief points (later ones may miss vectors
        # that the successor beliefs would need, Pineau et al. 2003 sec. 3.1)
        np.testing.assert_allclose(pbvi(m, B, horizon=1).value(B),
                                   exact_value_iteration(m, horizon=1).value(B), atol=1e-12)
    # discounted tiger: PBVI from the lower bound stays below V* and reaches it at its beliefs
    m, ex = tiger(), tiger95
    B = np.vstack([line_beliefs(41), sample_beliefs(m, [0.5, 0.5], 20, seed=0)])
    pb = pbvi(m, B, tol=1e-8)
    assert pb.success
    Bt = line_beliefs(1001)
    assert np.all(pb.value(Bt) <= ex.value(Bt) + 1e-6)
    assert pb.value([0.5, 0.5]) == pytest.approx(ex.value([0.5, 0.5]), abs=1e-4)
    stopped = pbvi(m, B, max_iters=2)
    assert not stopped.success and stopped.status is mt.POMDPStatus.MAX_ITERS


def test_belief_update_is_bayes_rule():
    m = corridor_pomdp(5, doors=[1, 3], slip=0.2, accuracy=0.8)
    T = np.asarray([t.toarray() for t in m.T])
    B = random_beliefs(6, 7, seed=4)
    for a in range(3):
        for o in range(2):
            ref = np.array([[m.Z[a, t, o] * sum(T[a, s, t] * b[s] for s in range(6))
                             for t in range(6)] for b in B])
            up = belief_update(m, B, a, o)
            np.testing.assert_allclose(up.probability, ref.sum(1), atol=1e-14)
            np.testing.assert_allclose(up.belief, ref / ref.sum(1, keepdims=True), atol=1e-14)
            one = belief_update(m, B[2], a, o)
            assert one.success and one.status is mt.BeliefStatus.SUCCESS
            np.testing.assert_allclose(one.belief, up.belief[2], atol=1e-15)
    # P(o | b, a) sums to one over o; per-belief actions and observations
    tot = sum(belief_update(m, B, 1, o).probability for o in range(2))
    np.testing.assert_allclose(tot, 1.0, atol=1e-14)
    mixed = belief_update(m, B[:2], [0, 2], [1, 0])
    np.testing.assert_allclose(mixed.belief[1], belief_update(m, B[1], 2, 0).belief)


def test_impossible_observation_is_reported():
    T = np.array([np.eye(2)])
    Z = np.array([[[1.0, 0.0], [1.0, 0.0]]])        # observation 1 never happens
    m = POMDP(T, Z, np.zeros((1, 2)), 0.9)
    up = belief_update(m, [0.3, 0.7], 0, 1)
    assert not up.success and up.status is mt.BeliefStatus.IMPOSSIBLE
    assert up.probability == 0 and np.all(np.isnan(up.belief))
    batch = belief_update(m, [[0.3, 0.7], [0.5, 0.5]], 0, [0, 1])
    assert batch.success.tolist() == [True, False] and "IMPOSSIBLE: 1" in batch.message


def test_simulation_is_seeded_and_its_returns_average_to_the_value(tiger95):
    m, res = tiger(), tiger95
    a = simulate_policy(m, res, [0.5, 0.5], 120, runs=1500, seed=7)
    b = simulate_policy(m, res.policy, [0.5, 0.5], 120, runs=1500, seed=7)
    assert a.success and np.array_equal(a.actions, b.actions)
    assert a.states.shape == (1500, 121) and a.beliefs.shape == (1500, 121, 2)
    se = a.discounted_return.std() / np.sqrt(1500)   # the tail beyond 120 steps: ≤ 0.95^120·200
    assert abs(a.discounted_return.mean() - res.value([0.5, 0.5])) < 4 * se
    # the filtered beliefs are the Bayes updates of the sampled actions and observations
    k = 5
    up = belief_update(m, a.beliefs[:, k], a.actions[:, k], a.observations[:, k])
    np.testing.assert_allclose(up.belief, a.beliefs[:, k + 1], atol=1e-14)
    # a callable policy works too: always listen costs 1 per step
    listen = simulate_policy(m, lambda B: np.zeros(len(B), int), [0.5, 0.5], 10, seed=0)
    assert np.all(listen.rewards == -1)


def test_bad_input_names_the_array():
    T = np.array([np.eye(2), np.full((2, 2), 0.5)])
    Z = np.array([[[0.85, 0.15], [0.15, 0.85]], np.full((2, 2), 0.5)])
    R = np.zeros((2, 2))
    bad = Z.copy()
    bad[0, 1] = [0.15, 0.8]
    with pytest.raises(mt.InvalidInputError, match="^Z: rows must sum to 1"):
        POMDP(T, bad, R, 0.95)
    neg = Z.copy()
    neg[1, 0] = [1.2, -0.2]
    with pytest.raises(mt.InvalidInputError, match="Z has negative"):
        POMDP(T, neg, R, 0.95)
    with pytest.raises(mt.ShapeError, match="^Z:"):
        POMDP(T, Z[:, :, :1].repeat(3, axis=1), R, 0.95)
    badT = T.copy()
    badT[0, 0, 0] = 0.9
    with pytest.raises(mt.InvalidInputError, match="^T: rows must sum"):
        POMDP(badT, Z, R, 0.95)
    with pytest.raises(mt.ShapeError, match="^R:"):
        POMDP(T, Z, np.zeros((3, 2)), 0.95)
    with pytest.raises(mt.InvalidInputError, match="discount"):
        POMDP(T, Z, R, 1.5)
    m = tiger()
    with pytest.raises(mt.InvalidInputError, match="^b must sum to 1"):
        belief_update(m, [0.5, 0.6], 0, 0)
    with pytest.raises(mt.ShapeError, match="^b:"):
        belief_update(m, [1.0, 0, 0], 0, 0)
    with pytest.raises(mt.InvalidInputError, match="^a must hold"):
        belief_update(m, [0.5, 0.5], 3, 0)
    with pytest.raises(mt.InvalidInputError, match="^o must hold"):
        belief_update(m, [0.5, 0.5], 0, 0.5)
    with pytest.raises(mt.InvalidInputError, match="b has negative"):
        belief_update(m, [1.5, -0.5], 0, 0)
    with pytest.raises(mt.InvalidInputError, match="discount < 1"):
        exact_value_iteration(tiger(discount=1.0))
    with pytest.raises(mt.InvalidInputError, match="horizon"):
        exact_value_iteration(m, horizon=0)
    with pytest.raises(mt.InvalidInputError, match="pomdp"):
        pbvi("tiger", [[0.5, 0.5]])
    with pytest.raises(mt.ShapeError, match="beliefs"):
        pbvi(m, [[0.5, 0.5, 0.0]])
    with pytest.raises(mt.InvalidInputError, match="alphas contains NaN"):
        prune_alphas([[np.nan, 1.0]])
    with pytest.raises(mt.InvalidInputError, match="policy"):
        simulate_policy(m, "listen", [0.5, 0.5], 3)
    with pytest.raises(mt.InvalidInputError, match="doors"):
        corridor_pomdp(5, doors=[7])
