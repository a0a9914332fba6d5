"""Exact POMDP value iteration over alpha vectors by incremental pruning (Cassandra, Littman
& Zhang 1997; Kaelbling, Littman & Cassandra 1998 sec. 4).

One backup builds, for each action a and observation o, the projected vectors
``R_a/|O| + γ T_a diag(Z_{a,·,o}) α``, prunes them, and forms their cross sums over o one
observation at a time, pruning after each; the union over actions is pruned once more.
Pruning removes duplicates and pointwise-dominated vectors, then runs Lark's linear-program
filter (White 1991): a vector stays only if some belief prefers it by more than ``eps``
(scipy's HiGHS LP). Two-state problems take the exact upper envelope of lines instead.
"""
from __future__ import annotations

import numpy as np

from .._validate import count, positive, to_float
from ..errors import InvalidInputError, ShapeError
from .pomdp import AlphaPolicy, POMDPResult, POMDPStatus, _pomdp

__all__ = ["exact_value_iteration", "prune_alphas"]

_CAP = 2_000_000     # most candidate vectors one cross sum may build


def _lexbest(V, idx):
    """The index in ``idx`` of the lexicographically largest row of V (tie-break)."""
    sub = V[idx]
    return idx[np.lexsort(sub.T[::-1])[-1]]


def _best_at(V, idx, b, tol):
    vals = V[idx] @ b
    near = idx[vals >= vals.max() - tol]
    return near[0] if near.size == 1 else _lexbest(V, near)


