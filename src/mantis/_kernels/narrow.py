"""Boolean narrow phase: is a pair of rounded convex shapes closer than a margin? (mantis.planning)

Shapes arrive packed as in :mod:`.collision` (``si``, ``sf``, core vertices ``V`` in the frame of
the node a shape is fixed to, or in the world for node −1), with the hull vertex graphs as CSR
over the rows of ``V``: the neighbours of vertex j are ``AJ[AP[j]:AP[j + 1]]`` (global rows).

Nothing is moved to the world: the support of a link-fixed shape in a world direction d rotates
d into the link frame, finds the extreme vertex there (hill-climbing on the vertex graph from the
shape's previous support vertex for large hulls, a scan for small cores) and maps that one
vertex to the world.

A pair is first culled by bounding spheres, in one branch-free pass over all pairs, then (for
the pairs left) by the exact distance from the link shape's sphere to a world box. Then GJK on the Minkowski difference D = core_a ⊖ core_b with two early
exits against the threshold τ = margin + r_a + r_b: every support point w in direction −v proves
dist ≥ v·w / |v| (free as soon as that exceeds τ), and every simplex point v proves dist ≤ |v|
(a hit as soon as |v| ≤ τ); the origin inside the simplex is a hit. No penetration depth is ever
computed. Each pair keeps its last direction v across the configurations of one call (a batch,
the points of an edge): consecutive configurations usually separate along nearly the same
direction, so most free pairs exit after the first pair of supports. When GJK neither proves
nor disproves within its iteration budget, or converges to within rounding of τ, the pair counts
as a hit (conservative).
"""
import math

import numpy as np

from ._jit import inline_kernel, kernel
from .forward import fk_all_nodes
from .status import NONFINITE

#: cores with more vertices than this hill-climb on their vertex graph (when they have one)
HILL_MIN = 16
#: cells per cube-face side of the start-vertex tables (6 · CUBE² directions per hull)
CUBE = 4
#: warm-start GJK from each pair's previous direction in batches (random q: no coherence) and
#: along edges (consecutive points close)
WARM_BATCH = False
WARM_EDGE = True


@inline_kernel
def _cell(x, y, z):
    """The cube-map cell (0 .. 6·CUBE² − 1) of direction (x, y, z): the face of its largest
    component, then a CUBE × CUBE grid over the other two divided by it."""
    ax = abs(x)
    ay = abs(y)
    az = abs(z)
    if ax >= ay and ax >= az:
        f = 0 if x >= 0.0 else 1
        m = ax
        u = y
        w = z
    elif ay >= az:
        f = 2 if y >= 0.0 else 3
        m = ay
        u = x
        w = z
    else:
        f = 4 if z >= 0.0 else 5
        m = az
        u = x
        w = y
    if m <= 0.0:
        return 0
    iu = min(int((u / m + 1.0) * (0.5 * CUBE)), CUBE - 1)
    iw = min(int((w / m + 1.0) * (0.5 * CUBE)), CUBE - 1)
    return (f * CUBE + iu) * CUBE + iw


@inline_kernel
def _seg(ax, ay, az, bx, by, bz):
    """Nearest point to the origin on segment ab: (x, y, z, t) with t = 0 at a, 1 at b."""
    ex = bx - ax
    ey = by - ay
    ez = bz - az
    L = ex * ex + ey * ey + ez * ez
    t = -(ax * ex + ay * ey + az * ez) / L if L > 1e-300 else 0.0
    t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
    return ax + t * ex, ay + t * ey, az + t * ez, t


