"""Markov decision processes: the model, value iteration, policy iteration and Q-values.

Sutton & Barto ch. 4 (dynamic programming), LaValle 10.2 (planning with probabilistic
uncertainty), Thrun *Probabilistic Robotics* ch. 14 (MDP planning). A model has ``S`` states and
``A`` actions; ``T[a][s, s']`` = P(s' | s, a) is dense ``(A, S, S)`` or a list of ``A`` sparse
``(S, S)`` matrices, and rewards are given per state ``(S,)``, per action and state ``(A, S)``
or per transition ``(A, S, S)``. Every backup is one sparse (or dense) product of the stacked
``(A·S, S)`` transition matrix with the value vector: no Python loop over states.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._result import Result, Status
from .._validate import count, positive, to_float
from ..errors import InvalidInputError, ShapeError

__all__ = ["MDP", "MDPResult", "MDPStatus", "value_iteration", "policy_iteration", "q_values"]

_PTOL = 1e-9    # |row sum − 1| accepted in a transition or observation matrix


def _is_sparse(x) -> bool:
    return sp.issparse(x)


def check_stochastic(M, name: str, axis_len: int):
    """Raise InvalidInputError unless ``M`` (dense or sparse, rows on the last axis) is finite,
    non-negative and has rows summing to 1 (tolerance 1e-9 per row)."""
    data = M.data if _is_sparse(M) else M
    if not np.all(np.isfinite(data)):
        raise InvalidInputError(f"{name} contains NaN or inf")
    if data.size and data.min() < 0:
        raise InvalidInputError(f"{name} has negative probabilities (min {data.min():g})")
    sums = np.asarray(M.sum(axis=-1)).reshape(-1)
    bad = np.flatnonzero(np.abs(sums - 1.0) > _PTOL * max(1, axis_len))
    if bad.size:
        raise InvalidInputError(f"{name}: rows must sum to 1; row {int(bad[0])} (flat index) "
                                f"sums to {sums[bad[0]]:.12g}")


def _transitions(T, name="T"):
    """(list of A csr (S, S) or dense (A, S, S), A, S) from the user's T."""
    if isinstance(T, (list, tuple)) and T and any(_is_sparse(t) for t in T):
        mats = []
        for a, t in enumerate(T):
            m = sp.csr_matrix(t, dtype=float) if _is_sparse(t) else sp.csr_matrix(
                to_float(t, f"{name}[{a}]"))
            if m.shape[0] != m.shape[1] or (mats and m.shape != mats[0].shape):
                raise ShapeError(f"{name}[{a}]", str(mats[0].shape) if mats else "(S, S)",
                                 m.shape)
            check_stochastic(m, f"{name}[{a}]", m.shape[1])
            mats.append(m)
        return mats, len(mats), mats[0].shape[0]
    if _is_sparse(T):
        raise ShapeError(name, "(A, S, S) or a list of A sparse (S, S)", T.shape)
    t = to_float(T, name)
    if t.ndim != 3 or t.shape[1] != t.shape[2] or t.shape[0] < 1 or t.shape[1] < 1:
        raise ShapeError(name, "(A, S, S)", t.shape)
    check_stochastic(t, name, t.shape[2])
    return np.ascontiguousarray(t), t.shape[0], t.shape[1]


def _expected_reward(R, T, A, S, name="R"):
    """R as (A, S): the expected immediate reward of taking a in s."""
    if _is_sparse(R):
        raise ShapeError(name, "(S,), (A, S) or (A, S, S) dense", R.shape)
    r = to_float(R, name)
    if not np.all(np.isfinite(r)):
        raise InvalidInputError(f"{name} contains NaN or inf")
    if r.shape == (S,):
        return np.broadcast_to(r, (A, S)).copy()
    if r.shape == (A, S):
        return r.copy()
    if r.shape == (A, S, S):
        if isinstance(T, list):
            return np.stack([np.asarray(T[a].multiply(r[a]).sum(axis=1)).ravel() for a in range(A)])
        return np.einsum("ast,ast->as", T, r)
    raise ShapeError(name, f"(S,) = ({S},), (A, S) = ({A}, {S}) or (A, S, S)", r.shape)


