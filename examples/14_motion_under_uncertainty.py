"""Motion under uncertainty (LaValle ch. 12; Fiorini and Shiller 1998; Lozano-Pérez, Mason and
Taylor 1984).

1. Obstacles grown by the 95 % ellipse of an anisotropic position error keep a corridor open
   that a fixed margin (the disc of the worst direction) closes; the plan among the grown
   obstacles is shorter, and a Monte-Carlo check of Gaussian errors along it stays under 5 %.
2. Velocity obstacles: eight agents swap across a circle and a robot crosses a stream of moving
   discs; every pair keeps apart at every instant (checked densely between the samples).
3. Pre-image backchaining: a point robot with a ±10° velocity cone and friction reaches a hole
   under a shelf; every seeded Monte-Carlo run from the computed pre-image ends in the goal.
"""
import os
import tempfile

import numpy as np

import mantis as mt

# --- 1. grown obstacles vs a fixed margin ---------------------------------------------------
boxes = [np.array([[1.0, 0.5], [3, 0.5], [3, 2], [1, 2]]),
         np.array([[1.0, -2], [3, -2], [3, -0.5], [1, -0.5]])]
cov = np.diag([0.3 ** 2, 0.05 ** 2])                 # unsure along the corridor, sure across
chi = mt.chi2_scale(0.95, 2)
grown = mt.uncertain_obstacles(boxes, cov, level=0.95)
fixed = mt.uncertain_obstacles(boxes, np.eye(2) * cov.max(), level=0.95)   # radius χ σ_max
bounds = (-1.0, -3.5, 5.0, 3.5)
a = mt.visibility_plan(grown, [0, 0], [4, 0], bounds=bounds)
b = mt.visibility_plan(fixed, [0, 0], [4, 0], bounds=bounds)
assert a.success and b.success and a.cost < b.cost
print(f"grown obstacles: path {a.cost:.3f} through the corridor; fixed margin "
      f"{chi * 0.3:.3f}: path {b.cost:.3f} around")
# the ellipse swept along the plan never enters an obstacle, and Gaussian errors hit one at
# most 5 % of the time at every point of the plan
g = mt.grow_obstacle(boxes[0], cov, level=0.95)
t = np.linspace(0, 1, 60)[:, None]
pts = np.vstack([(1 - t) * p + t * q for p, q in zip(a.path[:-1], a.path[1:])])
rng = np.random.default_rng(0)
err = rng.multivariate_normal([0, 0], cov, 4000)


def inside(X, P):
    N = np.stack([np.roll(P, -1, 0)[:, 1] - P[:, 1], P[:, 0] - np.roll(P, -1, 0)[:, 0]], 1)
    return (np.einsum("nkj,kj->nk", X[:, None, :] - P[None], N) < 0).all(1)


ang = np.linspace(0, 2 * np.pi, 361)
ell = chi * np.stack([np.cos(ang), np.sin(ang)], 1) @ np.linalg.cholesky(cov).T
worst = 0.0
for p in pts:
    assert not any(inside(p + ell, B).any() for B in boxes)
    worst = max(worst, np.mean([inside(p + err, B) for B in boxes], axis=1).sum())
assert worst <= 0.05
print(f"Monte-Carlo collision rate along the plan ≤ {worst:.3%} (level 95 %); polygon error "
      f"{g.error:.1e}")

# --- 2. velocity obstacles: crossings ---------------------------------------------------------
runs = {s: mt.simulate_crossing(s, n_agents=8, seed=0) for s in ("circle", "stream")}
for s, r in runs.items():
    assert r.success and r.reached.all() and r.min_separation >= 0
    P = np.concatenate([r.positions, r.obstacles], 1)
    R = np.r_[r.radii, r.obstacle_radii]
    iu = np.triu_indices(len(R), 1)
    sub = np.linspace(0, 1, 20)[:, None, None]
    dense = min(float((np.linalg.norm(X[:, iu[0]] - X[:, iu[1]], axis=-1) - R[iu[0]] - R[iu[1]]).min())
                for X in ((1 - sub) * P[k] + sub * P[k + 1] for k in range(len(P) - 1)))
    assert dense >= -1e-9
    print(f"{s}: {len(r.radii)} agent(s), {len(R) - len(r.radii)} moving disc(s), arrived at "
          f"t = {r.times[-1]:.2f} s, min separation {r.min_separation:.2e} (dense {dense:.2e})")