@kernel
def _tri(W, i, j, k):
    """Nearest point to the origin on triangle W[i] W[j] W[k] by its Voronoi regions (Ericson,
    Real-Time Collision Detection 5.1.5): (x, y, z, mask) with mask the kept corners (1: i,
    2: j, 4: k)."""
    ax = W[i, 0]; ay = W[i, 1]; az = W[i, 2]  # noqa: E702
    bx = W[j, 0]; by = W[j, 1]; bz = W[j, 2]  # noqa: E702
    cx = W[k, 0]; cy = W[k, 1]; cz = W[k, 2]  # noqa: E702
    abx = bx - ax; aby = by - ay; abz = bz - az  # noqa: E702
    acx = cx - ax; acy = cy - ay; acz = cz - az  # noqa: E702
    d1 = -(abx * ax + aby * ay + abz * az)
    d2 = -(acx * ax + acy * ay + acz * az)
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az, 1
    d3 = -(abx * bx + aby * by + abz * bz)
    d4 = -(acx * bx + acy * by + acz * bz)
    if d3 >= 0.0 and d4 <= d3:
        return bx, by, bz, 2
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        t = d1 / (d1 - d3) if d1 - d3 > 0.0 else 0.0
        return ax + t * abx, ay + t * aby, az + t * abz, 3
    d5 = -(abx * cx + aby * cy + abz * cz)
    d6 = -(acx * cx + acy * cy + acz * cz)
    if d6 >= 0.0 and d5 <= d6:
        return cx, cy, cz, 4
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        t = d2 / (d2 - d6) if d2 - d6 > 0.0 else 0.0
        return ax + t * acx, ay + t * acy, az + t * acz, 5
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and d4 - d3 >= 0.0 and d5 - d6 >= 0.0:
        den = (d4 - d3) + (d5 - d6)
        t = (d4 - d3) / den if den > 0.0 else 0.0
        return bx + t * (cx - bx), by + t * (cy - by), bz + t * (cz - bz), 6
    den = va + vb + vc
    if den > 1e-300:
        v = vb / den
        w = vc / den
        return ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w, 7
    # a degenerate (flat) triangle: the nearest of its edges
    x, y, z, t = _seg(ax, ay, az, bx, by, bz)
    best = x * x + y * y + z * z
    rx, ry, rz, m = x, y, z, 3
    x, y, z, t = _seg(ax, ay, az, cx, cy, cz)
    if x * x + y * y + z * z < best:
        best = x * x + y * y + z * z
        rx, ry, rz, m = x, y, z, 5
    x, y, z, t = _seg(bx, by, bz, cx, cy, cz)
    if x * x + y * y + z * z < best:
        rx, ry, rz, m = x, y, z, 6
    return rx, ry, rz, m


@inline_kernel
def _keep(W, m, i, j, k):
    """Rewrite W[0:n] to the corners i, j, k selected by mask m (bits 1, 2, 4); returns n."""
    n = 0
    for b in range(3):
        if m & (1 << b):
            src = i if b == 0 else (j if b == 1 else k)
            W[n, 0] = W[src, 0]
            W[n, 1] = W[src, 1]
            W[n, 2] = W[src, 2]
            n += 1
    return n


@inline_kernel
def _side(W, i, j, k, l):
    """Is the origin on the far side of the plane of face ijk from corner l (or on it)?"""
    ux = W[j, 0] - W[i, 0]; uy = W[j, 1] - W[i, 1]; uz = W[j, 2] - W[i, 2]  # noqa: E702
    wx = W[k, 0] - W[i, 0]; wy = W[k, 1] - W[i, 1]; wz = W[k, 2] - W[i, 2]  # noqa: E702
    nx = uy * wz - uz * wy
    ny = uz * wx - ux * wz
    nz = ux * wy - uy * wx
    sp = -(nx * W[i, 0] + ny * W[i, 1] + nz * W[i, 2])
    sd = nx * (W[l, 0] - W[i, 0]) + ny * (W[l, 1] - W[i, 1]) + nz * (W[l, 2] - W[i, 2])
    return sp * sd <= 0.0


