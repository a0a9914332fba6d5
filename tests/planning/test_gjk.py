"""The compiled boolean narrow phase (GJK with early exits, hill-climbing supports) against coal
on real link meshes (example-robot-data's Panda), brute force, and the exact signed distance."""
from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import mantis as mt
from mantis._kernels import narrow as _nk
from mantis.planning.collision import (CollisionWorld, _pack, _pack_graphs, shapes_collide,
                                       signed_distance)
from mantis.planning.geometry import box, capsule, convex, sphere
from mantis.planning.mesh_files import mesh_data, read_stl_mesh

coal = pytest.importorskip("coal")


def _erd(rel):
    for p in sys.path:
        d = Path(p) / "cmeel.prefix" / "share" / "example-robot-data" / "robots" / rel
        if d.exists():
            return d
    pytest.skip("example-robot-data not installed")


@pytest.fixture(scope="module")
def link_meshes():
    d = _erd("panda_description/meshes/collision")
    return {p.stem: read_stl_mesh(p) for p in sorted(d.glob("*.stl"))}


def _pose(rng, spread):
    T = np.eye(4)
    T[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    T[:3, 3] = rng.uniform(-spread, spread, 3)
    return T


def _coal_hull(V, F):
    """coal's own convex hull of a mesh (through its BVH model), independent of Mantis' Qhull use."""
    m = coal.BVHModelOBBRSS()
    m.beginModel(len(F), len(V))
    m.addVertices(np.asarray(V, float))
    m.addTriangles(np.asarray(F, np.int64))
    m.endModel()
    m.buildConvexHull(True, "Qt")
    return m.convex


def _request():
    r = coal.DistanceRequest()
    r.gjk_tolerance = 1e-13  # coal's default (1e-6) would set the comparison's precision
    r.gjk_max_iterations = 1000
    return r


def _tf(T):
    return coal.Transform3s(T[:3, :3].copy(), T[:3, 3].copy())


def test_hull_pairs_match_coal(link_meshes):
    """Random pose pairs of real link hulls: distance equals coal's (1e-9) when apart, and the
    boolean (also with a margin) equals coal's answer for every pair."""
    rng = np.random.default_rng(7)
    names = list(link_meshes)
    hulls = {n: _coal_hull(*link_meshes[n]) for n in names}
    ours = {n: convex(link_meshes[n][0]) for n in names}
    apart = both = 0
    for _ in range(300):
        na, nb = rng.choice(names, 2)
        Ta, Tb = _pose(rng, 0.12), _pose(rng, 0.12)
        a = ours[na].transformed(Ta)
        b = ours[nb].transformed(Tb)
        res = coal.DistanceResult()
        dc = coal.distance(hulls[na], _tf(Ta), hulls[nb], _tf(Tb), _request(), res)
        hit = coal.collide(hulls[na], _tf(Ta), hulls[nb], _tf(Tb), coal.CollisionRequest(),
                           coal.CollisionResult()) > 0
        d = signed_distance(a, b)
        if not hit:
            apart += 1
            assert abs(d - dc) < 1e-9, (na, nb, d, dc)
        else:
            both += 1
            assert d <= 1e-9
        assert shapes_collide(a, b) == hit
        for m in (0.005, 0.03):
            if abs(dc - m) > 1e-9 and not hit:
                assert shapes_collide(a, b, margin=m) == (dc < m)
    assert apart > 50 and both > 50  # both kinds of answer were exercised


def test_hill_climbing_support_is_the_brute_force_support(link_meshes):
    rng = np.random.default_rng(3)
    items = [(-1, convex(V)) for V, _ in link_meshes.values()]
    si, sf, V, N, _ = _pack(items)
    AP, AJ, HT = _pack_graphs(items, si, V)
    for s in range(len(items)):
        v0, v1 = si[s, 1], si[s, 2]
        assert v1 - v0 > _nk.HILL_MIN and AP[v1] > AP[v0]  # these hulls do climb
        for d in rng.normal(size=(300, 3)):
            k = _nk.support_index(s, d, si, V, AP, AJ, HT)
            assert k == v0 + np.argmax(V[v0:v1] @ d)


def test_primitive_booleans_match_the_signed_distance():
    """Spheres, capsules, boxes and hulls, some rounded: the boolean is ``signed distance <
    margin`` (the exact SAT / closed-form path) for every pair away from the threshold."""
    rng = np.random.default_rng(11)

    def shape():
        T = _pose(rng, 0.3)
        k = rng.integers(4)
        if k == 0:
            return sphere(rng.uniform(0.02, 0.2), T)
        if k == 1:
            return capsule(rng.uniform(0.02, 0.1), rng.uniform(0, 0.3), T)
        if k == 2:
            return box(rng.uniform(0.02, 0.4, 3), T)
        return convex(rng.normal(size=(30, 3)) * 0.1, T, radius=rng.uniform(0, 0.05))

    for _ in range(400):
        a, b = shape(), shape()
        d = signed_distance(a, b)
        for m in (0.0, 0.02):
            if abs(d - m) > 1e-9:
                assert shapes_collide(a, b, margin=m) == (d < m)


def _hull_world(robot, **kw):
    index = {n: i for i, n in enumerate(robot.link_names)}
    shapes = []
    for g in robot.geometries:
        if g.role != "collision":
            continue
        T = np.asarray(g.origin, dtype=float)
        if g.kind == "mesh":
            shapes.append((index[g.link], convex(mesh_data(g)[0], T)))
        elif g.kind == "box":
            shapes.append((index[g.link], box(g.size, T)))
    boxes = [([0.6, 0.8, 0.02], [0.6, 0, z]) for z in (0.1, 0.4, 0.7)] + \
        [([0.6, 0.02, 1.0], [0.6, y, 0.5]) for y in (-0.4, 0.4)] + \
        [([1.5, 1.5, 0.02], [0, 0, -0.02]), ([0.2, 0.2, 0.2], [-0.4, 0.3, 0.5])]
    return CollisionWorld(robot, [box(s, p) for s, p in boxes], shapes=shapes,
                          ignore_links=["panda_link0"], **kw)


@pytest.mark.parametrize("margin", [0.0, 0.01])
def test_panda_hulls_never_report_contact_free(erd_panda_robot, margin):
    """Random configurations of the Panda hull model (self-collision on): in_collision equals
    the exact least signed distance < margin (no missed contact, no false alarm away from the
    threshold), and so do the points motion_valid checks along edges."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        w = _hull_world(erd_panda_robot, margin=margin)
    rng = np.random.default_rng(5)
    Q = rng.uniform(w.lower, w.upper, (400, w.robot.nq))
    hit = w.in_collision(Q)
    d = w.distance(Q)
    exact = d < margin
    assert 0.2 < exact.mean() < 0.95
    near = np.abs(d - margin) < 1e-9
    assert not np.any(exact & ~hit)  # a configuration in contact is never reported free
    assert np.array_equal(hit[~near], exact[~near])
    assert all(w.in_collision(q) == h for q, h in zip(Q[:40], hit[:40]))  # one call at a time
    # edges: motion_valid is False exactly when one of its sample points collides
    A, B = Q[:60], Q[60:120]
    B = A + 0.15 * (B - A) / np.linalg.norm(B - A, axis=1, keepdims=True)
    ok = w.motion_valid(A, B)
    for a, b, o in zip(A, B, ok):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / w.resolution - 1e-12)))
        P = a + np.arange(1, n + 1)[:, None] / n * (b - a)
        assert o == (not np.any(w.distance(P) < margin))


def test_world_distance_is_coal_distance_of_the_posed_pieces(erd_panda_robot):
    """The least signed distance of the default hull model (convex pieces, self-collision on)
    at random collision-free configurations equals the least coal distance over the same
    pairs of posed pieces (1e-9), and a configuration in penetration reads negative."""
    boxes = [box([0.6, 0.8, 0.02], [0.6, 0, z]) for z in (0.1, 0.4, 0.7)] + \
        [box([1.5, 1.5, 0.02], [0, 0, -0.02]), box([0.2, 0.2, 0.2], [-0.4, 0.3, 0.5])]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        w = CollisionWorld(erd_panda_robot, boxes, ignore_links=["panda_link0"])
    rng = np.random.default_rng(11)
    Q = rng.uniform(w.lower, w.upper, (120, w.robot.nq))
    d = w.distance(Q)
    nr = len(w.link_shapes)
    pieces = [s for _, s in w.link_shapes] + list(w.obstacles)
    hulls = []
    for s in pieces:
        pts = coal.StdVec_Vec3s()
        for v in np.asarray(s.vertices, float):
            pts.append(v)
        hulls.append(coal.Convex.convexHull(pts, False, "Qt"))
    free = 0
    for q, dq in zip(Q, d):
        T = mt.fk_all(w.robot, q)
        poses = [T[w.robot.frame_names.index(w.robot.link_names[link])] for link, _ in
                 w.link_shapes] + [np.eye(4)] * len(w.obstacles)
        ref = np.inf
        for a, b in w._all_pairs:
            res = coal.DistanceResult()
            dc = coal.distance(hulls[a], _tf(poses[a]), hulls[b], _tf(poses[b]), _request(), res)
            ref = min(ref, dc - pieces[a].radius - pieces[b].radius)
        if ref > 1e-6:
            free += 1
            assert dq == pytest.approx(ref, abs=1e-9)
        elif ref < -1e-6:
            assert dq < 0.0
    assert free >= 20 and nr > 0
