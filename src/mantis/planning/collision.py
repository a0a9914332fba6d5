"""Collision checking for robots among primitive obstacles (MR 10.2.2, 10.4.1).

:class:`CollisionWorld` holds a robot's collision model (rounded convex shapes fixed to its
links, :mod:`mantis.planning.geometry`), world obstacles and the pairs to test. One kernel call
runs the FK of all links and the primitive tests of a whole batch of configurations.

Robot collision model (:func:`robot_shapes`), from the URDF ``<collision>`` elements the Robot
keeps: boxes, spheres, capsules as given; cylinders as capsules (conservative); meshes — files
read by :mod:`mantis.planning.mesh_files` (STL by Mantis itself, other formats through
``trimesh`` when it is importable) — by ``meshes="hull"`` (default): their tight conservative
convex model (:mod:`mantis.planning.hulls`: the convex hull, or a convex decomposition of a
non-convex mesh with the optional ``coacd``; a piece above 256 vertices is simplified and
rounded so that it still contains the mesh, the radius bounding the error — the Panda's hulls
stay exact; cached on disk);
``meshes="capsule"``: the bounding capsule (principal axis) of the vertices, coarse and fast;
``meshes="coal"``: exact (below). A mesh that cannot be read or is empty falls back to the
link's own extent, a flat one to a 1 mm box around it, a collinear one to its bounding capsule
(each with a warning naming the links). A model without collision geometry (the built-in
library) gets, per link, capsules of radius ``link_radius`` (default 0.06 m) from the link origin
to each child joint origin (a sphere at a leaf link's origin).

Exact meshes (``meshes="coal"``, the optional extra ``coal``): link meshes become
``coal.BVHModelOBBRSS`` triangle models (a bounding-volume hierarchy of the surface, so concave
links are exact — the convex hull would again be conservative, like the capsule) and mesh
obstacles (:func:`~mantis.planning.geometry.mesh`) may be given. Pairs involving a mesh are
tested (:mod:`mantis.planning.coal_meshes`) by coal's narrow phase at the link poses of
:func:`mantis.fk_all`, after a compiled broad phase over the whole batch (bounding spheres, AABBs,
sphere-to-box bounds; a mesh vertex deep inside a box obstacle decides a collision without coal)
that leaves about one pair per configuration for coal: the answers of a ``coal.collide`` loop
over every pair, tens of µs per Panda configuration (``bench/collision_coal.py``); all other
pairs keep the compiled primitive path. A BVH is a surface: two
meshes (or a mesh and a shape) that touch or overlap report a negative distance but (in general)
no penetration depth, and a shape wholly inside a closed mesh without touching its triangles is
not found (sample motions finely enough).

Queries: booleans (``in_collision``, ``is_valid``) by GJK with early exits in the link frames
(:mod:`mantis._kernels.narrow`, no penetration depth); ``motion_valid`` proves a whole segment
free by conservative advancement (``edges="guaranteed"``, :mod:`mantis._kernels.advancement`)
or checks points ``resolution`` apart (``edges="sampled"``); ``distance`` is the signed
distance (GJK, SAT depth in penetration).

Self-collision: shapes on the same rigid body (links joined by fixed joints) and on
parent–child bodies are never tested; pairs in contact at ``robot.neutral()`` (or at the
configuration ``allowed_at``), ``allowed_pairs`` (link-name pairs) and the ``<disable_collisions>``
pairs of an SRDF (``srdf``, :mod:`mantis.planning.srdf`) are skipped too.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

from .._kernels import collision as _k
from .._kernels import narrow as _nk
from .._validate import NONFINITE, ZERO_QUAT, fail
from ..errors import InvalidInputError, ModelError, ShapeError
from ._checks import count, floats, nonnegative, positive, real
from .coal_meshes import CoalPairs
from .geometry import Shape, bounding_capsule, box, capsule, convex, mesh, sphere
from .hulls import MAX_VERTICES, hull_shapes
from .mesh_files import mesh_data

__all__ = ["CollisionWorld", "JointSubspace", "robot_shapes", "signed_distance", "shapes_collide"]


_MESH_MODES = ("hull", "capsule", "coal")


def _check_meshes(meshes):
    if meshes not in _MESH_MODES:
        raise InvalidInputError(f"meshes must be one of {_MESH_MODES}, got {meshes!r}")
    return meshes


def _link_extent(robot, i, radius):
    """Capsules from link i's origin to each child joint origin (a sphere if it has none)."""
    out = []
    for c in np.flatnonzero(robot.parent == i):
        p = robot.joint_home[c][:3, 3]
        L = float(np.linalg.norm(p))
        if L < 1e-9:
            continue
        z = p / L
        x = np.cross(z, [1.0, 0, 0] if abs(z[0]) < 0.9 else [0, 1.0, 0])
        x /= np.linalg.norm(x)
        T = np.eye(4)
        T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
        T[:3, 3] = 0.5 * p
        out.append(capsule(radius, L, T))
    return out or [sphere(radius)]


