"""Velocity obstacles for a disc robot among moving discs (Fiorini and Shiller 1998; reciprocal
velocity obstacles: van den Berg, Lin and Manocha 2008; LaValle 8.5 / 13 on reactive planning).

Disc A (centre p_A, radius r_A) and disc B (p_B, r_B, velocity v_B) collide within the horizon τ
at the constant velocity v_A iff the relative velocity w = v_A − v_B brings the relative position
p = p_B − p_A within r = r_A + r_B at some t ∈ [0, τ]:

    VO^τ(A|B) = {v : min_{t∈[0,τ]} ‖p − t (v − v_B)‖ < r},

a cone with apex v_B tangent to the disc D(p, r) (half-angle asin(r/‖p‖)), truncated by the disc
D(p/τ, r/τ) for finite τ. The closest approach is a clipped quadratic, t* = clip(pᵀw/‖w‖², 0, τ),
so membership is exact. The *reciprocal* VO of two agents that both avoid shares the effort:
RVO = {v : 2v − v_A − v_B ∈ VO − v_B}, apex (v_A + v_B)/2.

A new velocity is the candidate closest to the preferred one that lies in the speed disc and
outside the union of VOs: the preferred velocity itself, its projections on every VO's legs and
truncation arc, the crossings of all legs, and a polar grid and seeded samples of the speed disc
(sampling, so "closest" is up to that resolution; every answer is re-checked exactly).
:func:`~mantis.uncertainty.crossing.simulate_crossing` runs agents that do this each step, with an exact check of the
continuous closest approach of every pair inside each step (agents whose chosen velocities would
still collide stop for that step; moving obstacles cannot).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._result import Result, Status
from .._validate import rng as _rng
from .._validate import to_float
from ..errors import InvalidInputError, ShapeError

__all__ = ["VelocityObstacle", "velocity_obstacle", "choose_velocity", "VelocityChoice",
           "VelocityChoiceStatus"]

_EPS = 1e-9


def _vec2(x, name):
    a = to_float(x, name)
    if a.shape != (2,):
        raise ShapeError(name, "(2,)", a.shape)
    if not np.isfinite(a).all():
        raise InvalidInputError(f"{name} contains NaN or inf")
    if np.abs(a).max() > 1e100:
        raise InvalidInputError(f"{name} is too large to compute with")
    return a


def _pos(x, name, *, allow_inf=False, zero=False):
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"{name} must be a real number, got {type(x).__name__}")
    v = float(x)
    ok = (v >= 0 if zero else v > 0) and (np.isfinite(v) or (allow_inf and v == np.inf))
    if not ok or v > 1e100 and np.isfinite(v):
        raise InvalidInputError(f"{name} must be {'≥ 0' if zero else 'positive'}"
                                f"{'' if allow_inf else ' and finite'}, got {v:g}")
    return v


def _closest(p, w, tau):
    """min_{t∈[0,τ]} ‖p − t w‖² for p (…, 2), w (…, 2): the clipped quadratic."""
    ww = np.einsum("...i,...i->...", w, w)
    pw = np.einsum("...i,...i->...", p, w)
    t = np.where(ww > 0, np.clip(pw / np.where(ww > 0, ww, 1.0), 0.0, tau), 0.0)
    d = p - t[..., None] * w
    return np.einsum("...i,...i->...", d, d)


@dataclass(frozen=True, eq=False)
class VelocityObstacle:
    """VO^τ(A|B) (or the reciprocal RVO) in A's velocity plane: ``apex`` (2,), relative position
    ``p`` = p_B − p_A (2,), combined radius ``r``, horizon ``tau`` (inf: the whole cone) and
    ``factor`` (1 for a VO, 2 for an RVO: v is in it iff factor·(v − apex) is in the cone).
    Fiorini and Shiller 1998; van den Berg et al. 2008."""

    apex: np.ndarray
    p: np.ndarray
    r: float
    tau: float
    factor: float = 1.0

    def contains(self, v, *, margin=0.0) -> np.ndarray:
        """Whether velocities ``v`` (2,) or (N, 2) lead to a collision within τ (distance
        < r + ``margin``); a bool or (N,) bools. Fiorini and Shiller 1998."""
        V = to_float(v, "v")
        if V.ndim not in (1, 2) or V.shape[-1] != 2:
            raise ShapeError("v", "(2,) or (N, 2)", V.shape)
        if not np.isfinite(V).all():
            raise InvalidInputError("v contains NaN or inf")
        out = self._inside(np.atleast_2d(V), float(margin))
        return out if V.ndim == 2 else bool(out[0])

    def _inside(self, V, margin):
        w = self.factor * (V - self.apex)
        return _closest(self.p, w, self.tau) < (self.r + margin) ** 2

    @property
    def legs(self) -> np.ndarray:
        """(2, 2) unit directions of the cone's two legs (relative velocity plane), left first;
        NaN when the discs already overlap. Fiorini and Shiller 1998."""
        d = float(np.hypot(*self.p))
        if d <= self.r:
            return np.full((2, 2), np.nan)
        b = np.arcsin(self.r / d)
        a = np.arctan2(self.p[1], self.p[0])
        return np.array([[np.cos(a + b), np.sin(a + b)], [np.cos(a - b), np.sin(a - b)]])

    def boundary(self, *, length=5.0, n=41) -> np.ndarray:
        """(K, 2) polyline of the boundary in A's velocity plane (left leg, truncation arc,
        right leg) for plots; legs drawn to ``length``. Fiorini and Shiller 1998."""
        L = self.legs
        if not np.isfinite(L).all():
            return np.empty((0, 2))
        d = float(np.hypot(*self.p))
        s0 = np.sqrt(d * d - self.r * self.r) / self.tau if np.isfinite(self.tau) else 0.0
        if np.isfinite(self.tau):
            c, R = self.p / self.tau, self.r / self.tau
            a0 = np.arctan2(*(s0 * L[0] - c)[::-1])
            a1 = np.arctan2(*(s0 * L[1] - c)[::-1])
            if a1 < a0:
                a1 += 2 * np.pi
            t = np.linspace(a0, a1, n)
            arc = c + R * np.stack([np.cos(t), np.sin(t)], 1)
        else:
            arc = np.zeros((1, 2))
        W = np.vstack([length * L[0], arc, length * L[1]])
        return self.apex + W / self.factor

    def _candidates(self, v):
        """Points just outside the boundary near velocity v (2,): projections on the legs and
        the truncation circle, nudged outward."""
        L = self.legs
        if not np.isfinite(L).all():
            return np.empty((0, 2))
        w = self.factor * (v - self.apex)
        d = float(np.hypot(*self.p))
        s0 = np.sqrt(d * d - self.r * self.r) / self.tau if np.isfinite(self.tau) else 0.0
        out = []
        eps = 1e-6 * (1.0 + float(np.hypot(*w)))
        for k, l in enumerate(L):
            nrm = np.array([-l[1], l[0]]) * (1 if k == 0 else -1)    # away from the cone
            out.append(max(float(w @ l), s0) * l + eps * nrm)
        if np.isfinite(self.tau):
            c, R = self.p / self.tau, self.r / self.tau
            u = w - c
            nu = float(np.hypot(*u))
            u = u / nu if nu > 0 else -self.p / d
            out.append(c + (R + eps) * u)
        return self.apex + np.array(out) / self.factor

    def _lines(self):
        """The two leg lines as (point (2,), direction (2,)) pairs in A's velocity plane."""
        L = self.legs
        return [(self.apex, l / self.factor) for l in L] if np.isfinite(L).all() else []


