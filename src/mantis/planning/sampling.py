"""Sampling-based planners (MR 10.5): RRT, RRT-Connect, RRT*, PRM and PRM* (lazy).

Every planner takes a *space* satisfying :class:`~mantis.planning.space.PlanningSpace`:
``lower``, ``upper`` (finite (n,) bounds), ``is_valid(Q)`` (batched) and ``motion_valid(QA, QB)``
(batched straight-segment check) — a :class:`~mantis.planning.collision.CollisionWorld` for an
arm or for a planar robot (:func:`mantis.planning.cspace.planar_robot`). Edges are straight lines in C-space, checked by
the space at its ``resolution`` (CollisionWorld: every ``resolution`` of Euclidean length).
Distances are Euclidean in the coordinates (angles are not wrapped). All planners are seedable
(``seed``: None for fresh randomness, an int for a reproducible run, or a numpy Generator;
``mantis.conventions``) and stop at ``max_samples`` samples or ``time_limit``
seconds, returning a :class:`~mantis.planning.result.PlanResult` whose ``success`` is True only
for a path from start to goal whose every edge the space accepted.

Every planner first checks both ends (an invalid one gives START_INVALID / GOAL_INVALID with
the reason: the colliding pair and its signed distance, or the joint outside its limits; see
:func:`~mantis.planning.result.why_invalid`) and then the straight segment start → goal: when
it is free the result is that segment at once (``info["direct"]`` True, ``nodes_expanded`` 0)
— the shortest path there is, so also the answer of the optimal planners RRT* and PRM*.
``PlanResult.time`` and ``time_limit`` count from after the end checks and one zero-length
edge check, so compiling the space's kernels on a first call is never planning time.
"""
from __future__ import annotations

import math
import time

import numpy as np

from .._validate import rng
from ..errors import InvalidInputError, ShapeError
from ._checks import count, floats, fraction, nonnegative, positive
from .graphs import Graph, astar
from .result import PlanResult, PlanStatus, why_invalid
from .space import check_space

__all__ = ["rrt", "rrt_connect", "rrt_star", "prm", "prm_star"]


class _Tree:
    def __init__(self, root, cap=1024):
        self.Q = np.empty((cap, len(root)))
        self.parent = np.full(cap, -1, dtype=np.int64)
        self.cost = np.zeros(cap)
        self.Q[0] = root
        self.n = 1

    def add(self, q, parent, cost=0.0):
        if self.n == len(self.Q):
            self.Q = np.concatenate([self.Q, np.empty_like(self.Q)])
            self.parent = np.concatenate([self.parent, np.full(len(self.parent), -1, np.int64)])
            self.cost = np.concatenate([self.cost, np.zeros(len(self.cost))])
        self.Q[self.n] = q
        self.parent[self.n] = parent
        self.cost[self.n] = cost
        self.n += 1
        return self.n - 1

    def d2(self, q):
        D = self.Q[:self.n] - q
        return np.einsum("ij,ij->i", D, D)

    def nearest(self, q):
        return int(np.argmin(self.d2(q)))

    def branch(self, i):
        out = []
        while i >= 0:
            out.append(self.Q[i])
            i = int(self.parent[i])
        return out