@kernel
def closest_on_simplex(W, k, v):
    """Nearest point to the origin of conv(W[:k]) (k ≤ 4) into v[0:3]; W[:k] is reduced to the
    corners of the feature that holds it (returns their number; 4: the origin is inside)."""
    if k == 1:
        v[0] = W[0, 0]; v[1] = W[0, 1]; v[2] = W[0, 2]  # noqa: E702
        return 1
    if k == 2:
        x, y, z, t = _seg(W[0, 0], W[0, 1], W[0, 2], W[1, 0], W[1, 1], W[1, 2])
        v[0] = x; v[1] = y; v[2] = z  # noqa: E702
        if t <= 0.0:
            return 1
        if t >= 1.0:
            W[0, 0] = W[1, 0]; W[0, 1] = W[1, 1]; W[0, 2] = W[1, 2]  # noqa: E702
            return 1
        return 2
    if k == 3:
        x, y, z, m = _tri(W, 0, 1, 2)
        v[0] = x; v[1] = y; v[2] = z  # noqa: E702
        return _keep(W, m, 0, 1, 2)
    best = np.inf
    bm = 0
    bf = -1
    bx = by = bz = 0.0
    for f in range(4):  # face f leaves out corner f
        i = 1 if f == 0 else 0
        j = 2 if f <= 1 else 1
        kk = 3 if f <= 2 else 2
        if _side(W, i, j, kk, f):
            x, y, z, m = _tri(W, i, j, kk)
            d = x * x + y * y + z * z
            if d < best:
                best = d
                bm = m
                bf = f
                bx, by, bz = x, y, z
    if bf < 0:
        return 4
    v[0] = bx; v[1] = by; v[2] = bz  # noqa: E702
    i = 1 if bf == 0 else 0
    j = 2 if bf <= 1 else 1
    kk = 3 if bf <= 2 else 2
    return _keep(W, bm, i, j, kk)


@inline_kernel
def _support(s, dx, dy, dz, si, V, AP, AJ, HT, T):
    """World point of shape s's core that is extreme in the world direction (dx, dy, dz); a
    large hull climbs from the vertex its table HT[s] holds for the direction's cube cell."""
    nd = si[s, 0]
    v0 = si[s, 1]
    v1 = si[s, 2]
    if nd >= 0:
        lx = T[nd, 0, 0] * dx + T[nd, 1, 0] * dy + T[nd, 2, 0] * dz
        ly = T[nd, 0, 1] * dx + T[nd, 1, 1] * dy + T[nd, 2, 1] * dz
        lz = T[nd, 0, 2] * dx + T[nd, 1, 2] * dy + T[nd, 2, 2] * dz
    else:
        lx = dx
        ly = dy
        lz = dz
    if v1 - v0 > HILL_MIN and AP[v1] > AP[v0]:
        k = HT[s, _cell(lx, ly, lz)]
        best = V[k, 0] * lx + V[k, 1] * ly + V[k, 2] * lz
        moved = True
        while moved:
            moved = False
            for e in range(AP[k], AP[k + 1]):
                j = AJ[e]
                t = V[j, 0] * lx + V[j, 1] * ly + V[j, 2] * lz
                if t > best:
                    best = t
                    k = j
                    moved = True
    else:
        k = v0
        best = V[v0, 0] * lx + V[v0, 1] * ly + V[v0, 2] * lz
        for j in range(v0 + 1, v1):
            t = V[j, 0] * lx + V[j, 1] * ly + V[j, 2] * lz
            if t > best:
                best = t
                k = j
    x = V[k, 0]
    y = V[k, 1]
    z = V[k, 2]
    if nd >= 0:
        return (T[nd, 0, 0] * x + T[nd, 0, 1] * y + T[nd, 0, 2] * z + T[nd, 0, 3],
                T[nd, 1, 0] * x + T[nd, 1, 1] * y + T[nd, 1, 2] * z + T[nd, 1, 3],
                T[nd, 2, 0] * x + T[nd, 2, 1] * y + T[nd, 2, 2] * z + T[nd, 2, 3])
    return x, y, z


