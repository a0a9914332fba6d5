"""Motion bounds (mantis.planning.motion_bounds) and the guaranteed edge check by conservative
advancement (CollisionWorld._motion_guaranteed), against sampling: FK of the shapes along a
segment, and the world's own ``in_collision`` every 0.001 rad."""
from __future__ import annotations

import numpy as np
import pytest

import mantis as mt
from mantis._kernels import advancement as adv
from mantis.errors import InvalidInputError, ModelError, ShapeError
from mantis.planning import CollisionWorld, box
from mantis.planning.collision import robot_shapes
from mantis.planning.motion_bounds import motion_bounds, pair_motion_bounds

MIMIC_URDF = """<robot name="mimicky">
  <link name="base"/>
  <link name="a"><collision><geometry><box size="0.3 0.05 0.05"/></geometry>
    <origin xyz="0.15 0 0"/></collision></link>
  <link name="b"><collision><geometry><cylinder radius="0.03" length="0.2"/></geometry>
    <origin xyz="0 0 0.1"/></collision></link>
  <link name="c"><collision><geometry><sphere radius="0.04"/></geometry>
    <origin xyz="0.2 0.05 0"/></collision></link>
  <link name="d"><collision><geometry><box size="0.1 0.1 0.02"/></geometry>
    <origin xyz="0 0.1 0"/></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.1" upper="0.25" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j4" type="revolute"><parent link="c"/><child link="d"/><origin xyz="0.2 0 0" rpy="0.3 0 0"/>
    <axis xyz="1 0 0"/><mimic joint="j1" multiplier="-2" offset="0.1"/>
    <limit lower="-7" upper="7" effort="1" velocity="1"/></joint>
</robot>"""


def _robots(name, request):
    if name == "panda":
        return request.getfixturevalue("erd_panda_robot")
    if name == "ur5":
        return mt.models.load("ur5")
    return mt.Robot.from_urdf(MIMIC_URDF)


def _points(shapes, rng, n=6):
    """Per shape, points of the rounded shape in its link frame: the core vertices and points
    at the rounding radius around them."""
    out = []
    for _, s in shapes:
        V = s.vertices
        d = rng.normal(size=(n, 3))
        d *= s.radius / np.linalg.norm(d, axis=1, keepdims=True)
        out.append(np.vstack([V, V[rng.integers(len(V), size=n)] + d]))
    return out


def _world_points(robot, shapes, pts, Q):
    """(len(Q), S) list of (k, 3) world points of every shape at every row of Q."""
    T = mt.fk_all(robot, Q)
    return [[P @ T[n, link, :3, :3].T + T[n, link, :3, 3] for (link, _), P in zip(shapes, pts)]
            for n in range(len(Q))]


def _ancestors(robot, link):
    out = []
    while link >= 0:
        out.append(link)
        link = int(robot.parent[link])
    return out