def velocity_obstacle(p_a, r_a, p_b, r_b, v_b, *, tau=np.inf, v_a=None,
                      reciprocal=False) -> VelocityObstacle:
    """VO^τ(A|B) of disc A (centre ``p_a`` (2,), radius ``r_a``) for disc B (``p_b`` (2,),
    ``r_b``, velocity ``v_b`` (2,)) with the time horizon ``tau`` (inf: the full cone); with
    ``reciprocal=True`` (needs ``v_a``) the RVO of van den Berg et al. 2008, apex (v_A + v_B)/2.
    Fiorini and Shiller 1998 (module docstring)."""
    pa, pb, vb = _vec2(p_a, "p_a"), _vec2(p_b, "p_b"), _vec2(v_b, "v_b")
    ra, rb = _pos(r_a, "r_a"), _pos(r_b, "r_b")
    t = _pos(tau, "tau", allow_inf=True)
    if reciprocal:
        if v_a is None:
            raise InvalidInputError("reciprocal=True needs v_a, A's current velocity")
        va = _vec2(v_a, "v_a")
        return VelocityObstacle(0.5 * (va + vb), pb - pa, ra + rb, t, 2.0)
    if v_a is not None:
        _vec2(v_a, "v_a")
    return VelocityObstacle(vb, pb - pa, ra + rb, t, 1.0)


class VelocityChoiceStatus(Status):
    SUCCESS = "success", "a velocity outside every velocity obstacle"
    NO_FREE_VELOCITY = "no_free_velocity", ("every candidate velocity is inside a velocity "
                                            "obstacle; returned the one with the latest collision")