@inline_kernel
def _known(W, k, wx, wy, wz, vv):
    """True when the support point w is (to rounding, |v|² = vv) one of the simplex's W[:k]:
    GJK can make no more progress."""
    for j in range(k):
        ex = W[j, 0] - wx
        ey = W[j, 1] - wy
        ez = W[j, 2] - wz
        if ex * ex + ey * ey + ez * ez <= 1e-26 + 1e-20 * vv:
            return True
    return False


@kernel
def gjk_hit(a, b, tau, vx, vy, vz, si, V, AP, AJ, HT, T, W, v, dv):
    """True when the cores of shapes a and b are within ``tau`` of each other (GJK with early
    exits, see module), starting from direction v (any nonzero vector); the last direction is
    left in dv[0:3] for a warm start."""
    tt = tau * tau
    k = 0
    hit = True
    for _ in range(64):
        vv = vx * vx + vy * vy + vz * vz
        if vv < 1e-24:
            break  # the origin is on the simplex
        ax, ay, az = _support(a, -vx, -vy, -vz, si, V, AP, AJ, HT, T)
        bx, by, bz = _support(b, vx, vy, vz, si, V, AP, AJ, HT, T)
        wx = ax - bx
        wy = ay - by
        wz = az - bz
        vw = vx * wx + vy * wy + vz * wz
        if vw > 0.0 and vw * vw > tt * vv:
            hit = False  # the plane ⟂ v through w separates by more than tau
            break
        if k > 0 and vv - vw <= 1e-12 * vv:
            break  # converged to within rounding of tau: conservative hit
        if _known(W, k, wx, wy, wz, vv):
            break
        W[k, 0] = wx
        W[k, 1] = wy
        W[k, 2] = wz
        k = closest_on_simplex(W, k + 1, v)
        vx = v[0]
        vy = v[1]
        vz = v[2]
        if k == 4 or vx * vx + vy * vy + vz * vz <= tt:
            break  # the origin is inside, or a point of D is within tau
    dv[0] = vx
    dv[1] = vy
    dv[2] = vz
    return hit


@kernel
def gjk_distance(a, b, bound, vx, vy, vz, si, V, AP, AJ, HT, T, W, v):
    """Distance between the cores of shapes a and b when it is below ``bound`` (to a relative
    1e-10); a value ≥ ``bound`` (a proven lower bound) once a support plane shows it is not;
    −1 when the cores meet. Starts from direction v (nonzero). Every simplex point is an upper
    bound and the least one is returned: rounding can make GJK cycle between two simplices near
    convergence."""
    bb = bound * bound
    k = 0
    ub = np.inf
    vv = vx * vx + vy * vy + vz * vz
    for _ in range(128):
        if k > 0:
            if vv < 1e-24:
                return -1.0  # the origin is on the simplex: the cores meet (the depth decides)
            ub = min(ub, math.sqrt(vv))
        ax, ay, az = _support(a, -vx, -vy, -vz, si, V, AP, AJ, HT, T)
        bx, by, bz = _support(b, vx, vy, vz, si, V, AP, AJ, HT, T)
        wx = ax - bx
        wy = ay - by
        wz = az - bz
        vw = vx * wx + vy * wy + vz * wz
        if vw > 0.0 and vw * vw >= bb * vv:
            return vw / math.sqrt(vv)  # a separating plane at least ``bound`` away
        if k > 0 and vv - vw <= 1e-10 * vv:
            return ub  # converged: |v| − dist ≤ 1e-10 |v|
        if _known(W, k, wx, wy, wz, vv):
            return ub  # no new support point: v is the nearest point
        W[k, 0] = wx
        W[k, 1] = wy
        W[k, 2] = wz
        k = closest_on_simplex(W, k + 1, v)
        if k == 4:
            return -1.0
        vx = v[0]
        vy = v[1]
        vz = v[2]
        vv = vx * vx + vy * vy + vz * vz
    return ub


