"""Decisions under uncertainty (Sutton & Barto ch. 4; Thrun ch. 14–15; Kaelbling, Littman &
Cassandra 1998): a grid world with slip solved by value iteration, policy iteration and the
linear program of the discounted MDP; the tiger POMDP by exact value iteration (checked
against every policy tree at short horizons and the published tiger.95 value and policy),
point-based value iteration below it, and a seeded simulation whose returns average to V(b0).
"""
import os
import tempfile

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

import mantis as mt

# --- MDP: a grid world with slip (Thrun 14.2) --------------------------------------------------
occ = np.zeros((7, 9), bool)
occ[1:6, 3] = True
occ[3, 5:8] = True
grid = mt.grid_mdp(occ, (0, 8), slip=0.2, discount=0.95)
vi = mt.value_iteration(grid, tol=1e-10)
pi = mt.policy_iteration(grid)
# the primal LP: min Σ V subject to V ≥ R_a + γ T_a V for every action (Puterman 6.9)
S = grid.n_states
A_ub = sp.vstack([grid.discount * t - sp.identity(S) for t in grid.T]).toarray()
lp = linprog(np.ones(S), A_ub=A_ub, b_ub=-grid.R.reshape(-1), bounds=[(None, None)] * S,
             method="highs")
assert vi.success and pi.success and lp.status == 0
assert np.abs(vi.V - pi.V).max() < 1e-8 and np.abs(vi.V - lp.x).max() < 1e-6
assert np.array_equal(vi.policy, pi.policy)
print(f"grid world: {S} states, VI {vi.iterations} sweeps, PI {pi.iterations} policies, "
      f"|V_VI − V_LP| = {np.abs(vi.V - lp.x).max():.1e}")

# --- POMDP: the tiger (Kaelbling et al. 1998 sec. 5.1) ----------------------------------------
tiger = mt.tiger()


def all_trees(m, h):
    """Every horizon-h policy tree's alpha vector (no pruning): the brute-force reference."""
    G = np.zeros((1, 2))
    for _ in range(h):
        new = []
        for a in range(3):
            P = [m.discount * (m.T[a] @ (m.Z[a, :, o][:, None] * G.T)).T for o in range(2)]
            new.append(m.R[a] + (P[0][:, None] + P[1][None]).reshape(-1, 2))
        G = np.vstack(new)
    return G


x = np.linspace(0, 1, 101)
B = np.c_[x, 1 - x]
for h in (1, 2, 3):
    ex = mt.exact_value_iteration(tiger, horizon=h)
    ref = (B @ all_trees(tiger, h).T).max(axis=1)
    assert np.abs(ex.value(B) - ref).max() < 1e-9
    print(f"horizon {h}: {ex.n_vectors} vectors, V(0.5) = {ex.value([0.5, 0.5]):.4f}")
assert mt.exact_value_iteration(tiger, horizon=1).value([0.5, 0.5]) == -1.0
res = mt.exact_value_iteration(tiger, tol=1e-6)
v = res.value([0.5, 0.5])
assert res.success and abs(v - 19.3713) < 1e-3          # tiger.95 (Cassandra's pomdp-solve)
post = lambda k: 0.85 ** k / (0.85 ** k + 0.15 ** k)    # noqa: E731 (k net hearings "left")
assert [res.policy.action([post(k), 1 - post(k)]) for k in range(4)] == [0, 0, 2, 2]
print(f"discounted: {res.n_vectors} vectors after {res.iterations} backups, V(0.5) = {v:.4f} "
      f"(bound {res.bound:.1e}); listen until one side leads by two, then open the other")

beliefs = mt.sample_beliefs(tiger, [0.5, 0.5], 30, seed=0)
pb = mt.pbvi(tiger, beliefs)
assert np.all(pb.value(B) <= res.value(B) + 1e-6)       # PBVI is a lower bound everywhere
run = mt.simulate_policy(tiger, res, [0.5, 0.5], 120, runs=1000, seed=3)
mean, se = run.discounted_return.mean(), run.discounted_return.std() / np.sqrt(1000)
assert abs(mean - v) < 4 * se
print(f"PBVI on {len(beliefs)} beliefs: V(0.5) = {pb.value([0.5, 0.5]):.4f}; "
      f"simulated return {mean:.2f} ± {se:.2f}")

out = os.path.join(tempfile.gettempdir(), "mantis_uncertainty.png")
import matplotlib.pyplot as plt  # noqa: E402  (after the checks: plotting is optional)
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
mt.plot_policy(vi, grid, ax=ax1)
mt.plot_alpha_vectors(res, ax=ax2, labels=tiger.actions)
ax2.set_xlabel("b(tiger-left)")
fig.savefig(out, dpi=80)
plt.close(fig)
print("saved", out)