class _Run:
    """Shared set-up: bounds, start/goal checks, budget, RNG and bookkeeping."""

    def __init__(self, space, start, goal, seed, time_limit, max_samples):
        self.t0 = self.t_budget = time.perf_counter()  # reset by precheck, after the warm-up
        self.space = check_space(space)
        self.lo = floats(space.lower, "space.lower").reshape(-1)
        self.hi = floats(space.upper, "space.upper").reshape(-1)
        if self.lo.shape != self.hi.shape:
            raise ShapeError("space.upper", str(self.lo.shape), self.hi.shape)
        if not (np.all(np.isfinite(self.lo)) and np.all(np.isfinite(self.hi))):
            raise InvalidInputError("the space's bounds must be finite (limit continuous joints)")
        n = self.lo.shape[0]
        self.start = self._point(start, "start", n)
        self.goal = self._point(goal, "goal", n)
        self.rng = rng(seed)
        self.time_limit = nonnegative(time_limit, "time_limit", allow_inf=True)
        self.max_samples = count(max_samples, "max_samples")
        self.checks0 = getattr(space, "checks", 0)
        self.n = n
        self.extent = float(np.linalg.norm(self.hi - self.lo))

    @staticmethod
    def _point(q, name, n):
        q = floats(q, name)
        if q.shape != (n,):
            raise ShapeError(name, f"({n},)", q.shape)
        if not np.all(np.isfinite(q)):
            raise InvalidInputError(f"{name} contains NaN or inf")
        return q

    def precheck(self):
        """End checks, warm-up and the direct segment: a PlanResult to return at once (an
        invalid end, or the straight segment start → goal when it is free), else None.

        The clocks (``PlanResult.time`` and the time budget) start after the end checks, their
        diagnosis and a zero-length edge check at the start: the first calls of a space may
        load or compile its kernels (seconds), which is not planning time."""
        if self.n == 0:
            raise InvalidInputError("the space has no coordinates (a robot with zero DOF): "
                                    "there is nothing to plan")
        bad = None
        for end, q in (("start", self.start), ("goal", self.goal)):
            if not self.space.is_valid(q):
                bad = end, why_invalid(self.space, q)
                break
        if bad is None:
            self.space.motion_valid(self.start, self.start)  # loads the edge kernel
        self.t0 = self.t_budget = time.perf_counter()
        if bad is not None:
            return PlanResult.invalid_end(bad[0], bad[1], dim=self.n, time=0.0,
                                          checks=self.checks())
        if self.space.motion_valid(self.start, self.goal):
            return self.done([self.start, self.goal], 0, direct=True)
        return None

    def out_of_time(self):
        return time.perf_counter() - self.t_budget > self.time_limit

    def sample(self):
        return self.lo + (self.hi - self.lo) * self.rng.random(self.n)

    def fail(self, status, nodes, **info):
        return PlanResult.failed(status, dim=self.n, time=time.perf_counter() - self.t0,
                                 nodes_expanded=nodes, checks=self.checks(), info=info)

    def done(self, path, nodes, **info):
        info.setdefault("direct", False)
        return PlanResult.found(path, time=time.perf_counter() - self.t0, nodes_expanded=nodes,
                                checks=self.checks(), info=info)

    def checks(self):
        """Configuration checks spent so far (spaces without a ``checks`` counter: 0)."""
        return getattr(self.space, "checks", 0) - self.checks0

    def budget_status(self):
        return PlanStatus.TIME_LIMIT if self.out_of_time() else PlanStatus.SAMPLE_LIMIT


def _steer(a, b, step):
    d = b - a
    L = math.sqrt(float(d @ d))
    return (b.copy(), True) if L <= step else (a + (step / L) * d, False)


def _step(run, step):
    """The extension step: default 0.2 × the bounds' diagonal; else finite and > 0 (a tiny step
    is legal: the time limit still ends the run)."""
    if step is None:
        return 0.2 * run.extent if run.extent > 0 else 1.0
    return positive(step, "step")


