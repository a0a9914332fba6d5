"""Benchmark: mantis.vision against OpenCV, same process, same data.

- projecting 10⁶ camera-frame points with distortion (target ≤ 5 ms) vs cv2.projectPoints;
- Zhang calibration of 15 noisy views of a 9 × 6 board vs cv2.calibrateCamera (same
  detections, default flags; OpenCV at its default termination and at the tight one the tests
  use to agree to 1e-6);
- hand–eye calibration from 15 stations (Park, Tsai) vs cv2.calibrateHandEye.

The first call of the projection kernel (Numba cache load or compile) is reported apart.
Run: .venv/bin/python bench/vision.py   Writes nothing.
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import first_call, fmt, per_call, table  # noqa: E402

import mantis as mt  # noqa: E402

try:
    import cv2
except ImportError:
    raise SystemExit("bench/vision.py needs opencv-python-headless (the anchor)")

CAM = mt.Camera(800.0, 790.0, 318.0, 243.0, dist=(-0.15, 0.08, 1e-3, -5e-4, -0.02),
                width=640, height=480)


def numpy_project(P, prm):
    """The same model in plain numpy (the second anchor)."""
    fx, fy, cx, cy, s, k1, k2, p1, p2, k3 = prm
    x, y = P[:, 0] / P[:, 2], P[:, 1] / P[:, 2]
    r2 = x * x + y * y
    rad = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xd = x * rad + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * rad + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return np.stack([fx * xd + s * yd + cx, fy * yd + cy], -1)


def projection_rows(n=10**6):
    rng = np.random.default_rng(0)
    P = rng.uniform([-1, -1, 1.5], [1, 1, 4], (n, 3))
    first = first_call(lambda: mt.project(CAM, P[:10]))
    t = per_call(lambda: mt.project(CAM, P), number=5, repeat=5)
    z, K, d = np.zeros(3), CAM.K, CAM.dist_coeffs
    tc = per_call(lambda: cv2.projectPoints(P, z, z, K, d), number=1, repeat=3)
    tn = per_call(lambda: numpy_project(P, CAM._prm), number=1, repeat=5)
    return [("project 10⁶ points", fmt(t), fmt(tc), f"{tc / t:.1f}×",
             f"first call {fmt(first).strip()}; target ≤ 5 ms; projectPoints also fills its "
             "2N × 15 Jacobian"),
            ("  (numpy, same model)", fmt(t), fmt(tn), f"{tn / t:.1f}×", "vectorized numpy anchor")]


def calibration_data(rng, V=15):
    gx, gy = np.meshgrid(np.arange(9), np.arange(6))
    board = np.c_[gx.ravel(), gy.ravel()] * 0.025
    board = board - board.mean(0)
    q = []
    for _ in range(V):
        R = mt.exp3(rng.uniform(-0.5, 0.5, 3))
        t = np.r_[rng.uniform(-0.05, 0.05, 2), rng.uniform(0.35, 0.6)]
        uv, _ = mt.project(CAM, np.c_[board, np.zeros(len(board))] @ R.T + t)
        q.append(uv + rng.normal(0, 0.2, uv.shape))
    return board, np.array(q)


def calibration_rows():
    board, q = calibration_data(np.random.default_rng(1))
    obj = [np.c_[board, np.zeros(len(board))].reshape(-1, 1, 3)] * len(q)
    img = [v.reshape(-1, 1, 2) for v in q]
    tight = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 1000, 1e-16)
    t = per_call(lambda: mt.calibrate_camera(board, q), number=1, repeat=3)
    tc = per_call(lambda: cv2.calibrateCamera(obj, img, (640, 480), None, None), number=1, repeat=3)
    tt = per_call(lambda: cv2.calibrateCamera(obj, img, (640, 480), None, None, criteria=tight),
                  number=1, repeat=3)
    r = mt.calibrate_camera(board, q)
    K = cv2.calibrateCamera(obj, img, (640, 480), None, None, criteria=tight)[1]
    rel = np.abs(K - r.K).max() / K[0, 0]
    return [("calibrate 15 views × 54", fmt(t), fmt(tc), f"{tc / t:.2f}×",
             f"OpenCV default criteria; {r.iterations} LM iterations"),
            ("  (OpenCV tight criteria)", fmt(t), fmt(tt), f"{tt / t:.2f}×",
             f"K agrees to {rel:.0e} relative")]


def hand_eye_rows(M=15):
    rng = np.random.default_rng(2)
    robot = mt.models.load("panda")
    Q = robot.lower + (robot.upper - robot.lower) * rng.uniform(0.3, 0.7, (M, robot.nq))
    Tg = mt.fk(robot, Q)
    X = mt.rp_to_transform(mt.exp3([0.1, -0.2, 1.4]), [0.03, -0.02, 0.08])
    Tc = np.linalg.inv(Tg @ X) @ mt.rp_to_transform(mt.exp3([3.0, 0.1, 0]), [0.6, 0.1, 0])
    Rg, tg, Rc, tc_ = list(Tg[:, :3, :3]), list(Tg[:, :3, 3]), list(Tc[:, :3, :3]), list(Tc[:, :3, 3])
    rows = []
    for name, flag in (("park", cv2.CALIB_HAND_EYE_PARK), ("tsai", cv2.CALIB_HAND_EYE_TSAI)):
        t = per_call(lambda: mt.hand_eye(Tg, Tc, method=name))
        tc = per_call(lambda: cv2.calibrateHandEye(Rg, tg, Rc, tc_, method=flag))
        rows.append((f"hand_eye {name}, {M} stations", fmt(t), fmt(tc), f"{tc / t:.2f}×",
                     f"{M * (M - 1) // 2} pairs"))
    return rows


if __name__ == "__main__":
    rows = projection_rows() + calibration_rows() + hand_eye_rows()
    print(table(rows, ("what", "mantis", "OpenCV", "OpenCV/mantis", "note")))
