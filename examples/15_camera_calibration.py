"""Camera calibration and hand–eye calibration of an eye-in-hand camera on the Panda.

A camera is mounted on the Panda's flange (X = T_G_C, unknown to the solver) and looks at a fixed
checkerboard. At 12 stations q_i the corners are projected (with distortion and 0.1 px noise):
Zhang's method (Zhang 2000) recovers the intrinsics, the distortion and each view's board pose,
and Park–Martin / Tsai–Lenz hand–eye calibration (AX = XB, Park 1994, Tsai 1989) with the
flange poses from FK recovers X. Each result is checked against the truth and, when OpenCV is
installed, against cv2.calibrateCamera.
"""
import numpy as np

import mantis as mt

rng = np.random.default_rng(2)
robot = mt.models.load("panda")
cam = mt.Camera(820.0, 815.0, 322.0, 238.0, dist=(-0.12, 0.05, 5e-4, -3e-4, 0.0),
                width=640, height=480)
X_true = mt.rp_to_transform(mt.exp3([0.0, 0.0, np.pi / 2]), [0.04, 0.0, 0.05])   # T_G_C

# a 9 × 6 checkerboard, 25 mm squares, 0.45 m in front of the camera at the home station
gx, gy = np.meshgrid(np.arange(9), np.arange(6))
board = np.c_[gx.ravel(), gy.ravel()] * 0.025 - [0.1, 0.0625]
q_home = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
T_W_C0 = mt.camera_pose(robot, q_home, None, X_true)
T_W_P = T_W_C0 @ mt.rp_to_transform(np.eye(3), [0.0, 0.0, 0.45])
P_W = (np.c_[board, np.zeros(len(board)), np.ones(len(board))] @ T_W_P.T)[:, :3]

Q, views = [], []
while len(Q) < 12:
    q = q_home + rng.uniform(-0.25, 0.25, 7)
    uv, depth, visible = mt.project_world(cam, mt.camera_pose(robot, q, None, X_true), P_W,
                                          return_visible=True)
    if visible.all():
        Q.append(q)
        views.append(uv + rng.normal(0.0, 0.1, uv.shape))
Q, views = np.array(Q), np.array(views)

cal = mt.calibrate_camera(board, views, image_size=(640, 480))
print(cal)
print("K =\n", np.round(cal.K, 2))
assert cal.success and 0.05 < cal.rms < 0.2
assert np.allclose(cal.K, cam.K, rtol=0.01, atol=2.0), cal.K
try:
    import cv2
except ImportError:
    cv2 = None
if cv2 is not None:
    obj = [np.c_[board, np.zeros(len(board))].reshape(-1, 1, 3)] * len(views)
    rms, K, d, _, _ = cv2.calibrateCamera(
        obj, [v.reshape(-1, 1, 2) for v in views], (640, 480), None, None,
        criteria=(cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 1000, 1e-16))
    rel = np.abs(K - cal.K).max() / K[0, 0]
    print(f"OpenCV calibrateCamera: rms {rms:.6f} px (ours {cal.rms:.6f}); K differs by {rel:.1e}")
    assert rel < 1e-6

T_B_G = mt.fk(robot, Q)                        # flange poses from forward kinematics
for method in ("park", "tsai"):
    he = mt.hand_eye(T_B_G, cal.T_C_P, method=method)
    dR = np.linalg.norm(mt.log3(he.X[:3, :3].T @ X_true[:3, :3]))
    dt = np.linalg.norm(he.X[:3, 3] - X_true[:3, 3])
    print(f"hand–eye ({method}): {he}; error {np.degrees(dR):.3f}°, {1e3 * dt:.2f} mm")
    assert he.success and dR < np.radians(0.5) and dt < 5e-3
