"""Benchmark: Harris response and corners, Hough transform and lines, against OpenCV and
scikit-image on a 512 × 512 image, same process, same parameters (ratios, not absolutes).

The image is scikit-image's ``camera()`` (512²); edges for Hough are its Canny edges. Mantis'
first call (scipy, no Numba kernel: nothing to compile) is reported apart.

Run: .venv/bin/python bench/vision_features.py   Writes nothing.
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import first_call, fmt, per_call, table  # noqa: E402

import cv2  # noqa: E402
from skimage import data, feature, transform  # noqa: E402

import mantis as mt  # noqa: E402


def main():
    img8 = data.camera()
    img = img8.astype(np.float32) / 255.0
    imgd = img.astype(np.float64)
    edges = feature.canny(imgd, sigma=2.0)
    n_edge = int(edges.sum())
    th = np.linspace(-np.pi / 2, np.pi / 2, 180, endpoint=False)
    e8 = edges.astype(np.uint8) * 255

    cold = first_call(lambda: mt.harris(img))
    rows = []

    def add(what, mine, anchors):
        tm = per_call(mine, repeat=3)
        cells = [what, fmt(tm)]
        for name, fn in anchors:
            ta = per_call(fn, repeat=3)
            cells += [f"{name} {fmt(ta).strip()} (×{tm / ta:.2f})"]
        rows.append(cells + [""] * (4 - len(cells)))

    add("harris, box 3, Sobel 3", lambda: mt.harris(img, block=3),
        [("cv2", lambda: cv2.cornerHarris(img, 3, 3, 0.04))])
    add("harris, Gaussian σ = 1", lambda: mt.harris(imgd, sigma=1.0, border="constant"),
        [("skimage", lambda: feature.corner_harris(imgd, k=0.04, sigma=1.0))])
    add("harris_corners (σ = 1, min_distance 5)",
        lambda: mt.harris_corners(imgd, sigma=1.0, min_distance=5, threshold=0.01),
        [("skimage", lambda: feature.corner_peaks(feature.corner_harris(imgd, k=0.04, sigma=1.0),
                                                  min_distance=5, threshold_rel=0.01)),
         ("cv2 goodFeaturesToTrack", lambda: cv2.goodFeaturesToTrack(img, 0, 0.01, 5,
                                                                       useHarrisDetector=True))])
    add(f"hough_transform, {n_edge} edge px, 180 θ", lambda: mt.hough_transform(edges),
        [("skimage", lambda: transform.hough_line(edges, theta=th))])
    add("hough_lines (10 peaks)", lambda: mt.hough_lines(edges, num=10),
        [("skimage", lambda: transform.hough_line_peaks(*transform.hough_line(edges, theta=th),
                                                       num_peaks=10)),
         ("cv2 HoughLines", lambda: cv2.HoughLines(e8, 1, np.pi / 180, 100))])
    print(f"512 × 512 image (skimage camera), mantis first call (harris) {fmt(cold).strip()}")
    print(table(rows, ["mantis", "time", "anchor (mantis/anchor)", "anchor 2"]))


if __name__ == "__main__":
    main()
