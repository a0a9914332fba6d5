"""Corke ch. 13 and 15; Chaumette & Hutchinson 2006: image features and visual servoing.

Harris corners of a synthetic checkerboard land on its known junctions; the Hough transform
finds drawn lines with their (ρ, θ); the point-feature interaction matrix matches finite
differences of the projection; and an eye-in-hand camera on the Panda servos to a target by
IBVS (the feature error decays as exp(−λt)) and by PBVS (the camera moves on a straight line).
"""
import os
import tempfile

import numpy as np

import mantis as mt

# Harris corners (Corke 13.3.1): a 6 × 6 board of 12 px squares has 5 × 5 inner corners,
# between pixels at 11.5 + 12 k (pixel centres are integers).
board = np.kron(np.indices((6, 6)).sum(0) % 2, np.ones((12, 12)))
uv = mt.harris_corners(board, sigma=1.0, min_distance=5)
g = 11.5 + 12.0 * np.arange(5)
truth = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
dist = np.linalg.norm(uv[:, None] - truth[None], axis=-1).min(axis=1)
assert len(uv) == 25 and dist.max() < 0.05
print(f"Harris: {len(uv)} corners, largest distance to the true junctions {dist.max():.3f} px")

# Hough lines (Duda & Hart 1972): ρ = u cos θ + v sin θ.
edges = np.zeros((80, 100), bool)
u = np.arange(100)
edges[np.clip(np.rint((40 - u * np.cos(np.pi / 3)) / np.sin(np.pi / 3)).astype(int), 0, 79)
      [u < 69], u[u < 69]] = True                           # ρ = 40, θ = 60°
edges[:, 75] = True                                          # ρ = 75, θ = 0
lines = mt.hough_lines(edges, num=2, thetas=np.deg2rad(np.arange(180.0)), threshold=0.3)
found = sorted((round(r), round(np.rad2deg(t))) for r, t in lines)
assert found == [(40, 60), (75, 0)], found
print(f"Hough: lines (ρ, θ°) = {found}")

# The interaction matrix (C&H eq. 11) against finite differences of x = X/Z, y = Y/Z while
# the camera moves with body twist V = [ω, v]: a static point moves as ṗ = −ω × p − v.
rng = np.random.default_rng(0)
p = np.array([0.2, -0.1, 1.5])
V = rng.normal(size=6)
pdot = -np.cross(V[:3], p) - V[3:]
h = 1e-6
s = lambda p: p[:2] / p[2]  # noqa: E731
fd = (s(p + h * pdot) - s(p - h * pdot)) / (2 * h)
L = mt.interaction_matrix(s(p), p[2])
assert np.allclose(L @ V, fd, atol=1e-8)
print("interaction matrix: L_s V equals the finite-difference image velocity")

# Eye-in-hand servoing on the Panda: a camera on the flange, a 12 cm square 0.5 m ahead.
panda = mt.models.load("panda")
q_goal = np.array(panda.configurations["ready"])
K = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]])
T_F_C = mt.exp6([0, 0, 0.3, 0, 0, 0.05])
T_W_Cstar = mt.fk(panda, q_goal) @ T_F_C
centre = T_W_Cstar[:3, 3] + 0.5 * T_W_Cstar[:3, 2]
points = centre + 0.06 * np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]])
q0 = q_goal + rng.uniform(-0.15, 0.15, 7)

lam = 1.0
ibvs = mt.simulate_servo(panda, q0, K, T_F_C, points, T_W_Cstar, gain=lam, dt=0.05,
                         width=640, height=480)
assert ibvs.success and np.abs(ibvs.T_W_C[-1] - T_W_Cstar).max() < 1e-4
print(f"IBVS: {ibvs.message}; {len(ibvs.t) - 1} steps, error {ibvs.error[0]:.1f} px → "
      f"{ibvs.error[-1]:.4f} px")

# With three points L_s is square: ė = −λ e, so e(t) = e(0) exp(−λt).
three = mt.simulate_servo(panda, q_goal + 0.03, K, T_F_C, points[:3], T_W_Cstar, gain=lam,
                          dt=0.01, steps=100, damping=1e-9)
e = np.linalg.norm((three.uv - three.desired).reshape(len(three.t), -1), axis=1)
assert np.allclose(e / e[0], np.exp(-lam * three.t), atol=0.01)
print(f"IBVS, 3 points: |e(1 s)|/|e(0)| = {e[-1] / e[0]:.4f}, exp(−λ·1 s) = {np.exp(-lam):.4f}")

pbvs = mt.simulate_servo(panda, q0, K, T_F_C, points, T_W_Cstar, law="pbvs", gain=lam,
                         dt=0.05, damping=1e-6)
t = (mt.inv_transform(T_W_Cstar) @ pbvs.T_W_C)[:, :3, 3]
d = t[0] / np.linalg.norm(t[0])
off = np.linalg.norm(t - np.outer(t @ d, d), axis=1).max()
assert pbvs.success and off < 0.02 * np.linalg.norm(t[0])
print(f"PBVS: {pbvs.message}; the camera stays within {1e3 * off:.2f} mm of a straight line")

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    axes = ibvs.plot(width=640, height=480)
    out = os.path.join(tempfile.gettempdir(), "mantis_visual_servoing.png")
    axes[0].figure.savefig(out, dpi=80)
    plt.close(axes[0].figure)
    print(f"feature plot: {out}")
except ImportError:
    pass
