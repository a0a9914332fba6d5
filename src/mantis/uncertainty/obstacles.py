"""Obstacles grown by position uncertainty (LaValle, *Planning Algorithms*, 12.1 and 12.5:
motion planning with uncertain position; the grown C-obstacle of a robot whose position is
known only to lie in an uncertainty set).

A robot whose estimated position has the covariance Σ lies, with probability ``level``, in the
ellipse (ellipsoid) E = {e : eᵀ Σ⁻¹ e ≤ χ²}, χ² the ``level`` quantile of the χ² distribution
with d degrees of freedom. A planned position x is safe at that level when x + E misses the
obstacle O, i.e. when x lies outside the Minkowski sum O ⊕ E (E is symmetric). That sum is
convex for a convex O and its support function is exact and cheap:

    h_{O⊕E}(u) = h_O(u) + χ √(uᵀ Σ u)

(the support functions of a Minkowski sum add; h_E(u) = χ‖Σ^{1/2} u‖). A fixed margin (the
disc of radius χ √λ_max(Σ)) contains E and is what the grown obstacle improves on: it grows the
obstacle as much in every direction as in the worst one.

The planners need polygons (polyhedra), so the sum is replaced by the outer polytope
P = ∩_i {x : u_iᵀ x ≤ h(u_i)} of its tangent half-spaces at directions u_i (uniform angles in
2-D or a Fibonacci sphere in 3-D, plus the core's face normals, where the sum is flat). P
contains O ⊕ E by construction. Its error is the Hausdorff distance max_{x∈P} dist(x, O⊕E),
attained at a vertex v of P (distance to a convex set is convex); each vertex is bounded by its
distance to the convex hull of the touching points of its active half-spaces, which lie in the
sum: ``error`` is that guaranteed bound, and the direction set is doubled until it is ≤ ``tol``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError, ShapeError
from .._validate import to_float

__all__ = ["GrownObstacle", "grow_obstacle", "uncertain_obstacles", "chi2_scale"]

_MAX_DIRECTIONS = {2: 1024, 3: 1024}


def chi2_scale(level, dim) -> float:
    """χ = √(χ²_d quantile at ``level``): the scale of the confidence ellipse (ellipsoid)
    {e : eᵀ Σ⁻¹ e ≤ χ²} that holds a Gaussian error of dimension ``dim`` (2 or 3) with
    probability ``level`` in (0, 1). Shape: a scalar. LaValle 12.1 (uncertainty sets)."""
    from scipy.special import gammaincinv
    p = _real(level, "level")
    if not 0.0 < p < 1.0:
        raise InvalidInputError(f"level must lie strictly between 0 and 1, got {p:g}")
    if isinstance(dim, bool) or dim not in (2, 3):
        raise InvalidInputError(f"dim must be 2 or 3, got {dim!r}")
    return float(np.sqrt(2.0 * gammaincinv(dim / 2.0, p)))


def _real(x, name):
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"{name} must be a real number, got {type(x).__name__}")
    v = float(x)
    if not np.isfinite(v):
        raise InvalidInputError(f"{name} must be finite, got {v}")
    return v


def _covariance(cov):
    S = to_float(cov, "cov")
    if S.shape not in ((2, 2), (3, 3)):
        raise ShapeError("cov", "(2, 2) or (3, 3)", S.shape)
    if not np.isfinite(S).all():
        raise InvalidInputError("cov contains NaN or inf")
    big = float(np.abs(S).max())
    if big > 1e150:
        raise InvalidInputError(f"cov is too large to compute with (largest entry {big:g})")
    if np.abs(S - S.T).max() > 1e-9 * max(big, 1e-300):
        raise InvalidInputError("cov must be symmetric (a covariance matrix)")
    S = 0.5 * (S + S.T)
    lam = np.linalg.eigvalsh(S)
    if not lam[0] > 1e-12 * lam[-1] or lam[-1] <= 0:
        raise InvalidInputError(f"cov must be positive definite; its smallest eigenvalue is {lam[0]:g}")
    return S


@dataclass(frozen=True, eq=False)
class GrownObstacle:
    """A convex obstacle grown by an uncertainty ellipse (ellipsoid): O ⊕ E (module docstring).

    core : (k, d) vertices of the obstacle's core polytope, ``radius`` its rounding (a sphere is
        one vertex and a radius); ``cov`` (d, d) the covariance, ``chi`` the scale (E =
        {e : eᵀ Σ⁻¹ e ≤ χ²}); ``A`` (m, d), ``b`` (m,) the outer polytope {x : A x ≤ b};
        ``vertices`` (V, d) its corners (counter-clockwise in 2-D); ``error`` a guaranteed bound
        on the Hausdorff distance between the polytope and the exact sum (tight in 2-D; in
        3-D conservative, measured ≈ 10 × the true distance); ``z_range`` the height of a
        planar (2-D) grown Shape.
    LaValle 12.1 (uncertainty sets), 12.5 (planning with them).
    """

    core: np.ndarray
    radius: float
    cov: np.ndarray
    chi: float
    A: np.ndarray
    b: np.ndarray
    vertices: np.ndarray
    error: float
    z_range: tuple | None = None

    @property
    def dim(self) -> int:
        return self.core.shape[1]

    def support(self, u) -> np.ndarray:
        """Exact support function h(u) = h_O(u) + χ √(uᵀΣu) for directions ``u`` (d,) or
        (N, d) (any length); returns a scalar or (N,). LaValle 12.1."""
        U = _directions(u, self.dim)
        h = _support(self.core, self.radius, self.cov, self.chi, U)
        return h if np.ndim(u) == 2 else h[0]

    def contains(self, x, *, tol=1e-9) -> np.ndarray:
        """Whether points ``x`` (d,) or (N, d) lie in the outer polytope (within ``tol``);
        a bool or (N,) bools. LaValle 12.1."""
        X = to_float(x, "x")
        if X.ndim not in (1, 2) or X.shape[-1] != self.dim:
            raise ShapeError("x", f"({self.dim},) or (N, {self.dim})", X.shape)
        if not np.isfinite(X).all():
            raise InvalidInputError("x contains NaN or inf")
        inside = (np.atleast_2d(X) @ self.A.T <= self.b + float(tol)).all(1)
        return inside if X.ndim == 2 else bool(inside[0])

    def polygon(self) -> np.ndarray:
        """(V, 2) counter-clockwise corners of the outer polygon (2-D obstacles), the form
        ``visibility_plan``/``cell_decomposition_plan`` take. LaValle 12.5."""
        if self.dim != 2:
            raise InvalidInputError("polygon() is for 2-D obstacles; use shape() in 3-D")
        return self.vertices.copy()

    def shape(self):
        """The outer polytope as a planning :class:`~mantis.planning.Shape` (``convex``) for
        ``CollisionWorld``; a 2-D obstacle becomes a prism over ``z_range`` (default a height
        of 1 about z = 0). LaValle 12.5."""
        from ..planning.geometry import convex
        V = self.vertices
        if self.dim == 2:
            z0, z1 = self.z_range or (-0.5, 0.5)
            V = np.vstack([np.c_[V, np.full(len(V), z0)], np.c_[V, np.full(len(V), z1)]])
        return convex(V)


def _directions(u, d):
    U = to_float(u, "u")
    if U.ndim not in (1, 2) or U.shape[-1] != d:
        raise ShapeError("u", f"({d},) or (N, {d})", U.shape)
    if not np.isfinite(U).all():
        raise InvalidInputError("u contains NaN or inf")
    return np.atleast_2d(U)


def _support(core, r, S, chi, U):
    n = np.linalg.norm(U, axis=1)
    return (U @ core.T).max(1) + r * n + chi * np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", U, S, U), 0.0))


def _touch(core, r, S, chi, U, scale):
    """For each unit direction u, the points of O ⊕ E on its tangent plane that bound the error:
    every core vertex of the supporting face (ties of the max) moved by r u and E's support
    point. Returns (points (M, d), owner (M,) index of the direction)."""
    dots = U @ core.T
    tie = dots >= dots.max(1, keepdims=True) - 1e-12 * scale
    su = U @ S
    q = np.sqrt(np.maximum(np.einsum("ij,ij->i", su, U), 0.0))
    e = np.where(q[:, None] > 0, chi * su / np.where(q > 0, q, 1.0)[:, None], 0.0)
    i, j = np.nonzero(tie)
    return core[j] + r * U[i] + e[i], i


def _sphere_dirs(n):
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    t = np.pi * (1 + 5 ** 0.5) * k
    s = np.sqrt(1 - z * z)
    return np.stack([s * np.cos(t), s * np.sin(t), z], 1)


def _circle_dirs(n):
    a = 2 * np.pi * np.arange(n) / n
    return np.stack([np.cos(a), np.sin(a)], 1)


def _dist_hull(v, P):
    """dist(v, conv P) (an upper bound, exact up to the solver: it is the distance to a point
    of the hull) by non-negative least squares with a heavily weighted Σλ = 1 row."""
    from scipy.optimize import nnls
    M = 1e3 * max(1.0, float(np.abs(P).max()))
    lam = nnls(np.vstack([P.T, np.full(len(P), M)]), np.r_[v, M])[0]
    s = lam.sum()
    x = lam @ P / s if s > 0 else P[0]
    return float(np.linalg.norm(v - x))


def _hausdorff_bound(V, active, touch, U, core, r, S, chi):
    """max over vertices v of an upper bound on dist(v, O ⊕ E): the distance to the hull of
    the points c_j + r u_a + e(u_a) (core vertices c_j, active directions u_a, e(u) the point
    of E supporting u), a polytope inside the sum. With more than 64 core vertices only those
    of the touching faces are used."""
    T, owner = touch
    start = np.searchsorted(owner, np.arange(len(U) + 1))
    W = _touch(np.zeros((1, core.shape[1])), r, S, chi, U, 1.0)[0]   # r u + e(u), (m, d)
    worst = 0.0
    for v, act in zip(V, active):
        act = list(act)
        if len(core) <= 64:
            P = (core[:, None, :] + W[act][None]).reshape(-1, core.shape[1])
        else:
            P = np.vstack([T[start[i]:start[i + 1]] for i in act])
        worst = max(worst, _dist_hull(v, P))
    return worst


def _rings(edges, m):
    """m directions on each great circle ⊥ an edge direction (the normal cones of the core's
    edges lie on them: the sum is a swept ellipse there)."""
    out = []
    for e in edges[:32]:
        e = e / np.linalg.norm(e)
        a = np.cross(e, [1.0, 0, 0] if abs(e[0]) < 0.9 else [0, 1.0, 0])
        a /= np.linalg.norm(a)
        c = np.cross(e, a)
        t = 2 * np.pi * np.arange(m) / m
        out.append(np.outer(np.cos(t), a) + np.outer(np.sin(t), c))
    return np.vstack(out) if out else np.zeros((0, 3))


def _outer(core, r, S, chi, normals, edges, tol):
    from scipy.spatial import ConvexHull, HalfspaceIntersection
    d = core.shape[1]
    centre = 0.5 * (core.min(0) + core.max(0))
    scale = float(np.abs(core).max() + r + chi * np.sqrt(np.abs(S).max()) + 1.0)
    n = 32 if d == 2 else 64
    while True:
        U = _circle_dirs(n) if d == 2 else _sphere_dirs(n)
        if len(normals):
            U = np.vstack([U, normals, -normals])
        if d == 3 and len(edges):
            U = np.vstack([U, _rings(edges, int(2 * np.sqrt(n)))])
        U /= np.linalg.norm(U, axis=1, keepdims=True)
        h = _support(core, r, S, chi, U)
        b = h + 1e-12 * scale                  # round outward: the polytope must contain the sum
        try:
            hs = HalfspaceIntersection(np.c_[U, -b], centre)
        except Exception as e:   # Qhull: a degenerate or overflowing input
            raise InvalidInputError(f"the grown obstacle has no finite polytope ({type(e).__name__});"
                                    " check the obstacle and cov") from None
        V = hs.intersections
        err = _hausdorff_bound(V, hs.dual_facets, _touch(core, r, S, chi, U, scale), U, core, r, S,
                               chi)
        if err <= tol or n >= _MAX_DIRECTIONS[d]:
            break
        n *= 2
    hull = ConvexHull(V)
    return U, b, V[hull.vertices], err


def _core_of(obstacle, index):
    """(core vertices (k, d), radius, face normals (f, d), edge directions, kind) of a polygon
    or a Shape."""
    from ..planning.geometry import Shape
    name = f"obstacles[{index}]" if index is not None else "obstacle"
    if isinstance(obstacle, Shape):
        if obstacle.kind == "mesh":
            raise InvalidInputError(f"{name} is a mesh; grow its convex pieces (planning.convex)")
        if np.abs(obstacle.vertices).max() + obstacle.radius > 1e100:
            raise InvalidInputError(f"{name} is too large to compute with (|x| > 1e100)")
        return (obstacle.vertices, float(obstacle.radius), obstacle.normals, obstacle.edges,
                "shape")
    P = to_float(obstacle, name)
    if P.ndim != 2 or P.shape[1] != 2 or P.shape[0] < 3:
        raise ShapeError(name, "(k ≥ 3, 2) polygon vertices, or a planning Shape", P.shape)
    if not np.isfinite(P).all():
        raise InvalidInputError(f"{name} contains NaN or inf")
    if np.abs(P).max() > 1e100:
        raise InvalidInputError(f"{name} is too large to compute with (|x| > 1e100)")
    from scipy.spatial import ConvexHull
    try:
        hull = ConvexHull(P)
    except Exception:
        raise InvalidInputError(f"{name} has no 2-D interior (collinear or repeated points)") from None
    P = P[hull.vertices]
    E = np.roll(P, -1, 0) - P
    N = np.stack([E[:, 1], -E[:, 0]], 1)
    return P, 0.0, N / np.linalg.norm(N, axis=1, keepdims=True), np.zeros((0, 2)), "polygon"


def _footprint(core, r):
    """A Shape's core seen from above: (xy points, outward edge normals) for a planar error."""
    from scipy.spatial import ConvexHull
    xy = np.unique(np.round(core[:, :2], 12), axis=0)
    try:
        xy = xy[ConvexHull(xy).vertices]
    except Exception:                                  # a point or a vertical segment
        return xy, np.zeros((0, 2))
    E = np.roll(xy, -1, 0) - xy
    N = np.stack([E[:, 1], -E[:, 0]], 1)
    return xy, N / np.linalg.norm(N, axis=1, keepdims=True)


