"""Obstacles grown by position uncertainty: the polytope contains obstacle ⊕ ellipse (dense
samples of the sweep), the support function against brute force, the error bound against a
lower bound from dense directions, and plans that keep the ellipse off the obstacles."""
import numpy as np
import pytest
from scipy.stats import chi2

from mantis.errors import InvalidInputError, ShapeError
from mantis.planning import box, box2d, capsule, sphere, visibility_plan
from mantis.uncertainty import chi2_scale, grow_obstacle, uncertain_obstacles

SQ = np.array([[0.0, 0], [1, 0], [1.2, 0.8], [0.3, 1.1]])
S2 = np.array([[0.04, 0.015], [0.015, 0.01]])
S3 = np.array([[0.01, 0.004, 0.0], [0.004, 0.02, 0.003], [0.0, 0.003, 0.03]])


def _polygon_samples(P, rng, n):
    """Points of a convex polygon: random convex combinations and its boundary."""
    w = rng.dirichlet(np.ones(len(P)), n)
    t = rng.random(n)[:, None]
    k = rng.integers(len(P), size=n)
    edge = (1 - t) * P[k] + t * P[(k + 1) % len(P)]
    return np.vstack([w @ P, edge, P])


def _ellipse_samples(S, chi, rng, n):
    """Points of {e : eᵀ S⁻¹ e ≤ χ²}: its boundary and its interior."""
    L = np.linalg.cholesky(S)
    z = rng.normal(size=(n, len(S)))
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    z = np.vstack([z, z * rng.random((n, 1)) ** 0.5])
    return chi * z @ L.T


def test_chi2_scale_is_the_chi2_quantile():
    for d in (2, 3):
        for p in (0.5, 0.95, 0.999):
            assert np.isclose(chi2_scale(p, d) ** 2, chi2.ppf(p, d), rtol=1e-12)


def test_polygon_grown_contains_the_sweep_and_support_is_exact():
    rng = np.random.default_rng(0)
    g = grow_obstacle(SQ, S2, level=0.99)
    O = _polygon_samples(SQ, rng, 400)
    E = _ellipse_samples(S2, g.chi, rng, 400)
    X = (O[:, None, :] + E[None, :, :]).reshape(-1, 2)
    assert g.contains(X, tol=0.0).all()
    # support: brute force over the vertices ⊕ a dense ellipse boundary, from below and close
    u = rng.normal(size=(50, 2))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    a = np.linspace(0, 2 * np.pi, 20001)
    Eb = g.chi * np.stack([np.cos(a), np.sin(a)], 1) @ np.linalg.cholesky(S2).T
    brute = (SQ @ u.T).max(0) + (Eb @ u.T).max(0)
    h = g.support(u)
    assert np.all(brute <= h + 1e-12) and np.allclose(brute, h, atol=1e-8)


def test_error_bound_holds_and_meets_the_tolerance():
    g = grow_obstacle(SQ, S2, tol=1e-3)
    a = np.linspace(0, 2 * np.pi, 200001)
    u = np.stack([np.cos(a), np.sin(a)], 1)
    # dist(v, K) ≥ uᵀv − h(u) for every unit u: the largest is (up to sampling) the distance
    lower = (g.vertices @ u.T - g.support(u)).max()
    assert 0 < lower <= g.error + 1e-12 and g.error <= 1e-3
    assert lower > 0.2 * g.error           # the bound is tight in 2-D


@pytest.mark.parametrize("shape", [sphere(0.3, [0.5, 0, 0]), box([0.6, 0.4, 0.2]),
                                   capsule(0.1, 0.5)], ids=["sphere", "box", "capsule"])