@pytest.mark.parametrize("name", ["panda", "ur5", "mimic"])
def test_bounds_hold_along_sampled_segments(name, request):
    robot = _robots(name, request)
    shapes = robot_shapes(robot)
    r = motion_bounds(robot, shapes)
    assert r.shape == (len(shapes), robot.nq) and np.all(r >= 0)
    pairs = np.array([(a, b) for a in range(len(shapes)) for b in range(a + 1, len(shapes))]
                     + [(a, len(shapes)) for a in range(len(shapes))])
    K, lo, hi = pair_motion_bounds(robot, shapes, pairs)
    rng = np.random.default_rng(3)
    pts = _points(shapes, rng)
    slo, shi = robot.sampling_lower, robot.sampling_upper
    worst = 0.0
    for trial in range(12):
        qa = rng.uniform(slo, shi)
        dq = rng.normal(size=robot.nq) * (0.02 if trial % 2 else 0.4)
        qb = np.clip(qa + dq, slo, shi)
        ts = np.linspace(0, 1, 17)
        W = _world_points(robot, shapes, pts, qa + ts[:, None] * (qb - qa))
        bound = r @ np.abs(qb - qa)
        for s in range(len(shapes)):  # polygonal path length ≤ arc length ≤ bound
            path = sum(np.linalg.norm(W[i + 1][s] - W[i][s], axis=1) for i in range(16))
            assert path.max() <= bound[s] * (1 + 1e-9) + 1e-12
            worst = max(worst, path.max() / max(bound[s], 1e-300))
        Mp = K @ np.abs(qb - qa)
        T = mt.fk_all(robot, qa + ts[:, None] * (qb - qa))
        for p, (a, b) in enumerate(pairs):  # relative motion of two shapes' points, seen
            if b >= len(shapes):           # from their deepest common link (distances are)
                continue
            c = max(set(_ancestors(robot, shapes[a][0])) & set(_ancestors(robot, shapes[b][0])))
            Rc = [T[i, c, :3, :3] for i in range(17)]
            rel = [(W[i][a][:, None, :] - W[i][b][None, :, :]) @ Rc[i] for i in range(17)]
            path = sum(np.linalg.norm(rel[i + 1] - rel[i], axis=2) for i in range(16))
            assert path.max() <= Mp[p] * (1 + 1e-9) + 1e-12
    assert worst > 0.05  # the bounds are not vacuous


def test_bounds_structure(request):
    robot = mt.Robot.from_urdf(MIMIC_URDF)
    shapes = robot_shapes(robot)
    r = motion_bounds(robot, shapes)
    link = [robot.link_names[i] for i, _ in shapes]
    j1, j2, j3 = (robot.joint_index(n) for n in ("j1", "j2", "j3"))
    assert r[link.index("a"), j2] == 0 and r[link.index("a"), j3] == 0  # not an ancestor
    assert r[link.index("b"), j2] == 1.0  # prismatic
    # the mimic joint j4 (multiplier −2) adds twice its own bound to j1's coordinate
    assert r[link.index("d"), j1] > r[link.index("c"), j1]
    K, lo, hi = pair_motion_bounds(robot, shapes, [(link.index("c"), link.index("d"))])
    assert K[0, j3] == 0 and K[0, j2] == 0 and K[0, j1] > 0  # only j4 moves d against c
    assert lo[j2] == -0.1 and hi[j2] == 0.25 and np.isinf(lo[j1])  # j1 relies on j2's travel
    with pytest.raises(ModelError):
        motion_bounds(mt.Robot.from_urdf(MIMIC_URDF, floating_base=True), shapes)
    with pytest.raises(InvalidInputError):
        motion_bounds(robot, [(99, shapes[0][1])])


def _panda_scene():
    """A table, a shelf of 2 cm boards beside the arm and two blocks (world frame)."""
    def at(size, p):
        T = np.eye(4)
        T[:3, 3] = p
        return box(size, T)
    return [at([1.2, 1.2, 0.02], [0.3, 0.0, -0.02]),
            at([0.4, 0.8, 0.02], [0.6, 0.0, 0.3]), at([0.4, 0.8, 0.02], [0.6, 0.0, 0.6]),
            at([0.4, 0.02, 0.7], [0.6, 0.4, 0.45]), at([0.4, 0.02, 0.7], [0.6, -0.4, 0.45]),
            at([0.1, 0.1, 0.3], [-0.4, 0.4, 0.15]), at([0.15, 0.15, 0.15], [0.0, -0.5, 0.6])]


def _dense_hit(world, qa, qb, step=1e-3):
    L = float(np.linalg.norm(qb - qa))
    t = np.linspace(0.0, 1.0, max(2, int(np.ceil(L / step)) + 1))[:, None]
    return bool(world.in_collision(qa + t * (qb - qa)).any())


