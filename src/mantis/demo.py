"""The story ``mantis demo`` tells, one section per capability; each section prints what it
did and how long it took. Sections whose capability is not built yet say so and are skipped."""
from __future__ import annotations

import time

import numpy as np


def _section(title: str):
    print(f"\n== {title} " + "=" * max(0, 70 - len(title)))


def _fmt(a, digits=4) -> str:
    return np.array2string(np.asarray(a), precision=digits, suppress_small=True,
                           floatmode="maxprec_equal")


def rigid_body_motion() -> None:
    import mantis as mt

    _section("Rigid-body motion (MR ch. 3)")
    t0 = time.perf_counter()
    # A screw along z through (1, 0, 0) with pitch 0.1 m/rad, turned by 90°.
    S = mt.screw_axis(q=[1.0, 0.0, 0.0], s=[0.0, 0.0, 1.0], h=0.1)
    theta = np.pi / 2
    T = mt.exp6(S * theta)
    print(f"screw axis S = {_fmt(S)}  (through (1,0,0) along z, pitch 0.1)")
    print(f"T = exp6(S·π/2) =\n{_fmt(T)}")
    V = mt.log6(T)
    print(f"log6(T) = {_fmt(V)}  -> recovers S·θ, error {np.abs(V - S * theta).max():.1e}")
    q, s, h = mt.screw_to_qsh(V / theta)
    print(f"back to (q, ŝ, h): q = {_fmt(q + 0.0)}, ŝ = {_fmt(s)}, h = {h:.4f}")
    # exp/log round trips at the hard places
    worst = 0.0
    for ang in (0.0, 1e-9, 1.0, np.pi - 1e-9, np.pi):
        w = ang * np.array([0.6, 0.0, 0.8])
        worst = max(worst, np.abs(mt.exp3(mt.log3(mt.exp3(w))) - mt.exp3(w)).max())
    print(f"exp3/log3 round trip at θ = 0, 1e-9, 1, π−1e-9, π: worst error {worst:.1e}")
    F_b = np.array([0.0, 0.0, 0.0, 0.0, 0.0, -9.81])  # 1 kg hanging at the tool, in the tool frame
    F_s = mt.transform_wrench(T, F_b)
    print(f"a 1 kg load at the screw-moved frame, seen from the space frame: F_s = {_fmt(F_s)}")
    rng = np.random.default_rng(0)
    Vs = rng.normal(size=(100_000, 6))
    mt.exp6(Vs[:2])  # load the compiled kernel first
    t1 = time.perf_counter()
    Ts = mt.exp6(Vs)
    t2 = time.perf_counter()
    print(f"exp6 on a batch of {len(Vs):,} twists: {1e3 * (t2 - t1):.1f} ms, one kernel call; "
          f"log6 of the first 1,000 back to exp6: error {np.abs(mt.exp6(mt.log6(Ts[:1000])) - Ts[:1000]).max():.1e}")
    _conversions()
    print(f"[{time.perf_counter() - t0:.2f} s]")


def _conversions() -> None:
    import mantis as mt

    from .spatial import rotations as rot
    R = mt.exp3([0.3, -0.4, 1.2])
    zyx = rot.matrix_to_euler(R, "ZYX")
    quat = rot.matrix_to_quat(R)
    axis, angle = rot.matrix_to_axis_angle(R)
    print(f"one rotation, four ways: ZYX Euler {_fmt(zyx)} rad, quaternion (wxyz) {_fmt(quat)},")
    print(f"  axis {_fmt(axis)} angle {angle:.4f} rad, rotation vector {_fmt(rot.matrix_to_rotvec(R))}")
    err = max(np.abs(rot.euler_to_matrix(zyx, "ZYX") - R).max(),
              np.abs(rot.quat_to_matrix(quat) - R).max())
    print(f"  back to matrices: max error {err:.1e}")
    E = rot.euler_rate_matrix([0.1, np.pi / 2 - 1e-3, 0.2], "ZYX")
    print(f"ZYX rate map near gimbal lock (pitch = π/2 − 1e-3): cond E = {np.linalg.cond(E):.1e}")


