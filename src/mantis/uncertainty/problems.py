"""Built-in decision problems: grid-world navigation with slip (an MDP; Thrun 14.2, LaValle
10.2), the tiger POMDP (Kaelbling, Littman & Cassandra 1998) and a corridor localization POMDP
with a noisy door sensor (Thrun 15.1's door world, made a decision problem).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._validate import count, positive, to_float
from ..errors import InvalidInputError, ShapeError
from .mdp import MDP
from .pomdp import POMDP

__all__ = ["GridMDP", "grid_mdp", "tiger", "corridor_pomdp"]

#: the moves of each connectivity, in ring order (row, column): N, E, S, W / N, NE, E, …
_MOVES = {4: np.array([[-1, 0], [0, 1], [1, 0], [0, -1]]),
          8: np.array([[-1, 0], [-1, 1], [0, 1], [1, 1], [1, 0], [1, -1], [0, -1], [-1, -1]])}


class GridMDP(MDP):
    """An :class:`MDP` over the free cells of an occupancy grid (built by :func:`grid_mdp`).

    Extra attributes: ``occupancy`` (H, W) bool, ``cells`` (S, 2) the (row, column) of each
    state, ``index`` (H, W) the state of each cell (−1 where occupied), ``moves`` (A, 2) the
    intended (row, column) step of each action, ``goal`` (K, 2) the goal cells (Thrun 14.2).
    """

    def __repr__(self) -> str:
        return f"GridMDP(shape={self.occupancy.shape}, n_states={self.n_states}, " \
               f"n_actions={self.n_actions}, discount={self.discount:g})"


def grid_mdp(occupancy, goal, *, slip=0.1, step_cost=1.0, connectivity=4, discount=0.99):
    """Grid-world navigation with slip: an MDP over the free cells of a boolean occupancy grid
    (Thrun 14.2's robot world; LaValle 10.2; Sutton & Barto ex. 4.1).

    ``occupancy`` (H, W) (True = obstacle); ``goal`` (2,) or (K, 2) free (row, column) cells,
    absorbing with reward 0. An action moves one cell in its direction with probability
    1 − ``slip`` and to each neighbouring direction of the ring (±90° when 4-connected, ±45°
    when 8-connected) with ``slip``/2; a move into an obstacle or off the grid stays put.
    Each action costs ``step_cost`` times its length (√2 on diagonals). Sparse, vectorised.
    """
    occ = np.asarray(occupancy)
    if occ.dtype != bool:
        o = to_float(occupancy, "occupancy")
        if not np.all(np.isin(o, (0.0, 1.0))):
            raise InvalidInputError("occupancy must be a boolean grid (True/1 = obstacle)")
        occ = o.astype(bool)
    if occ.ndim != 2 or occ.size == 0:
        raise ShapeError("occupancy", "(H, W)", occ.shape)
    slip = positive(slip, "slip", zero=True)
    if slip > 1:
        raise InvalidInputError(f"slip must be in [0, 1], got {slip:g}")
    step_cost = positive(step_cost, "step_cost", zero=True)
    if connectivity not in (4, 8) or isinstance(connectivity, bool):
        raise InvalidInputError(f"connectivity must be 4 or 8, got {connectivity!r}")
    H, W = occ.shape
    gl = to_float(goal, "goal")
    if gl.ndim == 1:
        gl = gl[None]
    if gl.ndim != 2 or gl.shape[1] != 2 or gl.shape[0] < 1:
        raise ShapeError("goal", "(2,) or (K, 2)", np.shape(gl))
    if not np.all(np.isfinite(gl)) or np.any(gl != np.round(gl)):
        raise InvalidInputError("goal must hold integer (row, column) cells")
    gl = gl.astype(np.int64)
    if np.any(gl < 0) or np.any(gl >= (H, W)):
        raise InvalidInputError(f"goal cells must lie in the {H}×{W} grid")
    if occ[gl[:, 0], gl[:, 1]].any():
        raise InvalidInputError("goal cells must be free (not occupied)")
    free = ~occ
    cells = np.argwhere(free)
    S = cells.shape[0]
    index = np.full((H, W), -1, np.int64)
    index[cells[:, 0], cells[:, 1]] = np.arange(S)
    is_goal = np.zeros(S, bool)
    is_goal[index[gl[:, 0], gl[:, 1]]] = True
    moves = _MOVES[connectivity]
    A = len(moves)
    own = np.arange(S)

    def target(d):
        nxt = cells + moves[d]
        ok = (nxt[:, 0] >= 0) & (nxt[:, 0] < H) & (nxt[:, 1] >= 0) & (nxt[:, 1] < W)
        t = own.copy()
        t[ok] = index[nxt[ok, 0], nxt[ok, 1]]
        return np.where(t < 0, own, t)

    mats = []
    for a in range(A):
        outcomes = [(a, 1.0 - slip)] + ([((a - 1) % A, slip / 2), ((a + 1) % A, slip / 2)]
                                        if slip > 0 else [])
        rows, cols, vals = [], [], []
        for d, p in outcomes:
            t = np.where(is_goal, own, target(d))
            rows.append(own)
            cols.append(t)
            vals.append(np.where(is_goal, 1.0 if d == a else 0.0, p))
        M = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(S, S))
        M.eliminate_zeros()
        mats.append(M)
    length = np.linalg.norm(moves, axis=1)
    R = -step_cost * length[:, None] * np.where(is_goal, 0.0, 1.0)[None, :]
    m = GridMDP(mats, R, discount)
    m.occupancy, m.cells, m.index, m.moves, m.goal = occ, cells, index, moves, gl
    return m


def tiger(*, discount=0.95):
    """The tiger problem (Kaelbling, Littman & Cassandra 1998 sec. 5.1; Cassandra's
    tiger.95.POMDP): states [tiger-left, tiger-right], actions [listen, open-left, open-right],
    observations [hear-left, hear-right]. Listening costs 1 and hears the tiger's side with
    probability 0.85; opening the tiger's door costs 100, the other door pays 10, and either
    resets the problem (uniform state, uninformative observation). T (3, 2, 2), Z (3, 2, 2).
    """
    T = np.array([np.eye(2), np.full((2, 2), 0.5), np.full((2, 2), 0.5)])
    Z = np.array([[[0.85, 0.15], [0.15, 0.85]], np.full((2, 2), 0.5), np.full((2, 2), 0.5)])
    R = np.array([[-1.0, -1.0], [-100.0, 10.0], [10.0, -100.0]])
    return POMDP(T, Z, R, discount, states=["tiger-left", "tiger-right"],
                 actions=["listen", "open-left", "open-right"],
                 observations=["hear-left", "hear-right"])


def corridor_pomdp(n=10, *, doors=None, goal=None, slip=0.1, accuracy=0.9, reward=10.0,
             discount=0.95):
    """Robot localization in a corridor of ``n`` cells with doors (Thrun 15.1's door world as
    a POMDP): actions [left, right, declare], observations [no-door, door].

    A move costs 1, reaches the next cell with probability 1 − ``slip`` (else stays; walls
    stop it). The door sensor reports the cell's truth with probability ``accuracy``.
    ``declare`` ends the episode (an absorbing ``done`` state, state n) and pays ``reward``
    at the ``goal`` cell, −``reward`` elsewhere. ``doors`` default to cells at 10 %, 40 % and
    60 % of the corridor, ``goal`` to the middle. T is a list of 3 sparse (S, S), S = n + 1;
    Z (3, S, 2).
    """
    n = count(n, "n", 2, 10**7)
    slip = positive(slip, "slip", zero=True)
    acc = positive(accuracy, "accuracy", zero=True)
    if slip > 1 or acc > 1:
        raise InvalidInputError("slip and accuracy must be probabilities in [0, 1]")
    reward = positive(reward, "reward", zero=True)
    d = np.unique(np.round(np.array([0.1, 0.4, 0.6]) * (n - 1)).astype(int)) if doors is None \
        else to_float(doors, "doors")
    if np.ndim(d) != 1 or not np.all(np.isfinite(d)) or np.any(d != np.round(d)) or (
            d.size and (d.min() < 0 or d.max() >= n)):
        raise InvalidInputError(f"doors must be a list of cells in [0, {n - 1}]")
    g = n // 2 if goal is None else count(goal, "goal", 0, n - 1)
    S, done, cells = n + 1, n, np.arange(n)
    door = np.zeros(S, bool)
    door[d.astype(int)] = True

    def move(step):
        nxt = np.clip(cells + step, 0, n - 1)
        rows = np.r_[cells, cells, done]
        cols = np.r_[nxt, cells, done]
        vals = np.r_[np.full(n, 1.0 - slip), np.full(n, slip), 1.0]
        M = sp.csr_matrix((vals, (rows, cols)), shape=(S, S))
        M.eliminate_zeros()
        return M
    end = sp.csr_matrix((np.ones(S), (np.arange(S), np.full(S, done))), shape=(S, S))
    sense = np.where(door[:, None], [1 - acc, acc], [acc, 1 - acc])
    sense[done] = 0.5
    Z = np.array([sense, sense, np.full((S, 2), 0.5)])
    R = np.zeros((3, S))
    R[:2, :n] = -1.0
    R[2, :n] = -reward
    R[2, g] = reward
    return POMDP([move(-1), move(1), end], Z, R, discount,
                 actions=["left", "right", "declare"], observations=["no-door", "door"])