def robot_shapes(robot, *, link_radius=0.06, role="collision", meshes="hull",
                 max_vertices=MAX_VERTICES, decompose=True):
    """The collision model: a list of ``(link index, Shape in the link frame)`` (see module).
    URDF meshes: ``meshes="hull"`` their convex pieces (:func:`~mantis.planning.hulls.hull_model`
    with ``max_vertices``, ``decompose``), ``"capsule"`` their bounding capsules, ``"coal"``
    :func:`~mantis.planning.geometry.mesh` shapes. MR 10.2.2; not batched (one robot).
    """
    _check_meshes(meshes)
    max_vertices = count(max_vertices, "max_vertices", minimum=4)
    if not isinstance(decompose, (bool, np.bool_)):
        raise InvalidInputError(f"decompose must be True or False, got {decompose!r}")
    geoms = [g for g in robot.geometries if g.role == role]
    out = []
    if not geoms:
        for i in range(robot.n_links):
            out += [(i, s) for s in _link_extent(robot, i, link_radius)]
        return out
    index = {n: i for i, n in enumerate(robot.link_names)}
    fallback, stand_in = [], {}
    for g in geoms:
        i = index[g.link]
        T = np.asarray(g.origin, dtype=float)
        if g.kind == "box":
            out.append((i, box(g.size, T)))
        elif g.kind == "sphere":
            out.append((i, sphere(g.size[0], T)))
        elif g.kind in ("cylinder", "capsule"):
            out.append((i, capsule(g.size[0], g.size[1], T)))
        elif g.kind == "mesh":
            M = mesh_data(g)
            if M is None or len(M[0]) == 0 or len(M[1]) == 0:
                fallback.append(g.link)
                out += [(i, s) for s in _link_extent(robot, i, link_radius)]
            elif meshes == "coal":
                out.append((i, mesh(M[0], M[1], T)))
            elif meshes == "hull":
                shapes, why = hull_shapes(M[0], M[1], T, max_vertices=max_vertices,
                                          decompose=decompose)
                out += [(i, s) for s in shapes]
                if why:
                    stand_in.setdefault(why, []).append(g.link)
            else:
                out.append((i, bounding_capsule(M[0], T)))
    if fallback:
        warnings.warn(f"mesh collision geometry of links {sorted(set(fallback))} could not be read "
                      f"or is empty; using capsules of radius {link_radius} m along the links",
                      stacklevel=3)
    for why, links in stand_in.items():
        warnings.warn(f"mesh collision geometry of links {sorted(set(links))} is {why}; using "
                      f"{_STAND_IN[why]}", stacklevel=3)
    return out


_STAND_IN = {"flat": "a 1 mm thick box around it", "collinear": "its bounding capsule"}


def _obstacle_hulls(obstacles, meshes):
    """Mesh obstacles as convex shapes: their hull (``"capsule"``) or hull pieces (``"hull"``)."""
    if meshes == "capsule":
        return [convex(o.vertices) if o.kind == "mesh" else o for o in obstacles]
    if meshes == "coal":
        return obstacles
    out = []
    for k, o in enumerate(obstacles):
        if o.kind != "mesh":
            out.append(o)
            continue
        shapes, why = hull_shapes(o.vertices, o.faces)
        if why:
            warnings.warn(f"mesh obstacle {k} is {why}; using {_STAND_IN[why]}", stacklevel=4)
        out += shapes
    return out