def rrt(space, start, goal, *, step=None, goal_bias=0.05, max_samples=20000, time_limit=10.0,
        seed=None) -> PlanResult:
    """Rapidly-exploring random tree (MR 10.5.1, Algorithm 10.3; LaValle 1998).

    Grow a tree from ``start``: sample (the goal with probability ``goal_bias``), extend the
    nearest node by at most ``step`` (default 0.2 × the diagonal of the bounds, OMPL's range)
    when that edge is free; finish when a new node connects to the goal by a free edge.
    ``space`` is a :class:`~mantis.planning.space.PlanningSpace`; ``start``, ``goal`` (n,);
    returns a :class:`PlanResult` with ``path`` (K, n). Does not batch: one start and goal per
    call, since the tree grows one sample at a time.
    """
    run = _Run(space, start, goal, seed, time_limit, max_samples)
    goal_bias = fraction(goal_bias, "goal_bias")
    eta = _step(run, step)
    bad = run.precheck()
    if bad:
        return bad
    T = _Tree(run.start)
    for _ in range(run.max_samples):
        if run.out_of_time():
            break
        qr = run.goal if run.rng.random() < goal_bias else run.sample()
        i = T.nearest(qr)
        qn, _ = _steer(T.Q[i], qr, eta)
        if not space.motion_valid(T.Q[i], qn):
            continue
        j = T.add(qn, i)
        if np.linalg.norm(qn - run.goal) <= eta and space.motion_valid(qn, run.goal):
            if not np.array_equal(qn, run.goal):
                j = T.add(run.goal, j)
            return run.done(T.branch(j)[::-1], T.n)
    return run.fail(run.budget_status(), T.n)


def _extend(space, T, q, eta):
    """One RRT-Connect EXTEND: 0 trapped, 1 advanced, 2 reached; and the new node."""
    i = T.nearest(q)
    qn, reached = _steer(T.Q[i], q, eta)
    if not space.motion_valid(T.Q[i], qn):
        return 0, -1
    return (2 if reached else 1), T.add(qn, i)


def rrt_connect(space, start, goal, *, step=None, max_samples=20000, time_limit=10.0,
                seed=None) -> PlanResult:
    """Bidirectional RRT-Connect (Kuffner and LaValle 2000; MR 10.5.1.3).

    Two trees, from start and goal, take turns: one EXTENDs toward a random sample; the other
    then CONNECTs toward the new node (repeated extensions of at most ``step``) until it reaches
    it (a path) or is trapped.
    ``space`` is a :class:`~mantis.planning.space.PlanningSpace`; ``start``, ``goal`` (n,);
    returns a :class:`PlanResult` with ``path`` (K, n). Does not batch: one start and goal per
    call, since the tree grows one sample at a time.
    """
    run = _Run(space, start, goal, seed, time_limit, max_samples)
    eta = _step(run, step)
    bad = run.precheck()
    if bad:
        return bad
    Ta, Tb = _Tree(run.start), _Tree(run.goal)
    a_is_start = True
    for _ in range(run.max_samples):
        if run.out_of_time():
            break
        s, ia = _extend(space, Ta, run.sample(), eta)
        if s:
            qa = Ta.Q[ia]
            while True:  # CONNECT: bounded by the time limit whatever the step
                s2, ib = _extend(space, Tb, qa, eta)
                if s2 != 1 or run.out_of_time():
                    break
            if s2 == 2:
                pa = Ta.branch(ia)[::-1]
                pb = Tb.branch(ib)[1:]  # ib duplicates qa
                path = pa + pb if a_is_start else (pb[::-1] + pa[::-1])
                return run.done(path, Ta.n + Tb.n)
        Ta, Tb = Tb, Ta
        a_is_start = not a_is_start
    return run.fail(run.budget_status(), Ta.n + Tb.n)


def _unit_ball(d):
    return math.pi ** (d / 2) / math.gamma(d / 2 + 1)


