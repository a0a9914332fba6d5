"""Signed-distance kernels for robots among rounded convex shapes (mantis.planning); the boolean
queries (``in_collision``, ``motion_valid``, ``shapes_collide``) run in :mod:`.narrow`.

A shape set arrives packed: ``si`` (S, 8) int rows ``[node, v0, v1, n0, n1, e0, e1, kind]`` (the
robot node the shape is fixed to, −1 for the world; ranges of its core vertices, face normals
and edge directions in ``V``, ``N``, ``E``, each (·, 3) in the node frame; kind 1 for a box),
``sf`` (S, 8) rows ``[radius, bounding-sphere centre (3), bounding-sphere radius, box half
sizes (3)]``. ``pairs`` (P, 2) lists the shape pairs to test. World copies ``Vw, Nw, Ew`` and
``Cw`` (bounding-sphere centre, AABB) are refreshed from the FK of each q; ``distance_batch``
skips a pair whose bounding spheres prove it farther than the best distance so far.
"""
import math

import numpy as np

from ._jit import inline_kernel, kernel
from .distance import INF, gjk, sat_depth, segbox_dist, segseg_dist
from .forward import fk_all_nodes
from .narrow import _box_culled, _centres, _start, gjk_distance

@kernel
def pair_sd(sa, sb, si, sf, Vw, Nw, Ew, Cw, W, v):
    """Signed distance between packed shapes sa and sb (world copies)."""
    r = sf[sa, 0] + sf[sb, 0]
    na = si[sa, 2] - si[sa, 1]
    nb = si[sb, 2] - si[sb, 1]
    if na > 2 and nb <= 2:
        sa, sb = sb, sa
        na, nb = nb, na
    if na <= 2 and nb <= 2:
        d = segseg_dist(Vw[si[sa, 1]], Vw[si[sa, 2] - 1], Vw[si[sb, 1]], Vw[si[sb, 2] - 1])
        return d - r if d > 1e-12 else -r  # flat Minkowski difference: depth 0
    if na <= 2 and si[sb, 7] == 1:
        # segment/point vs box, in the box frame (axes: the box's world face normals)
        n0 = si[sb, 3]
        p = Vw[si[sa, 1]]
        q = Vw[si[sa, 2] - 1]
        cx = Cw[sb, 0]; cy = Cw[sb, 1]; cz = Cw[sb, 2]  # noqa: E702
        a0 = (p[0] - cx) * Nw[n0, 0] + (p[1] - cy) * Nw[n0, 1] + (p[2] - cz) * Nw[n0, 2]
        a1 = (p[0] - cx) * Nw[n0 + 1, 0] + (p[1] - cy) * Nw[n0 + 1, 1] + (p[2] - cz) * Nw[n0 + 1, 2]
        a2 = (p[0] - cx) * Nw[n0 + 2, 0] + (p[1] - cy) * Nw[n0 + 2, 1] + (p[2] - cz) * Nw[n0 + 2, 2]
        b0 = (q[0] - cx) * Nw[n0, 0] + (q[1] - cy) * Nw[n0, 1] + (q[2] - cz) * Nw[n0, 2]
        b1 = (q[0] - cx) * Nw[n0 + 1, 0] + (q[1] - cy) * Nw[n0 + 1, 1] + (q[2] - cz) * Nw[n0 + 1, 2]
        b2 = (q[0] - cx) * Nw[n0 + 2, 0] + (q[1] - cy) * Nw[n0 + 2, 1] + (q[2] - cz) * Nw[n0 + 2, 2]
        d = segbox_dist(a0, a1, a2, b0, b1, b2, sf[sb, 5], sf[sb, 6], sf[sb, 7], v)
        if d > 1e-12:
            return d - r
        d = -1.0
    else:
        d = gjk(Vw, si[sa, 1], si[sa, 2], Vw, si[sb, 1], si[sb, 2], W, v)
    if d >= 0.0:
        return d - r
    p = sat_depth(Vw, si[sa, 1], si[sa, 2], Nw, si[sa, 3], si[sa, 4], Ew, si[sa, 5], si[sa, 6],
                  Vw, si[sb, 1], si[sb, 2], Nw, si[sb, 3], si[sb, 4], Ew, si[sb, 5], si[sb, 6])
    return -(p + r)


@inline_kernel
def pose_shape(s, T, si, sf, V, N, E, Vw, Nw, Ew, Cw):
    """World copies of robot-fixed shape s (vertices, normals, edges, sphere centre, AABB) at
    the node poses T; a world shape is left as it is."""
    nd = si[s, 0]
    if nd < 0:
        return
    R = T[nd]
    for rng in range(3):
        if rng == 0:
            A = V; B = Vw; j0 = si[s, 1]; j1 = si[s, 2]  # noqa: E702
        elif rng == 1:
            A = N; B = Nw; j0 = si[s, 3]; j1 = si[s, 4]  # noqa: E702
        else:
            A = E; B = Ew; j0 = si[s, 5]; j1 = si[s, 6]  # noqa: E702
        for j in range(j0, j1):
            x = A[j, 0]
            y = A[j, 1]
            z = A[j, 2]
            B[j, 0] = R[0, 0] * x + R[0, 1] * y + R[0, 2] * z
            B[j, 1] = R[1, 0] * x + R[1, 1] * y + R[1, 2] * z
            B[j, 2] = R[2, 0] * x + R[2, 1] * y + R[2, 2] * z
            if rng == 0:
                B[j, 0] += R[0, 3]
                B[j, 1] += R[1, 3]
                B[j, 2] += R[2, 3]
    x = sf[s, 1]
    y = sf[s, 2]
    z = sf[s, 3]
    Cw[s, 0] = R[0, 0] * x + R[0, 1] * y + R[0, 2] * z + R[0, 3]
    Cw[s, 1] = R[1, 0] * x + R[1, 1] * y + R[1, 2] * z + R[1, 3]
    Cw[s, 2] = R[2, 0] * x + R[2, 1] * y + R[2, 2] * z + R[2, 3]
    _aabb(s, si, sf, Vw, Cw)