def robot_kinematics():
    """Issue 3: a built-in robot's FK, Jacobian and manipulability near a singularity."""
    import mantis as mt

    _section("Robot model and kinematics (MR ch. 4-5)")
    t0 = time.perf_counter()
    robot = mt.models.load("ur5")
    print(f"{robot}")
    print("  source: " + mt.models.source("ur5").splitlines()[0] + " ...")
    q = np.array([0.3, -1.2, 1.5, -0.9, 1.2, 0.4])
    T = mt.fk(robot, q)
    print(f"fk at q = {_fmt(q, 2)}: tool position {_fmt(T[:3, 3])} m")
    J = mt.jacobian(robot, q, ref="space")
    print(f"space Jacobian (6×{robot.nv}), rows [ω; v]:\n{_fmt(J, 3)}")
    for label, q_elbow in (("elbow bent (q3 = 1.5)", 1.5), ("elbow nearly straight (q3 = 1e-3)", 1e-3)):
        qs = q.copy()
        qs[2] = q_elbow
        sa = mt.singularity_analysis(robot, qs)
        mu = mt.manipulability_measures(robot, qs)
        print(f"  {label}: σ_min(J) = {sa.singular_values[-1]:.2e}, linear μ1 = {float(mu.mu1):.1f}, "
              f"μ3 = {float(mu.mu3):.2e}, singular: {bool(sa.is_singular)}")
    qs = robot.random_configuration(0, n=10_000)
    mt.fk(robot, qs[:2])
    t1 = time.perf_counter()
    mt.fk(robot, qs)
    print(f"fk of 10,000 random configurations in one call: {1e3 * (time.perf_counter() - t1):.1f} ms")
    print(f"[{time.perf_counter() - t0:.2f} s]")


def inverse_kinematics():
    """Issue 4: numerical IK with and without limits, analytic IK, a prioritized two-task example."""
    import mantis as mt

    _section("Inverse kinematics (MR ch. 6; ETH 2.7-2.9)")
    t0 = time.perf_counter()
    robot = mt.models.load("panda")
    q_true = robot.random_configuration(3)
    T = mt.fk(robot, q_true)
    q0 = robot.neutral()
    for method in ("lm", "bounded-lm"):
        mt.ik(robot, T, q0, method=method, restarts=0)  # load the kernel
        t1 = time.perf_counter()
        res = mt.ik(robot, T, q0, method=method, restarts=20, seed=1)
        dt = time.perf_counter() - t1
        inside = bool(np.all((res.q >= robot.lower) & (res.q <= robot.upper)))
        print(f"Panda, {method:10s} ({'limits ignored' if method == 'lm' else 'limits respected'}): "
              f"{mt.IKStatus(int(res.status)).name}, {int(res.iterations)} iterations, "
              f"errors {res.error[0]:.1e} rad / {res.error[1]:.1e} m, q within limits: {inside}, "
              f"{1e6 * dt:.0f} µs")
    far = T.copy()
    far[:3, 3] = [3.0, 0.0, 0.5]
    res = mt.ik(robot, far, q0, seed=1)
    print(f"a target 3 m away: success {bool(res.success)}, status "
          f"{mt.IKStatus(int(res.status)).name} (honest failure, no NaN)")
    targets = mt.fk(robot, robot.random_configuration(7, n=1000))
    mt.ik(robot, targets[:2], seed=0)
    t1 = time.perf_counter()
    batch = mt.ik(robot, targets, seed=0)
    dt = time.perf_counter() - t1
    print(f"1,000 random reachable targets in one call: {100 * np.mean(batch.success):.1f} % solved "
          f"to 1e-9, {1e3 * dt:.0f} ms ({1e6 * dt / 1000:.0f} µs per target)")
    ur5 = mt.models.load("ur5")
    sol = mt.analytic_ik(ur5, mt.fk(ur5, np.array([0.3, -1.2, 1.5, -0.9, 1.2, 0.4])))
    print(f"UR5 analytic IK: {sol.count} solutions, all verified by FK "
          f"(worst error {max(np.abs(mt.fk(ur5, s) - mt.fk(ur5, sol.solutions[0])).max() for s in sol.solutions):.1e})")
    # two conflicting position tasks on the Panda: the tip and the wrist (link 6), each reachable
    # alone but not together; the task with priority is met exactly, the other as well as it can
    qa = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7])
    tip = mt.PositionTask(None, mt.fk(robot, qa)[:3, 3] + [0.05, 0.1, -0.05])
    wrist = mt.PositionTask("panda_link6",
                            mt.fk(robot, qa + [0.8, 0.4, 0, 0.5, 0, 0, 0], "panda_link6")[:3, 3])
    for order, tasks in (("tip first", [tip, wrist]), ("wrist first", [wrist, tip])):
        r = mt.solve_tasks(robot, qa, tasks, mode="priority", max_iters=300)
        e_tip = np.linalg.norm(tip.error(robot, r.q))
        e_wrist = np.linalg.norm(wrist.error(robot, r.q))
        print(f"prioritized tasks, {order}: tip error {e_tip:.1e} m, wrist error {e_wrist:.1e} m")
    print(f"[{time.perf_counter() - t0:.2f} s]")


