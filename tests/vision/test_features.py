"""Harris corners and Hough lines against OpenCV and scikit-image (the oracles) and against
synthetic images whose corners and lines are known; SIFT and checkerboards through OpenCV."""
import numpy as np
import pytest

import mantis as mt
from mantis.errors import InvalidInputError, ShapeError
from mantis.vision import (CheckerboardStatus, find_checkerboard, harris, harris_corners,
                           hough_lines, hough_transform, sift)

cv2 = pytest.importorskip("cv2")
skimage = pytest.importorskip("skimage")
from skimage import data, feature, transform  # noqa: E402


def _random_image(rng, shape=(40, 50)):
    return rng.random(shape).astype(np.float32)


# ------------------------------------------------------------------------------ Harris
@pytest.mark.parametrize("aperture, block", [(3, 2), (3, 3), (5, 4), (7, 3)])
def test_harris_equals_opencv(rng, aperture, block):
    """cv2.cornerHarris sums its box and scales Sobel by 1/(2^(a−1) block): R_cv = 16^(a−2) R;
    both use BORDER_REFLECT_101 (scipy "mirror"). OpenCV computes in float32."""
    img = _random_image(rng)
    R = harris(img, k=0.04, block=block, aperture=aperture)
    C = cv2.cornerHarris(img, block, aperture, 0.04).astype(np.float64)
    np.testing.assert_allclose(16.0 ** (aperture - 2) * R, C, rtol=0, atol=2e-6 * np.abs(C).max())


def test_harris_equals_opencv_on_a_uint8_photograph():
    img = data.camera()[::2, ::2].copy()          # uint8: both scale it by 1/255
    R = harris(img, k=0.05, block=3)
    C = cv2.cornerHarris(img, 3, 3, 0.05).astype(np.float64)
    np.testing.assert_allclose(16.0 * R, C, rtol=0, atol=2e-6 * np.abs(C).max())


@pytest.mark.parametrize("sigma", [0.7, 1.0, 2.0])
def test_harris_equals_skimage(rng, sigma):
    """skimage: unscaled ndi.sobel (a unit ramp gives 8) and a Gaussian window, zero border:
    R_sk = 8⁴ R."""
    for img in (rng.random((30, 41)), data.camera()[100:200, 150:260]):
        R = harris(img, k=0.05, sigma=sigma, border="constant")
        S = feature.corner_harris(img, method="k", k=0.05, sigma=sigma)
        np.testing.assert_allclose(8.0 ** 4 * R, S, rtol=0, atol=1e-12 * np.abs(S).max())


def test_corners_of_a_checkerboard():
    """skimage.data.checkerboard(): 8 × 8 squares of 25 px, so the 7 × 7 inner corners lie
    between pixels at 24.5 + 25 k."""
    img = data.checkerboard()
    uv = harris_corners(img, sigma=1.0, min_distance=5)
    g = 24.5 + 25.0 * np.arange(7)
    truth = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    assert len(uv) == 49
    d = np.linalg.norm(uv[:, None] - truth[None], axis=-1)
    assert d.min(axis=1).max() < 0.05 and len(set(d.argmin(axis=1))) == 49


def _render(f, shape=(90, 90), ss=8):
    """The image of an intensity f(u, v) ∈ [0, 1] averaged over ss × ss samples per pixel."""
    H, W = shape
    o = (np.arange(ss) + 0.5) / ss - 0.5
    v, u = np.mgrid[0:H, 0:W]
    uu = np.broadcast_to(u[..., None, None] + o[:, None], (H, W, ss, ss))
    vv = np.broadcast_to(v[..., None, None] + o[None, :], (H, W, ss, ss))
    return f(uu, vv).mean(axis=(-2, -1))


def _rotated(c, angle):
    ca, sa = np.cos(angle), np.sin(angle)
    to_local = lambda u, v: (ca * (u - c[0]) + sa * (v - c[1]),  # noqa: E731
                             -sa * (u - c[0]) + ca * (v - c[1]))
    to_image = lambda xy: xy @ np.array([[ca, -sa], [sa, ca]]).T + c  # noqa: E731
    return to_local, to_image