def rrt_star(space, start, goal, *, step=None, goal_bias=0.05, max_samples=3000, time_limit=10.0,
             seed=None, stop_at_first=False) -> PlanResult:
    """RRT* (Karaman and Frazzoli 2011; MR 10.5.1.4): RRT that picks each new node's cheapest
    parent among the nodes within r_n = min(γ (log n / n)^{1/d}, step) and rewires them through
    it, with γ = 2 (1 + 1/d)^{1/d} (μ(X)/ζ_d)^{1/d} · 1.1 (μ(X) the volume of the bounds, an upper
    bound of the free volume). Runs the whole budget (anytime) unless ``stop_at_first``; the
    result is the cheapest goal connection found. A free straight segment start → goal is
    returned at once: no path is shorter.
    ``space`` is a :class:`~mantis.planning.space.PlanningSpace`; ``start``, ``goal`` (n,);
    returns a :class:`PlanResult` with ``path`` (K, n). Does not batch: one start and goal per
    call, since the tree grows one sample at a time.
    """
    run = _Run(space, start, goal, seed, time_limit, max_samples)
    goal_bias = fraction(goal_bias, "goal_bias")
    eta = _step(run, step)
    bad = run.precheck()
    if bad:
        return bad
    d = run.n
    gamma = 1.1 * 2 * (1 + 1 / d) ** (1 / d) * (np.prod(run.hi - run.lo) / _unit_ball(d)) ** (1 / d)
    T = _Tree(run.start)
    children = [[]]
    goal_parents = []
    for _ in range(run.max_samples):
        if run.out_of_time():
            break
        qr = run.goal if run.rng.random() < goal_bias else run.sample()
        i = T.nearest(qr)
        qn, _ = _steer(T.Q[i], qr, eta)
        r = min(gamma * (math.log(T.n + 1) / (T.n + 1)) ** (1 / d), eta)
        d2 = T.d2(qn)
        near = np.flatnonzero(d2 <= r * r)
        if i not in near:
            near = np.append(near, i)
        dn = np.sqrt(d2[near])
        order = np.argsort(T.cost[near] + dn)
        par = -1
        for k in order:
            if space.motion_valid(T.Q[near[k]], qn):
                par = int(near[k])
                cpar = T.cost[par] + dn[k]
                break
        if par < 0:
            continue
        j = T.add(qn, par, cpar)
        children.append([])
        children[par].append(j)
        for k in range(len(near)):  # rewire
            m = int(near[k])
            if m == par:
                continue
            c = cpar + dn[k]
            if c < T.cost[m] - 1e-12 and space.motion_valid(qn, T.Q[m]):
                children[int(T.parent[m])].remove(m)
                T.parent[m] = j
                children[j].append(m)
                delta = c - T.cost[m]
                stack = [m]
                while stack:  # the subtree's costs drop by delta
                    u = stack.pop()
                    T.cost[u] += delta
                    stack.extend(children[u])
        dg = float(np.linalg.norm(qn - run.goal))
        if dg <= eta and space.motion_valid(qn, run.goal):
            goal_parents.append(j)
            if stop_at_first:
                break
    if not goal_parents:
        return run.fail(run.budget_status(), T.n)
    gp = np.array(goal_parents)
    best = int(gp[np.argmin(T.cost[gp] + np.linalg.norm(T.Q[gp] - run.goal, axis=1))])
    path = T.branch(best)[::-1]
    if not np.array_equal(path[-1], run.goal):
        path.append(run.goal)
    return run.done(path, T.n)


def _roadmap(run, n_samples, k_of_n):
    """Valid samples (drawn in batches, checked in one kernel call each) joined to their k
    nearest neighbours; nodes 0 and 1 are start and goal."""
    from scipy.spatial import cKDTree
    pts = [run.start[None], run.goal[None]]
    have = 0
    tries = 0
    while have < n_samples and tries < 50 and not run.out_of_time():
        m = max(64, 2 * (n_samples - have))
        S = run.lo + (run.hi - run.lo) * run.rng.random((m, run.n))
        S = S[run.space.is_valid(S)][: n_samples - have]
        pts.append(S)
        have += len(S)
        tries += 1
    V = np.concatenate(pts)
    k = min(k_of_n(len(V)), len(V) - 1)
    _, nb = cKDTree(V).query(V, k + 1)
    a = np.repeat(np.arange(len(V)), k)
    b = nb[:, 1:].reshape(-1)
    e = np.unique(np.sort(np.stack([a, b], 1), axis=1), axis=0)
    # a neighbour at an infinite distance (coordinates near the float limit) comes back as
    # index len(V): no edge
    e = e[(e[:, 0] != e[:, 1]) & (e[:, 1] < len(V))]
    return V, e


