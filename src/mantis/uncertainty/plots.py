"""Plots for decisions under uncertainty (matplotlib, imported lazily): a grid-world policy
as arrows (Thrun fig. 14.3) and a two-state POMDP value function over the belief segment
with its alpha vectors (Kaelbling, Littman & Cassandra 1998 fig. 5).
"""
from __future__ import annotations

import os
import sys

import numpy as np

from ..errors import InvalidInputError
from .mdp import MDPResult
from .pomdp import AlphaPolicy

__all__ = ["plot_policy", "plot_alpha_vectors"]


def _axes(ax):
    if ax is not None and not (hasattr(ax, "plot") and hasattr(ax, "figure")):
        raise InvalidInputError(f"ax must be a matplotlib Axes or None, got {type(ax).__name__}")
    if ax is None:
        import matplotlib
        headless = (sys.platform.startswith("linux") and not os.environ.get("DISPLAY")
                    and not os.environ.get("WAYLAND_DISPLAY"))
        if headless and "MPLBACKEND" not in os.environ and "matplotlib.pyplot" not in sys.modules:
            matplotlib.use("Agg")          # as mantis.viz does: no display, no GUI backend
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(6, 5))
    return ax


def plot_policy(result, grid, *, ax=None, values=True):
    """Draw a grid-world policy (Thrun fig. 14.3): obstacles black, the value V (S,) as colour
    (``values=True``), one arrow per free cell in its action's direction, goals as stars.

    ``result`` an :class:`MDPResult` (or a policy array (S,)); ``grid`` the :class:`GridMDP`
    it solves. Returns the matplotlib Axes.
    """
    from .problems import GridMDP
    if not isinstance(grid, GridMDP):
        raise InvalidInputError("grid must be the GridMDP built by grid_mdp")
    pol = result.policy if isinstance(result, MDPResult) else np.asarray(result)
    if np.shape(pol) != (grid.n_states,):
        raise InvalidInputError(f"the policy must have one action per state ({grid.n_states})")
    ax = _axes(ax)
    H, W = grid.occupancy.shape
    img = np.full((H, W), np.nan)
    if values and isinstance(result, MDPResult):
        img[grid.cells[:, 0], grid.cells[:, 1]] = result.V
        im = ax.imshow(img, cmap="viridis", origin="upper")
        ax.figure.colorbar(im, ax=ax, label="V")
    ax.imshow(np.where(grid.occupancy, 1.0, np.nan), cmap="gray_r", vmin=0, vmax=1,
              origin="upper")
    if grid.n_states <= 10_000:
        d = grid.moves[pol].astype(float)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        goal = np.zeros(grid.n_states, bool)
        goal[grid.index[grid.goal[:, 0], grid.goal[:, 1]]] = True
        c = grid.cells[~goal]
        ax.quiver(c[:, 1], c[:, 0], d[~goal, 1], d[~goal, 0], angles="xy", pivot="middle",
                  scale=1.4, scale_units="xy", width=0.004, color="white")
    ax.plot(grid.goal[:, 1], grid.goal[:, 0], "r*", ms=14)
    ax.set_xlim(-0.5, W - 0.5)
    ax.set_ylim(H - 0.5, -0.5)
    ax.set_title("policy and value")
    return ax


def plot_alpha_vectors(policy, *, ax=None, labels=None):
    """Draw a two-state value function V(b) = max_k α_k·b over b(s₀) ∈ [0, 1] (tiger:
    b(tiger-left)) and each alpha vector as a line, coloured by action (Kaelbling et al. 1998
    fig. 5). ``policy`` an :class:`AlphaPolicy` or a POMDP result with alphas (K, 2);
    ``labels`` optional action names. Returns the matplotlib Axes.
    """
    pol = getattr(policy, "policy", policy)
    if not isinstance(pol, AlphaPolicy) or pol.n_states != 2:
        raise InvalidInputError("policy must hold alpha vectors over two states, (K, 2)")
    if labels is not None and (isinstance(labels, str) or not hasattr(labels, "__len__")
                               or len(labels) <= int(pol.actions.max())
                               or not all(isinstance(x, str) for x in labels)):
        raise InvalidInputError("labels must be a list of action names (str), one per action")
    ax = _axes(ax)
    x = np.linspace(0, 1, 201)
    Bs = np.c_[x, 1 - x]
    cmap = __import__("matplotlib").colormaps["tab10"]
    seen = set()
    for al, a in zip(pol.alphas, pol.actions):
        name = labels[a] if labels is not None else f"action {a}"
        ax.plot(x, Bs @ al, color=cmap(int(a) % 10), lw=1, alpha=0.7,
                label=None if a in seen else name)
        seen.add(a)
    ax.plot(x, pol.value(Bs), "k", lw=2.5, label="V(b)")
    ax.set_xlabel("b(s₀)")
    ax.set_ylabel("value")
    ax.legend(fontsize=8)
    return ax