@inline_kernel
def _centres(si, sf, T, Cw):
    """World bounding-sphere centres of the link-fixed shapes (world shapes keep theirs)."""
    for s in range(si.shape[0]):
        nd = si[s, 0]
        if nd < 0:
            continue
        x = sf[s, 1]
        y = sf[s, 2]
        z = sf[s, 3]
        for c in range(3):
            Cw[s, c] = T[nd, c, 0] * x + T[nd, c, 1] * y + T[nd, c, 2] * z + T[nd, c, 3]


@inline_kernel
def _box_culled(a, b, si, sf, N, Cw, margin):
    """True when b is a world box farther than ``margin`` from a's bounding sphere."""
    if si[b, 0] >= 0 or si[b, 7] != 1:
        return False
    n0 = si[b, 3]
    dx = Cw[a, 0] - Cw[b, 0]
    dy = Cw[a, 1] - Cw[b, 1]
    dz = Cw[a, 2] - Cw[b, 2]
    g = 0.0
    for c in range(3):
        t = abs(dx * N[n0 + c, 0] + dy * N[n0 + c, 1] + dz * N[n0 + c, 2]) - sf[b, 5 + c]
        if t > 0.0:
            g += t * t
    R = sf[a, 4] + sf[b, 0] + margin
    return g > R * R


@kernel
def scratch(fd, si, sf, npairs):
    """Per-call scratch: node poses T, sphere centres Cw (world shapes' already set), pair
    directions D (zero: no warm start yet), GJK's W (12, 3), v (11,), dv (3,), pair gaps F."""
    S = si.shape[0]
    Cw = np.empty((S, 3))
    for s in range(S):
        Cw[s, 0] = sf[s, 1]
        Cw[s, 1] = sf[s, 2]
        Cw[s, 2] = sf[s, 3]
    return (np.empty((max(fd.shape[0], 1), 4, 4)), Cw, np.zeros((npairs, 3)), np.empty((12, 3)),
            np.empty(11), np.empty(3), np.empty(npairs))


@inline_kernel
def _start(a, b, si, sf, N, Cw):
    """A first GJK direction for pair (a, b): from the nearest point of a world box to a's
    sphere centre (when outside), else between the sphere centres."""
    vx = Cw[a, 0] - Cw[b, 0]
    vy = Cw[a, 1] - Cw[b, 1]
    vz = Cw[a, 2] - Cw[b, 2]
    if si[b, 0] < 0 and si[b, 7] == 1:
        n0 = si[b, 3]
        ox = 0.0
        oy = 0.0
        oz = 0.0
        for c in range(3):
            t = vx * N[n0 + c, 0] + vy * N[n0 + c, 1] + vz * N[n0 + c, 2]
            h = sf[b, 5 + c]
            e = t - h if t > h else (t + h if t < -h else 0.0)
            ox += e * N[n0 + c, 0]
            oy += e * N[n0 + c, 1]
            oz += e * N[n0 + c, 2]
        if ox * ox + oy * oy + oz * oz > 1e-24:
            return ox, oy, oz
    if vx * vx + vy * vy + vz * vz < 1e-24:
        return 1.0, 0.0, 0.0
    return vx, vy, vz


@kernel
def collides_posed(pairs, si, sf, V, N, AP, AJ, HT, margin, T, Cw, D, W, v, dv, F, warm):
    """True when any listed pair is closer than ``margin`` at the node poses T; ``warm``:
    start each pair's GJK from its direction of the previous call (kept in D). F (P,) is
    scratch: a first, branch-free pass stores each pair's sphere gap there (a mispredicted
    branch per pair would cost more than the test), then only the pairs it keeps go on."""
    _centres(si, sf, T, Cw)
    for p in range(pairs.shape[0]):
        a = pairs[p, 0]
        b = pairs[p, 1]
        dx = Cw[a, 0] - Cw[b, 0]
        dy = Cw[a, 1] - Cw[b, 1]
        dz = Cw[a, 2] - Cw[b, 2]
        R = sf[a, 4] + sf[b, 4] + margin
        F[p] = dx * dx + dy * dy + dz * dz - R * R
    for p in range(pairs.shape[0]):
        if F[p] > 0.0:
            continue
        a = pairs[p, 0]
        b = pairs[p, 1]
        if _box_culled(a, b, si, sf, N, Cw, margin):
            continue
        vx = D[p, 0]
        vy = D[p, 1]
        vz = D[p, 2]
        if not warm or vx * vx + vy * vy + vz * vz < 1e-24:
            vx, vy, vz = _start(a, b, si, sf, N, Cw)
        hit = gjk_hit(a, b, margin + sf[a, 0] + sf[b, 0], vx, vy, vz, si, V, AP, AJ, HT, T,
                      W, v, dv)
        if warm:
            D[p, 0] = dv[0]
            D[p, 1] = dv[1]
            D[p, 2] = dv[2]
        if hit:
            return True
    return False