def _pack(items):
    """items: [(node, Shape)] -> si, sf, V, N, E."""
    S = len(items)
    si = np.zeros((S, 8), dtype=np.int64)
    sf = np.zeros((S, 8))
    Vs, Ns, Es = [], [], []
    nv = nn = ne = 0
    for s, (node, sh) in enumerate(items):
        si[s] = [node, nv, nv + len(sh.vertices), nn, nn + len(sh.normals), ne, ne + len(sh.edges),
                 1 if sh.kind == "box" else 0]
        nv += len(sh.vertices)
        nn += len(sh.normals)
        ne += len(sh.edges)
        Vs.append(sh.vertices)
        Ns.append(sh.normals)
        Es.append(sh.edges)
        sf[s, 0] = sh.radius
        sf[s, 1:4] = sh.center
        sf[s, 4] = sh.bounding_radius
        if sh.kind == "box":
            sf[s, 5:8] = 0.5 * np.asarray(sh.size)
    def cat(L):
        return np.ascontiguousarray(np.concatenate(L + [np.zeros((0, 3))]), dtype=float)
    return si, sf, cat(Vs), cat(Ns), cat(Es)


def _pack_graphs(items, si, V):
    """The hull vertex graphs of packed shapes as one CSR over the rows of the packed V:
    AP (nV + 1,), AJ (global rows); shapes without ``adjacency`` get no edges. HT (S, 6·c²):
    per shape, the support row (global) of each cube-map cell's centre direction, where the
    compiled support's hill-climb starts."""
    nv = int(si[-1, 2]) if len(si) else 0
    deg = np.zeros(nv, dtype=np.int64)
    cols = []
    for s, (_, sh) in enumerate(items):
        adj = getattr(sh, "adjacency", None)
        v0, v1 = int(si[s, 1]), int(si[s, 2])
        if adj is None or len(adj[0]) != v1 - v0 + 1:
            continue
        deg[v0:v1] = np.diff(adj[0])
        cols.append(np.asarray(adj[1], dtype=np.int64) + v0)
    AP = np.zeros(nv + 1, dtype=np.int64)
    np.cumsum(deg, out=AP[1:])
    AJ = np.concatenate(cols + [np.zeros(0, np.int64)]) if cols else np.zeros(0, np.int64)
    c = _nk.CUBE
    g = (np.arange(c) + 0.5) / c * 2 - 1
    U, W = (x.ravel() for x in np.meshgrid(g, g, indexing="ij"))
    one = np.ones_like(U)
    dirs = np.concatenate([np.stack(f, 1) for f in (
        (one, U, W), (-one, U, W), (U, one, W), (U, -one, W), (U, W, one), (U, W, -one))])
    HT = np.zeros((len(si), len(dirs)), dtype=np.int64)
    for s in range(len(si)):
        v0, v1 = int(si[s, 1]), int(si[s, 2])
        if v1 > v0:
            HT[s] = v0 + np.argmax(V[v0:v1] @ dirs.T, axis=0)
    return AP, np.ascontiguousarray(AJ), HT


def _bodies(robot):
    """Rigid-body id of each link (links joined by fixed joints share one)."""
    body = np.arange(robot.n_links)
    for i in range(1, robot.n_links):
        if int(robot.joint_type[i]) == 0:  # JointType.FIXED
            body[i] = body[robot.parent[i]]
    return body


def _items(v, name: str) -> list:
    """A list/tuple/other iterable argument as a list (a string, mapping or number is no such
    argument: InvalidInputError naming ``name``)."""
    if isinstance(v, (str, bytes, dict)) or not hasattr(v, "__iter__"):
        raise InvalidInputError(f"{name} must be a sequence, got {type(v).__name__}")
    return list(v)