@kernel
def pose_shapes(q, fd, idd, T, si, sf, V, N, E, Vw, Nw, Ew, Cw):
    """FK of every node, then world copies of the robot-fixed shapes; returns the FK status."""
    st = fk_all_nodes(q, fd, idd, T)
    for s in range(si.shape[0]):
        pose_shape(s, T, si, sf, V, N, E, Vw, Nw, Ew, Cw)
    return st


@inline_kernel
def _aabb(s, si, sf, Vw, Cw):
    """Cw[s, 3:6] / Cw[s, 6:9]: the world axis-aligned bounds of shape s."""
    r = sf[s, 0]
    for c in range(3):
        lo = INF
        hi = -INF
        for j in range(si[s, 1], si[s, 2]):
            lo = min(lo, Vw[j, c])
            hi = max(hi, Vw[j, c])
        Cw[s, 3 + c] = lo - r
        Cw[s, 6 + c] = hi + r


@kernel
def scratch_init(fd, si, sf, V, N, E):
    """Scratch of the batch kernels: node poses T (F, 4, 4), world copies of the shapes
    (obstacles are already in the world) and their bounding-sphere centres Cw, and the
    distance routines' W (12, 3) and v (11,)."""
    Cw = np.empty((si.shape[0], 9))
    for s in range(si.shape[0]):
        Cw[s, 0] = sf[s, 1]
        Cw[s, 1] = sf[s, 2]
        Cw[s, 2] = sf[s, 3]
        _aabb(s, si, sf, V, Cw)
    return (np.empty((fd.shape[0], 4, 4)), V.copy(), N.copy(), E.copy(), Cw, np.empty((12, 3)),
            np.empty(11))


@kernel
def distance_batch(Q, fd, idd, si, sf, V, N, E, AP, AJ, HT, pairs, dout, pout):
    """dout[n] = the least signed distance over the pairs at Q[n], pout[n] = that pair's row.

    A pair is skipped when its bounding spheres (or a world box) prove it farther than the best
    so far; separated polytopes run GJK in the link frames with hill-climbing supports
    (:func:`.narrow.gjk_distance`, stopping once it proves the pair farther than the best);
    only segments (capsules, spheres) and penetrating pairs are moved to the world for their
    closed forms and the SAT depth."""
    T, Vw, Nw, Ew, Cw, W, v = scratch_init(fd, si, sf, V, N, E)
    for n in range(Q.shape[0]):
        st = fk_all_nodes(Q[n], fd, idd, T)
        if st:
            return st
        _centres(si, sf, T, Cw)
        best = INF
        bp = -1
        for p in range(pairs.shape[0]):
            a = pairs[p, 0]
            b = pairs[p, 1]
            dx = Cw[a, 0] - Cw[b, 0]
            dy = Cw[a, 1] - Cw[b, 1]
            dz = Cw[a, 2] - Cw[b, 2]
            if math.sqrt(dx * dx + dy * dy + dz * dz) - sf[a, 4] - sf[b, 4] >= best:
                continue  # a lower bound already above the best
            r = sf[a, 0] + sf[b, 0]
            if best < INF and _box_culled(a, b, si, sf, N, Cw, best):
                continue
            if si[a, 2] - si[a, 1] > 2 and si[b, 2] - si[b, 1] > 2:
                vx, vy, vz = _start(a, b, si, sf, N, Cw)
                dc = gjk_distance(a, b, best + r, vx, vy, vz, si, V, AP, AJ, HT, T, W, v)
                if dc >= 0.0:
                    d = dc - r
                    if d < best:
                        best = d
                        bp = p
                    continue
            pose_shape(a, T, si, sf, V, N, E, Vw, Nw, Ew, Cw)
            pose_shape(b, T, si, sf, V, N, E, Vw, Nw, Ew, Cw)
            d = pair_sd(a, b, si, sf, Vw, Nw, Ew, Cw, W, v)
            if d < best:
                best = d
                bp = p
        dout[n] = best
        pout[n] = bp
    return 0


@kernel
def shape_pair_sd(Va, Na, Ea, ra, Vb, Nb, Eb, rb):
    """Signed distance of two shapes given as world arrays (the public pairwise function)."""
    W = np.empty((12, 3))
    v = np.empty(11)
    d = gjk(Va, 0, Va.shape[0], Vb, 0, Vb.shape[0], W, v)
    if d >= 0.0:
        return d - ra - rb
    p = sat_depth(Va, 0, Va.shape[0], Na, 0, Na.shape[0], Ea, 0, Ea.shape[0],
                  Vb, 0, Vb.shape[0], Nb, 0, Nb.shape[0], Eb, 0, Eb.shape[0])
    return -(p + ra + rb)


@kernel
def packed_pair_sd(si, sf, V, N, E):
    """Signed distance of packed shapes 0 and 1 (world-fixed), through the dispatching path."""
    W = np.empty((12, 3))
    v = np.empty(11)
    Cw = np.empty((2, 9))
    for s in range(2):
        for j in range(3):
            Cw[s, j] = sf[s, 1 + j]
        _aabb(s, si, sf, V, Cw)
    return pair_sd(0, 1, si, sf, V, N, E, Cw, W, v)