def _grow(obstacle, S, chi, tol, index=None):
    core, r, normals, edges, kind = _core_of(obstacle, index)
    if kind == "polygon" and S.shape != (2, 2):
        raise ShapeError("cov", "(2, 2) for polygon obstacles", S.shape)
    z = None
    if core.shape[1] == 3 and S.shape == (2, 2):   # a planar error about a 3-D shape: grow the
        z = (float(core[:, 2].min() - r), float(core[:, 2].max() + r))   # footprint, extrude
        core, normals = _footprint(core, r)
    semi = chi * np.sqrt(np.linalg.eigvalsh(S)[-1])
    t = (0.01 if core.shape[1] == 2 else 0.05) * semi if tol is None else tol
    U, b, V, err = _outer(core, r, S, chi, normals, edges, t)
    return GrownObstacle(core, r, S, chi, U, b, V, err, z)


def _options(cov, level, scale, tol):
    S = _covariance(cov)
    if scale is None:
        chi = chi2_scale(level, S.shape[0])
    else:
        chi = _real(scale, "scale")
        if chi <= 0:
            raise InvalidInputError(f"scale must be positive, got {chi:g}")
    if tol is not None:
        tol = _real(tol, "tol")
        if tol <= 0:
            raise InvalidInputError(f"tol must be positive, got {tol:g}")
    return S, chi, tol