class CollisionWorld:
    """A robot, its collision model and world obstacles, checked in compiled batches (MR 10.2.2).

    A :class:`~mantis.planning.space.CollisionSpace` (so a
    :class:`~mantis.planning.space.PlanningSpace`): ``lower``, ``upper`` (nq,); ``is_valid``,
    ``in_collision``, ``distance`` take q (nq,) or (..., nq); ``motion_valid`` takes pairs
    (..., nq); ``path_valid`` a path (K, nq).

    Parameters
    ----------
    robot : Robot
    obstacles : list of :class:`~mantis.planning.geometry.Shape` in the world frame.
    self_collision : test link–link pairs (adjacent bodies excluded, see module).
    allowed_pairs : iterable of (link name, link name) never tested against each other.
    srdf : optional SRDF path or XML text (str / bytes) whose ``<disable_collisions>`` pairs
        (:func:`~mantis.planning.srdf.disabled_collisions`) are allowed too; links it names that
        the robot lacks (other variants of the robot) are skipped with one warning naming them.
    allowed_at : (nq,) configuration whose contacting link pairs are allowed (default: neutral);
        ``False`` to allow none.
    link_radius : capsule radius for links without collision geometry (m).
    margin : a pair closer than ``margin`` (m) counts as a collision.
    resolution : the planners' step scale and, with ``edges="sampled"``, the edge-checking
        step of :meth:`motion_valid`, Euclidean joint-space norm (rad or m): a segment of length
        L is then checked at ceil(L / resolution) evenly spaced points.
    edges : how :meth:`motion_valid` checks a straight segment: ``"guaranteed"`` (the default
        for compiled shapes on a fixed base: the whole segment, by conservative advancement
        with motion bounds, Schwarzer, Saha & Latombe 2005 — no pair comes closer than
        ``margin`` anywhere on it) or ``"sampled"`` (at points ``resolution`` apart, as OMPL
        and MoveIt do; the default with ``meshes="coal"`` or a floating base, where no motion
        bound is available here). A thin obstacle can slip between sampled points.
    shapes : optional explicit robot model [(link index, Shape)], instead of :func:`robot_shapes`.
    meshes : ``"hull"`` (default: link meshes and mesh obstacles by their tight conservative
        convex pieces, :mod:`~mantis.planning.hulls`), ``"capsule"`` (link meshes by their
        bounding capsule, mesh obstacles by their convex hull; coarse) — both compiled — or
        ``"coal"`` (exact triangle meshes through coal, see module).
    """

    def __init__(self, robot, obstacles=(), *, self_collision=True, allowed_pairs=(), srdf=None,
                 allowed_at=None, link_radius=0.06, margin=0.0, resolution=0.05, shapes=None,
                 ignore_links=(), meshes="hull", edges=None):
        from ..model import Robot
        if not isinstance(robot, Robot):
            raise InvalidInputError(f"robot must be a mantis Robot, got {type(robot).__name__}")
        self.robot = robot
        self.meshes = _check_meshes(meshes)
        self.obstacles = _items(obstacles, "obstacles")
        for o in self.obstacles:
            if not isinstance(o, Shape):
                raise InvalidInputError(f"obstacles must be Shapes, got {type(o).__name__}")
        self.obstacles = _obstacle_hulls(self.obstacles, meshes)
        bounded = meshes != "coal" and not robot.floating_base
        if edges is None:
            edges = "guaranteed" if bounded else "sampled"
        if edges not in ("guaranteed", "sampled"):
            raise InvalidInputError(f'edges must be "guaranteed" or "sampled", got {edges!r}')
        if edges == "guaranteed" and not bounded:
            raise InvalidInputError('edges="guaranteed" needs compiled shapes on a fixed base '
                                    '(not meshes="coal", not a floating base): use "sampled"')
        self.edges = edges
        self.margin = nonnegative(margin, "margin")
        self.resolution = positive(resolution, "resolution")
        link_radius = positive(link_radius, "link_radius")
        if shapes is not None:
            self.link_shapes = []
            for it in _items(shapes, "shapes"):
                ok = (isinstance(it, (tuple, list)) and len(it) == 2 and isinstance(it[1], Shape)
                      and isinstance(it[0], (int, np.integer)) and not isinstance(it[0], bool)
                      and 0 <= it[0] < robot.n_links)
                if not ok:
                    raise InvalidInputError(f"shapes must hold (link index in [0, {robot.n_links}), "
                                            f"Shape) pairs, got {type(it).__name__}")
                self.link_shapes.append((int(it[0]), it[1]))
        else:
            self.link_shapes = robot_shapes(robot, link_radius=link_radius, meshes=meshes)
        items = self.link_shapes + [(-1, o) for o in self.obstacles]
        self._is_mesh = np.array([sh.kind == "mesh" for _, sh in items], dtype=bool)
        self._coal = None
        if self._is_mesh.any():
            if meshes != "coal":
                raise InvalidInputError('mesh shapes in the robot model need meshes="coal"')
            self._coal = CoalPairs(items)
        self._si, self._sf, self._V, self._N, self._E = _pack(items)
        self._graph_csr = _pack_graphs(items, self._si, self._V)  # (AP, AJ, HT): hull graphs
        nr = len(self.link_shapes)
        ign = _link_ids(robot, ignore_links, "ignore_links")
        pairs = [(a, nr + b) for a in range(nr) for b in range(len(self.obstacles))
                 if self.link_shapes[a][0] not in ign]
        srdf_allowed = set() if srdf is None else _srdf_allowed(robot, srdf)
        self.self_pairs = []
        if self_collision:
            body = _bodies(robot)
            allowed = set()
            for pair in allowed_pairs:
                if isinstance(pair, str) or len(pair) != 2:
                    raise InvalidInputError(f"allowed_pairs must hold (link, link) pairs, got {pair!r}")
                ia, ib = _link_ids(robot, pair, "allowed_pairs")
                allowed |= {(ia, ib), (ib, ia)}
            allowed |= srdf_allowed
            cand = []
            for a in range(nr):
                for b in range(a + 1, nr):
                    la, lb = self.link_shapes[a][0], self.link_shapes[b][0]
                    ba, bb = body[la], body[lb]
                    if ba == bb or (la, lb) in allowed:
                        continue
                    pa, pb = body[robot.parent[ba]] if ba > 0 else -1, body[robot.parent[bb]] if bb > 0 else -1
                    if pa == bb or pb == ba:
                        continue
                    cand.append((a, b))
            if cand and allowed_at is not False:
                q0 = robot.neutral() if allowed_at is None else floats(allowed_at, "allowed_at")
                if not np.all(np.isfinite(q0)):
                    fail(NONFINITE, "allowed_at", q0)
                Q0, _ = self._Q(q0, "allowed_at")
                cand = [c for c in cand
                        if self._distances(Q0, np.array([c], dtype=np.int64))[0][0] >= self.margin]
            self.self_pairs = cand
        allp = np.array(pairs + self.self_pairs, dtype=np.int64).reshape(-1, 2)
        mk = self._is_mesh[allp].any(1) if len(allp) else np.zeros(0, bool)
        self._pairs = np.ascontiguousarray(allp[~mk])  # compiled primitive pairs
        self._mesh_pairs = np.ascontiguousarray(allp[mk])  # coal pairs
        self._all_pairs = np.concatenate([self._pairs, self._mesh_pairs])
        self.checks = 0  # configurations checked so far (collision and motion queries)

    # ---------------------------------------------------------------- queries
    @property
    def lower(self):
        """(nq,) finite sampling bounds of the planners: ``robot.sampling_lower``."""
        return self.robot.sampling_lower

    @property
    def upper(self):
        """(nq,) finite sampling bounds of the planners: ``robot.sampling_upper``."""
        return self.robot.sampling_upper

    def _Q(self, q, name="q"):
        q = floats(q, name)
        nq = self.robot.nq
        if q.shape[-1:] != (nq,):
            raise ShapeError(name, f"(..., {nq})", q.shape)
        lead = q.shape[:-1]
        return np.ascontiguousarray(q.reshape(math.prod(lead), nq)), lead  # math: np.prod costs µs

    def _status(self, st, q, name="q"):
        fail(st if st == ZERO_QUAT else NONFINITE, name, q)

    def _distances(self, Q, pairs):
        """Least signed distance over ``pairs`` (P, 2) at each row of Q and its pair index."""
        mk = self._is_mesh[pairs].any(1) if len(pairs) else np.zeros(0, bool)
        prim = np.flatnonzero(~mk)
        d = np.empty(Q.shape[0])
        p = np.empty(Q.shape[0], np.int64)
        st = _k.distance_batch(Q, self.robot._fdata, self.robot._idata, self._si, self._sf,
                               self._V, self._N, self._E, *self._graph_csr,
                               np.ascontiguousarray(pairs[prim]), d, p)
        if st:
            self._status(st, Q)
        p = np.where(p >= 0, prim[np.maximum(p, 0)] if len(prim) else -1, -1)
        if mk.any():
            dm, pm = self._coal_distances(Q, pairs[mk])
            better = dm < d
            d = np.where(better, dm, d)
            p = np.where(better, np.flatnonzero(mk)[np.maximum(pm, 0)], p)
        return d, p

    def _poses(self, Q):
        from ..kinematics.forward import fk_all
        return fk_all(self.robot, Q).reshape(-1, self.robot._fdata.shape[0], 4, 4)

    def _coal_distances(self, Q, pairs):
        return self._coal.distances(self._poses(Q), pairs)

    def _coal_collides(self, Q, groups=None):
        return self._coal.collides_q(self.robot, Q, self._mesh_pairs, self.margin, groups)

    def in_collision(self, q):
        """True where configuration q (nq,) or (..., nq) collides (closer than ``margin``)."""
        Q, lead = self._Q(q)
        return self._in_collision(Q, lead)

    def _kargs(self):
        """The packed model as the narrow-phase kernels take it (fd … HT, pairs), built once."""
        a = self.__dict__.get("_narrow_args")
        if a is None:
            a = self._narrow_args = (self.robot._fdata, self.robot._idata, self._si, self._sf,
                                     self._V, self._N, *self._graph_csr, self._pairs)
        return a

    def _in_collision(self, Q, lead, name="q"):
        out = np.zeros(Q.shape[0], dtype=np.bool_)
        st = _nk.collides_batch(Q, *self._kargs(), self.margin, out)
        if st:
            self._status(st, Q, name)
        if len(self._mesh_pairs):
            free = np.flatnonzero(~out)
            out[free] = self._coal_collides(Q[free])
        self.checks += Q.shape[0]
        return out.reshape(lead) if lead else bool(out[0])

    def is_valid(self, q):
        """Within the joint limits and collision-free; (nq,) → bool, (..., nq) → bool array."""
        Q, lead = self._Q(q)
        ok = ~self._in_collision(Q, (len(Q),)) & np.all((Q >= self.robot.lower) & (Q <= self.robot.upper), 1)
        return ok.reshape(lead) if lead else bool(ok[0])

    def distance(self, q, *, return_pair=False):
        """Least signed distance (m, negative in penetration) over the tested pairs at q;
        with ``return_pair`` also the pair as (shape a, shape b) descriptions."""
        Q, lead = self._Q(q)
        d, p = self._distances(Q, self._all_pairs)
        d = d.reshape(lead) if lead else float(d[0])
        if not return_pair:
            return d
        names = [self.describe_pair(int(k)) for k in np.atleast_1d(p)]
        return d, (names if lead else names[0])

    def describe_pair(self, k):
        if k < 0:
            return None
        a, b = self._all_pairs[k]
        nr = len(self.link_shapes)
        f = lambda s: (self.robot.link_names[self.link_shapes[s][0]] if s < nr  # noqa: E731
                       else f"obstacle {s - nr}")
        return f(a), f(b)

    def motion_valid(self, qa, qb):
        """True where the straight segment qa → qb is collision-free: along its whole length
        with ``edges="guaranteed"`` (qa included), at its sample points with ``"sampled"`` (see
        ``resolution``; qa itself is not re-checked). Batched over leading axes."""
        if self.edges == "guaranteed":
            return self._motion_guaranteed(qa, qb)[0]
        QA, lead = self._Q(qa, "qa")
        QB, lead_b = self._Q(qb, "qb")
        if QA.shape != QB.shape:
            raise ShapeError("qb", str(QA.shape), QB.shape)
        out = np.zeros(QA.shape[0], dtype=np.bool_)
        cnt = np.zeros(QA.shape[0], dtype=np.int64)
        st = _nk.motions_batch(QA, QB, self.resolution, *self._kargs(), self.margin, out, cnt)
        if st:
            bad_a = not np.all(np.isfinite(QA))
            self._status(st, QA if bad_a else QB, "qa" if bad_a else "qb")
        if len(self._mesh_pairs):
            # the kernel's sample points of every edge still free (the end first), one batch
            seg = np.flatnonzero(~out)
            L = np.linalg.norm(QB[seg] - QA[seg], axis=1)
            ns = np.maximum(1, np.ceil(L / self.resolution - 1e-12).astype(np.int64))
            g = np.repeat(np.arange(len(seg)), ns)
            j = np.arange(len(g)) - np.repeat(np.cumsum(ns) - ns, ns)  # index along the edge
            t = np.where(j == 0, 1.0, j / ns[g])
            hit = self._coal_collides(QA[seg[g]] + t[:, None] * (QB[seg[g]] - QA[seg[g]]), groups=g)
            if hit.any():
                gh = g[hit]
                first = np.unique(gh, return_index=True)[1]  # first hit of each edge
                out[seg[gh[first]]] = True
                cnt[seg[gh[first]]] = j[hit][first] + 1
        self.checks += int(cnt.sum())
        ok = ~out
        return ok.reshape(lead) if lead else bool(ok[0])

    def subspace(self, fixed):
        """A planning space over the coordinates not in ``fixed`` ({joint name: value}), e.g. an
        arm with its gripper held still; see :class:`JointSubspace`."""
        return JointSubspace(self, fixed)

    def path_valid(self, path):
        """True if every waypoint of ``path`` (K, nq) is valid and every segment is."""
        P, _ = self._Q(path, "path")
        if not self.is_valid(P[:1])[0]:
            return False
        return bool(np.all(self.is_valid(P)) and (len(P) < 2 or np.all(self.motion_valid(P[:-1], P[1:]))))

    # ------------------------------------------------ guaranteed (continuous) motion checks
    def _guaranteed_bounds(self):
        """(K (P, nq), lo (nq,), hi (nq,)): the motion bounds of the compiled pairs
        (:func:`~mantis.planning.motion_bounds.pair_motion_bounds`), built on first use and
        kept as ``self._bounds``."""
        b = getattr(self, "_bounds", None)
        if b is None:
            from .motion_bounds import pair_motion_bounds
            b = self._bounds = pair_motion_bounds(self.robot, self.link_shapes, self._pairs)
        return b

    def _motion_guaranteed(self, qa, qb, *, floor=1e-6, detail=False):
        """Guaranteed (continuous) check of the straight segments qa → qb (..., nq), by
        conservative advancement (:mod:`mantis._kernels.advancement`; MR 10.4.1): True only
        where no tested pair comes closer than ``margin`` anywhere on the segment, both ends
        included. Conservative: a pair that grazes the margin (free radius below ``floor``, in
        units of the segment) or an end outside the box the motion bounds rely on reports the
        segment as colliding. Returns (valid, configurations visited) shaped like the leading
        axes; with ``detail`` also the outcome codes and the colliding pair's row (−1 none)."""
        from .._kernels import advancement as _a
        QA, lead = self._Q(qa, "qa")
        QB, _ = self._Q(qb, "qb")
        if QA.shape != QB.shape:
            raise ShapeError("qb", str(QA.shape), QB.shape)
        floor = positive(floor, "floor")
        if len(self._mesh_pairs):
            raise InvalidInputError('guaranteed motion checks need compiled shapes; meshes="coal" '
                                    "pairs have no motion-bounded distance here")
        K, lo, hi = self._guaranteed_bounds()
        M = QA.shape[0]
        out = np.zeros(M, dtype=np.bool_)
        cnt = np.zeros(M, dtype=np.int64)
        why = np.zeros(M, dtype=np.int64)
        hit = np.full(M, -1, dtype=np.int64)
        st = _a.motions_guaranteed(QA, QB, *self._kargs(), K, lo, hi, self.margin, floor, out,
                                   cnt, why, hit)
        if st:
            bad_a = not np.all(np.isfinite(QA))
            self._status(st, QA if bad_a else QB, "qa" if bad_a else "qb")
        self.checks += int(cnt.sum())
        res = (~out, cnt) + ((why, hit) if detail else ())
        return tuple(r.reshape(lead) if lead else r[0].item() for r in res)