@pytest.mark.parametrize("angle", [0.3, 0.6, -0.2])
def test_corners_of_rotated_squares(angle):
    """A white square on black: four L-corners. Harris peaks sit inside an L-corner by about
    the window's width (the response needs both gradients), along its bisector."""
    c = np.array([45.3, 43.7])
    to_local, to_image = _rotated(c, angle)

    def f(u, v):
        x, y = to_local(u, v)
        return ((np.abs(x) <= 20) & (np.abs(y) <= 20)).astype(float)
    img = _render(f)
    truth = to_image(20.0 * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1.0]]))
    uv = harris_corners(img, num=4, sigma=1.0, min_distance=5)
    d = np.linalg.norm(uv[:, None] - truth[None], axis=-1)
    assert len(uv) == 4 and len(set(d.argmin(axis=1))) == 4
    near = truth[d.argmin(axis=1)]
    assert d.min(axis=1).max() < 1.5
    inward = np.einsum("ij,ij->i", uv - near, c - near) / np.linalg.norm(c - near, axis=1)
    assert np.all(inward > 0.8 * d.min(axis=1))          # displaced towards the centre


@pytest.mark.parametrize("angle", [0.25, -0.5, 0.7])
def test_corners_of_a_rotated_checkerboard_subpixel(angle):
    """X-junctions are point-symmetric, so the Harris peak is the junction, to sub-pixel
    (0.1 px here with a σ = 2 window). Known limit, not tested: an axis-aligned board whose
    junctions fall off the pixel grid has a flat-topped response, refined only to ~0.5 px
    (cv2.cornerSubPix is the tool for that); on the grid it is exact (the test above)."""
    c = np.array([45.2, 44.6])
    to_local, to_image = _rotated(c, angle)

    def f(u, v):
        x, y = to_local(u, v)
        inside = (np.abs(x) < 24) & (np.abs(y) < 24)
        return np.where(inside, (np.floor(x / 12) + np.floor(y / 12)) % 2, 0.5)
    img = _render(f)
    g = np.array([-12.0, 0.0, 12.0])
    truth = to_image(np.stack(np.meshgrid(g, g), -1).reshape(-1, 2))
    uv = harris_corners(img, sigma=2.0, min_distance=4)
    d = np.linalg.norm(truth[:, None] - uv[None], axis=-1).min(axis=1)
    assert d.max() < 0.1


def test_corner_options():
    img = data.checkerboard()
    assert len(harris_corners(img, num=5, sigma=1.0)) == 5
    uv = harris_corners(img, sigma=1.0, min_distance=5, subpixel=False)
    assert np.array_equal(uv, np.round(uv))
    assert harris_corners(np.zeros((10, 10))).shape == (0, 2)


# ------------------------------------------------------------------------------ Hough
@pytest.mark.parametrize("thetas", [None, np.linspace(0, np.pi, 360, endpoint=False)])
def test_hough_accumulator_equals_skimage(rng, thetas):
    edges = [rng.random((37, 53)) > 0.85, feature.canny(data.camera()[::4, ::4] / 255.0)]
    for e in edges:
        H, th, d = (transform.hough_line(e) if thetas is None
                    else transform.hough_line(e, theta=thetas))
        h = hough_transform(e, thetas=thetas)
        assert np.array_equal(h.accumulator, H)
        np.testing.assert_allclose(h.rhos, d)
        np.testing.assert_allclose(h.thetas, th)


TRUTH = [(40.0, 30.0), (-20.0, 120.0), (80.0, 90.0), (100.0, 0.0)]   # (ρ px, θ deg)


def _drawn_lines():
    img = np.zeros((120, 160), np.uint8)
    for rho, deg in TRUTH:
        c, s = np.cos(np.deg2rad(deg)), np.sin(np.deg2rad(deg))
        x0, y0 = c * rho, s * rho
        cv2.line(img, (int(round(x0 - 1000 * s)), int(round(y0 + 1000 * c))),
                 (int(round(x0 + 1000 * s)), int(round(y0 - 1000 * c))), 255, 1)
    return img


def test_hough_lines_of_known_lines_and_opencv():
    img = _drawn_lines()
    th = np.deg2rad(np.arange(180.0))              # OpenCV's θ grid: [0, π) by 1°
    L = hough_lines(img > 0, num=4, thetas=th, threshold=0.3)
    got = sorted((round(r), round(np.rad2deg(t))) for r, t in L)
    assert got == sorted((round(r), round(t)) for r, t in TRUTH)
    C = cv2.HoughLines(img, 1, np.pi / 180, 40)[:, 0]
    top = sorted((round(float(r)), round(float(np.rad2deg(t)))) for r, t in C[:4])
    assert got == top