def _discount(g, name="discount", *, one=False) -> float:
    g = positive(g, name, zero=True)
    if not (g < 1.0 or (one and g == 1.0)):
        raise InvalidInputError(f"{name} must be in [0, 1{']' if one else ')'}, got {g:g}")
    return g


class MDP:
    """A finite Markov decision process (Sutton & Barto 3.1; LaValle 10.2; Thrun 14.2).

    ``MDP(T, R, discount)``: ``T`` is the dense ``(A, S, S)`` array of P(s' | s, a) or a list of
    ``A`` scipy.sparse ``(S, S)`` matrices (each row a distribution: non-negative, summing to 1);
    ``R`` the rewards, ``(S,)``, ``(A, S)`` or ``(A, S, S)`` (per transition; stored as its
    expectation over s'); ``discount`` γ in [0, 1). Attributes: ``n_states``, ``n_actions``,
    ``R`` (A, S), ``discount``, ``sparse``, and ``T`` as given (validated).
    """

    def __init__(self, T, R, discount):
        self.T, self.n_actions, self.n_states = _transitions(T)
        self.sparse = isinstance(self.T, list)
        self.R = _expected_reward(R, self.T, self.n_actions, self.n_states)
        self.discount = _discount(discount)
        A, S = self.n_actions, self.n_states
        self._stack = sp.vstack(self.T, format="csr") if self.sparse else self.T.reshape(A * S, S)

    def backup(self, V):
        """Q(a, s) = R(a, s) + γ Σ_s' T(a, s, s') V(s'): V (S,) → (A, S), (S, N) → (A, S, N)."""
        tv = self._stack @ V
        return self.R.reshape(self.R.shape + (1,) * (V.ndim - 1)) + self.discount * tv.reshape(
            (self.n_actions, self.n_states) + V.shape[1:])

    def policy_matrix(self, policy):
        """(T_π (S, S), R_π (S,)) of a deterministic policy (S,) of action indices."""
        S = self.n_states
        rows = policy * S + np.arange(S)
        return self._stack[rows], self.R[policy, np.arange(S)]

    def __repr__(self) -> str:
        return (f"MDP(n_states={self.n_states}, n_actions={self.n_actions}, "
                f"discount={self.discount:g}, sparse={self.sparse})")


def _mdp(mdp, name="mdp") -> MDP:
    if not isinstance(mdp, MDP):
        raise InvalidInputError(f"{name} must be a mantis.uncertainty.MDP, "
                                f"got {type(mdp).__name__}")
    return mdp


def _values(V, S, name="V"):
    v = to_float(V, name)
    if v.ndim < 1 or v.shape[-1] != S:
        raise ShapeError(name, f"(..., S) = (..., {S})", v.shape)
    if not np.all(np.isfinite(v)):
        raise InvalidInputError(f"{name} contains NaN or inf")
    return v


def q_values(mdp, V):
    """The action values Q(a, s) = R(a, s) + γ Σ_s' T(a, s, s') V(s') (Sutton & Barto eq. 4.6).

    ``V`` is ``(S,)`` → ``(A, S)``, or a batch ``(N, S)`` → ``(N, A, S)`` (one sparse product).
    """
    m = _mdp(mdp)
    v = _values(V, m.n_states)
    if v.ndim == 1:
        return m.backup(v)
    flat = v.reshape(-1, m.n_states)
    q = m.backup(flat.T)                              # (A, S, N)
    return np.moveaxis(q, -1, 0).reshape(v.shape[:-1] + (m.n_actions, m.n_states))


class MDPStatus(Status):
    SUCCESS = "success", "converged: the value is within tol of the optimum"
    MAX_ITERS = "max_iters", "stopped at max_iters before reaching tol"


class MDPResult(Result):
    """Solution of an MDP: ``V`` (S,), greedy ``policy`` (S,) of action indices, ``iterations``,
    ``residual`` ‖B V − V‖∞ of the last sweep and ``bound`` ≥ ‖V − V*‖∞ (Puterman 6.3)."""

    __slots__ = ("V", "policy", "iterations", "residual", "bound", "status")
    _repr_fields = ("iterations", "residual", "bound")

    def __init__(self, V, policy, iterations, residual, bound, status):
        self.V, self.policy, self.iterations = V, policy, iterations
        self.residual, self.bound, self.status = residual, bound, status


