"""Pre-image backchaining for compliant motion with uncertain commanded velocity (Lozano-Pérez,
Mason and Taylor 1984; Erdmann 1986; LaValle, *Planning Algorithms*, 12.5; Latombe, *Robot
Motion Planning*, ch. 11), on a discretised grid of the plane.

The robot is a point in the rectangle ``bounds`` among convex polygonal obstacles. A command is
a direction θ; the actual direction of motion may be anything in the cone [θ − α, θ + α]
(``uncertainty`` α) and may change at any time. Free motion follows it at unit speed; in contact
with an edge of outward normal n the *generalized damper* with Coulomb friction μ (``friction``)
applies: with d = d_n n + d_t, the robot sticks if ‖d_t‖ ≤ μ|d_n| and otherwise slides along the
edge at d_t − μ|d_n| d_t/‖d_t‖ (it leaves the edge where the edge ends; two contacts at once —
a concave corner — stop it). The motion terminates when it reaches the target region.

Discretisation (stated; sampled, so verified by simulation): the plane is cut into square cells
of side ``cell``. For each command θ, motions are simulated from 9 points of every cell with a
set of direction patterns that spans the cone — five constant directions, the two switches
between its edges at a third of the way, and two zig-zags between the edges — for up to the
perimeter of ``bounds``, in substeps of half a cell, recording the cells they pass; a motion that
sticks (no progress in a substep) or enters a cell without free samples fails from then on. The
*strong backprojection* of a target set of cells under θ is the set of cells all of whose
motions enter the target before they fail (the target included): the cells from which holding θ
reaches the target whatever the cone does, up to that sampling (LaValle 12.5.1, backprojections
of nondeterministic systems; Erdmann 1986). *Backchaining* starts from the goal cells (cells
inside the goal polygon), takes P_k = P_{k−1} ∪ ⋃_θ BP(P_{k−1}, θ) over the given commands and
stops when the start's cell is reached; executing it holds the command of the current stage
until the robot enters the previous pre-image (a recognisable termination, assuming exact
position sensing; LaValle 12.5.2). :func:`execute_backchain` checks a plan by
seeded Monte-Carlo runs of the continuous model.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._result import Result, Status
from .._validate import rng as _rng
from .._validate import to_float
from ..errors import InvalidInputError, ShapeError
from .obstacles import _real

__all__ = ["CompliantWorld", "compliant_world", "compliant_motion", "backprojection",
           "backchain", "BackchainResult", "BackchainStatus", "execute_backchain",
           "BackchainRunResult", "BackchainRunStatus"]

_TOL = 1e-9


def _convex_ccw(P, name):
    from scipy.spatial import ConvexHull
    P = to_float(P, name)
    if P.ndim != 2 or P.shape[1] != 2 or len(P) < 3:
        raise ShapeError(name, "(k ≥ 3, 2)", P.shape)
    if not np.isfinite(P).all():
        raise InvalidInputError(f"{name} contains NaN or inf")
    try:
        return P[ConvexHull(P).vertices]
    except Exception:
        raise InvalidInputError(f"{name} has no 2-D interior (collinear or repeated points)") from None


def _faces(P):
    """(points (k, 2), outward unit normals (k, 2)) of a counter-clockwise polygon."""
    E = np.roll(P, -1, 0) - P
    N = np.stack([E[:, 1], -E[:, 0]], 1)
    return P, N / np.linalg.norm(N, axis=1, keepdims=True)


@dataclass(frozen=True, eq=False)
class CompliantWorld:
    """A planar compliant-motion problem (module docstring): ``obstacles`` list of (k, 2)
    counter-clockwise polygons, ``goal`` (g, 2) convex polygon, ``bounds`` (xmin, ymin, xmax,
    ymax), cone half-angle ``uncertainty`` α, ``friction`` μ and grid ``cell`` side; the grid has
    ``shape`` (ny, nx). Lozano-Pérez, Mason and Taylor 1984; LaValle 12.5."""

    obstacles: list
    goal: np.ndarray
    bounds: np.ndarray
    uncertainty: float
    friction: float
    cell: float
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def shape(self) -> tuple:
        x0, y0, x1, y1 = self.bounds
        return (int(np.ceil((y1 - y0) / self.cell - 1e-9)), int(np.ceil((x1 - x0) / self.cell - 1e-9)))

    def _walls(self):
        if "walls" not in self._cache:
            x0, y0, x1, y1 = self.bounds
            w = max(x1 - x0, y1 - y0)
            boxes = [(x0 - w, y0 - w, x0, y1 + w), (x1, y0 - w, x1 + w, y1 + w),
                     (x0 - w, y0 - w, x1 + w, y0), (x0 - w, y1, x1 + w, y1 + w)]
            polys = [np.array([[a, b], [c, b], [c, d], [a, d]], float) for a, b, c, d in boxes]
            self._cache["walls"] = [_faces(P) + (P.min(0), P.max(0))
                                    for P in list(self.obstacles) + polys]
        return self._cache["walls"]

    def free(self, x) -> np.ndarray:
        """Whether points ``x`` (N, 2) are in free space (inside the bounds, in no obstacle's
        interior); (N,) bools. LaValle 12.5."""
        X = np.atleast_2d(to_float(x, "x"))
        ok = np.ones(len(X), dtype=bool)
        for A, N, lo, hi in self._walls():
            near = np.flatnonzero(((X > lo) & (X < hi)).all(1))
            if len(near):
                inside = (np.einsum("nkj,kj->nk", X[near, None, :] - A[None], N) < -_TOL).all(1)
                ok[near[inside]] = False
        return ok

    def in_goal(self, x) -> np.ndarray:
        """Whether points ``x`` (N, 2) lie in the goal polygon; (N,) bools. LaValle 12.5."""
        X = np.atleast_2d(to_float(x, "x"))
        A, N = _faces(self.goal)
        return (np.einsum("nkj,kj->nk", X[:, None, :] - A[None], N) <= _TOL).all(1)

    def cell_of(self, x) -> np.ndarray:
        """Flat cell indices (N,) of points ``x`` (N, 2) (row-major over ``shape``). LaValle 12.5."""
        X = np.atleast_2d(to_float(x, "x"))
        ny, nx = self.shape
        i = np.clip(((X[:, 0] - self.bounds[0]) / self.cell).astype(np.int64), 0, nx - 1)
        j = np.clip(((X[:, 1] - self.bounds[1]) / self.cell).astype(np.int64), 0, ny - 1)
        return j * nx + i


def compliant_world(obstacles, goal, *, bounds, uncertainty=0.15, friction=0.25,
                    cell=0.1) -> CompliantWorld:
    """A :class:`CompliantWorld`: convex ``obstacles`` (list of (k, 2)), a convex ``goal``
    polygon (g, 2) in free space, ``bounds`` (4,) (xmin, ymin, xmax, ymax), the half-angle
    ``uncertainty`` α ∈ [0, π/2) of the velocity cone, Coulomb ``friction`` μ ≥ 0 and the grid
    ``cell`` side (at most 200 000 cells). Lozano-Pérez, Mason and Taylor 1984; LaValle 12.5."""
    b = to_float(bounds, "bounds")
    if b.shape != (4,):
        raise ShapeError("bounds", "(4,) (xmin, ymin, xmax, ymax)", b.shape)
    if not np.isfinite(b).all() or not (b[2] > b[0] and b[3] > b[1]):
        raise InvalidInputError("bounds must be finite with xmax > xmin and ymax > ymin")
    if isinstance(obstacles, (str, bytes, dict)) or not hasattr(obstacles, "__iter__"):
        raise InvalidInputError("obstacles must be a list of convex polygons (k, 2)")
    obs = [_convex_ccw(P, f"obstacles[{k}]") for k, P in enumerate(obstacles)]
    g = _convex_ccw(goal, "goal")
    a = _real(uncertainty, "uncertainty")
    if not 0 <= a < np.pi / 2:
        raise InvalidInputError(f"uncertainty must be an angle in [0, π/2), got {a:g}")
    mu = _real(friction, "friction")
    if not 0 <= mu <= 1e6:
        raise InvalidInputError(f"friction must be ≥ 0, got {mu:g}")
    h = _real(cell, "cell")
    if not h > 0:
        raise InvalidInputError(f"cell must be positive, got {h:g}")
    n = np.ceil((b[2] - b[0]) / h) * np.ceil((b[3] - b[1]) / h)
    if n > 200_000:
        raise InvalidInputError(f"cell gives {n:.0f} cells; at most 200000 (use a larger cell)")
    w = CompliantWorld(obs, g, b, a, mu, h)
    if not _goal_cells(w).any():
        raise InvalidInputError("goal contains no whole free cell of the grid; use a smaller cell "
                                "or a larger goal")
    return w


def _substep(world, X, D, delta):
    """One substep of length ``delta`` with directions D (N, 2) from free points X (N, 2)."""
    Y = X + delta * D
    touched, owner = [], []
    walls = world._walls()
    for j, (A, N, lo, hi) in enumerate(walls):
        near = np.flatnonzero(((Y > lo) & (Y < hi)).all(1))
        if not len(near):
            continue
        sY = np.einsum("nkj,kj->nk", Y[near, None, :] - A[None], N)
        hit = (sY < -_TOL).all(1)
        if not hit.any():
            continue
        h = near[hit]
        a = np.einsum("nkj,kj->nk", X[h, None, :] - A[None], N)
        b = sY[hit]
        front = (a >= -_TOL) & (b < a)
        t = np.where(front, np.clip(a, 0, None) / np.where(front, a - b, 1.0), -np.inf)
        e = t.argmax(1)
        te = np.clip(t[np.arange(len(h)), e], 0.0, 1.0)
        n = N[e]
        C = X[h] + (te * delta)[:, None] * D[h]
        C -= np.minimum(np.einsum("ij,ij->i", C - A[e], n), 0.0)[:, None] * n   # onto the edge
        dn = np.einsum("ij,ij->i", D[h], n)
        dt = D[h] - dn[:, None] * n
        nt = np.linalg.norm(dt, axis=1)
        slide = nt > world.friction * np.abs(dn) + 1e-12
        v = np.where(slide[:, None], dt - (world.friction * np.abs(dn) / np.where(
            nt > 0, nt, 1.0))[:, None] * dt, 0.0)
        Y[h] = C + ((1 - te) * delta)[:, None] * v
        touched.append(h)
        owner.append(np.full(len(h), j))
    if touched:                           # a second contact (a concave corner): stop short
        t = np.concatenate(touched)
        own = np.concatenate(owner)
        stuck = np.zeros(len(t), dtype=bool)
        for j, (A, N, lo, hi) in enumerate(walls):   # in (or on) any other polygon
            s = np.einsum("nkj,kj->nk", Y[t, None, :] - A[None], N)
            stuck |= (own != j) & (s < 1e-12).all(1)
        Y[t[stuck]] = X[t[stuck]]
    return Y


def _patterns(world, theta, T):
    """(P, T) actual direction angles of the patterns that span the cone (module docstring)."""
    a = world.uncertainty
    t = np.arange(T)
    rows = [np.full(T, theta + a * f) for f in (-1, -0.5, 0, 0.5, 1)]
    rows += [np.where(t < T // 3, theta - a, theta + a), np.where(t < T // 3, theta + a, theta - a)]
    rows += [theta + a * np.where((t // 6) % 2 == 0, 1, -1), theta - a * np.where((t // 6) % 2 == 0, 1, -1)]
    return np.array(rows)


def _samples(world):
    """(cell index (M,), points (M, 2)): 3 × 3 points per cell at the fractions −0.1, 0.5, 1.1
    of its side — the outer ones a tenth of a cell beyond it, a margin for the points between
    samples — each moved to 0.02 / 0.98 when not free, dropped when that is not free either."""
    if "samples" not in world._cache:
        ny, nx = world.shape
        J, I = np.divmod(np.arange(ny * nx), nx)
        c = np.repeat(np.arange(ny * nx), 9)
        pts = []
        for f in (np.array([-0.1, 0.5, 1.1]), np.array([0.02, 0.5, 0.98])):
            ox, oy = np.meshgrid(f, f)
            X = world.bounds[0] + world.cell * (I[:, None] + ox.ravel()[None])
            Y = world.bounds[1] + world.cell * (J[:, None] + oy.ravel()[None])
            P = np.stack([X.ravel(), Y.ravel()], 1)
            pts.append(np.clip(P, world.bounds[:2] + 1e-9, world.bounds[2:] - 1e-9))
        ok = world.free(pts[0])
        P = np.where(ok[:, None], pts[0], pts[1])
        ok |= world.free(pts[1])
        world._cache["samples"] = (c[ok], P[ok])
    return world._cache["samples"]


def _goal_cells(world):
    ny, nx = world.shape
    J, I = np.divmod(np.arange(ny * nx), nx)
    inside = np.ones(ny * nx, dtype=bool)
    for dx in (0, 1):
        for dy in (0, 1):
            C = np.stack([world.bounds[0] + world.cell * (I + dx), world.bounds[1] + world.cell * (J + dy)], 1)
            inside &= world.in_goal(C)
    cells, _ = _samples(world)
    has = np.zeros(ny * nx, dtype=bool)
    has[cells] = True
    return inside & has


def _traces(world, theta):
    """(cell of each motion's start (M,), cells visited (M, T + 1), −1 once it has failed) for
    command θ; cached per world."""
    key = ("traces", float(theta))
    if key not in world._cache:
        ny, nx = world.shape
        cells, P = _samples(world)
        x0, y0, x1, y1 = world.bounds
        delta = 0.5 * world.cell
        T = int(np.ceil(2 * ((x1 - x0) + (y1 - y0)) / delta))  # the perimeter
        pats = _patterns(world, float(theta), T)
        M = len(P) * len(pats)
        X = np.repeat(P, len(pats), 0)
        A = np.tile(pats, (len(P), 1))
        has = np.zeros(ny * nx, dtype=bool)
        has[cells] = True
        gc = _goal_cells(world)
        out = np.full((M, T + 1), -1, dtype=np.int32)
        out[:, 0] = world.cell_of(X)
        alive = np.ones(M, dtype=bool)
        for k in range(T):
            act = np.flatnonzero(alive)
            if not len(act):
                break
            D = np.stack([np.cos(A[act, k]), np.sin(A[act, k])], 1)
            Y = _substep(world, X[act], D, delta)
            moved = np.hypot(*(Y - X[act]).T) > 1e-6 * delta
            c = world.cell_of(Y)
            ok = moved & has[c]
            X[act] = Y
            out[act[ok], k + 1] = c[ok]
            alive[act[~ok]] = False
            g = ok & gc[c]                       # a goal cell ends a motion: it stays there
            out[act[g], k + 1:] = c[g][:, None]
            alive[act[g]] = False
        world._cache[key] = (np.repeat(cells, len(pats)), out, has)
    return world._cache[key]


def _bp(world, B, th):
    """Strong backprojection of the cell mask B (flat) under θ (flat mask)."""
    src, C, has = _traces(world, th)
    hit = np.where(C >= 0, B[np.maximum(C, 0)], False)
    dead = C < 0
    first_hit = np.where(hit.any(1), hit.argmax(1), np.iinfo(np.int32).max)
    first_dead = np.where(dead.any(1), dead.argmax(1), np.iinfo(np.int32).max)
    ok = first_hit < first_dead
    bad = np.bincount(src, weights=~ok, minlength=len(B))
    return B | (has & (bad == 0))


def _check_world(world):
    if not isinstance(world, CompliantWorld):
        raise InvalidInputError(f"world must be a CompliantWorld (compliant_world), got {type(world).__name__}")


def _command(c, name="command"):
    v = _real(c, name)
    if abs(v) > 1e6:
        raise InvalidInputError(f"{name} must be an angle in radians, got {v:g}")
    return v


def backprojection(world, target, command) -> np.ndarray:
    """Strong backprojection (module docstring) of ``target`` — a (ny, nx) bool cell mask, or
    None for the goal polygon's cells — under the commanded direction ``command`` (radians):
    the (ny, nx) mask of cells from which holding the command surely reaches the target (the
    target included). LaValle 12.5.1; Lozano-Pérez, Mason and Taylor 1984."""
    _check_world(world)
    th = _command(command)
    ny, nx = world.shape
    if target is None:
        B = _goal_cells(world)
    else:
        B = np.asarray(target)
        if B.shape != (ny, nx):
            raise ShapeError("target", f"({ny}, {nx}) cell mask", B.shape)
        if B.dtype != bool:
            raise InvalidInputError("target must be a bool cell mask")
        B = B.ravel().copy()
    return _bp(world, B, th).reshape(ny, nx)


class BackchainStatus(Status):
    SUCCESS = "success", "the start lies in a pre-image of the chain"
    START_INVALID = "start_invalid", "the start is not in free space"
    NOT_REACHED = "not_reached", "the pre-images stopped growing before they reached the start"
    MAX_STAGES = "max_stages", "max_stages pre-images did not reach the start"


@dataclass(frozen=True, eq=False, repr=False)
class BackchainResult(Result):
    """A backchained plan: ``preimages`` (K + 1, ny, nx) bool, P_0 = goal cells ⊂ P_1 ⊂ …;
    ``stage_commands`` (K, C) bool: command c is used at stage k; ``commands`` (C,) the
    directions; ``regions`` (K, C, ny, nx) BP(P_{k−1}, θ_c); ``sequence``: the commands from the
    start's cell, stage by stage (one of the possible sequences); ``world``.
    LaValle 12.5; Lozano-Pérez, Mason and Taylor 1984."""

    world: CompliantWorld
    commands: np.ndarray
    preimages: np.ndarray
    regions: np.ndarray
    sequence: np.ndarray
    status: BackchainStatus
    _repr_fields = ("preimages", "sequence")


def backchain(world, start, commands, *, max_stages=10) -> BackchainResult:
    """Pre-image backchaining (module docstring) from the goal to ``start`` (2,) over the
    commanded directions ``commands`` (C,) (radians): pre-images P_k (K + 1, ny, nx) until the
    start's cell is in one, at most ``max_stages``. Does not batch: one start per call.
    Lozano-Pérez, Mason and Taylor 1984; LaValle 12.5."""
    _check_world(world)
    s = to_float(start, "start")
    if s.shape != (2,):
        raise ShapeError("start", "(2,)", s.shape)
    if not np.isfinite(s).all():
        raise InvalidInputError("start contains NaN or inf")
    C = to_float(commands, "commands")
    if C.ndim != 1 or len(C) < 1 or len(C) > 64:
        raise ShapeError("commands", "(C,) with 1 ≤ C ≤ 64", C.shape)
    for c in C:
        _command(c, "commands")
    if isinstance(max_stages, bool) or not isinstance(max_stages, (int, np.integer)) or not (
            1 <= max_stages <= 1000):
        raise InvalidInputError(f"max_stages must be an int in [1, 1000], got {max_stages!r}")
    ny, nx = world.shape
    P = [_goal_cells(world)]
    regions = []
    x0, y0, x1, y1 = world.bounds
    ok = x0 <= s[0] <= x1 and y0 <= s[1] <= y1 and bool(world.free(s)[0])
    sc = int(world.cell_of(s)[0])
    status = BackchainStatus.START_INVALID if not ok else BackchainStatus.MAX_STAGES
    while ok and not P[-1][sc] and len(regions) < max_stages:
        R = np.array([_bp(world, P[-1], c) for c in C])
        nxt = P[-1] | R.any(0)
        if (nxt == P[-1]).all():
            status = BackchainStatus.NOT_REACHED
            break
        regions.append(R)
        P.append(nxt)
    if ok and P[-1][sc]:
        status = BackchainStatus.SUCCESS
    seq = []
    if status.success:
        for k in range(len(regions), 0, -1):
            if P[k - 1][sc]:
                break
            seq.append(float(C[int(np.argmax(regions[k - 1][:, sc]))]))
    R = np.array(regions).reshape(len(regions), len(C), ny, nx)
    return BackchainResult(world, C, np.array(P).reshape(-1, ny, nx), R, np.array(seq), status)


def compliant_motion(world, x, directions, *, length=None) -> np.ndarray:
    """Endpoints (N, 2) of compliant motions from free points ``x`` (N, 2) along the actual
    directions ``directions`` (N,) (radians, held constant) over ``length`` (default one move,
    half a cell), stopping in the goal polygon. Lozano-Pérez, Mason and Taylor 1984 (the
    generalized damper)."""
    _check_world(world)
    X = to_float(x, "x")
    if X.ndim != 2 or X.shape[1] != 2:
        raise ShapeError("x", "(N, 2)", X.shape)
    A = to_float(directions, "directions")
    if A.shape != (len(X),):
        raise ShapeError("directions", f"({len(X)},)", A.shape)
    if not (np.isfinite(X).all() and np.isfinite(A).all()):
        raise InvalidInputError("x and directions must be finite")
    if not world.free(X).all():
        raise InvalidInputError("x: every start must be in free space")
    L = 0.5 * world.cell if length is None else _real(length, "length")
    if not 0 < L <= 1e4 * world.cell:
        raise InvalidInputError(f"length must be in (0, {1e4 * world.cell:g}], got {L:g}")
    D = np.stack([np.cos(A), np.sin(A)], 1)
    n = int(np.ceil(L / (0.5 * world.cell)))
    X = X.copy()
    done = world.in_goal(X)
    for _ in range(n):
        act = np.flatnonzero(~done)
        X[act] = _substep(world, X[act], D[act], L / n)
        done[act] = world.in_goal(X[act])
    return X


class BackchainRunStatus(Status):
    SUCCESS = "success", "every run reached the goal"
    FAILED = "failed", "some runs did not reach the goal (started outside the pre-images, or out of steps)"


@dataclass(frozen=True, eq=False, repr=False)
class BackchainRunResult(Result):
    """Monte-Carlo runs of a plan: ``reached`` (N,) bools, ``steps`` (N,) substeps used,
    ``final`` (N, 2) end points, ``paths`` (min(N, 64), S + 1, 2) the first runs' positions
    after each substep. LaValle 12.5."""

    reached: np.ndarray
    steps: np.ndarray
    final: np.ndarray
    paths: np.ndarray
    status: BackchainRunStatus
    _repr_fields = ("reached",)


def execute_backchain(plan, starts, *, seed=None, max_steps=None) -> BackchainRunResult:
    """Run a :class:`BackchainResult` from ``starts`` (N, 2) in the continuous model, in
    substeps of half a cell: each stage holds the command whose backprojection holds the cell
    where the stage began until the robot enters the previous pre-image. The actual direction
    is drawn in the cone for every run (seeded by ``seed``): a third of the runs hold one
    random direction, a third switch between the cone's edges at random times, a third redraw
    a uniform direction at random times. A run fails when it leaves the pre-images or after
    ``max_steps`` substeps (default: the plan's stages × twice the bounds' perimeter).
    Returns an :class:`BackchainRunResult`. Lozano-Pérez, Mason and Taylor 1984; LaValle 12.5."""
    if not isinstance(plan, BackchainResult) or not plan.success:
        raise InvalidInputError("plan must be a successful BackchainResult (backchain)")
    w = plan.world
    X = to_float(starts, "starts")
    if X.ndim != 2 or X.shape[1] != 2 or len(X) < 1:
        raise ShapeError("starts", "(N ≥ 1, 2)", X.shape)
    if not np.isfinite(X).all():
        raise InvalidInputError("starts contains NaN or inf")
    if not w.free(X).all():
        raise InvalidInputError("starts: every start must be in free space")
    delta = 0.5 * w.cell
    x0, y0, x1, y1 = w.bounds
    if max_steps is None:
        max_steps = max(1, len(plan.regions)) * int(np.ceil(4 * ((x1 - x0) + (y1 - y0)) / delta))
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or not (
            1 <= max_steps <= 10_000_000):
        raise InvalidInputError(f"max_steps must be a positive int, got {max_steps!r}")
    gen = _rng(seed)
    P = plan.preimages.reshape(len(plan.preimages), -1)
    R = plan.regions.reshape(len(plan.regions), len(plan.commands), -1)
    N, a = len(X), w.uncertainty
    X = X.copy()
    kind = np.arange(N) % 3
    u = gen.uniform(-a, a, N)
    u[kind == 1] = a * np.sign(u[kind == 1] + 1e-300)
    stage = np.full(N, np.iinfo(np.int64).max)
    cmd = np.zeros(N)
    done = np.zeros(N, dtype=bool)
    failed = np.zeros(N, dtype=bool)
    steps = np.zeros(N, dtype=np.int64)
    keep = min(N, 64)
    paths = [X[:keep].copy()]
    for it in range(int(max_steps)):
        c = w.cell_of(X)
        lv = _level(P, c)
        done |= ~failed & (w.in_goal(X) | (lv == 0))
        if it == 0:                                    # starts outside the pre-images fail
            failed |= ~done & (lv < 0)
        act = np.flatnonzero(~done & ~failed)
        if not len(act):
            break
        new = act[(lv[act] >= 0) & (lv[act] < stage[act])]
        stage[new] = lv[new]
        cmd[new] = plan.commands[R[stage[new] - 1, :, c[new]].argmax(1)]
        sw = gen.random(len(act)) < 0.1
        flip = act[sw & (kind[act] == 1)]
        u[flip] = -u[flip]
        redraw = act[sw & (kind[act] == 2)]
        u[redraw] = gen.uniform(-a, a, len(redraw))
        t = cmd[act] + u[act]
        X[act] = _substep(w, X[act], np.stack([np.cos(t), np.sin(t)], 1), delta)
        steps[act] += 1
        paths.append(X[:keep].copy())
    st = BackchainRunStatus.SUCCESS if done.all() else BackchainRunStatus.FAILED
    return BackchainRunResult(done, steps, X, np.stack(paths, 1), st)


def _level(P, c):
    """(N,) smallest k with cell c in P_k (−1 when none)."""
    inside = P[:, c]
    return np.where(inside.any(0), inside.argmax(0), -1)