def test_hough_peaks_options():
    img = np.zeros((40, 40))
    img[:, 10] = 1
    img[25, :] = 1
    L = hough_lines(img)                  # default θ ∈ [−π/2, π/2): the row is θ = −π/2, ρ = −25
    assert sorted(map(tuple, np.round(L, 6))) == [(-25.0, round(-np.pi / 2, 6)), (10.0, 0.0)]
    assert len(hough_lines(img, num=1)) == 1
    assert hough_lines(np.zeros((5, 5))).shape == (0, 2)
    h = hough_transform(img, rho_res=0.5)
    assert h.accumulator.sum() == np.count_nonzero(img) * h.thetas.size
    assert "HoughTransform" in repr(h)


# ------------------------------------------------------------------------------ OpenCV
def test_sift_recovers_a_translation():
    img = data.camera()[100:356, 100:356]
    a, b = sift(img), sift(img[7:, 12:])          # b sees the same scene shifted by (−12, −7)
    assert len(a) > 50 and a.descriptors.shape == (len(a), 128)
    assert len(a) == len(cv2.SIFT_create().detect(img, None))
    m = cv2.BFMatcher(cv2.NORM_L2, crossCheck=True).match(a.descriptors, b.descriptors)
    shift = np.array([a.uv[x.queryIdx] - b.uv[x.trainIdx] for x in m])
    np.testing.assert_allclose(np.median(shift, axis=0), [12, 7], atol=0.05)
    assert np.all((a.angle >= 0) & (a.angle < 2 * np.pi))


def test_find_checkerboard():
    img = np.pad(data.checkerboard(), 20, constant_values=255)   # a white margin around it
    res = find_checkerboard(img, (7, 7))
    assert res.success and res.corners.shape == (49, 2)
    g = 44.5 + 25.0 * np.arange(7)
    truth = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    d = np.linalg.norm(res.corners[:, None] - truth[None], axis=-1)
    assert d.min(axis=1).max() < 0.2
    miss = find_checkerboard(np.full((60, 60), 0.5), (7, 7))
    assert not miss.success and miss.status is CheckerboardStatus.NOT_FOUND
    assert miss.corners.shape == (0, 2) and "\n" not in repr(miss)


# ------------------------------------------------------------------------------ bad input
@pytest.mark.parametrize("bad, err", [
    (np.zeros((10, 10, 3)), ShapeError), (np.zeros(10), ShapeError), (np.zeros((2, 9)), ShapeError),
    (np.zeros((4, 4, 4, 4)), ShapeError), (np.full((5, 5), "a"), InvalidInputError),
    (np.zeros((5, 5), dtype=complex), InvalidInputError), (np.zeros((5, 5), np.int64), InvalidInputError),
    (np.full((5, 5), np.nan), InvalidInputError), ("img", InvalidInputError), (None, InvalidInputError)])
def test_bad_images(bad, err):
    for f in (harris, harris_corners, hough_lines):
        with pytest.raises(err):
            f(bad)


def test_bad_options():
    img = np.zeros((10, 10))
    for kw in [dict(k=-1), dict(k=0.3), dict(aperture=4), dict(aperture=1), dict(block=0),
               dict(sigma=0), dict(sigma=np.nan), dict(border="bogus")]:
        with pytest.raises(mt.MantisError):
            harris(img, **kw)
    for kw in [dict(threshold=2.0), dict(min_distance=0), dict(num=-1), dict(subpixel="yes")]:
        with pytest.raises(mt.MantisError):
            harris_corners(img, **kw)
    for kw in [dict(thetas=[]), dict(thetas=[[0.1]]), dict(thetas=[np.nan]), dict(rho_res=0),
               dict(threshold=-0.1)]:
        with pytest.raises(mt.MantisError):
            hough_lines(img, **kw)
    with pytest.raises(ShapeError):
        find_checkerboard(img, (7,))
    with pytest.raises(InvalidInputError):
        find_checkerboard(img, (1, 7))
