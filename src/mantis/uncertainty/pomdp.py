"""Partially observable MDPs: the model, Bayesian belief update, alpha-vector policies and
seeded simulation (Kaelbling, Littman & Cassandra 1998; Thrun *Probabilistic Robotics* ch. 15).

A POMDP has ``S`` states, ``A`` actions and ``O`` observations: ``T[a][s, s']`` = P(s' | s, a)
(dense ``(A, S, S)`` or a list of ``A`` sparse ``(S, S)``), ``Z[a, s', o]`` = P(o | s', a)
``(A, S, O)``, rewards ``R[a, s]`` ``(A, S)`` (or ``(S,)``, ``(A, S, S)``) and a discount γ.
A belief is a distribution over states, ``(S,)``; every function here also takes a batch
``(N, S)``. Solvers: :mod:`.incremental_pruning` (exact) and :mod:`.point_based` (PBVI).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._result import IntStatus, Result, Status
from .._validate import count, rng, to_float
from ..errors import InvalidInputError, ShapeError
from .mdp import _discount, _expected_reward, _transitions, check_stochastic

__all__ = ["POMDP", "AlphaPolicy", "belief_update", "BeliefUpdate", "BeliefStatus",
           "simulate_policy", "PolicyRun", "PolicyRunStatus", "POMDPResult", "POMDPStatus"]

_BTOL = 1e-9    # |Σ b − 1| accepted in a belief


class POMDP:
    """A finite POMDP (S, A, Ω, T, Z, R, γ) (Kaelbling, Littman & Cassandra 1998, sec. 3).

    ``POMDP(T, Z, R, discount, *, states=None, actions=None, observations=None)``: ``T`` the
    dense ``(A, S, S)`` array of P(s' | s, a) or a list of ``A`` scipy.sparse ``(S, S)``; ``Z``
    ``(A, S, O)`` with ``Z[a, s', o]`` = P(o | s', a); ``R`` ``(A, S)`` (or ``(S,)``, or
    ``(A, S, S)`` stored as its expectation over s'); ``discount`` γ in [0, 1] (1 only for
    finite horizons). Names (lists of str) are optional labels. Rows of T and Z must be
    distributions (non-negative, summing to 1).
    """

    def __init__(self, T, Z, R, discount, *, states=None, actions=None, observations=None):
        self.T, self.n_actions, self.n_states = _transitions(T)
        self.sparse = isinstance(self.T, list)
        A, S = self.n_actions, self.n_states
        if sp.issparse(Z):
            raise ShapeError("Z", "(A, S, O) dense", Z.shape)
        z = to_float(Z, "Z")
        if z.ndim != 3 or z.shape[:2] != (A, S) or z.shape[2] < 1:
            raise ShapeError("Z", f"(A, S, O) = ({A}, {S}, O)", z.shape)
        check_stochastic(z, "Z", z.shape[2])
        self.Z = np.ascontiguousarray(z)
        self.n_observations = z.shape[2]
        self.R = _expected_reward(R, self.T, A, S)
        self.discount = _discount(discount, one=True)
        self._mats = self.T if self.sparse else list(self.T)
        self._matsT = [t.T.tocsr() for t in self.T] if self.sparse else [t.T for t in self.T]
        self._stack = (sp.vstack(self.T, format="csr") if self.sparse
                       else self.T.reshape(A * S, S))
        self.states = _names(states, S, "states")
        self.actions = _names(actions, A, "actions")
        self.observations = _names(observations, self.n_observations, "observations")

    def tmul(self, a: int, M):
        """T_a M for M (S, K): Σ_s' T(a, s, s') M(s', k), sparse or dense."""
        return self._mats[a] @ M

    def predict(self, b, a):
        """The predicted beliefs b T_a, (N, S), for beliefs (N, S) and actions (N,)."""
        out = np.empty_like(b)
        for k in range(self.n_actions):
            rows = np.flatnonzero(a == k)
            if rows.size:
                out[rows] = (self._matsT[k] @ b[rows].T).T
        return out

    def __repr__(self) -> str:
        return (f"POMDP(n_states={self.n_states}, n_actions={self.n_actions}, "
                f"n_observations={self.n_observations}, discount={self.discount:g})")


def _names(names, n, what):
    if names is None:
        return None
    if isinstance(names, str) or len(names) != n or not all(isinstance(x, str) for x in names):
        raise InvalidInputError(f"{what} must be a list of {n} strings")
    return list(names)


def _pomdp(p, name="pomdp") -> POMDP:
    if not isinstance(p, POMDP):
        raise InvalidInputError(f"{name} must be a mantis.uncertainty.POMDP, "
                                f"got {type(p).__name__}")
    return p


def check_belief(b, S: int, name: str = "b") -> np.ndarray:
    """``b`` as a float array (..., S) of distributions; ShapeError / InvalidInputError."""
    x = to_float(b, name)
    if x.ndim < 1 or x.shape[-1] != S:
        raise ShapeError(name, f"(..., S) = (..., {S})", x.shape)
    if not np.all(np.isfinite(x)):
        raise InvalidInputError(f"{name} contains NaN or inf")
    if x.size and x.min() < 0:
        raise InvalidInputError(f"{name} has negative probabilities")
    if np.any(np.abs(x.sum(axis=-1) - 1.0) > _BTOL * max(1, S)):
        raise InvalidInputError(f"{name} must sum to 1 over states")
    return x


def _indices(x, n: int, name: str, lead: tuple) -> np.ndarray:
    """Action/observation index (scalar or array broadcast to ``lead``) as an int array."""
    if isinstance(x, (bool, np.bool_)):
        raise InvalidInputError(f"{name} must be an integer index in [0, {n - 1}], got a bool")
    v = to_float(x, name)
    if not np.all(np.isfinite(v)) or np.any(v != np.round(v)) or (v.size and (v.min() < 0
                                                                             or v.max() >= n)):
        raise InvalidInputError(f"{name} must hold integer indices in [0, {n - 1}]")
    try:
        return np.broadcast_to(v.astype(np.int64), lead).reshape(-1)
    except ValueError:
        raise ShapeError(name, f"a scalar or {lead}", v.shape) from None


class BeliefStatus(IntStatus):
    SUCCESS = 0, "the posterior belief is defined"
    IMPOSSIBLE = 1, "the observation has probability 0 under this belief and action"


class BeliefUpdate(Result):
    """A Bayes filter step: ``belief`` (S,) or (N, S) (NaN rows where impossible),
    ``probability`` P(o | b, a) () or (N,), ``status`` (a :class:`BeliefStatus`, or an int
    array of codes for a batch)."""

    __slots__ = ("belief", "probability", "status")
    _status_type = BeliefStatus
    _repr_fields = ("belief", "probability")

    def __init__(self, belief, probability, status):
        self.belief, self.probability, self.status = belief, probability, status


def _update(m: POMDP, B, a, o):
    """(posterior (N, S) with NaN rows where P = 0, P(o | b, a) (N,)) for flat inputs."""
    unnorm = m.predict(B, a) * m.Z[a, :, o]
    p = unnorm.sum(axis=1)
    ok = p > 0
    post = np.full_like(unnorm, np.nan)
    post[ok] = unnorm[ok] / p[ok, None]
    return post, p


def belief_update(pomdp, b, a, o):
    """The Bayes filter b'(s') ∝ P(o | s', a) Σ_s P(s' | s, a) b(s) (Thrun 15.2; Kaelbling et al.
    1998 eq. 3.1).

    ``b`` is ``(S,)`` or ``(N, S)``; ``a`` and ``o`` are indices (ints, or ``(N,)`` arrays).
    Returns a :class:`BeliefUpdate` with the posterior, P(o | b, a) and a status that is
    ``IMPOSSIBLE`` (with a NaN posterior) where P(o | b, a) = 0.
    """
    m = _pomdp(pomdp)
    x = check_belief(b, m.n_states)
    lead = x.shape[:-1]
    B = x.reshape(-1, m.n_states)
    av = _indices(a, m.n_actions, "a", lead)
    ov = _indices(o, m.n_observations, "o", lead)
    post, p = _update(m, B, av, ov)
    codes = np.where(p > 0, 0, 1).astype(np.int64)
    post, p, codes = post.reshape(x.shape), p.reshape(lead), codes.reshape(lead)
    status = BeliefStatus(int(codes)) if not lead else codes
    return BeliefUpdate(post, float(p) if not lead else p, status)


class AlphaPolicy:
    """A policy from alpha vectors (Kaelbling et al. 1998 sec. 4; Thrun 15.3): V(b) = max_k
    α_k · b and the action of the maximising vector.

    ``AlphaPolicy(alphas, actions)``: ``alphas`` (K, S), ``actions`` (K,) action indices.
    ``value(b)`` and ``action(b)`` take a belief (S,) or a batch (N, S).
    """

    def __init__(self, alphas, actions):
        al = to_float(alphas, "alphas")
        if al.ndim != 2 or al.shape[0] < 1 or al.shape[1] < 1:
            raise ShapeError("alphas", "(K, S)", al.shape)
        if not np.all(np.isfinite(al)):
            raise InvalidInputError("alphas contains NaN or inf")
        ac = to_float(actions, "actions")
        if ac.shape != (al.shape[0],):
            raise ShapeError("actions", f"({al.shape[0]},)", ac.shape)
        if not np.all(np.isfinite(ac)) or np.any(ac != np.round(ac)) or ac.min() < 0:
            raise InvalidInputError("actions must hold non-negative integer indices")
        self.alphas, self.actions = al, ac.astype(np.int64)
        self.n_states = al.shape[1]

    def _best(self, b):
        x = check_belief(b, self.n_states)
        vals = x @ self.alphas.T
        return vals, vals.argmax(axis=-1)

    def value(self, b):
        """max_k α_k · b: a float for b (S,), (N,) for beliefs (N, S)."""
        vals, k = self._best(b)
        v = np.take_along_axis(vals, k[..., None], axis=-1)[..., 0]
        return float(v) if v.ndim == 0 else v

    def action(self, b):
        """The action of the maximising vector: an int for b (S,), (N,) for (N, S)."""
        _, k = self._best(b)
        a = self.actions[k]
        return int(a) if np.ndim(a) == 0 else a

    def __repr__(self) -> str:
        return f"AlphaPolicy(vectors={self.alphas.shape[0]}, n_states={self.n_states})"


def _categorical(P, g):
    """One index per row of P (N, n), sampled by inverse CDF with uniforms from g."""
    c = np.cumsum(P, axis=1)
    u = g.random(P.shape[0])[:, None] * c[:, -1:]
    return np.minimum((c < u).sum(axis=1), P.shape[1] - 1)


class PolicyRunStatus(IntStatus):
    SUCCESS = 0, "simulated every step"
    IMPOSSIBLE = 1, "an observation had probability 0 under the belief (model inconsistent)"


class PolicyRun(Result):
    """Simulated runs of a POMDP policy: ``states`` (N, steps+1), ``actions``, ``observations``,
    ``rewards`` (N, steps), ``beliefs`` (N, steps+1, S), ``discounted_return`` (N,)."""

    __slots__ = ("states", "actions", "observations", "rewards", "beliefs",
                 "discounted_return", "status")
    _status_type = PolicyRunStatus
    _repr_fields = ("states", "discounted_return")

    def __init__(self, states, actions, observations, rewards, beliefs, ret, status):
        self.states, self.actions, self.observations = states, actions, observations
        self.rewards, self.beliefs, self.discounted_return = rewards, beliefs, ret
        self.status = status


def simulate_policy(pomdp, policy, b0, steps, *, runs=1, seed=None):
    """Run a policy on the POMDP: sample s0 ~ b0, then act, sample s' ~ T, o ~ Z, and filter
    the belief (Thrun 15.2; Kaelbling et al. 1998 fig. 2), ``runs`` at once (vectorised).

    ``policy`` is an :class:`AlphaPolicy` (or a solver result holding one) or a callable mapping
    beliefs (N, S) to actions (N,); ``b0`` (S,); ``seed`` as everywhere (``None``: fresh).
    Returns a :class:`PolicyRun` (arrays with a leading (runs,) axis).
    """
    m = _pomdp(pomdp)
    pol = getattr(policy, "policy", policy)
    if isinstance(pol, AlphaPolicy):
        if pol.n_states != m.n_states:
            raise ShapeError("policy", f"alpha vectors over {m.n_states} states",
                             pol.alphas.shape)
        act = pol.action
    elif callable(pol):
        act = pol
    else:
        raise InvalidInputError("policy must be an AlphaPolicy or a callable b -> action")
    b = check_belief(b0, m.n_states, "b0")
    if b.shape != (m.n_states,):
        raise ShapeError("b0", f"({m.n_states},)", b.shape)
    steps = count(steps, "steps", 0, 10**7)
    N = count(runs, "runs", 1, 10**7)
    g = rng(seed)
    S = m.n_states
    states = np.empty((N, steps + 1), np.int64)
    acts = np.empty((N, steps), np.int64)
    obs = np.empty((N, steps), np.int64)
    rew = np.empty((N, steps))
    beliefs = np.empty((N, steps + 1, S))
    B = np.broadcast_to(b, (N, S)).copy()
    s = _categorical(B, g)
    states[:, 0], beliefs[:, 0] = s, B
    code = 0
    for t in range(steps):
        a = np.asarray(act(B), dtype=np.int64).reshape(-1)
        if a.shape != (N,) or a.min() < 0 or a.max() >= m.n_actions:
            raise InvalidInputError(f"policy must return one action index in [0, "
                                    f"{m.n_actions - 1}] per belief")
        rows = m._stack[a * S + s]
        s = _categorical(rows.toarray() if sp.issparse(rows) else rows, g)
        o = _categorical(m.Z[a, s], g)
        rew[:, t] = m.R[a, states[:, t]]
        B, p = _update(m, B, a, o)
        if np.any(p <= 0):
            code = 1
            B = np.nan_to_num(B)
        acts[:, t], obs[:, t], states[:, t + 1], beliefs[:, t + 1] = a, o, s, B
    ret = rew @ (m.discount ** np.arange(steps))
    return PolicyRun(states, acts, obs, rew, beliefs, ret, PolicyRunStatus(code))


class POMDPStatus(Status):
    SUCCESS = "success", "converged: the value is within tol (or the horizon is reached)"
    MAX_ITERS = "max_iters", "stopped at max_iters before reaching tol"
    TOO_MANY_VECTORS = "too_many_vectors", "stopped: the value function needs more than max_vectors"


class POMDPResult(Result):
    """A POMDP value function: ``policy`` (an :class:`AlphaPolicy`; ``alphas`` (K, S) and
    ``actions`` (K,) are its arrays), ``iterations`` (backups done), ``residual`` (the last
    change of the value, sup over beliefs, or over the belief set for point-based methods)
    and ``bound`` (≥ ‖V − V*‖∞ where known, else inf)."""

    __slots__ = ("policy", "iterations", "residual", "bound", "status")
    _repr_fields = ("iterations", "n_vectors", "residual", "bound")

    def __init__(self, policy, iterations, residual, bound, status):
        self.policy, self.iterations = policy, iterations
        self.residual, self.bound, self.status = residual, bound, status

    @property
    def alphas(self):
        return self.policy.alphas

    @property
    def actions(self):
        return self.policy.actions

    @property
    def n_vectors(self) -> int:
        return self.policy.alphas.shape[0]

    def value(self, b):
        """V(b) = max_k α_k · b (see :meth:`AlphaPolicy.value`)."""
        return self.policy.value(b)