def _lazy_prm(space, start, goal, n_samples, k_of_n, max_samples, time_limit, seed):
    run = _Run(space, start, goal, seed, time_limit, max_samples)
    n_samples = count(n_samples, "n_samples")
    bad = run.precheck()
    if bad:
        return bad
    V, E = _roadmap(run, min(n_samples, max_samples), k_of_n)
    w = np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1)
    h = np.linalg.norm(V - run.goal, axis=1)
    if not np.isfinite(h).all():
        raise InvalidInputError("the distances between start, goal and the samples overflow "
                                "(coordinates near the float limit): no roadmap can join them")
    state = np.zeros(len(E), np.int8)  # 0 unchecked, 1 free, −1 blocked (lazy: checked on demand)
    index = {(int(a), int(b)): i for i, (a, b) in enumerate(E)}
    expanded = 0
    while True:
        if run.out_of_time():
            return run.fail(PlanStatus.TIME_LIMIT, len(V))
        keep = state >= 0
        G = Graph(len(V), E[keep], w[keep])
        gp = astar(G, 0, 1, heuristic=h)
        expanded += gp.nodes_expanded
        if not gp.success:
            return run.fail(PlanStatus.ROADMAP_DISCONNECTED, len(V), roadmap_nodes=len(V))
        ids = [index[(min(a, b), max(a, b))] for a, b in zip(gp.nodes[:-1], gp.nodes[1:])]
        todo = [i for i in ids if state[i] == 0]
        if todo:
            ok = space.motion_valid(V[E[todo, 0]], V[E[todo, 1]])
            state[todo] = np.where(ok, 1, -1)
        if all(state[i] == 1 for i in ids):
            return run.done(V[gp.nodes], len(V), edges_checked=int(np.count_nonzero(state)),
                            roadmap_edges=len(E))


def prm(space, start, goal, *, n_samples=1000, k=10, max_samples=100000, time_limit=10.0,
        seed=None) -> PlanResult:
    """Lazy probabilistic roadmap (MR 10.5.2; Bohlin and Kavraki 2000).

    After the direct segment (returned when free, see module), sample ``n_samples`` valid
    configurations, join each (and start and goal) to its ``k``
    nearest neighbours *without* checking the edges, then repeat: A* on the roadmap (Euclidean
    heuristic), check only the edges of the path found, delete the blocked ones — until a path
    of checked edges remains (success) or start and goal are disconnected
    (ROADMAP_DISCONNECTED; more samples may still connect them).
    ``space`` is a :class:`~mantis.planning.space.PlanningSpace`; ``start``, ``goal`` (n,);
    returns a :class:`PlanResult` with ``path`` (K, n). Does not batch: one start and goal per
    call, since the lazy search alternates graph search and edge checks.
    """
    k = count(k, "k", minimum=1)
    return _lazy_prm(space, start, goal, n_samples, lambda n: k, max_samples, time_limit, seed)


def prm_star(space, start, goal, *, n_samples=1000, max_samples=100000, time_limit=10.0,
             seed=None) -> PlanResult:
    """Lazy PRM* (Karaman and Frazzoli 2011): :func:`prm` with k(n) = ⌈e (1 + 1/d) log n⌉
    neighbours, the rate that makes the roadmap asymptotically optimal (MR 10.5.2). A free
    straight segment start → goal is returned at once, before any sampling: no path is shorter.
    ``space`` is a :class:`~mantis.planning.space.PlanningSpace`; ``start``, ``goal`` (n,);
    returns a :class:`PlanResult` with ``path`` (K, n). Does not batch: one start and goal per
    call, since the lazy search alternates graph search and edge checks.
    """
    d = max(1, len(floats(check_space(space).lower, "space.lower")))
    return _lazy_prm(space, start, goal, n_samples,
                     lambda n: int(math.ceil(math.e * (1 + 1 / d) * math.log(n))), max_samples,
                     time_limit, seed)
