"""Image features: Harris corners and Hough lines (Corke ch. 12–13), SIFT and checkerboard
corners through OpenCV.

Images are 2-D grey arrays (H, W) of bool, unsigned integers or floats; integers are scaled to
[0, 1] (uint8 by 1/255, uint16 by 1/65535), as OpenCV and scikit-image do. Pixel coordinates
follow Corke and OpenCV: ``uv[..., 0] = u`` is the column (x, to the right) and
``uv[..., 1] = v`` the row (y, down), with the centre of the top-left pixel at (0, 0).

* :func:`harris` — the Harris & Stephens (1988) response R = det M − k (tr M)² of the structure
  tensor M = w ∗ [[I_u², I_u I_v], [I_u I_v, I_v²]] (Corke 13.3.1). Gradients are Sobel
  derivatives scaled to units of intensity per pixel (a unit ramp has gradient 1); the window
  w is a normalized box of ``block`` pixels (OpenCV's ``cornerHarris``) or a Gaussian of std
  ``sigma`` (Corke, scikit-image).
* :func:`harris_corners` — non-maximum suppression, a threshold relative to the strongest
  response and a parabolic sub-pixel fit.
* :func:`hough_transform` / :func:`hough_lines` — the (ρ, θ) accumulator of Duda & Hart (1972),
  ρ = u cos θ + v sin θ, filled by one ``bincount`` over every (edge pixel, θ) pair, and its peaks.
* :func:`sift` (Lowe 2004) and :func:`find_checkerboard` run OpenCV (the optional ``vision``
  extra, imported on first use): pixels are OpenCV's job, not re-implemented here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._result import Result, Status
from .._validate import count, flag, floats, positive, real
from ..errors import InvalidInputError, MantisError, ShapeError

__all__ = ["harris", "harris_corners", "hough_transform", "hough_lines", "HoughTransform",
           "sift", "SIFTFeatures", "find_checkerboard", "CheckerboardResult",
           "CheckerboardStatus"]

_BORDERS = ("mirror", "reflect", "nearest", "constant", "wrap")


# ------------------------------------------------------------------------------ validation
def as_image(image, name: str = "image") -> np.ndarray:
    """A grey image (H, W) as float64: integers scaled to [0, 1], bools to 0/1.

    ShapeError for anything but two axes of at least 3 pixels (a colour image (H, W, 3) is
    named as such); InvalidInputError for non-numeric dtypes and NaN/inf pixels.
    """
    if isinstance(image, (str, bytes, dict)) or image is None:
        raise InvalidInputError(f"{name} must be a 2-D array of pixels, got {type(image).__name__}")
    try:
        a = np.asarray(image)
    except (TypeError, ValueError):
        raise ShapeError(name, "(H, W)", ()) from None
    if a.ndim == 3 and a.shape[-1] in (3, 4):
        raise ShapeError(name, "(H, W) grey image (convert colour first, e.g. "
                               "cv2.cvtColor(img, cv2.COLOR_BGR2GRAY))", a.shape)
    if a.ndim != 2 or min(a.shape) < 3:
        raise ShapeError(name, "(H, W) with H, W ≥ 3", a.shape)
    kind = a.dtype.kind
    if kind == "b":
        return a.astype(np.float64)
    if kind == "u":
        return a.astype(np.float64) / float(np.iinfo(a.dtype).max)
    if kind == "i":
        raise InvalidInputError(f"{name} has the signed integer dtype {a.dtype}; pass uint8, "
                                "uint16, bool or float pixels")
    if kind != "f":
        raise InvalidInputError(f"{name} must hold numbers (bool, uint8, uint16 or float), "
                                f"got dtype {a.dtype}")
    a = a.astype(np.float64, copy=False)
    if not np.isfinite(a).all():
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
        raise InvalidInputError(f"{name} contains NaN or inf (first at pixel {bad})")
    return a


def _border(border):
    if not isinstance(border, str) or border not in _BORDERS:
        raise InvalidInputError(f"border must be one of {_BORDERS}, got {border!r}")
    return border


# ------------------------------------------------------------------------------ Harris
def _sobel_kernels(aperture: int):
    """(smoothing, derivative) 1-D Sobel kernels of odd size ``aperture``, the derivative
    scaled so that the 2-D operator returns 1 on a unit ramp."""
    smooth = np.array([1.0])
    for _ in range(aperture - 1):
        smooth = np.convolve(smooth, [1.0, 1.0])
    deriv = np.array([1.0])
    for _ in range(aperture - 3):
        deriv = np.convolve(deriv, [1.0, 1.0])
    deriv = np.convolve(deriv, [-1.0, 0.0, 1.0])          # correlation taps: f(x+1) − f(x−1)
    deriv = deriv / np.dot(deriv, np.arange(aperture) - aperture // 2)
    return smooth / smooth.sum(), deriv


def structure_tensor(image, *, block=3, sigma=None, aperture=3, border="mirror"):
    """The windowed structure tensor (Corke 13.3.1): (A, B, C) = w ∗ (I_u², I_v², I_u I_v),
    each (H, W). See :func:`harris` for the parameters."""
    from scipy import ndimage as ndi
    img = as_image(image)
    aperture = count(aperture, "aperture", 3, 31)
    if aperture % 2 == 0:
        raise InvalidInputError(f"aperture must be odd, got {aperture}")
    mode = _border(border)
    smooth, deriv = _sobel_kernels(aperture)
    Iu = ndi.correlate1d(ndi.correlate1d(img, smooth, axis=0, mode=mode), deriv, axis=1, mode=mode)
    Iv = ndi.correlate1d(ndi.correlate1d(img, smooth, axis=1, mode=mode), deriv, axis=0, mode=mode)
    if sigma is None:
        block = count(block, "block", 1, max(img.shape))
        window = lambda x: ndi.uniform_filter(x, block, mode=mode)  # noqa: E731
    else:
        sigma = positive(sigma, "sigma")
        if sigma > max(img.shape):
            raise InvalidInputError(f"sigma must be at most the image size {max(img.shape)}, "
                                    f"got {sigma:g}")
        window = lambda x: ndi.gaussian_filter(x, sigma, mode=mode)  # noqa: E731
    return window(Iu * Iu), window(Iv * Iv), window(Iu * Iv)


def harris(image, *, k=0.04, block=3, sigma=None, aperture=3, border="mirror"):
    """Harris corner response R = det M − k (tr M)² (Harris & Stephens 1988; Corke 13.3.1).

    ``image`` (H, W) grey → R (H, W) float64. M is the structure tensor of Sobel gradients of
    size ``aperture`` (3, 5, 7 …, in intensity per pixel) averaged over a ``block`` × ``block``
    box, or, with ``sigma`` given, over a Gaussian of that std (the box is then unused).
    ``border`` is the scipy.ndimage mode for both filters; the default "mirror" is OpenCV's
    BORDER_REFLECT_101. The same parameters give ``cv2.cornerHarris(img, block, aperture, k)``
    × 16^(aperture − 2) (OpenCV sums the box and scales its Sobel by 1/(2^(aperture−1) block)).

    >>> img = np.zeros((12, 12)); img[4:, 4:] = 1.0
    >>> R = harris(img)
    >>> tuple(int(i) for i in np.unravel_index(np.argmax(R), R.shape))
    (4, 4)
    """
    k = real(k, "k")
    if not 0.0 <= k < 0.25:
        raise InvalidInputError(f"k must be in [0, 0.25) (typically 0.04–0.06), got {k:g}")
    A, B, C = structure_tensor(image, block=block, sigma=sigma, aperture=aperture, border=border)
    tr = A + B
    with np.errstate(over="ignore", invalid="ignore"):
        R = A * B - C * C - k * tr * tr
    if not np.isfinite(R).all():
        raise InvalidInputError("image values are too large: the Harris response overflows "
                                "(scale the image to [0, 1])")
    return R


def _vertex(R, rows, cols):
    """Offsets (N, 2) [du, dv] ∈ [−0.5, 0.5]² of the vertex of the quadratic through each
    peak's 3 × 3 neighbourhood (central differences: d = −H⁻¹ g); per axis where H is not
    negative definite."""
    at = lambda dv, du: R[rows + dv, cols + du]  # noqa: E731
    c = at(0, 0)
    gu, gv = 0.5 * (at(0, 1) - at(0, -1)), 0.5 * (at(1, 0) - at(-1, 0))
    huu, hvv = at(0, 1) - 2 * c + at(0, -1), at(1, 0) - 2 * c + at(-1, 0)
    huv = 0.25 * (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1))
    det = huu * hvv - huv * huv
    full = (huu < 0) & (det > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        du = np.where(full, (huv * gv - hvv * gu) / det, np.where(huu < 0, -gu / huu, 0.0))
        dv = np.where(full, (huv * gu - huu * gv) / det, np.where(hvv < 0, -gv / hvv, 0.0))
    return np.clip(np.stack([du, dv], axis=1), -0.5, 0.5)


def peaks(R, *, min_distance=1, threshold=0.01, num=None, subpixel=True):
    """Local maxima of a response R (H, W) → (N, 2) [u, v], strongest first (Corke 13.3.1).

    A peak is the largest value in its (2 min_distance + 1)² window, above ``threshold`` × max R
    and > 0, at least one pixel from the border; a plateau of equal maxima counts once.
    ``subpixel`` moves each peak to the vertex of the quadratic through its 3 × 3 neighbourhood.
    """
    from scipy import ndimage as ndi
    r = count(min_distance, "min_distance", 1, max(R.shape))
    thr = real(threshold, "threshold")
    if not 0.0 <= thr <= 1.0:
        raise InvalidInputError(f"threshold must be in [0, 1] (relative to the largest "
                                f"response), got {thr:g}")
    num = None if num is None else count(num, "num", 0, R.size)
    sub = flag(subpixel, "subpixel")
    top = R.max()
    cand = (R == ndi.maximum_filter(R, size=2 * r + 1, mode="constant", cval=-np.inf))
    cand &= (R > thr * top) & (R > 0)
    cand[[0, -1], :] = False
    cand[:, [0, -1]] = False
    labels, n = ndi.label(cand, structure=np.ones((3, 3)))
    if n == 0:
        return np.zeros((0, 2))
    flat = np.flatnonzero(labels)           # adjacent maxima are equal: keep each plateau's first
    _, first = np.unique(labels.ravel()[flat], return_index=True)
    rows, cols = np.divmod(flat[first], R.shape[1])
    order = np.argsort(-R[rows, cols], kind="stable")[:num]
    rows, cols = rows[order], cols[order]
    uv = np.stack([cols, rows], axis=1).astype(np.float64)
    if sub:
        uv += _vertex(R, rows, cols)
    return uv


def harris_corners(image, *, num=None, min_distance=3, threshold=0.01, k=0.04, block=3,
                   sigma=None, aperture=3, border="mirror", subpixel=True):
    """Harris corners of a grey image (H, W) → (N, 2) pixel coordinates [u, v], strongest
    first (Harris & Stephens 1988; Corke 13.3.1).

    Parameters
    ----------
    num : the most corners to return (None: all).
    min_distance : a corner is the largest response within this many pixels.
    threshold : keep responses above this fraction of the largest (and above 0: edges and
        flat areas have R ≤ 0).
    k, block, sigma, aperture, border : the response, as in :func:`harris`.
    subpixel : refine each corner to the vertex of the quadratic through its 3 × 3
        neighbourhood (else integers).

    A bright square whose corner lies at (4.5, 4.5) (the pixel edge): Harris' response peaks
    inside the L-corner, here 0.7 px inward.

    >>> img = np.zeros((20, 20)); img[5:15, 5:15] = 1.0
    >>> harris_corners(img, sigma=1.0).round(1).tolist()[:1]
    [[5.2, 5.2]]
    """
    R = harris(image, k=k, block=block, sigma=sigma, aperture=aperture, border=border)
    return peaks(R, min_distance=min_distance, threshold=threshold, num=num, subpixel=subpixel)


# ------------------------------------------------------------------------------ Hough
@dataclass(frozen=True, repr=False)
class HoughTransform:
    """The (ρ, θ) vote accumulator of a line Hough transform (Duda & Hart 1972; Corke 13.2).

    accumulator (n_rho, n_theta) int64 votes; rhos (n_rho,) bin centres in pixels; thetas
    (n_theta,) radians. Bin (i, j) counts the edge pixels with round(ρ/ρ_res) = i − offset for
    ρ = u cos θ_j + v sin θ_j.
    """

    accumulator: np.ndarray
    rhos: np.ndarray
    thetas: np.ndarray

    def __repr__(self):
        return (f"HoughTransform(accumulator{self.accumulator.shape}, "
                f"max votes={int(self.accumulator.max(initial=0))})")

    def lines(self, *, num=None, threshold=0.5, min_distance=9, min_angle=10):
        """Peaks of the accumulator → (N, 2) lines [ρ, θ], most votes first (Corke 13.2).

        A peak is the largest count in its window of ± ``min_distance`` ρ bins and ± ``min_angle``
        θ bins and has more than ``threshold`` × the largest count (and ≥ 1 vote); peaks are then
        taken greedily by votes, dropping any inside the window of one already taken, where
        (ρ, θ) and (−ρ, θ ± π) count as the same line.
        """
        from scipy import ndimage as ndi
        H = self.accumulator
        dr = count(min_distance, "min_distance", 0, H.shape[0])
        da = count(min_angle, "min_angle", 0, H.shape[1])
        thr = real(threshold, "threshold")
        if not 0.0 <= thr <= 1.0:
            raise InvalidInputError(f"threshold must be in [0, 1] (relative to the most votes), "
                                    f"got {thr:g}")
        num = None if num is None else count(num, "num", 0, H.size)
        top = H.max(initial=0)
        cand = (H == ndi.maximum_filter(H, size=(2 * dr + 1, 2 * da + 1), mode="constant",
                                        cval=-1)) & (H > thr * top) & (H >= 1)
        ii, jj = np.nonzero(cand)
        order = np.argsort(-H[ii, jj], kind="stable")
        rho, th = self.rhos[ii[order]], self.thetas[jj[order]]
        res = self.rhos[1] - self.rhos[0]
        step = np.median(np.abs(np.diff(self.thetas))) if self.thetas.size > 1 else 1.0
        tr, tt = (dr + 0.5) * res, (da + 0.5) * step
        keep = np.ones(rho.size, dtype=bool)
        for a in range(rho.size):      # over candidate peaks (few), never over pixels
            if keep[a]:
                r, t = rho[a + 1:], th[a + 1:]
                near = (np.abs(r - rho[a]) <= tr) & (np.abs(t - th[a]) <= tt)
                # (ρ, θ) and (−ρ, θ ± π) are the same line: suppress across the wrap too
                near |= (np.abs(r + rho[a]) <= tr) & (np.abs(np.abs(t - th[a]) - np.pi) <= tt)
                keep[a + 1:] &= ~near
        return np.stack([rho[keep], th[keep]], axis=1)[:num]


def hough_transform(edges, *, thetas=None, rho_res=1.0):
    """Line Hough transform of a binary edge image (H, W) (Duda & Hart 1972; Corke 13.2).

    Every nonzero pixel (u, v) votes in each θ of ``thetas`` (default 180 angles over
    [−π/2, π/2), scikit-image's) for the bin round(ρ/ρ_res) of ρ = u cos θ + v sin θ, rounding
    halves away from zero; ρ bins span ±⌈√(H² + W²)/ρ_res⌉. With the default resolution the
    accumulator equals ``skimage.transform.hough_line``'s. Returns a :class:`HoughTransform`.
    """
    e = as_image(edges, "edges")
    if thetas is None:
        th = np.linspace(-np.pi / 2, np.pi / 2, 180, endpoint=False)
    else:
        th = floats(thetas, "thetas")
        if th.ndim != 1 or th.size == 0:
            raise ShapeError("thetas", "(n_theta,) with n_theta ≥ 1", th.shape)
        if not np.isfinite(th).all():
            raise InvalidInputError("thetas contains NaN or inf")
    res = positive(rho_res, "rho_res")
    if np.hypot(*e.shape) / res * th.size > 2.5e7:
        raise InvalidInputError(f"rho_res = {res:g} with {th.size} angles makes an accumulator "
                                "of more than 5e7 bins: use a coarser rho_res or fewer thetas")
    off = int(np.ceil(np.hypot(*e.shape) / res))
    v, u = np.nonzero(e)
    n_rho, n_th = 2 * off + 1, th.size
    acc = np.zeros(n_rho * n_th, dtype=np.int64)
    c, s = np.cos(th) / res, np.sin(th) / res
    step = max(1, 4_000_000 // n_th)                 # bound the (pixels × θ) scratch
    cols = np.arange(n_th)
    for a in range(0, u.size, step):                 # chunks of edge pixels, one bincount each
        r = u[a:a + step, None] * c + v[a:a + step, None] * s
        idx = (np.trunc(r + np.copysign(0.5, r)).astype(np.int64) + off) * n_th + cols
        acc += np.bincount(idx.ravel(), minlength=acc.size)
    return HoughTransform(acc.reshape(n_rho, n_th), (np.arange(n_rho) - off) * res, th)


def hough_lines(edges, *, num=None, threshold=0.5, min_distance=9, min_angle=10, thetas=None,
                rho_res=1.0):
    """Straight lines in a binary edge image (H, W) → (N, 2) [ρ, θ], most votes first
    (Duda & Hart 1972; Corke 13.2): the peaks (:meth:`HoughTransform.lines`) of
    :func:`hough_transform`. A line is the set of pixels with u cos θ + v sin θ = ρ.

    >>> img = np.zeros((40, 40)); img[:, 10] = 1       # the column u = 10
    >>> hough_lines(img, num=1).round(3).tolist()
    [[10.0, 0.0]]
    """
    return hough_transform(edges, thetas=thetas, rho_res=rho_res).lines(
        num=num, threshold=threshold, min_distance=min_distance, min_angle=min_angle)


# ------------------------------------------------------------------------------ OpenCV
def _cv2(what: str):
    try:
        import cv2
    except ImportError:
        raise MantisError(f"{what} runs OpenCV, the optional extra 'vision': "
                          "pip install 'mantis-robotics[vision]'") from None
    return cv2


def _uint8(image, name="image"):
    return np.clip(np.rint(as_image(image, name) * 255.0), 0, 255).astype(np.uint8)


@dataclass(frozen=True, repr=False)
class SIFTFeatures:
    """SIFT keypoints and descriptors (Lowe 2004; Corke 13.3.2), N of them.

    uv (N, 2) pixel positions [u, v]; size (N,) diameter of the keypoint's region in pixels;
    angle (N,) orientation in radians; response (N,) detector strength; descriptors (N, 128)
    float32.
    """

    uv: np.ndarray
    size: np.ndarray
    angle: np.ndarray
    response: np.ndarray
    descriptors: np.ndarray

    def __len__(self):
        return len(self.uv)

    def __repr__(self):
        return f"SIFTFeatures({len(self)} keypoints)"


def sift(image, *, n_features=0, contrast_threshold=0.04, edge_threshold=10.0, sigma=1.6):
    """SIFT keypoints and descriptors of a grey image (H, W) through OpenCV
    (``cv2.SIFT_create``; Lowe 2004; Corke 13.3.2) → :class:`SIFTFeatures` (N keypoints).

    ``n_features`` keeps the best that many (0: all). Float images are taken in [0, 1] and
    quantized to 8 bits, as OpenCV's SIFT needs.
    """
    cv2 = _cv2("sift")
    img = _uint8(image)
    n = count(n_features, "n_features", 0, 10**7)
    ct = positive(contrast_threshold, "contrast_threshold", zero=True)
    et = positive(edge_threshold, "edge_threshold")
    sg = positive(sigma, "sigma")
    if not 0.1 <= sg <= 10.0:    # beyond: OpenCV asserts, or blurs for ever
        raise InvalidInputError(f"sigma must be in [0.1, 10] (OpenCV's default is 1.6), "
                                f"got {sg:g}")
    try:
        det = cv2.SIFT_create(nfeatures=n, contrastThreshold=ct, edgeThreshold=et, sigma=sg)
        kps, des = det.detectAndCompute(img, None)
    except cv2.error as e:
        raise InvalidInputError(f"OpenCV's SIFT rejected the input: {str(e).strip()[-120:]}") from None
    if des is None:
        des = np.zeros((0, 128), dtype=np.float32)
    return SIFTFeatures(np.array([k.pt for k in kps], dtype=np.float64).reshape(-1, 2),
                        np.array([k.size for k in kps], dtype=np.float64),
                        np.deg2rad(np.array([k.angle for k in kps], dtype=np.float64)),
                        np.array([k.response for k in kps], dtype=np.float64), des)


class CheckerboardStatus(Status):
    """Whether :func:`find_checkerboard` found the whole pattern."""

    SUCCESS = "found", "found every inner corner of the pattern"
    NOT_FOUND = "not found", "the pattern's inner corners were not all found in the image"


@dataclass(frozen=True, repr=False)
class CheckerboardResult(Result):
    """Inner corners of a checkerboard (Zhang 2000; Corke 13.1): corners (N, 2) pixel
    positions [u, v] row by row in OpenCV's order (N = columns × rows of ``pattern``, empty
    when not found); pattern (columns, rows); status :class:`CheckerboardStatus`."""

    corners: np.ndarray
    pattern: tuple
    status: CheckerboardStatus

    _status_type = CheckerboardStatus
    _repr_fields = ("corners", "pattern")


def find_checkerboard(image, pattern, *, subpixel=True):
    """Inner corners of a checkerboard in a grey image (H, W) through OpenCV
    (``cv2.findChessboardCorners``, then ``cv2.cornerSubPix`` with ``subpixel``; Zhang 2000)
    → :class:`CheckerboardResult` with corners (N, 2).

    ``pattern`` = (columns, rows) of inner corners, e.g. (9, 6) for a board of 10 × 7 squares.
    """
    cv2 = _cv2("find_checkerboard")
    img = _uint8(image)
    try:
        shape = () if isinstance(pattern, (str, bytes, dict)) else np.shape(pattern)
    except ValueError:                          # ragged nesting
        shape = (len(pattern),)
    if shape != (2,):
        raise ShapeError("pattern", "(2,) = (columns, rows) of inner corners", shape)
    pat = (count(pattern[0], "pattern[0]", 2, 1000), count(pattern[1], "pattern[1]", 2, 1000))
    sub = flag(subpixel, "subpixel")
    ok, c = cv2.findChessboardCorners(img, pat, flags=cv2.CALIB_CB_ADAPTIVE_THRESH
                                      + cv2.CALIB_CB_NORMALIZE_IMAGE)
    if not ok or c is None:
        return CheckerboardResult(np.zeros((0, 2)), pat, CheckerboardStatus.NOT_FOUND)
    if sub:
        crit = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
        c = cv2.cornerSubPix(img, c.astype(np.float32), (5, 5), (-1, -1), crit)
    return CheckerboardResult(c.reshape(-1, 2).astype(np.float64), pat,
                              CheckerboardStatus.SUCCESS)