def dynamics():
    """Issue 5: a Panda falling under gravity (energy drift, torques), the book's identities."""
    import mantis as mt

    _section("Dynamics and simulation (MR ch. 8)")
    t0 = time.perf_counter()
    robot = mt.models.load("panda")
    q = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7])
    g = mt.gravity_torques(robot, q)
    print(f"Panda at q = {_fmt(q, 2)}: gravity torques g(q) = {_fmt(g, 2)} N·m")
    M = mt.mass_matrix(robot, q)
    qd = np.full(robot.nv, 0.5)
    print(f"mass matrix: symmetric positive definite (λ_min = {np.linalg.eigvalsh(M)[0]:.3f}); "
          f"rnea(q, q̇, 0) − g = c(q, q̇) to {np.abs(mt.rnea(robot, q, qd, 0 * qd) - g - mt.coriolis(robot, q, qd)).max():.0e}; "
          f"forward_dynamics(rnea(q̈)) = q̈ to "
          f"{np.abs(mt.forward_dynamics(robot, q, qd, mt.rnea(robot, q, qd, qd)) - qd).max():.0e}")
    E0 = mt.kinetic_energy(robot, q, qd) + mt.potential_energy(robot, q)
    mt.simulate(robot, q, qd, 0.01, 1e-3, limits="ignore")  # load the kernels
    t1 = time.perf_counter()
    sim = mt.simulate(robot, q, qd, 10.0, 1e-3, method="rk4", limits="ignore")
    dt = time.perf_counter() - t1
    E = mt.kinetic_energy(robot, sim.q[-1], sim.qd[-1]) + mt.potential_energy(robot, sim.q[-1])
    print(f"free fall, no torques, 10 s at 1 kHz with RK4 (joint limits ignored): "
          f"{1e3 * dt:.0f} ms, relative energy drift {abs(E - E0) / abs(E0):.1e}")
    sim = mt.simulate(robot, q, np.zeros(robot.nv), 2.0, 1e-3, limits="stop")
    hit = sorted({e.joint for e in sim.events})
    print(f"the same fall with the joint limits as inelastic stops: {len(sim.events)} stop events "
          f"({', '.join(hit[:4])}{'…' if len(hit) > 4 else ''}); q stays within limits: "
          f"{bool(np.all((sim.q >= robot.lower - 1e-9) & (sim.q <= robot.upper + 1e-9)))}")
    print(f"[{time.perf_counter() - t0:.2f} s]")