def test_3d_grown_shapes_contain_the_sweep(shape):
    rng = np.random.default_rng(1)
    g = grow_obstacle(shape, S3, tol=0.05)
    w = rng.dirichlet(np.ones(len(shape.vertices)), 300)
    d = rng.normal(size=(300, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    O = np.vstack([w @ shape.vertices, shape.vertices]) + shape.radius * np.vstack(
        [d, d[:len(shape.vertices)]])
    E = _ellipse_samples(S3, g.chi, rng, 200)
    X = (O[:, None, :] + E[None, :, :]).reshape(-1, 3)
    assert g.contains(X, tol=0.0).all()
    u = _ellipse_samples(np.eye(3), 1.0, rng, 30)[:30]
    Eb = _ellipse_samples(S3, g.chi, rng, 100000)[:100000]
    brute = (shape.vertices @ u.T).max(0) + shape.radius + (Eb @ u.T).max(0)
    assert np.all(brute <= g.support(u) + 1e-12) and np.allclose(brute, g.support(u), atol=2e-3)
    lower = (g.vertices @ u.T - g.support(u)).max()
    assert lower <= g.error
    assert g.shape().kind == "convex"


def test_planar_error_about_3d_shapes_grows_the_footprint():
    g = grow_obstacle(box2d(0, 0, 1, 1), S2)
    s = g.shape()
    assert np.isclose(s.vertices[:, 2].min(), -0.5) and np.isclose(s.vertices[:, 2].max(), 0.5)
    ref = grow_obstacle([[0, 0], [1, 0], [1, 1], [0, 1]], S2)
    assert np.allclose(g.support(np.eye(2)), ref.support(np.eye(2)))


def test_plan_among_grown_obstacles_keeps_the_ellipse_off():
    polys = [np.array([[1.0, -1], [2, -1], [2, 0.6], [1, 0.6]]),
             np.array([[3.0, -0.4], [4, -0.4], [4, 2], [3, 2]])]
    S = np.array([[0.02, 0.0], [0.0, 0.002]])
    grown = uncertain_obstacles(polys, S, level=0.95)
    res = visibility_plan(grown, [0, 0], [5, 0.5], bounds=(-1, -2, 6, 3))
    assert res.success
    chi = chi2_scale(0.95, 2)
    a = np.linspace(0, 2 * np.pi, 721)
    Eb = chi * np.stack([np.cos(a), np.sin(a)], 1) @ np.linalg.cholesky(S).T
    t = np.linspace(0, 1, 200)[:, None]
    pts = np.vstack([(1 - t) * p + t * q for p, q in zip(res.path[:-1], res.path[1:])])
    X = (pts[:, None, :] + Eb[None]).reshape(-1, 2)
    for P in polys:     # no ellipse point strictly inside an obstacle
        N = np.stack([np.roll(P, -1, 0)[:, 1] - P[:, 1], P[:, 0] - np.roll(P, -1, 0)[:, 0]], 1)
        inside = np.einsum("nkj,kj->nk", X[:, None, :] - P[None], N) < -1e-9
        assert not inside.all(1).any()


def test_bad_covariance_and_obstacles():
    for bad in ([[1.0, 0.5], [0.0, 1.0]], [[1.0, 0], [0, -1.0]], [[1.0, 0], [0, 0.0]],
                [[np.nan, 0], [0, 1.0]]):
        with pytest.raises(InvalidInputError, match="cov"):
            grow_obstacle(SQ, bad)
    with pytest.raises(ShapeError, match="cov"):
        grow_obstacle(SQ, np.eye(4))
    with pytest.raises(ShapeError, match="cov"):
        grow_obstacle(SQ, np.eye(3))
    with pytest.raises(InvalidInputError, match="level"):
        grow_obstacle(SQ, S2, level=1.0)
    with pytest.raises(InvalidInputError, match="obstacle"):
        grow_obstacle([[0, 0], [1, 1], [2, 2]], S2)
    with pytest.raises(ShapeError, match=r"obstacles\[1\]"):
        uncertain_obstacles([SQ, [[0, 0], [1, 1]]], S2)
    with pytest.raises(InvalidInputError, match="scale"):
        grow_obstacle(SQ, S2, scale=-1.0)