def _random_segments(world, n, rng, near=None):
    """n segments from valid random starts (fingers held still), length 0.05–0.8 rad; with
    ``near`` (the world with a 2 cm margin) only those whose least clearance (every 0.01 rad: a
    cheap selection, the test's checks are dense) lies in (−1 cm, 2 cm)."""
    lo, hi = world.robot.sampling_lower, world.robot.sampling_upper
    QA, QB = [], []
    while len(QA) < n:
        qa = rng.uniform(lo, hi)
        qa[7] = 0.02
        if world.in_collision(qa):
            continue
        d = rng.normal(size=8)
        d[7] = 0.0
        qb = np.clip(qa + d * rng.uniform(0.05, 0.8) / np.linalg.norm(d), lo, hi)
        if near is not None:
            t = np.linspace(0, 1, int(np.ceil(np.linalg.norm(qb - qa) / 1e-2)) + 1)[:, None]
            path = qa + t * (qb - qa)
            if not near.in_collision(path).any() or not world.distance(path).min() > -0.01:
                continue
        QA.append(qa)
        QB.append(qb)
    return np.array(QA), np.array(QB)


@pytest.mark.parametrize("near, margin", [(False, 0.0), (True, 0.0), (False, 0.01)])
def test_guaranteed_segments_are_free_when_sampled_densely(erd_panda_robot, near, margin):
    world = CollisionWorld(erd_panda_robot, _panda_scene(), ignore_links=["panda_link0"],
                           margin=margin)
    wide = CollisionWorld(erd_panda_robot, _panda_scene(), ignore_links=["panda_link0"],
                          margin=0.02) if near else None
    QA, QB = _random_segments(world, 24 if near else 150, np.random.default_rng(7), wide)
    c0 = world.checks
    ok, cnt, why, hit = world._motion_guaranteed(QA, QB, detail=True)
    assert world.checks - c0 == cnt.sum() and np.all(cnt >= 1)
    dense = np.array([_dense_hit(world, a, b) for a, b in zip(QA, QB)])
    assert not np.any(ok & dense)          # reported free → free every 0.001 rad
    assert np.all(~ok[dense])              # colliding every 0.001 rad → reported colliding
    assert np.all(hit[why == adv.HIT] >= 0) and np.all(hit[why != adv.HIT] == -1)
    assert 5 < ok.sum() and 5 < dense.sum()
    # conservative rejections (free when sampled, not proven free) are the exception
    assert (~ok & ~dense).sum() <= 0.2 * (~dense).sum()
    # one segment at a time gives the same answers
    one = [world._motion_guaranteed(a, b) for a, b in zip(QA[:5], QB[:5])]
    assert [o for o, _ in one] == ok[:5].tolist() and [c for _, c in one] == cnt[:5].tolist()