def _srdf_allowed(robot, srdf):
    """{(link index, link index)} both ways of an SRDF's disable_collisions pairs; one warning
    naming the links the robot lacks."""
    from .srdf import disabled_collisions
    ids = {n: i for i, n in enumerate(robot.link_names)}
    out, missing = set(), set()
    for a, b, _ in disabled_collisions(srdf):
        missing |= {n for n in (a, b) if n not in ids}
        if a in ids and b in ids:
            out |= {(ids[a], ids[b]), (ids[b], ids[a])}
    if missing:
        warnings.warn(f"the SRDF names links the robot does not have (skipped): {sorted(missing)}",
                      stacklevel=4)
    return out


def _link_ids(robot, links, name):
    """Link indices of ``links`` (names or indices): ModelError for an unknown name,
    InvalidInputError for an index out of range."""
    if links is None:
        return []
    if isinstance(links, (str, int, np.integer)):
        links = [links]
    out = []
    for n in links:
        if isinstance(n, str):
            if n not in robot.link_names:
                raise ModelError(f"{name}: unknown link {n!r} (the robot's links: "
                                 f"{', '.join(robot.link_names[:8])}{' …' if robot.n_links > 8 else ''})")
            out.append(robot.link_names.index(n))
        elif isinstance(n, (int, np.integer)) and not isinstance(n, bool):
            if not 0 <= int(n) < robot.n_links:
                raise InvalidInputError(f"{name}: link index {int(n)} is out of range "
                                        f"[0, {robot.n_links})")
            out.append(int(n))
        else:
            raise InvalidInputError(f"{name} must hold link names or indices, got {type(n).__name__}")
    return out if name == "allowed_pairs" else set(out)