@dataclass(frozen=True, eq=False, repr=False)
class VelocityChoice(Result):
    """The chosen ``velocity`` (2,), its ``status`` and distance ``deviation`` from the preferred
    velocity. Fiorini and Shiller 1998."""

    velocity: np.ndarray
    status: VelocityChoiceStatus
    deviation: float
    _repr_fields = ("velocity", "deviation")


def _time_to_collision(vo, V):
    """(N,) earliest t ∈ [0, τ] with ‖p − t w‖ ≤ r (inf when none) for velocities V."""
    w = vo.factor * (V - vo.apex)
    ww = np.einsum("ij,ij->i", w, w)
    pw = w @ vo.p
    c = vo.p @ vo.p - vo.r ** 2
    disc = pw * pw - ww * c
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where((ww > 0) & (disc >= 0), (pw - np.sqrt(np.maximum(disc, 0))) / ww, np.inf)
    t = np.where(c <= 0, 0.0, np.where(t >= 0, t, np.inf))
    return np.where(t <= vo.tau, t, np.inf)


def _choose(v_pref, vos, v_max, gen, n_samples, margin):
    cand = [v_pref[None]]
    for vo in vos:
        cand.append(vo._candidates(v_pref))
    lines = [ln for vo in vos for ln in vo._lines()]
    X = []
    for i in range(len(lines)):
        for j in range(i + 1, len(lines)):
            (a, u), (b, w) = lines[i], lines[j]
            den = u[0] * w[1] - u[1] * w[0]
            if abs(den) > 1e-12:
                s = ((b - a)[0] * w[1] - (b - a)[1] * w[0]) / den
                if s >= 0:
                    X.append(a + s * u)
    if X:
        cand.append(np.array(X))
    k = max(8, int(np.sqrt(n_samples)))
    rad = v_max * np.linspace(0, 1, k + 1)[1:]
    ang = np.linspace(0, 2 * np.pi, 4 * k, endpoint=False)
    cand.append((rad[:, None, None] * np.stack([np.cos(ang), np.sin(ang)], 1)[None]).reshape(-1, 2))
    r = v_max * np.sqrt(gen.random(n_samples))
    a = 2 * np.pi * gen.random(n_samples)
    cand.append(np.stack([r * np.cos(a), r * np.sin(a)], 1))
    C = np.vstack(cand)
    sp = np.hypot(C[:, 0], C[:, 1])
    C = np.where((sp > v_max)[:, None], C * (v_max / np.maximum(sp, 1e-300))[:, None], C)
    bad = np.zeros(len(C), dtype=bool)
    for vo in vos:
        bad |= vo._inside(C, margin)
    dev = np.hypot(*(C - v_pref).T)
    if not bad.all():
        i = int(np.argmin(np.where(bad, np.inf, dev)))
        return C[i], VelocityChoiceStatus.SUCCESS, float(dev[i])
    ttc = np.full(len(C), np.inf)
    for vo in vos:
        ttc = np.minimum(ttc, _time_to_collision(vo, C))
    i = int(np.argmin(dev / max(v_max, 1e-300) + 10.0 / np.maximum(ttc, 1e-9)))
    return C[i], VelocityChoiceStatus.NO_FREE_VELOCITY, float(dev[i])


def choose_velocity(v_pref, obstacles, *, v_max, n_samples=256, seed=None) -> VelocityChoice:
    """The velocity (2,) closest to ``v_pref`` (2,) with speed ≤ ``v_max`` outside every
    :class:`VelocityObstacle` in ``obstacles`` (a list); candidates as in the module docstring
    (``n_samples`` seeded samples of the speed disc besides the exact boundary points). When
    none is free, status NO_FREE_VELOCITY and the candidate with the latest collision (the RVO
    penalty). Fiorini and Shiller 1998."""
    v = _vec2(v_pref, "v_pref")
    vm = _pos(v_max, "v_max")
    if isinstance(obstacles, VelocityObstacle):
        obstacles = [obstacles]
    if isinstance(obstacles, (str, bytes, dict)) or not hasattr(obstacles, "__iter__"):
        raise InvalidInputError("obstacles must be a list of VelocityObstacle")
    obstacles = list(obstacles)
    if not all(isinstance(o, VelocityObstacle) for o in obstacles):
        raise InvalidInputError("obstacles must be VelocityObstacle objects (velocity_obstacle)")
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or not (
            0 <= n_samples <= 100_000):
        raise InvalidInputError(f"n_samples must be an int in [0, 100000], got {n_samples!r}")
    vel, st, dev = _choose(v, obstacles, vm, _rng(seed), int(n_samples), 0.0)
    return VelocityChoice(vel, st, dev)