@kernel
def collides_batch(Q, fd, idd, si, sf, V, N, AP, AJ, HT, pairs, margin, out):
    """out[n] = 1 if configuration Q[n] puts any listed pair closer than ``margin``; status
    NONFINITE for a non-finite q, ZERO_QUAT for a zero quaternion."""
    T, Cw, D, W, v, dv, F = scratch(fd, si, sf, pairs.shape[0])
    for n in range(Q.shape[0]):
        st = fk_all_nodes(Q[n], fd, idd, T)
        if st:
            return st
        out[n] = collides_posed(pairs, si, sf, V, N, AP, AJ, HT, margin, T, Cw, D, W, v, dv,
                                F, WARM_BATCH)
    return 0


@kernel
def motions_batch(QA, QB, step, fd, idd, si, sf, V, N, AP, AJ, HT, pairs, margin, out, counts):
    """out[m] = 1 if the straight joint-space segment QA[m] → QB[m] collides at any of its
    n = ceil(|QB − QA| / step) sample points q(i/n), i = 1..n (the end first, then in order);
    counts[m] = configurations checked. Pair directions are warm-started along each edge."""
    T, Cw, D, W, v, dv, F = scratch(fd, si, sf, pairs.shape[0])
    nq = QA.shape[1]
    q = np.empty(nq)
    for m in range(QA.shape[0]):
        L2 = 0.0
        for j in range(nq):
            L2 += (QB[m, j] - QA[m, j]) ** 2
        L = math.sqrt(L2)
        if not math.isfinite(L):
            return NONFINITE
        ns = max(1, int(math.ceil(L / step - 1e-12)))
        hit = False
        c = 0
        D[:] = 0.0
        for i in range(ns):
            t = 1.0 if i == 0 else i / ns
            for j in range(nq):
                q[j] = QA[m, j] + t * (QB[m, j] - QA[m, j])
            st = fk_all_nodes(q, fd, idd, T)
            if st:
                return st
            c += 1
            if collides_posed(pairs, si, sf, V, N, AP, AJ, HT, margin, T, Cw, D, W, v, dv,
                              F, WARM_EDGE):
                hit = True
                break
        out[m] = hit
        counts[m] = c
    return 0


@kernel
def world_pair_hit(si, sf, V, N, AP, AJ, HT, margin):
    """True when world-fixed packed shapes 0 and 1 are closer than ``margin``."""
    T, Cw, D, W, v, dv, F = scratch(np.empty((0, 1)), si, sf, 1)
    pairs = np.zeros((1, 2), dtype=np.int64)
    pairs[0, 1] = 1
    return collides_posed(pairs, si, sf, V, N, AP, AJ, HT, margin, T, Cw, D, W, v, dv, F, False)


@kernel
def support_index(s, d, si, V, AP, AJ, HT):
    """(tests) The row of V that world-fixed shape s reaches as its support in direction d."""
    T = np.empty((1, 4, 4))
    x, y, z = _support(s, d[0], d[1], d[2], si, V, AP, AJ, HT, T)
    for j in range(si[s, 1], si[s, 2]):
        if V[j, 0] == x and V[j, 1] == y and V[j, 2] == z:
            return j
    return -1