class JointSubspace:
    """The world seen through some fixed joints: q_sub (..., m) holds the m free coordinates in
    q order (MR 10.2). A :class:`~mantis.planning.space.CollisionSpace` like the world (with
    ``resolution``, ``checks``, ``margin``) and :meth:`full` to expand configurations to (..., nq)."""

    def __init__(self, world, fixed):
        self.world = world
        r = world.robot
        self.template = r.neutral().astype(float)
        fixed_idx = []
        for name, v in dict(fixed).items():
            k = r.joint_index(name)
            self.template[k] = real(v, f"fixed[{name!r}]")
            fixed_idx.append(k)
        self.free = np.array([k for k in range(r.nq) if k not in fixed_idx], dtype=np.int64)
        self.lower = r.sampling_lower[self.free]
        self.upper = r.sampling_upper[self.free]
        self.resolution = world.resolution

    @property
    def checks(self):
        return self.world.checks

    def full(self, q):
        q = floats(q, "q")
        if q.shape[-1:] != (len(self.free),):
            raise ShapeError("q", f"(..., {len(self.free)})", q.shape)
        out = np.broadcast_to(self.template, q.shape[:-1] + self.template.shape).copy()
        out[..., self.free] = q
        return out

    def in_collision(self, q):
        return self.world.in_collision(self.full(q))

    def is_valid(self, q):
        return self.world.is_valid(self.full(q))

    def motion_valid(self, qa, qb):
        return self.world.motion_valid(self.full(qa), self.full(qb))

    def path_valid(self, path):
        return self.world.path_valid(self.full(path))

    def distance(self, q, *, return_pair=False):
        return self.world.distance(self.full(q), return_pair=return_pair)

    @property
    def margin(self):
        return self.world.margin


