"""MDPs against independent oracles: the primal LP of the discounted MDP (scipy linprog),
pymdptoolbox's value and policy iteration on its forest example, brute-force Bellman sums and
breadth-first shortest paths for deterministic grid worlds."""
import warnings

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.optimize import linprog
from scipy.sparse.csgraph import shortest_path

import mantis as mt
from mantis.uncertainty import MDP, grid_mdp, policy_iteration, q_values, value_iteration


def random_mdp(S=7, A=3, seed=0, sparse=False):
    g = np.random.default_rng(seed)
    T = g.random((A, S, S)) * (g.random((A, S, S)) < 0.5) + np.eye(S) * 1e-3
    T /= T.sum(axis=2, keepdims=True)
    R = g.normal(size=(A, S, S))
    return MDP([sp.csr_matrix(t) for t in T] if sparse else T, R, 0.9), T, R


def lp_values(T, Rexp, gamma):
    """V* from the primal LP: min Σ V s.t. V ≥ R_a + γ T_a V for every a (Puterman 6.9)."""
    A, S, _ = T.shape
    A_ub = np.vstack([gamma * T[a] - np.eye(S) for a in range(A)])
    res = linprog(np.ones(S), A_ub=A_ub, b_ub=-Rexp.reshape(-1), bounds=[(None, None)] * S,
                  method="highs", options={"primal_feasibility_tolerance": 1e-10,
                                           "dual_feasibility_tolerance": 1e-10})
    assert res.status == 0
    return res.x


@pytest.mark.parametrize("sparse", [False, True])
def test_value_and_policy_iteration_match_the_linear_program(sparse):
    m, T, R = random_mdp(sparse=sparse)
    V_lp = lp_values(T, np.einsum("ast,ast->as", T, R), 0.9)
    vi = value_iteration(m, tol=1e-11)
    pi = policy_iteration(m)
    assert vi.success and pi.success and vi.bound <= 1e-11
    np.testing.assert_allclose(vi.V, V_lp, atol=1e-8)
    np.testing.assert_allclose(pi.V, V_lp, atol=1e-8)
    assert np.array_equal(vi.policy, pi.policy)
    # the bound is honest: ‖V − V*‖∞ ≤ bound for a loose tolerance as well
    loose = value_iteration(m, tol=1e-2)
    assert np.max(np.abs(loose.V - V_lp)) <= loose.bound + 1e-12


def test_q_values_are_the_bellman_sum():
    m, T, R = random_mdp(S=5, A=2, seed=3)
    V = np.random.default_rng(1).normal(size=5)
    ref = np.array([[sum(T[a, s, t] * (R[a, s, t] + 0.9 * V[t]) for t in range(5))
                     for s in range(5)] for a in range(2)])
    np.testing.assert_allclose(q_values(m, V), ref, atol=1e-12)
    batch = q_values(m, np.stack([V, 2 * V, V]))
    assert batch.shape == (3, 2, 5)
    np.testing.assert_allclose(batch[2], ref, atol=1e-12)
    np.testing.assert_allclose(batch[1], q_values(m, 2 * V), atol=1e-12)


@pytest.mark.parametrize("sparse", [False, True])
def test_pymdptoolbox_forest(sparse):
    from mdptoolbox import example, mdp as tb
    P, Rt = example.forest(S=12, r1=4, r2=2, p=0.1, is_sparse=sparse)
    m = MDP(list(P) if sparse else P, Rt.T, 0.9)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tpi = tb.PolicyIteration(P, Rt, 0.9)
        tpi.run()
        tvi = tb.ValueIteration(P, Rt, 0.9, epsilon=1e-10, max_iter=100000)
        tvi.run()
    pi, vi = policy_iteration(m), value_iteration(m, tol=1e-10)
    np.testing.assert_allclose(pi.V, np.array(tpi.V), atol=1e-8)
    np.testing.assert_allclose(vi.V, np.array(tpi.V), atol=1e-8)
    # its value iteration stops on the span of V_{k+1} − V_k: equal to ours up to a constant
    assert np.ptp(vi.V - np.array(tvi.V)) < 1e-8 and tuple(tvi.policy) == tuple(vi.policy)
    assert tuple(pi.policy) == tuple(tpi.policy) == tuple(vi.policy)


def _occupancy():
    occ = np.zeros((6, 9), bool)
    occ[1:5, 3] = True
    occ[2, 5:8] = True
    return occ


@pytest.mark.parametrize("connectivity", [4, 8])
def test_deterministic_grid_values_are_discounted_shortest_paths(connectivity):
    occ = _occupancy()
    goal = (0, 8)
    g = grid_mdp(occ, goal, slip=0.0, connectivity=connectivity, discount=0.97)
    # the grid graph, built independently: unit edges between free 4-neighbours
    cells = [tuple(c) for c in np.argwhere(~occ)]
    idx = {c: i for i, c in enumerate(cells)}
    steps = [(0, 1), (1, 0), (0, -1), (-1, 0)] + ([(1, 1), (1, -1), (-1, 1), (-1, -1)]
                                                   if connectivity == 8 else [])
    W = sp.lil_matrix((len(cells), len(cells)))
    for (r, c), i in idx.items():
        for dr, dc in steps:
            j = idx.get((r + dr, c + dc))
            if j is not None:
                W[i, j] = 1.0
    hops = shortest_path(W.tocsr(), unweighted=True, indices=idx[goal])
    res = value_iteration(g, tol=1e-10)
    assert res.success
    if connectivity == 4:   # unit steps: V = −(1 − γ^d)/(1 − γ)
        np.testing.assert_allclose(res.V, -(1 - 0.97 ** hops) / 0.03, atol=1e-8)
    else:                   # diagonal steps cost √2: compare with weighted Dijkstra on costs
        Wc = W.tocsr().copy()
        rr, cc = Wc.nonzero()
        d = np.array([np.hypot(*np.subtract(cells[a], cells[b])) for a, b in zip(rr, cc)])
        Wc = sp.csr_matrix((d, (rr, cc)), shape=W.shape)
        assert np.all(res.V <= 1e-12)
        # with γ → 1 the cost-to-go is the weighted distance
        near = value_iteration(grid_mdp(occ, goal, slip=0.0, connectivity=8,
                                        discount=1 - 1e-9), tol=1e-3, max_iters=10_000)
        np.testing.assert_allclose(-near.V, shortest_path(Wc, indices=idx[goal]), atol=1e-4)
    # following the policy from any cell reaches the goal in exactly `hops` moves (4-conn.)
    if connectivity == 4:
        s = np.arange(g.n_states)
        for _ in range(int(hops.max())):
            s = np.array([g.T[res.policy[k]][k].indices[0] for k in s])
        assert np.all(s == idx[goal])