def test_thin_board_clip_missed_by_sampling_is_caught(erd_panda_robot):
    """A 2 cm board placed under the hand's path so that the hand clips its edge by 0.5 mm
    between two samples of the 0.05 rad check: that check passes the segment, the dense one
    does not, and the guaranteed one rejects it."""
    robot = erd_panda_robot
    free = CollisionWorld(robot, [], ignore_links=["panda_link0"])
    hand = robot.link_names.index("panda_hand")
    shapes = [s for link, s in free.link_shapes if link == hand]
    rng = np.random.default_rng(2)
    lo, hi = robot.sampling_lower, robot.sampling_upper

    def pts(q):
        T = mt.fk_all(robot, q)[hand]
        return [s.vertices @ T[:3, :3].T + T[:3, 3] for s in shapes]

    missed = 0
    for _ in range(60):
        qa = rng.uniform(lo, hi)
        qa[[1, 3, 7]] = rng.uniform(0.3, 1.2), rng.uniform(-0.3, -0.07), 0.02
        d = 0.1 * rng.normal(size=8)
        d[[0, 7]] = 1.0, 0.0
        qb = np.clip(qa + 0.6 * d / np.linalg.norm(d), lo, hi)
        if free.in_collision(qa) or free.in_collision(qb):
            continue
        ns = int(np.ceil(np.linalg.norm(qb - qa) / free.resolution))
        q = qa + (ns // 2 + 0.5) / ns * (qb - qa)  # between two samples
        P = pts(q)
        vel = np.vstack(pts(q + 1e-6 * (qb - qa))).mean(0) - np.vstack(P).mean(0)
        vel /= np.linalg.norm(vel)
        up = np.array([0.0, 0.0, 1.0]) - vel[2] * vel
        up /= np.linalg.norm(up)
        V, s = min(zip(P, shapes), key=lambda vs: (vs[0] @ up).min() - vs[1].radius)
        x = V[np.argmin(V @ up)] - s.radius * up  # the hand's lowest point across the motion
        T = np.eye(4)
        T[:3, :3] = np.column_stack([vel, np.cross(up, vel), up])
        T[:3, 3] = x + (0.0005 - 0.025) * up  # the board's top 0.5 mm above that point
        w = CollisionWorld(robot, [box([0.02, 0.05, 0.05], T)], ignore_links=["panda_link0"],
                           edges="sampled")
        if w.in_collision(qa) or w.in_collision(qb):
            continue
        if w.motion_valid(qa, qb) and _dense_hit(w, qa, qb):
            missed += 1
            assert not w._motion_guaranteed(qa, qb)[0]
    assert missed >= 1


def test_zero_motion_and_box(erd_panda_robot):
    robot = erd_panda_robot
    world = CollisionWorld(robot, _panda_scene(), ignore_links=["panda_link0"])
    q = robot.neutral()
    assert not world.in_collision(q)
    ok, cnt = world._motion_guaranteed(q, q)
    assert ok and cnt == 2  # the two ends; nothing moves
    q2 = q.copy()
    q2[7] = 0.05  # the finger beyond its limit: the bounds do not hold there
    ok, _, why, _ = world._motion_guaranteed(q, q2, detail=True)
    assert not ok and why == adv.OUT_OF_BOX


def test_bad_input(erd_panda_robot):
    world = CollisionWorld(erd_panda_robot, _panda_scene(), ignore_links=["panda_link0"])
    q = erd_panda_robot.neutral()
    bad = q.copy()
    bad[2] = np.nan
    with pytest.raises(InvalidInputError, match="qa"):
        world._motion_guaranteed(bad, q)
    with pytest.raises(InvalidInputError, match="qb"):
        world._motion_guaranteed(q, bad)
    with pytest.raises(ShapeError):
        world._motion_guaranteed(q[:7], q[:7])
    with pytest.raises(ShapeError):
        world._motion_guaranteed(np.stack([q, q]), q)
    with pytest.raises(InvalidInputError):
        world._motion_guaranteed(q, q, floor=0.0)


def test_edges_option(erd_panda_robot):
    """motion_valid is guaranteed by default and equals _motion_guaranteed; "sampled" is the
    default only where no motion bound exists (coal meshes); bad values are rejected."""
    robot = erd_panda_robot
    w = CollisionWorld(robot, _panda_scene(), ignore_links=["panda_link0"])
    assert w.edges == "guaranteed"
    rng = np.random.default_rng(11)
    QA = rng.uniform(robot.sampling_lower, robot.sampling_upper, (30, robot.nq))
    QB = np.clip(QA + 0.3 * rng.normal(size=QA.shape), robot.sampling_lower, robot.sampling_upper)
    assert np.array_equal(w.motion_valid(QA, QB), w._motion_guaranteed(QA, QB)[0])
    pytest.importorskip("coal")
    assert CollisionWorld(robot, [], meshes="coal", self_collision=False).edges == "sampled"
    with pytest.raises(InvalidInputError, match="edges"):
        CollisionWorld(robot, [], meshes="coal", edges="guaranteed")
    with pytest.raises(InvalidInputError, match="edges"):
        CollisionWorld(robot, [], edges="dense")