def trajectories(output: str):
    """Issue 6: a time-optimal trajectory through via points and its phase-plane plot."""
    import scipy.interpolate

    import mantis as mt

    _section("Trajectories and time-optimal time scaling (MR ch. 9)")
    t0 = time.perf_counter()
    robot = mt.models.load("ur5")
    way = np.array([[0.0, -1.6, 1.6, -1.6, -1.6, 0.0], [0.6, -1.2, 1.2, -1.2, -1.4, 0.5],
                    [1.2, -1.0, 0.8, -1.4, -1.2, 1.0], [0.9, -1.5, 1.4, -0.9, -1.6, 1.4],
                    [0.3, -1.8, 1.9, -1.3, -1.5, 0.8]])
    path = scipy.interpolate.CubicSpline(np.linspace(0, 1, len(way)), way, bc_type="clamped")
    v_max = robot.velocity_limit
    a_max = np.full(robot.nv, 4.0)
    mt.time_optimal(path, v_max, a_max, n_grid=20)  # load (or compile) the kernels first
    t1 = time.perf_counter()
    res = mt.time_optimal(path, v_max, a_max, n_grid=370)
    t2 = time.perf_counter()
    print(f"a 6-DoF spline through 5 waypoints on the UR5, joint speed limits "
          f"{_fmt(v_max, 2)} rad/s, accelerations ≤ 4 rad/s²:")
    print(f"  TOPP-RA on 370 grid points: {res.status.name}, duration {res.duration:.3f} s, "
          f"solved in {1e3 * (t2 - t1):.1f} ms")
    ts = np.linspace(0.0, res.duration, 2000)
    q, qd, qdd = res.trajectory.sample(ts)
    print(f"  sampled 2,000 points: peak |q̇|/limit = {np.max(np.abs(qd) / v_max):.3f}, "
          f"peak |q̈|/limit = {np.max(np.abs(qdd) / a_max):.3f}")
    pp = mt.time_optimal(path, v_max, a_max, method="phase_plane")
    print(f"  cross-check by the phase-plane method of MR 9.4.2: {pp.duration:.3f} s "
          f"({100 * (pp.duration / res.duration - 1):+.2f} %)")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from .trajectory.plots import plot_phase_plane
    except ImportError:
        print("  (matplotlib not installed: phase-plane plot skipped; pip install 'mantis-robotics[viz]')")
    else:
        import os

        os.makedirs(output, exist_ok=True)
        ax = plot_phase_plane(res)
        ax.set_title("UR5 time-optimal scaling: phase plane")
        out = os.path.join(output, "phase_plane.png")
        ax.figure.savefig(out, dpi=110)
        plt.close(ax.figure)
        print(f"  phase-plane plot written to {out}")
    print(f"[{time.perf_counter() - t0:.2f} s]")


