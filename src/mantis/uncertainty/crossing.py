"""Crossing scenarios for velocity-obstacle agents (Fiorini and Shiller 1998; van den Berg, Lin
and Manocha 2008): disc agents swapping places across a circle, or a robot crossing a stream of
discs that move at constant velocity and do not react.

Every step of length ``dt`` each agent that has not arrived takes its preferred velocity (toward
its goal at ``v_max``, with a seeded tilt of a few milliradians that breaks the symmetry of the
swap) and replaces it by :func:`~mantis.uncertainty.velocity_obstacles.choose_velocity` among the
(reciprocal) velocity obstacles of the other agents and the VOs of the moving discs. Velocities
are constant within a step, so the closest approach of every pair in it is exact (the clipped
quadratic). Agents of a pair that would still come closer than the sum of their radii choose
again, one after the other, outside the one-step VOs of everyone's new velocities; any that
still would stop for that step (repeated until no such pair is left among agents; a moving disc
cannot stop, so the step then collides and the run says so). Arrived agents stay still and
count as obstacles.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._result import Result, Status
from .._validate import rng as _rng
from ..errors import InvalidInputError
from .velocity_obstacles import _choose, _closest, _pos, velocity_obstacle

__all__ = ["simulate_crossing", "CrossingResult", "CrossingStatus"]


class CrossingStatus(Status):
    SUCCESS = "success", "every agent reached its goal without a collision"
    COLLISION = "collision", "two discs came closer than the sum of their radii"
    TIMEOUT = "timeout", "not every agent reached its goal within max_time"


@dataclass(frozen=True, eq=False, repr=False)
class CrossingResult(Result):
    """A crossing run: ``positions`` (T + 1, N, 2) of the agents at ``times`` (T + 1,),
    ``velocities`` (T, N, 2) held in each step, ``goals`` (N, 2), ``radii`` (N,),
    ``obstacles`` (T + 1, M, 2) of the moving discs (``obstacle_radii`` (M,)), ``reached`` (N,)
    bools, ``min_separation`` the smallest ‖p_i − p_j‖ − r_i − r_j over every pair and every
    instant (continuous within steps; ≥ 0 means no collision), ``stops`` the agent-steps spent
    braking. Fiorini and Shiller 1998."""

    positions: np.ndarray
    times: np.ndarray
    velocities: np.ndarray
    goals: np.ndarray
    radii: np.ndarray
    obstacles: np.ndarray
    obstacle_radii: np.ndarray
    reached: np.ndarray
    min_separation: float
    stops: int
    status: CrossingStatus
    _repr_fields = ("positions", "min_separation", "reached")


def _scenario(kind, n, radius, v_max, gen):
    if kind == "circle":
        R = max(3.0, 1.6 * n * radius / np.pi + 1.0)
        a = 2 * np.pi * np.arange(n) / n
        P = R * np.stack([np.cos(a), np.sin(a)], 1)
        return P, -P, np.full(n, radius), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0)
    # "stream": a robot from (0, -4) to (0, 4) across two lanes of discs moving at ±0.5 v_max
    lanes, speed, rr = (-1.0, 1.0), 0.5 * v_max, radius
    Q, W = [], []
    for k, y in enumerate(lanes):
        x = -12.0 + 3.0 * np.arange(9) + gen.uniform(-0.6, 0.6, 9)
        s = speed if k == 0 else -speed
        Q += [[xi if k == 0 else -xi, y] for xi in x]
        W += [[s, 0.0]] * len(x)
    Q, W = np.array(Q), np.array(W)
    return (np.array([[0.0, -4.0]]), np.array([[0.0, 4.0]]), np.array([radius]), Q, W,
            np.full(len(Q), rr))


def _pair_min(P, V, R, dt):
    """(min over pairs of the closest distance − r_i − r_j within the step, the pair matrix of
    predicted collisions) for positions P (K, 2), velocities V (K, 2), radii R (K,)."""
    dp = P[None, :, :] - P[:, None, :]
    dv = V[None, :, :] - V[:, None, :]
    d = np.sqrt(_closest(dp, -dv, dt)) - (R[:, None] + R[None, :])
    np.fill_diagonal(d, np.inf)
    return d


def simulate_crossing(scenario, *, n_agents=8, radius=0.3, v_max=1.0, tau=3.0, dt=0.05,
                      max_time=40.0, reciprocal=True, goal_tol=0.05, n_samples=128,
                      seed=None) -> CrossingResult:
    """Simulate velocity-obstacle agents (module docstring). ``scenario`` "circle": ``n_agents``
    discs swap to the antipodes of a circle; "stream": one robot crosses two lanes of discs moving
    at ±``v_max``/2 (``n_agents`` is ignored). ``tau`` the VO horizon, ``reciprocal`` RVOs between
    agents; ``seed`` the tilt of the preferred velocities and the velocity samples. Does not batch
    (one run per call). Returns a :class:`CrossingResult` with positions of shape (T + 1, N, 2).
    Fiorini and Shiller 1998; van den Berg et al. 2008."""
    if scenario not in ("circle", "stream"):
        raise InvalidInputError(f"scenario must be 'circle' or 'stream', got {scenario!r}")
    if isinstance(n_agents, bool) or not isinstance(n_agents, (int, np.integer)) or not (
            2 <= n_agents <= 64):
        raise InvalidInputError(f"n_agents must be an int in [2, 64], got {n_agents!r}")
    radius, v_max = _pos(radius, "radius"), _pos(v_max, "v_max")
    tau, dt = _pos(tau, "tau", allow_inf=True), _pos(dt, "dt")
    max_time, goal_tol = _pos(max_time, "max_time"), _pos(goal_tol, "goal_tol")
    if dt > tau:
        raise InvalidInputError(f"dt must be ≤ tau (the VOs guard one step at least), got {dt:g}")
    steps = int(np.ceil(max_time / dt))
    if steps > 100_000:
        raise InvalidInputError(f"max_time / dt must be ≤ 100000 steps, got {steps}")
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or not (
            0 <= n_samples <= 10_000):
        raise InvalidInputError(f"n_samples must be an int in [0, 10000], got {n_samples!r}")
    if not isinstance(reciprocal, (bool, np.bool_)):
        raise InvalidInputError("reciprocal must be True or False")
    gen = _rng(seed)
    P, G, R, Q, W, RQ = _scenario(scenario, int(n_agents), radius, v_max, gen)
    n, m = len(P), len(Q)
    tilt = gen.uniform(-0.005, 0.005, n)
    V = np.zeros((n, 2))
    done = np.zeros(n, dtype=bool)
    pos, obs, vel = [P.copy()], [Q.copy()], []
    RR = np.r_[R, RQ]
    sep, stops, status = np.inf, 0, CrossingStatus.TIMEOUT
    for _ in range(steps):
        done |= np.hypot(*(G - P).T) <= goal_tol
        if done.all():
            status = CrossingStatus.SUCCESS
            break
        new = np.zeros((n, 2))
        prefs = np.zeros((n, 2))
        for i in np.flatnonzero(~done):
            g = G[i] - P[i]
            dist = float(np.hypot(*g))
            c, s = np.cos(tilt[i]), np.sin(tilt[i])
            pref = min(v_max, dist / dt) * np.array([c * g[0] - s * g[1], s * g[0] + c * g[1]]) / dist
            prefs[i] = pref
            vos = [velocity_obstacle(P[i], R[i], P[j], R[j], V[j], tau=tau, v_a=V[i],
                                     reciprocal=bool(reciprocal and not done[j]))
                   for j in range(n) if j != i]
            vos += [velocity_obstacle(P[i], R[i], Q[k], RQ[k], W[k], tau=tau) for k in range(m)]
            new[i] = _choose(pref, vos, v_max, gen, int(n_samples), 1e-9)[0]
        d = _pair_min(np.vstack([P, Q]), np.vstack([new, W]), RR, dt)
        for i in np.flatnonzero(((d[:n] < 0).any(1)) & ~done):   # re-choose, one at a time,
            vos = [velocity_obstacle(P[i], R[i], P[j], R[j], new[j], tau=dt)   # against the
                   for j in range(n) if j != i]                                 # others' new
            vos += [velocity_obstacle(P[i], R[i], Q[k], RQ[k], W[k], tau=dt) for k in range(m)]
            new[i] = _choose(prefs[i], vos, v_max, gen, int(n_samples), 1e-9)[0]
        while True:                       # stop agents whose pair would still collide
            d = _pair_min(np.vstack([P, Q]), np.vstack([new, W]), RR, dt)
            hit = (d < 0)[:n].any(1) & np.any(new != 0, axis=1)
            hit |= (d[:n, :n] < 0).any(0) & np.any(new != 0, axis=1)
            if not hit.any():
                break
            stops += int(hit.sum())
            new[hit] = 0.0
        sep = min(sep, float(d.min()))
        P = P + dt * new
        Q = Q + dt * W
        V = new
        pos.append(P.copy())
        obs.append(Q.copy())
        vel.append(new)
        if sep < 0:
            status = CrossingStatus.COLLISION
            break
    else:
        done |= np.hypot(*(G - P).T) <= goal_tol
        if done.all():
            status = CrossingStatus.SUCCESS
    T = len(pos)
    return CrossingResult(np.array(pos), dt * np.arange(T), np.array(vel).reshape(-1, n, 2), G, R,
                          np.array(obs).reshape(T, m, 2), RQ, done, sep, stops, status)
