"""Point-based value iteration: backups at a finite set of beliefs (Pineau, Gordon & Thrun
2003, PBVI; Spaan & Vlassis 2005, Perseus' belief collection by random exploration).

A point-based backup keeps, for each belief b of the set, the one vector the exact backup
would give at b: for each action a and observation o the projected vector that is best at b,
summed over o and maximised over a. All beliefs are backed up together (one matrix product per
(a, o)). Started below V* (zero for a horizon, min R/(1−γ) for the discounted problem), every
iterate stays a lower bound of the optimal value at every belief.
"""
from __future__ import annotations

import numpy as np

from .._validate import count, positive, rng
from ..errors import InvalidInputError, ShapeError
from .pomdp import (AlphaPolicy, POMDPResult, POMDPStatus, _categorical, _pomdp, _update,
                    check_belief)

__all__ = ["pbvi", "sample_beliefs"]


def sample_beliefs(pomdp, b0, n, *, depth=20, seed=None):
    """``n`` distinct beliefs (n, S) reached from ``b0`` by random exploration: walks with
    uniformly random actions, sampled states and observations, Bayes-filtered (Spaan & Vlassis
    2005 sec. 4; Pineau et al. 2003 sec. 3.2). ``b0`` comes first; walks restart every
    ``depth`` steps. Fewer than ``n`` rows come back when three rounds of walks find no new
    belief (few are reachable).
    """
    m = _pomdp(pomdp)
    b = check_belief(b0, m.n_states, "b0")
    if b.shape != (m.n_states,):
        raise ShapeError("b0", f"({m.n_states},)", b.shape)
    n = count(n, "n", 1, 10**6)
    depth = count(depth, "depth", 1, 10**5)
    g = rng(seed)
    found = {np.round(b, 9).tobytes(): b}
    walkers = min(n, 64)
    stale = 0
    while len(found) < n and stale < 3:       # stop after three rounds that find nothing new
        before = len(found)
        B = np.broadcast_to(b, (walkers, m.n_states)).copy()
        s = _categorical(B, g)
        for _ in range(depth):
            a = g.integers(m.n_actions, size=walkers)
            rows = m._stack[a * m.n_states + s]
            s = _categorical(rows.toarray() if hasattr(rows, "toarray") else rows, g)
            o = _categorical(m.Z[a, s], g)
            B, p = _update(m, B, a, o)
            for x in B:
                if len(found) < n:
                    found.setdefault(np.round(x, 9).tobytes(), x)
        stale = stale + 1 if len(found) == before else 0
    return np.array(list(found.values()))


def _point_backup(m, G, B):
    """(vectors (N, S), actions (N,)): the point-based backup of set G (K, S) at beliefs B."""
    g, O = m.discount, m.n_observations
    best_v, best_a, best_x, best_k = None, None, None, None
    for a in range(m.n_actions):
        acc = np.broadcast_to(m.R[a], B.shape).copy()
        ks = np.empty((B.shape[0], O), np.int64)
        for o in range(O):
            proj = g * m.tmul(a, m.Z[a, :, o][:, None] * G.T).T               # (K, S)
            ks[:, o] = (B @ proj.T).argmax(axis=1)
            acc += proj[ks[:, o]]
        val = np.einsum("ns,ns->n", B, acc)
        if best_v is None:
            best_v, best_a, best_x, best_k = val, np.full(B.shape[0], a), acc, ks
        else:
            up = val > best_v
            best_v = np.where(up, val, best_v)
            best_a = np.where(up, a, best_a)
            best_x[up], best_k[up] = acc[up], ks[up]
    # a vector is fixed by its action and its choice per observation: the key for duplicates
    return best_x, best_a, best_v, np.c_[best_a, best_k]


def pbvi(pomdp, beliefs, *, horizon=None, tol=1e-6, max_iters=1000):
    """Point-based value iteration over a fixed belief set (Pineau, Gordon & Thrun 2003).

    ``beliefs`` (N, S), e.g. from :func:`sample_beliefs`. With ``horizon`` h: h backups from
    V_0 = 0. Without: from the lower bound min R/(1−γ), backups (a belief keeps its old vector
    if the new one is worse) until the value at every belief changes by at most ``tol``.
    Either way the result is a lower bound of V* at every belief. Returns a
    :class:`POMDPResult` (``bound`` is inf: the gap to V* off the set is not computed).
    """
    m = _pomdp(pomdp)
    B = check_belief(beliefs, m.n_states, "beliefs")
    if B.ndim == 1:
        B = B[None]
    if B.ndim != 2:
        raise ShapeError("beliefs", f"(N, {m.n_states})", B.shape)
    if horizon is not None:
        horizon = count(horizon, "horizon", 1, 10**6)
    elif m.discount >= 1.0:
        raise InvalidInputError("an infinite-horizon solve needs discount < 1; pass horizon=")
    tol = positive(tol, "tol")
    max_iters = count(max_iters, "max_iters", 1, 10**7)
    S = m.n_states
    if horizon is None:
        G = np.full((1, S), m.R.min() / (1.0 - m.discount))
    else:
        G = np.zeros((1, S))
    acts = np.zeros(1, np.int64)
    V = (B @ G.T).max(axis=1)
    n = horizon if horizon is not None else max_iters
    status, res, k = POMDPStatus.MAX_ITERS, np.inf, 0
    for k in range(1, n + 1):
        X, ac, val, key = _point_backup(m, G, B)
        if horizon is None:                   # monotone: keep a belief's old vector if better
            old = (B @ G.T).argmax(axis=1)
            worse = val < V
            X[worse], ac[worse], val[worse] = G[old[worse]], acts[old[worse]], V[worse]
            key[worse] = -1
            key[worse, 1] = old[worse]
        _, first = np.unique(key, axis=0, return_index=True)
        G, acts = X[first], ac[first]
        Vn = (B @ G.T).max(axis=1)
        res, V = float(np.max(np.abs(Vn - V))), Vn
        if horizon is None and res <= tol:
            status = POMDPStatus.SUCCESS
            break
    else:
        if horizon is not None:
            status = POMDPStatus.SUCCESS
    return POMDPResult(AlphaPolicy(G, acts), k, res, np.inf, status)