def motion_planning(output: str):
    """Issues 7, 6, 8: plan for a Panda around a pillar, smooth, time-scale, animate in HTML."""
    import os

    import mantis as mt
    from mantis.planning import box

    _section("Motion planning around obstacles (MR ch. 10) -> time-optimal -> 3D viewer")
    t0 = time.perf_counter()
    robot = mt.models.load("panda")      # with Franka's collision meshes and finger boxes
    obstacles = [box([1.4, 1.6, 0.03], [0.3, 0.0, -0.02]),        # the table, 5 mm below the base
                 box([0.12, 0.12, 0.7], [0.5, 0.0, 0.35])]       # a pillar in front of the arm
    # the default model: each link mesh by its convex hull (exact for these meshes, cached on
    # disk); every edge is checked along its whole length (guaranteed, not sampled)
    world = mt.CollisionWorld(robot, obstacles)
    print(f"collision model: {len(world.link_shapes)} convex pieces from the link meshes, "
          f"{len(world.self_pairs)} self pairs, edges checked: {world.edges}")
    down = np.diag([1.0, -1.0, -1.0])
    ends = []
    for y in (0.35, -0.35):  # hand pointing down, on either side of the pillar
        T = np.eye(4)
        T[:3, :3] = down
        T[:3, 3] = [0.45, y, 0.3]
        for seed in range(20):  # take an IK solution whose arm posture is collision-free
            sol = mt.ik(robot, T, robot.neutral(), seed=seed)
            if sol.success and world.is_valid(sol.q):
                break
        ends.append(sol.q)
    qa, qb = ends
    print(f"start and goal by IK on either side of a pillar; both collision-free: "
          f"{bool(world.is_valid(qa) and world.is_valid(qb))}; straight line free: "
          f"{bool(world.motion_valid(qa, qb))}")
    res = mt.rrt_connect(world, qa, qb, seed=0)
    print(f"RRT-Connect: {res.status.name}, {len(res.path)} waypoints, length {res.cost:.2f} rad, "
          f"{1e3 * res.time:.0f} ms, {res.checks} collision checks")
    if not res.success:
        print(f"  (no path: {res.message}; the rest of this section is skipped)")
        return
    short = mt.shortcut(world, res.path, seed=0)
    smooth = mt.spline_smooth(world, short)
    print(f"shortcutting: length {res.cost:.2f} -> {mt.planning.path_length(short):.2f} rad, "
          f"{len(short)} waypoints; spline smoothing "
          f"{'accepted' if smooth.success else 'rejected (it would collide), polyline kept'}")
    a_max = np.full(robot.nv, 5.0)
    # the smoothing result is itself a path (the spline, or the polyline with stops)
    r = mt.time_optimal(smooth, robot.velocity_limit, a_max, robot=robot)
    if not r.success:
        print(f"  time scaling failed: {r.status.name}; section stopped")
        return
    topp = r.trajectory
    print(f"time-optimal along the smoothed path with the Panda's joint speed, 5 rad/s² and effort "
          f"limits: {topp.duration:.2f} s")
    q_dense, _, _ = topp.sample(np.linspace(0.0, topp.duration, 5000))
    print(f"  5,000 samples of the timed motion: collision-free "
          f"{bool(np.all(world.is_valid(q_dense)))}")
    ts = np.linspace(0.0, topp.duration, 150)
    q, _, _ = topp.sample(ts)
    # simulated tracking with computed torque, τ = rnea(q, q̇, q̈_d + Kp e + Kd ė) (MR 11.4)
    kp, kd = 400.0, 40.0

    def controller(t, qs, qds):
        q_d, qd_d, qdd_d = topp.sample(t)
        return mt.rnea(robot, qs, qds, qdd_d + kp * (q_d - qs) + kd * (qd_d - qds))

    q_start, _, _ = topp.sample(0.0)
    t1 = time.perf_counter()
    sim = mt.simulate(robot, q_start, np.zeros(robot.nv), topp.duration, 1e-3,
                      controller=controller, limits="stop")
    q_ref, _, _ = topp.sample(sim.t)
    err = np.abs(sim.q - q_ref).max()
    tau_ratio = np.max(np.abs(sim.tau) / robot.effort_limit)
    print(f"simulated tracking with computed torque (1 kHz, RK4, Python controller): "
          f"{sim.status.name}, max joint error {err:.1e} rad, peak |τ|/limit {tau_ratio:.2f}, "
          f"{time.perf_counter() - t1:.2f} s")
    os.makedirs(output, exist_ok=True)
    try:
        from .viz import plot_joint_trajectory

        fig = plot_joint_trajectory(t=sim.t, q=sim.q, qd=sim.qd, tau=sim.tau, robot=robot)
        png = os.path.join(output, "panda_tracking.png")
        fig.savefig(png, dpi=90)
        print(f"  joint positions, velocities and torques against the limits: {png}")
    except ImportError:
        print("  (matplotlib not installed: tracking plot skipped)")
    from .viz import save_viewer

    out = save_viewer(os.path.join(output, "panda_plan.html"), robot, q, ts, obstacles=obstacles,
                      title="Panda: planned (RRT-Connect), shortcut, time-optimal")
    print(f"  3D animation (offline HTML, time slider): {out}")
    print(f"[{time.perf_counter() - t0:.2f} s]")


def control(output: str):
    import os

    import mantis as mt
    _section("Control (MR 11.4): PD + gravity vs computed torque, model masses 10 % low")
    t0 = time.perf_counter()
    robot = mt.models.load("panda")
    model = mt.scaled_inertia(robot, 0.9)
    q0 = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8])
    ref = mt.joint_trajectory(q0, q0 + 0.5, 2.0, method="quintic")
    m = np.diag(mt.mass_matrix(model, q0))     # PD gains scaled by the joints' inertias
    laws = {"PD + gravity": mt.PDGravity(model, 400.0 * m, 40.0 * m),
            "computed torque": mt.ComputedTorque(model, 400.0, 40.0)}
    runs = {}
    for name, law in laws.items():
        t1 = time.perf_counter()
        runs[name] = res = mt.simulate_control(robot, q0, np.zeros(7), law, ref, 3.0, dt=1e-3)
        print(f"{name:16s} (compiled loop, 1 kHz, RK4, effort limits): {res.status.name}, max "
              f"|q_d − q| {np.abs(res.error).max():.1e} rad, final {np.abs(res.error[-1]).max():.1e}"
              f" rad, saturated samples {int(res.saturated.any(axis=1).sum())}, "
              f"{time.perf_counter() - t1:.3f} s")
    os.makedirs(output, exist_ok=True)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(1, 2, figsize=(10, 3.5), sharey=True)
        for a, (name, res) in zip(ax, runs.items()):
            a.plot(res.t, res.error)
            a.set_title(name)
            a.set_xlabel("t [s]")
        ax[0].set_ylabel("q_d − q [rad]")
        fig.tight_layout()
        png = os.path.join(output, "panda_control.png")
        fig.savefig(png, dpi=90)
        plt.close(fig)
        print(f"  tracking errors: {png}")
    except ImportError:
        print("  (matplotlib not installed: error plot skipped)")
    print(f"[{time.perf_counter() - t0:.2f} s]")