def _arrays(s):
    c = lambda a: np.ascontiguousarray(a, dtype=float).reshape(-1, 3)  # noqa: E731
    return c(s.vertices), c(s.normals), c(s.edges), float(s.radius)


def signed_distance(a: Shape, b: Shape) -> float:
    """Signed distance between two shapes (m): the gap when apart, minus the penetration depth
    (the shortest translation that separates them) when overlapping; exact for the rounded
    convex polytopes of :mod:`mantis.planning.geometry` (MR 10.2.2).

    >>> from mantis.planning.geometry import sphere, box
    >>> round(signed_distance(sphere(0.5, [2.0, 0, 0]), box([1.0, 1.0, 1.0])), 12)
    1.0
    """
    if not isinstance(a, Shape) or not isinstance(b, Shape):
        raise InvalidInputError("signed_distance takes two Shapes")
    if "mesh" in (a.kind, b.kind):
        raise InvalidInputError('signed_distance takes primitive shapes; test meshes with '
                                'CollisionWorld(..., meshes="coal")')
    si, sf, V, N, E = _pack([(-1, a), (-1, b)])
    return float(_k.packed_pair_sd(si, sf, V, N, E))


def _signed_distance_gjk(a: Shape, b: Shape) -> float:
    """:func:`signed_distance` by GJK + SAT only, without the closed-form fast paths (tests)."""
    Va, Na, Ea, ra = _arrays(a)
    Vb, Nb, Eb, rb = _arrays(b)
    return float(_k.shape_pair_sd(Va, Na, Ea, ra, Vb, Nb, Eb, rb))


def shapes_collide(a: Shape, b: Shape, *, margin=0.0) -> bool:
    """True when the shapes overlap or are closer than ``margin`` (m; MR 10.2.2). Two shapes,
    not batched (a batch of configurations goes through :class:`CollisionWorld`).
    ``a``, ``b``: Shapes (cores of (k, 3) vertices); returns a bool.
    """
    margin = nonnegative(margin, "margin")
    if not isinstance(a, Shape) or not isinstance(b, Shape):
        raise InvalidInputError("shapes_collide takes two Shapes")
    if "mesh" in (a.kind, b.kind):
        raise InvalidInputError('shapes_collide takes primitive shapes; test meshes with '
                                'CollisionWorld(..., meshes="coal")')
    items = [(-1, a), (-1, b)]
    si, sf, V, N, _ = _pack(items)
    return bool(_nk.world_pair_hit(si, sf, V, N, *_pack_graphs(items, si, V), margin))