# --- 3. pre-image backchaining ---------------------------------------------------------------
floor = [[[0, 0], [2.75, 0], [2.75, 0.5], [0, 0.5]], [[3.25, 0], [6, 0], [6, 0.5], [3.25, 0.5]],
         [[0, 2.0], [2.0, 2.0], [2.0, 2.3], [0, 2.3]]]                       # floor, shelf
hole = [[2.75, 0], [3.25, 0], [3.25, 0.45], [2.75, 0.45]]            # whole cells of 0.25
world = mt.compliant_world(floor, hole, bounds=(0, 0, 6, 4), uncertainty=np.radians(10),
                           friction=0.25, cell=0.25)
commands = np.radians([-90, -60, -120, 0, 180])
plan = mt.backchain(world, [0.5, 3.5], commands)
assert plan.success
ny, nx = world.shape
cells = rng.choice(np.flatnonzero(plan.preimages[-1].ravel()), 2000)
starts = np.stack([(cells % nx + rng.random(len(cells))) * world.cell,
                   (cells // nx + rng.random(len(cells))) * world.cell], 1)
starts = starts[world.free(starts)]
run = mt.execute_backchain(plan, starts, seed=1)
assert run.success and world.in_goal(run.final).all()
print(f"pre-images (cells) {plan.preimages.reshape(len(plan.preimages), -1).sum(1).tolist()}; "
      f"from (0.5, 3.5): {np.degrees(plan.sequence).round().tolist()} deg; "
      f"{run.reached.sum()}/{len(starts)} Monte-Carlo runs reached the hole")

try:  # the four pictures, when the optional matplotlib is installed
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 2, figsize=(11, 9))
    for B, G, F in zip(boxes, grown, fixed):
        ax[0, 0].fill(*B.T, color="0.4")
        ax[0, 0].plot(*np.vstack([G, G[:1]]).T, "b-", lw=1)
        ax[0, 0].plot(*np.vstack([F, F[:1]]).T, "r--", lw=1)
    ax[0, 0].plot(*a.path.T, "b.-", label="grown (ellipse)")
    ax[0, 0].plot(*b.path.T, "r.-", label="fixed margin")
    for p in a.path[1:-1]:
        ax[0, 0].plot(*(p + ell).T, "c-", lw=0.7)
    ax[0, 0].set(aspect="equal", title="obstacles grown by the 95 % ellipse")
    ax[0, 0].legend(fontsize=8)
    vo = mt.velocity_obstacle([0, 0], 0.3, [2, 0.5], 0.3, [-0.3, 0.1], tau=3.0)
    V = np.stack(np.meshgrid(np.linspace(-2, 2, 200), np.linspace(-2, 2, 200)), -1).reshape(-1, 2)
    ax[0, 1].scatter(*V[vo.contains(V)].T, s=1, c="orange")
    ax[0, 1].plot(*vo.boundary(length=2.5).T, "k-")
    ax[0, 1].set(aspect="equal", xlim=(-2, 2), ylim=(-2, 2), title="truncated VO (τ = 3 s)")
    r = runs["circle"]
    for i in range(r.positions.shape[1]):
        ax[1, 0].plot(*r.positions[:, i].T, lw=1)
    ax[1, 0].set(aspect="equal", title="antipodal swap with reciprocal VOs")
    ax[1, 1].imshow(np.argmax(plan.preimages, 0) + (~plan.preimages[-1]) * 99, origin="lower",
                    extent=(0, 6, 0, 4), cmap="viridis", vmax=len(plan.preimages))
    for B in floor:
        ax[1, 1].fill(*np.array(B, float).T, color="0.3")
    for k in range(min(10, len(run.paths))):
        ax[1, 1].plot(*run.paths[k].T, "w-", lw=0.6)
    ax[1, 1].set(title="pre-images P_k (colour = stage) and Monte-Carlo runs")
    out = os.path.join(tempfile.gettempdir(), "mantis_motion_uncertainty.png")
    fig.savefig(out, dpi=80)
    plt.close(fig)
    print("plots in", out)
except ImportError:
    print("(matplotlib not installed: no plots)")