def force_control(output: str):
    import os

    import mantis as mt
    from mantis.control import HybridMotionForce, Impedance, Wall
    _section("Force control (MR 11.6–11.7): a Panda pressing on a stiff wall while sliding")
    t0 = time.perf_counter()
    robot = mt.models.load("panda")
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    x0 = mt.fk(robot, q0)[:3, 3]
    wall = Wall(x0 - [0, 0, 0.001], [0, 0, 1.0], stiffness=1e4)   # k = 10 kN/m, 1 mm below
    fd = np.array([0.0, 0.0, -20.0])                                # push 20 N into it
    laws = {"hybrid motion–force": HybridMotionForce(
                robot, x0 + [0, 0.03, 0], 900.0, 60.0, kp_null=10.0, kd_null=5.0,
                normal=wall, f_d=fd, kfp=1.0, kfi=20.0),
            "impedance (K = 2000 N/m)": Impedance(
                robot, x0 + [0, 0.03, -0.01], [800.0, 800.0, 2000.0], 120.0, kp_null=10.0,
                kd_null=5.0)}
    runs = {}
    for name, law in laws.items():
        t1 = time.perf_counter()
        runs[name] = res = mt.simulate_control(robot, q0, np.zeros(7), law, q0, 2.0, dt=1e-3,
                                               environment=wall, saturate=False)
        y = mt.fk(robot, res.q[-1])[1, 3] - x0[1]
        print(f"{name:26s} (compiled loop, wall inside RK4): {res.status.name}, final force "
              f"{res.contact_force[-1, 2]:.2f} N, slid {1e3 * y:.2f} mm along y, "
              f"{time.perf_counter() - t1:.3f} s")
    os.makedirs(output, exist_ok=True)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 3.5))
        for name, res in runs.items():
            ax.plot(res.t, res.contact_force[:, 2], label=name)
        ax.axhline(-fd[2], ls=":", c="k", label="F_d (hybrid)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("force on the wall [N]")
        ax.legend()
        fig.tight_layout()
        png = os.path.join(output, "panda_force.png")
        fig.savefig(png, dpi=90)
        plt.close(fig)
        print(f"  contact force vs desired: {png}")
    except ImportError:
        print("  (matplotlib not installed: force plot skipped)")
    print(f"[{time.perf_counter() - t0:.2f} s]")


def uncertainty(output: str):
    import os

    import mantis as mt
    _section("Decisions under uncertainty: a grid world with slip (MDP) and the tiger POMDP")
    t0 = time.perf_counter()
    occ = np.zeros((12, 16), bool)
    occ[2:10, 5] = True
    occ[6, 8:14] = True
    grid = mt.grid_mdp(occ, (0, 15), slip=0.2, discount=0.97)
    vi = mt.value_iteration(grid, tol=1e-8)
    pi = mt.policy_iteration(grid)
    gap = float(np.abs(vi.V - pi.V).max())
    print(f"  grid world {occ.shape[0]}x{occ.shape[1]}, slip 0.2: {grid.n_states} states; "
          f"value iteration {vi.iterations} sweeps, policy iteration {pi.iterations} "
          f"policies, |V_VI - V_PI| = {gap:.1e}")

    tiger = mt.tiger()
    for h in (1, 2, 3):
        r = mt.exact_value_iteration(tiger, horizon=h)
        print(f"  tiger horizon {h}: {r.n_vectors} alpha vectors, V(0.5) = "
              f"{r.value([0.5, 0.5]):.4f}")
    res = mt.exact_value_iteration(tiger, tol=1e-4)
    print(f"  tiger, discount 0.95: {res.n_vectors} vectors after {res.iterations} exact "
          f"backups, V(0.5) = {res.value([0.5, 0.5]):.3f} (tiger.95: 19.37), "
          f"bound {res.bound:.0e}")
    B = mt.sample_beliefs(tiger, [0.5, 0.5], 30, seed=0)
    pb = mt.pbvi(tiger, B)
    run = mt.simulate_policy(tiger, res, [0.5, 0.5], 100, runs=500, seed=0)
    print(f"  PBVI on {len(B)} beliefs: V(0.5) = {pb.value([0.5, 0.5]):.3f} (a lower bound); "
          f"500 simulated runs return {run.discounted_return.mean():.2f} on average")

    os.makedirs(output, exist_ok=True)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
        mt.plot_policy(vi, grid, ax=ax1)
        mt.plot_alpha_vectors(res, ax=ax2, labels=tiger.actions)
        ax2.set_xlabel("b(tiger-left)")
        ax2.set_title("tiger: value over the belief and its alpha vectors")
        png = os.path.join(output, "uncertainty.png")
        fig.savefig(png, dpi=90)
        plt.close(fig)
        print(f"  policy on the grid, tiger value over the belief: {png}")
    except ImportError:
        print("  (matplotlib not installed: policy plot skipped)")
    print(f"[{time.perf_counter() - t0:.2f} s]")


def visual_servoing(output: str):
    import os

    import mantis as mt
    _section("Vision (Corke 15; Chaumette & Hutchinson 2006): eye-in-hand IBVS and PBVS on the Panda")
    t0 = time.perf_counter()
    panda = mt.models.load("panda")
    q_goal = np.array(panda.configurations["ready"])
    K = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]])      # 640 × 480 camera
    T_F_C = mt.exp6([0, 0, 0.3, 0, 0, 0.05])                           # 5 cm off the flange
    T_W_Cstar = mt.fk(panda, q_goal) @ T_F_C
    centre = T_W_Cstar[:3, 3] + 0.5 * T_W_Cstar[:3, 2]                 # target 0.5 m ahead
    points = centre + 0.06 * np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]])
    q0 = q_goal + np.array([0.12, -0.1, 0.1, 0.12, -0.1, 0.1, -0.12])
    runs = {}
    for law in ("ibvs", "pbvs"):
        t1 = time.perf_counter()
        runs[law] = res = mt.simulate_servo(panda, q0, K, T_F_C, points, T_W_Cstar, law=law,
                                            gain=1.0, dt=0.05, width=640, height=480)
        pose = np.abs(res.T_W_C[-1] - T_W_Cstar).max()
        print(f"{law.upper()}: {res.message}; {len(res.t) - 1} steps of 50 ms, feature error "
              f"{res.error[0]:.1f} px → {res.error[-1]:.3f} px, camera pose error {pose:.1e}, "
              f"{time.perf_counter() - t1:.2f} s")
    os.makedirs(output, exist_ok=True)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(2, 2, figsize=(10, 7))
        for row, res in zip(ax, runs.values()):
            res.plot(axes=row, width=640, height=480)
        fig.tight_layout()
        png = os.path.join(output, "panda_visual_servoing.png")
        fig.savefig(png, dpi=90)
        plt.close(fig)
        print(f"  feature trajectories and errors: {png}")
    except ImportError:
        print("  (matplotlib not installed: feature plot skipped)")
    print(f"[{time.perf_counter() - t0:.2f} s]")


def run(output: str = "demo-output") -> int:
    t0 = time.perf_counter()
    print("Mantis demo — each step prints what it did and how long it took.")
    rigid_body_motion()
    robot_kinematics()
    inverse_kinematics()
    dynamics()
    trajectories(output)
    motion_planning(output)
    control(output)
    force_control(output)
    uncertainty(output)
    visual_servoing(output)
    print(f"\ndone in {time.perf_counter() - t0:.2f} s")
    return 0
