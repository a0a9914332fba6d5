"""Benchmark: mantis.uncertainty against pymdptoolbox and pomdp_py, same process, same models.

1. Value iteration on a sparse grid MDP of 10⁶ states (1000 × 1000, walls, slip 0.1, γ = 0.95);
   pymdptoolbox's ValueIteration on the same sparse matrices (R as (S, A)) runs next to it on
   the 100 × 100 grid (10⁴ states): at 10⁶ its input check allocates an S × S dense array.
   Both stop at the same target (mantis: bound ≤ tol; pymdptoolbox: span ≤ ε(1−γ)/γ).
2. Exact value iteration on tiger to horizon 50, and at short horizons next to pomdp_py's exact
   recursive belief value (policy-tree expansion, (|A||O|)^h) on its own tiger model.
3. PBVI on the 1001-state corridor localization POMDP (300 sampled beliefs). pomdp_py has no
   offline point-based solver (its SARSOP wrapper needs the external `pomdpsol` binary; POUCT
   and POMCP plan online per decision), so this row has no anchor.

Run: .venv/bin/python bench/uncertainty.py [--small]   Writes nothing.
"""
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import fmt, table  # noqa: E402

import mantis as mt  # noqa: E402


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def grid_rows(side):
    occ = np.zeros((side, side), bool)
    occ[side // 4: 3 * side // 4, side // 3] = True
    occ[side // 2, side // 3: 2 * side // 3] = True
    g, t_build = timed(lambda: mt.grid_mdp(occ, (0, side - 1), slip=0.1, discount=0.95))
    tol = 1e-4
    ours, t_ours = timed(lambda: mt.value_iteration(g, tol=tol, max_iters=100_000))
    name = f"VI grid {side}x{side} ({g.n_states} states)"
    if g.n_states > 20_000:   # pymdptoolbox's input check forms (S,1) − (S,): S² floats
        return [[name, fmt(t_ours), "—", "—",
                 f"{ours.iterations} sweeps, bound {ours.bound:.0e}, build "
                 f"{fmt(t_build).strip()}; pymdptoolbox cannot: its stochasticity check "
                 f"allocates S² = {8 * g.n_states ** 2 / 2 ** 40:.1f} TiB"]]
    from mdptoolbox import mdp as tb
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        vi = tb.ValueIteration(g.T, g.R.T.copy(), 0.95, epsilon=tol, max_iter=100_000)
        _, t_tb = timed(vi.run)
    gap = np.ptp(ours.V - np.asarray(vi.V))    # equal up to a constant (its span rule)
    return [[name, fmt(t_ours), fmt(t_tb), f"{t_tb / t_ours:.1f}x",
             f"{ours.iterations} / {vi.iter} sweeps, span gap {gap:.1e}, "
             f"build {fmt(t_build).strip()}"]]


def tiger_rows():
    m = mt.tiger()
    rows = []
    res, t50 = timed(lambda: mt.exact_value_iteration(m, horizon=50))
    rows.append(["exact VI tiger, horizon 50", fmt(t50), "—", "—",
                 f"{res.n_vectors} vectors, V(0.5) = {res.value([0.5, 0.5]):.4f}"])
    from pomdp_py import Histogram
    from pomdp_py.algorithms.value_function import value
    from pomdp_py.problems.tiger.tiger_problem import (ObservationModel, RewardModel,
                                                       TigerAction, TigerObservation,
                                                       TigerState, TransitionModel)
    S = [TigerState("tiger-left"), TigerState("tiger-right")]
    A = [TigerAction(a) for a in ("listen", "open-left", "open-right")]
    Z = [TigerObservation(o) for o in ("tiger-left", "tiger-right")]
    b = Histogram({S[0]: 0.5, S[1]: 0.5})
    for h in (4, 5):
        ours, t_o = timed(lambda: mt.exact_value_iteration(m, horizon=h))
        ref, t_p = timed(lambda: value(b, S, A, Z, TransitionModel(), ObservationModel(0.15),
                                       RewardModel(), 0.95, horizon=h))
        rows.append([f"exact VI tiger, horizon {h}", fmt(t_o), fmt(t_p), f"{t_p / t_o:.0f}x",
                     f"V(0.5) {ours.value([0.5, 0.5]):.6f} vs pomdp_py {ref:.6f}"])
    return rows


def pbvi_rows(n):
    m = mt.corridor_pomdp(n)
    b0 = np.r_[np.full(n, 1.0 / n), 0.0]
    B, t_b = timed(lambda: mt.sample_beliefs(m, b0, 300, depth=60, seed=0))
    res, t = timed(lambda: mt.pbvi(m, B, tol=1e-3, max_iters=300))
    return [[f"PBVI corridor ({m.n_states} states, {len(B)} beliefs)", fmt(t), "—", "—",
             f"{res.status.name}, {res.iterations} backups, {res.n_vectors} vectors, "
             f"V(b0) = {res.value(b0):.3f}; sampling {fmt(t_b).strip()}"]]


if __name__ == "__main__":
    small = "--small" in sys.argv
    rows = grid_rows(100) + ([] if small else grid_rows(1000)) + tiger_rows() + \
        pbvi_rows(100 if small else 1000)
    print(table(rows, ["case", "mantis", "anchor", "anchor/mantis", "notes"]))