def test_slip_splits_to_the_neighbouring_directions():
    g = grid_mdp(np.zeros((5, 5), bool), (0, 0), slip=0.2)
    s = g.index[2, 2]
    row = g.T[0][s].toarray().ravel()            # action 0: north
    assert row[g.index[1, 2]] == pytest.approx(0.8)
    assert row[g.index[2, 3]] == pytest.approx(0.1) and row[g.index[2, 1]] == pytest.approx(0.1)
    corner = g.T[0][g.index[4, 4]].toarray().ravel()   # east is a wall: that slip stays put
    assert corner[g.index[4, 4]] == pytest.approx(0.1)
    goal = g.T[2][g.index[0, 0]].toarray().ravel()
    assert goal[g.index[0, 0]] == 1.0 and g.R[:, g.index[0, 0]].max() == 0.0
    vi, pi = value_iteration(g, tol=1e-10), policy_iteration(g)
    np.testing.assert_allclose(vi.V, pi.V, atol=1e-8)


def test_plot_policy(tmp_path):
    pytest.importorskip("matplotlib")
    g = grid_mdp(_occupancy(), (0, 8), slip=0.1)
    ax = mt.plot_policy(value_iteration(g), g)
    ax.figure.savefig(tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 1000
    with pytest.raises(mt.InvalidInputError, match="grid"):
        mt.plot_policy(value_iteration(g), "grid")


def test_results_are_honest():
    m, _, _ = random_mdp()
    r = value_iteration(m, tol=1e-12, max_iters=3)
    assert not r.success and r.status is mt.MDPStatus.MAX_ITERS and r.iterations == 3
    assert "max_iters" in r.message and len(repr(r)) < 200


def test_bad_input_names_the_array():
    T = np.array([np.eye(3), np.eye(3)])
    R = np.zeros((2, 3))
    bad = T.copy()
    bad[1, 2] = [0.5, 0.6, 0.0]
    with pytest.raises(mt.InvalidInputError, match=r"^T: rows must sum to 1"):
        MDP(bad, R, 0.9)
    neg = T.copy()
    neg[0, 0] = [1.5, -0.5, 0.0]
    with pytest.raises(mt.InvalidInputError, match="T has negative"):
        MDP(neg, R, 0.9)
    with pytest.raises(mt.InvalidInputError, match=r"T\[1\]: rows must sum"):
        MDP([sp.identity(3, format="csr"), sp.csr_matrix(bad[1])], R, 0.9)
    with pytest.raises(mt.ShapeError, match="^R:"):
        MDP(T, np.zeros((3, 2)), 0.9)
    with pytest.raises(mt.ShapeError, match="^T:"):
        MDP(np.ones((2, 3, 2)) / 2, R, 0.9)
    with pytest.raises(mt.ShapeError, match=r"T\[1\]"):
        MDP([sp.identity(3, format="csr"), sp.identity(4, format="csr")], R, 0.9)
    with pytest.raises(mt.InvalidInputError, match="T contains NaN"):
        MDP(T * np.nan, R, 0.9)
    with pytest.raises(mt.InvalidInputError, match="R contains NaN"):
        MDP(T, R + np.nan, 0.9)
    for g in (1.0, -0.1, np.nan):
        with pytest.raises(mt.InvalidInputError, match="discount"):
            MDP(T, R, g)
    m = MDP(T, R, 0.9)
    with pytest.raises(mt.ShapeError, match="^V:"):
        q_values(m, np.zeros(4))
    with pytest.raises(mt.InvalidInputError, match="mdp"):
        value_iteration("mdp")
    with pytest.raises(mt.InvalidInputError, match="policy0"):
        policy_iteration(m, policy0=[0, 1, 2])
    occ = np.zeros((3, 3), bool)
    occ[1, 1] = True
    with pytest.raises(mt.InvalidInputError, match="goal cells must be free"):
        grid_mdp(occ, (1, 1))
    with pytest.raises(mt.InvalidInputError, match="goal cells must lie"):
        grid_mdp(occ, (3, 0))
    with pytest.raises(mt.InvalidInputError, match="slip"):
        grid_mdp(occ, (0, 0), slip=1.5)
    with pytest.raises(mt.InvalidInputError, match="connectivity"):
        grid_mdp(occ, (0, 0), connectivity=6)
    with pytest.raises(mt.ShapeError, match="occupancy"):
        grid_mdp(np.zeros(4, bool), (0, 0))