def grow_obstacle(obstacle, cov, *, level=0.95, scale=None, tol=None) -> GrownObstacle:
    """The obstacle grown by the ``level`` confidence ellipse of the position covariance:
    O ⊕ {e : eᵀ Σ⁻¹ e ≤ χ²} (module docstring), exact support function and an outer polytope.

    Parameters
    ----------
    obstacle : (k, 2) convex polygon vertices, or a planning Shape (box, sphere, capsule,
        convex) for a (3, 3) — or planar (2, 2) — covariance.
    cov : (2, 2) or (3, 3) symmetric positive definite covariance Σ of the position error.
    level : probability in (0, 1) that the error lies in the ellipse (χ² quantile, d dof).
    scale : χ itself (e.g. 3 for "3 σ"), overriding ``level``.
    tol : the largest Hausdorff error of the polytope (default 1 % of the longest semi-axis).
    LaValle 12.1, 12.5.
    """
    S, chi, tol = _options(cov, level, scale, tol)
    return _grow(obstacle, S, chi, tol)


def uncertain_obstacles(obstacles, cov, *, level=0.95, scale=None, tol=None) -> list:
    """Planning obstacles grown by the position uncertainty (:func:`grow_obstacle` each):
    (k, 2) polygons in → (V, 2) counter-clockwise polygons out (``visibility_plan``,
    ``voronoi_plan``, ``cell_decomposition_plan``); planning Shapes in → convex Shapes out
    (``CollisionWorld``). Each output contains its obstacle ⊕ the ``level`` ellipse.
    LaValle 12.5 (planning with position uncertainty).
    """
    from ..planning.geometry import Shape
    if isinstance(obstacles, (str, bytes, dict)) or not hasattr(obstacles, "__len__"):
        raise InvalidInputError("obstacles must be a list of polygons (k, 2) or planning Shapes")
    S, chi, tol = _options(cov, level, scale, tol)
    out = []
    for i, o in enumerate(obstacles):
        g = _grow(o, S, chi, tol, i)
        out.append(g.shape() if isinstance(o, Shape) else g.polygon())
    return out