def value_iteration(mdp, *, tol=1e-8, max_iters=100_000, V0=None):
    """Value iteration V ← max_a [R_a + γ T_a V] (Sutton & Barto 4.4; Bellman 1957).

    Stops when the bound γ/(1−γ)·‖V_{k+1} − V_k‖∞ on ‖V − V*‖∞ (Puterman thm 6.3.1) is at most
    ``tol``. ``V0`` (S,) is the start (zeros by default). Returns an :class:`MDPResult`: V (S,),
    the greedy policy (S,), iterations, the last residual and that bound.
    """
    m = _mdp(mdp)
    tol = positive(tol, "tol")
    max_iters = count(max_iters, "max_iters", 1, 10**9)
    V = np.zeros(m.n_states) if V0 is None else _values(V0, m.n_states, "V0").astype(float)
    if V.shape != (m.n_states,):
        raise ShapeError("V0", f"({m.n_states},)", V.shape)
    g = m.discount
    factor = g / (1.0 - g)
    status, res, bound = MDPStatus.MAX_ITERS, np.inf, np.inf
    for k in range(1, max_iters + 1):
        Q = m.backup(V)
        Vn = Q.max(axis=0)
        res = float(np.max(np.abs(Vn - V)))
        V = Vn
        bound = factor * res
        if bound <= tol:
            status = MDPStatus.SUCCESS
            break
    policy = m.backup(V).argmax(axis=0)
    return MDPResult(V, policy, k, res, bound, status)


def _evaluate(m: MDP, policy):
    """V_π solving (I − γ T_π) V = R_π exactly (sparse LU or dense solve)."""
    Tp, Rp = m.policy_matrix(policy)
    S = m.n_states
    if m.sparse:
        from scipy.sparse.linalg import spsolve
        return spsolve((sp.identity(S, format="csc") - m.discount * Tp).tocsc(), Rp)
    return np.linalg.solve(np.eye(S) - m.discount * Tp, Rp)


def policy_iteration(mdp, *, max_iters=1000, policy0=None):
    """Policy iteration: exact evaluation, then greedy improvement, until the policy is stable
    (Sutton & Barto 4.3; Howard 1960). An action is replaced only by one better by more than
    1e-12·(1 + |V|), so ties cannot cycle. ``policy0`` (S,) ints (default: greedy on R).
    Returns an :class:`MDPResult` (``bound`` = ‖B V − V‖∞ /(1−γ), Puterman 6.2).
    """
    m = _mdp(mdp)
    max_iters = count(max_iters, "max_iters", 1, 10**9)
    S, A = m.n_states, m.n_actions
    if policy0 is None:
        pol = m.R.argmax(axis=0)
    else:
        p = to_float(policy0, "policy0")
        if p.shape != (S,):
            raise ShapeError("policy0", f"({S},)", p.shape)
        if not np.all(np.isfinite(p)) or np.any(p != np.round(p)) or p.min() < 0 or p.max() >= A:
            raise InvalidInputError(f"policy0 must hold action indices in [0, {A - 1}]")
        pol = p.astype(np.int64)
    idx = np.arange(S)
    status = MDPStatus.MAX_ITERS
    for k in range(1, max_iters + 1):
        V = _evaluate(m, pol)
        if not np.all(np.isfinite(V)):
            raise InvalidInputError("policy evaluation failed: I − γ T_π is singular "
                                    "(check T and discount)")
        Q = m.backup(V)
        best = Q.argmax(axis=0)
        better = Q[best, idx] > Q[pol, idx] + 1e-12 * (1.0 + np.abs(V))
        if not better.any():
            status = MDPStatus.SUCCESS
            break
        pol = np.where(better, best, pol)
    res = float(np.max(np.abs(Q.max(axis=0) - V)))
    return MDPResult(V, pol, k, res, res / (1.0 - m.discount), status)