def _pointwise(V, eps):
    """Indices of the rows of V not dominated pointwise (within eps) by another row; of
    rows equal within eps the first is kept."""
    K = V.shape[0]
    keep = np.ones(K, bool)
    step = max(1, int(4e6 // max(1, K * V.shape[1])))
    for i0 in range(0, K, step):
        blk = V[i0:i0 + step]
        ge = np.all(V[None, :, :] >= blk[:, None, :] - eps, axis=2)    # ge[i, j]: row j ≥ row i
        le = np.all(V[None, :, :] <= blk[:, None, :] + eps, axis=2)    # row j ≤ row i
        rows = np.arange(i0, i0 + blk.shape[0])
        ge[np.arange(blk.shape[0]), rows] = False
        mutual = ge & le
        earlier = np.arange(K)[None, :] < rows[:, None]
        keep[rows] = ~((ge & ~mutual).any(axis=1) | (mutual & earlier).any(axis=1))
    return np.flatnonzero(keep)


def _envelope_2(V, width):
    """Exact upper envelope over the belief segment for two states (b = [1 − x, x]): the
    lines that are the maximum on a piece of [0, 1] longer than ``width``."""
    c, m = V[:, 0], V[:, 1] - V[:, 0]
    order = np.lexsort((c, m))

    def cross(i, j):            # x where line j (steeper) overtakes line i
        return (c[i] - c[j]) / (m[j] - m[i])
    hull = []
    for i in order:
        if hull and m[hull[-1]] == m[i]:
            hull.pop()                       # same slope: the later one has the larger intercept
        while len(hull) >= 2 and cross(hull[-2], i) <= cross(hull[-2], hull[-1]):
            hull.pop()
        hull.append(i)
    xs = [-np.inf] + [cross(hull[k], hull[k + 1]) for k in range(len(hull) - 1)] + [np.inf]
    keep = [hull[k] for k in range(len(hull)) if min(xs[k + 1], 1.0) - max(xs[k], 0.0) > width]
    return np.sort(np.asarray(keep if keep else [hull[-1]], dtype=np.int64))


def _cross_sum_2(P, Q):
    """The pruned cross sum {p + q} of two pruned two-state sets: on each piece between the
    merged breakpoints of both envelopes, the sum of the two active lines (exact, O(K1 + K2))."""
    def pieces(V):
        V = V[np.argsort(V[:, 1] - V[:, 0], kind="stable")]       # envelope order: slope
        c, m = V[:, 0], V[:, 1] - V[:, 0]
        return V, (c[:-1] - c[1:]) / (m[1:] - m[:-1])
    P, xp = pieces(P)
    Q, xq = pieces(Q)
    x = np.unique(np.clip(np.r_[0.0, xp, xq, 1.0], 0.0, 1.0))
    mid = 0.5 * (x[:-1] + x[1:]) if x.size > 1 else x
    return P[np.searchsorted(xp, mid)] + Q[np.searchsorted(xq, mid)]


def _lp_witness(phi, W):
    """(δ, b): the belief b maximising δ = min_w (φ − w)·b over the simplex (HiGHS)."""
    from scipy.optimize import linprog
    S = phi.size
    A_ub = np.hstack([W - phi, np.ones((W.shape[0], 1))])
    res = linprog(np.r_[np.zeros(S), -1.0], A_ub=A_ub, b_ub=np.zeros(W.shape[0]),
                  A_eq=np.r_[np.ones(S), 0.0][None], b_eq=[1.0],
                  bounds=[(0, None)] * S + [(None, None)], method="highs")
    if res.status != 0:
        return np.inf, None                  # undecided: keep φ (a larger set stays exact)
    return -res.fun, res.x[:S]


def _lark(V, idx, eps):
    """Lark's filter over the rows ``idx`` of V: the rows that some belief prefers by > eps."""
    F = list(idx)
    W = []
    S = V.shape[1]
    for s in range(S):                        # the best vector at each corner of the simplex
        if not F:
            break
        j = _best_at(V, np.asarray(F), np.eye(S)[s], 0.0)
        if j not in W:
            W.append(j)
            F.remove(j)
    while F:
        phi = F[0]
        delta, b = _lp_witness(V[phi], V[W])
        if delta <= eps:
            F.pop(0)
        elif b is None:
            W.append(F.pop(0))
        else:
            j = _best_at(V, np.asarray(F), b, 1e-12 * (1 + np.abs(V[F]).max()))
            W.append(j)
            F.remove(j)
    return np.sort(np.asarray(W, dtype=np.int64))


def prune_alphas(alphas, *, eps=1e-9):
    """The indices of the alpha vectors that define max_k α_k · b somewhere on the belief
    simplex (Cassandra, Littman & Zhang 1997; White 1991: Lark's LP filter).

    ``alphas`` (K, S). Duplicates and pointwise-dominated vectors go first; then a vector is
    kept only where an LP finds a belief at which it beats all kept vectors by more than
    ``eps`` (relative to max |α|, at least 1). Two-state sets use the exact envelope of lines.
    Returns an int array (sorted) of kept row indices.
    """
    V = to_float(alphas, "alphas")
    if V.ndim != 2 or V.shape[1] < 1:
        raise ShapeError("alphas", "(K, S)", V.shape)
    if not np.all(np.isfinite(V)):
        raise InvalidInputError("alphas contains NaN or inf")
    eps = positive(eps, "eps", zero=True)
    return _prune(V, eps)


def _prune(V, eps):
    if V.shape[0] <= 1:
        return np.arange(V.shape[0])
    e = eps * max(1.0, float(np.abs(V).max()))
    if V.shape[1] == 2:                      # the hull drops duplicates and dominated lines too
        return _envelope_2(V, max(eps, 1e-12))
    idx = _pointwise(V, e)
    if idx.size <= 1 or V.shape[1] == 1:
        return idx[:1] if V.shape[1] == 1 else idx
    return _lark(V, idx, e)


def _sup_diff(P, Q):
    """An upper bound on sup_b |max_i P_i·b − max_j Q_j·b| (max_i min_j max_s (P_i − Q_j)_s,
    both ways)."""
    def one(X, Y):
        out = -np.inf
        step = max(1, int(4e6 // max(1, Y.shape[0] * X.shape[1])))
        for i0 in range(0, X.shape[0], step):
            d = (X[i0:i0 + step, None, :] - Y[None, :, :]).max(axis=2).min(axis=1)
            out = max(out, float(d.max()))
        return out
    return max(one(P, Q), one(Q, P), 0.0)


def _backup(m, G, eps):
    """One exact backup of the vector set G (K, S): (vectors, actions) or None if too large."""
    S, O, g = m.n_states, m.n_observations, m.discount
    vecs, acts = [], []
    for a in range(m.n_actions):
        Sa = None
        for o in range(O):
            proj = (g * m.tmul(a, m.Z[a, :, o][:, None] * G.T)).T + m.R[a] / O   # (K, S)
            proj = proj[_prune(proj, eps)]
            if Sa is None:
                Sa = proj
                continue
            if S == 2:
                cs = _cross_sum_2(Sa, proj)
            elif Sa.shape[0] * proj.shape[0] > _CAP:
                return None
            else:
                cs = (Sa[:, None, :] + proj[None, :, :]).reshape(-1, S)
            Sa = cs[_prune(cs, eps)]
        vecs.append(Sa)
        acts.append(np.full(Sa.shape[0], a))
    U, ac = np.vstack(vecs), np.concatenate(acts)
    keep = _prune(U, eps)
    return U[keep], ac[keep]


def exact_value_iteration(pomdp, *, horizon=None, tol=1e-6, max_iters=1000, max_vectors=5000,
                          eps=1e-9):
    """Exact value iteration over alpha vectors with incremental pruning (Cassandra, Littman &
    Zhang 1997; Kaelbling, Littman & Cassandra 1998 sec. 4; Thrun 15.4).

    With ``horizon`` h: h exact backups from V_0 = 0, the optimal h-step value V*_h (bound 0).
    Without: backups until the bound γ/(1−γ)·‖V_{k+1} − V_k‖∞ on ‖V − V*‖∞ is ≤ ``tol``
    (needs γ < 1). ``max_vectors`` caps the set (status ``TOO_MANY_VECTORS``); ``eps`` is the
    pruning tolerance. Returns a :class:`POMDPResult` whose policy has ``alphas`` (K, S).
    """
    m = _pomdp(pomdp)
    if horizon is not None:
        horizon = count(horizon, "horizon", 1, 10**6)
    elif m.discount >= 1.0:
        raise InvalidInputError("an infinite-horizon solve needs discount < 1; pass horizon=")
    tol = positive(tol, "tol")
    max_iters = count(max_iters, "max_iters", 1, 10**7)
    max_vectors = count(max_vectors, "max_vectors", 1, 10**7)
    eps = positive(eps, "eps", zero=True)
    G, acts = np.zeros((1, m.n_states)), np.zeros(1, np.int64)
    n = horizon if horizon is not None else max_iters
    status, res, bound, k = POMDPStatus.MAX_ITERS, np.inf, np.inf, 0
    for k in range(1, n + 1):
        out = _backup(m, G, eps)
        if out is None or out[0].shape[0] > max_vectors:
            status, k = POMDPStatus.TOO_MANY_VECTORS, k - 1
            break
        res = _sup_diff(out[0], G)
        G, acts = out
        if horizon is None:
            bound = m.discount / (1.0 - m.discount) * res
            if bound <= tol:
                status = POMDPStatus.SUCCESS
                break
    else:
        if horizon is not None:
            status, bound = POMDPStatus.SUCCESS, 0.0
    return POMDPResult(AlphaPolicy(G, acts), k, res, bound, status)
