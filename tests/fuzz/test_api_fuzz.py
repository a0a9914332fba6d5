"""Seeded argument fuzzer over the public API (``mantis.__all__``; issue 12).

Each public function has a valid base call (``TEMPLATES``); a case replaces one argument, or one
keyword option, by a hostile value derived from the valid one (NaN/inf/huge entries, wrong
shapes, empty arrays, str/None/dict/bytes, ragged or string lists, complex, bools, huge ints,
a zero-DOF robot with empty q, broken callables). Each call runs under a watchdog and must
return or raise a MantisError (a TypeError only for a call Python itself cannot bind).
Successful results are re-verified (``_invariants``): IK by FK, plans by a dense re-check,
time-optimal results by finite differences, dynamics by the identities of MR 8; a plain array
result with NaN/inf for a NaN/inf input is a silently accepted bad input. A base call that does
not succeed is itself a finding (the template or the function is wrong).
Case i of a run is ``make_case(seed, i)``, reproducible alone.
"""
from __future__ import annotations

import functools
import inspect
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, make_interp_spline

sys.path.insert(0, str(Path(__file__).parent))
import _invariants as inv  # noqa: E402

import mantis as mt  # noqa: E402
import mantis.planning as P  # noqa: E402

pytestmark = pytest.mark.fuzz


@functools.lru_cache(None)
def ctx():
    """The shared valid objects: small robots, a world, paths, a graph."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r2 = mt.models.load("planar2r")
        ur5 = mt.models.load("ur5")
        r0 = mt.Robot.from_urdf('<robot name="z"><link name="a"/></robot>')
    world = mt.CollisionWorld(r2, [P.sphere(0.3, [1.2, 0.8, 0])], self_collision=False)
    q = np.array([0.3, -0.4])
    T5 = mt.fk(ur5, np.full(6, 0.2))
    return dict(r2=r2, ur5=ur5, r0=r0, world=world, world0=mt.CollisionWorld(r0), q=q,
                qd=np.array([0.5, -0.2]), T5=T5, T2=mt.fk(r2, q),
                path=CubicSpline([0, 1], [[0, 0], [1, 0.5]], bc_type="clamped"),
                graph=P.Graph(3, [[0, 1], [1, 2]], [1.0, 2.0]))


R = mt.exp3([0.1, 0.2, 0.3])
T = mt.exp6([0.1, 0.2, 0.3, 1, 2, 3])
SA = np.array([[0.0, 1, 0], [0, 0, 1], [-1, -2, -3]])   # a controllable, observable system
SB, SC = np.array([[0.0], [0], [1]]), np.array([[1.0, 0, 0]])
W3, V6, Q4 = np.array([0.1, -0.2, 0.3]), np.array([0.1, 0.2, 0.3, 1, 2, 3]), np.array([1., 0, 0, 0])
# uncertainty — motion under uncertainty: a polygon, a covariance, a small compliant world
UPOLY, UCOV = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]]), np.array([[0.04, 0.01], [0.01, 0.02]])
UOBS = [[[0, 0], [1.5, 0], [1.5, 0.5], [0, 0.5]], [[2.5, 0], [4, 0], [4, 0.5], [2.5, 0.5]]]
UGOAL = [[1.5, 0], [2.5, 0], [2.5, 0.5], [1.5, 0.5]]


@functools.lru_cache(None)
def _u_world():
    return mt.compliant_world(UOBS, UGOAL, bounds=(0, 0, 4, 3), cell=0.5)


@functools.lru_cache(None)
def _u_plan():
    return mt.backchain(_u_world(), [1.0, 2.5], [-np.pi / 2, -np.pi / 3])


def _u_vo():
    return mt.velocity_obstacle([0, 0], 0.3, [2, 0.2], 0.3, [0, 0], tau=4.0)
IMG = np.zeros((16, 16))
IMG[4:12, 5:11] = 1.0                                          # vision: a bright rectangle
BOARD = np.pad(np.kron(np.indices((5, 5)).sum(0) % 2, np.ones((10, 10))), 10, constant_values=1.0)
VK = np.array([[400.0, 0, 160], [0, 400.0, 120], [0, 0, 1]])   # vision: camera intrinsics


def _points(c):
    """Four points 0.5 m ahead of the UR5 camera at q = 0.2 (its flange, vision templates)."""
    T5 = c["T5"]
    return T5[:3, 3] + 0.5 * T5[:3, 2] + np.array([[-.05, -.05, 0], [.05, -.05, 0], [.05, .05, 0],
                                                    [-.05, .05, 0]]) @ T5[:3, :3].T


def _spatial():
    one = {"w": W3, "V": V6, "R": R, "T": T, "M": T, "S": V6, "X": mt.twist_to_se3(V6), "p": W3,
           "c": W3, "s": np.array([1.0, 0.5, 0.5]), "r": W3, "q": Q4, "v": W3}
    out = {}
    for name in mt.__all__:
        f = getattr(mt, name)
        if not inspect.isfunction(f) or not f.__module__.startswith("mantis.spatial"):
            continue
        req = [p.name for p in inspect.signature(f).parameters.values() if p.default is p.empty]
        if all(a in one for a in req):
            vals = [one[a] for a in req]
            if name in ("distance_to_so3", "project_to_so3", "is_so3"):
                vals = [R]
            if name == "quat_rotate":
                vals = [Q4, W3]
            if name == "unskew":
                vals = [mt.skew(W3)]
            out[name] = (lambda vals: lambda c: (vals, {}))(vals)
    return out


def _vision():
    """vision: a camera, a 4×3 board seen in 3 views (pinhole, numpy only), 4 hand–eye stations."""
    cam = mt.vision.Camera(500.0, 500.0, 160.0, 120.0, dist=(-0.1, 0.01, 0, 0, 0))
    gx, gy = np.meshgrid(np.arange(4.0), np.arange(3.0))
    board = np.c_[gx.ravel(), gy.ravel()] * 0.03 - [0.045, 0.03]
    K = np.array([[500.0, 0, 160], [0, 500, 120], [0, 0, 1]])
    views, Tv = [], []
    for w in ([0.3, 0, 0], [0, 0.3, 0.1], [-0.2, 0.2, 0]):
        Tk = mt.rp_to_transform(mt.exp3(w), [0, 0, 0.5])
        h = (np.c_[board, np.zeros(12)] @ Tk[:3, :3].T + Tk[:3, 3]) @ K.T
        views.append(h[:, :2] / h[:, 2:])
        Tv.append(Tk)
    views, Tv = np.array(views), np.array(Tv)
    P3 = np.c_[board, np.zeros(12)]
    Tg = np.array([mt.exp6(w) for w in ([0, 0, 0, 0.1, 0, 0], [0.5, 0, 0, 0, 0.2, 0],
                                         [0, 0.6, 0, 0, 0, 0.3], [0.3, 0.3, 0.7, 0.1, 0.1, 0])])
    Tc = np.linalg.inv(Tg @ T) @ mt.exp6([0, 0, 1.0, 0.5, 0, 0])
    return {
        "project": lambda c: ([cam, [[0.1, 0.0, 1.0], [0, 0.1, 2.0]]], {}),
        "back_project": lambda c: ([cam, [[170.0, 120.0]]], {"depth": None}),
        "camera_pose": lambda c: ([c["r2"], c["q"], None, T], {}),
        "project_world": lambda c: ([cam, np.eye(4), [[0.1, 0.0, 1.0]]], {}),
        "homography": lambda c: ([board, views[0]], {}),
        "apply_homography": lambda c: ([np.eye(3) + 0.01, board], {}),
        "homography_to_pose": lambda c: ([K @ Tv[0][:3][:, [0, 1, 3]], K], {}),
        "solve_pnp": lambda c: ([cam, P3, mt.vision.project(cam, _tr(Tv[0], P3))[0]], {}),
        "calibrate_camera": lambda c: ([board, views], {"distortion": 0}),
        "intrinsics_from_homographies": lambda c: ([np.array([K @ t[:3][:, [0, 1, 3]] for t in Tv])], {}),
        "hand_eye": lambda c: ([Tg, Tc], {"method": "park"}),
    }


def _tr(Tk, P):
    return P @ Tk[:3, :3].T + Tk[:3, 3]


TEMPLATES = {
    **_spatial(),
    "quat_multiply": lambda c: ([Q4, Q4], {}), "slerp": lambda c: ([R, R.T, 0.3], {}),
    "slerp_quat": lambda c: ([Q4, Q4, 0.3], {}), "screw_interpolate": lambda c: ([T, np.eye(4), 0.3], {}),
    "decoupled_interpolate": lambda c: ([T, np.eye(4), 0.3], {}),
    "axis_angle_to_matrix": lambda c: ([[0, 0, 1.0], 0.3], {}),
    "euler_to_matrix": lambda c: ([W3], {"seq": "ZYX"}), "matrix_to_euler": lambda c: ([R], {}),
    "screw_axis": lambda c: ([W3, [0, 0, 1.0], 0.1], {}),
    "rp_to_transform": lambda c: ([R, W3], {}), "transform_twist": lambda c: ([T, V6], {}),
    "transform_wrench": lambda c: ([T, V6], {}),
    # kinematics
    "fk": lambda c: ([c["r2"], c["q"]], {"frame": "ee"}), "fk_all": lambda c: ([c["ur5"], np.full(6, .2)], {}),
    "fk_space": lambda c: ([T, np.array([[0, 0, 1, 0, 0, 0], [0, 0, 1, 0, -1, 0.]]).T, [.1, .2]], {}),
    "jacobian": lambda c: ([c["r2"], c["q"]], {"ref": "space"}),
    "jacobian_dot": lambda c: ([c["r2"], c["q"], c["qd"]], {}),
    "jacobian_by_propagation": lambda c: ([c["r2"], c["q"]], {}),
    "analytic_jacobian": lambda c: ([c["ur5"], np.full(6, .2)], {}),
    "joint_torques": lambda c: ([c["r2"], c["q"], V6], {}),
    "manipulability": lambda c: ([c["r2"], c["q"]], {}),
    "is_singular": lambda c: ([c["r2"], c["q"]], {}),
    "ik": lambda c: ([c["ur5"], c["T5"]], {"seed": 0, "tol_pos": 1e-9, "tol_rot": 1e-9, "restarts": 2}),
    "analytic_ik": lambda c: ([c["ur5"], c["T5"]], {}),
    "differential_ik": lambda c: ([np.eye(6)[:, :2], V6], {}),
    "pseudo_inverse": lambda c: ([np.eye(3)[:2]], {"damping": 0.0}),
    "sample_configurations": lambda c: ([[-1, -1], [1, 1], 5], {"seed": 0}),
    "sample_workspace": lambda c: ([c["r2"]], {"n": 20, "seed": 0}),
    # dynamics
    "rnea": lambda c: ([c["r2"], c["q"], c["qd"], c["qd"]], {}),
    "inverse_dynamics": lambda c: ([c["r2"], c["q"], c["qd"], c["qd"]], {}),
    "mass_matrix": lambda c: ([c["r2"], c["q"]], {}),
    "forward_dynamics": lambda c: ([c["r2"], c["q"], c["qd"], c["qd"]], {}),
    "gravity_torques": lambda c: ([c["r2"], c["q"]], {}),
    "coriolis": lambda c: ([c["r2"], c["q"], c["qd"]], {}),
    "coriolis_matrix": lambda c: ([c["r2"], c["q"], c["qd"]], {}),
    "nonlinear_effects": lambda c: ([c["r2"], c["q"], c["qd"]], {}),
    "kinetic_energy": lambda c: ([c["r2"], c["q"], c["qd"]], {}),
    "potential_energy": lambda c: ([c["r2"], c["q"]], {}),
    "rnea_derivatives": lambda c: ([c["r2"], c["q"], c["qd"], c["qd"]], {}),
    "forward_dynamics_derivatives": lambda c: ([c["r2"], c["q"], c["qd"], c["qd"]], {}),
    "inverse_mass_matrix": lambda c: ([c["r2"], c["q"]], {}),
    "simulate": lambda c: ([c["r2"], c["q"], c["qd"], 0.05, 1e-2], {}),
    # control
    "simulate_control": lambda c: ([c["r2"], c["q"], c["qd"], mt.PDGravity(c["r2"], 10.0, 2.0),
                                    c["q"], 0.05], {"dt": 1e-2, "noise_q": 1e-3, "seed": 0}),
    "error_dynamics": lambda c: ([4.0], {"kd": 2.0, "ki": 0.5}),
    "response_metrics": lambda c: ([np.linspace(0, 1, 5), np.array([1.0, 0.5, 0.1, 0.01, 0.0])],
                                   {}),
    "scaled_inertia": lambda c: ([c["ur5"], 1.1], {}),
    "task_space_inertia": lambda c: ([c["ur5"], np.full(6, .2)], {}),
    "friction_torque": lambda c: ([c["qd"]], {"viscous": 0.1}),
    # control: velocity-input control (MR 11.3)
    "simulate_velocity_control": lambda c: ([c["r2"], c["q"], mt.JointVelocity(2.0, 0.5),
                                             c["q"] + 0.1, 0.05], {"dt": 1e-2, "noise": 1e-3,
                                                                   "seed": 0}),
    "desired_twist": lambda c: ([T, np.eye(4), 0.1], {}),
    # control: contact environment and force control (MR 11.5–11.7)
    "Wall": lambda c: ([[0, 0, 0.0], [0, 0, 1.0]], {"stiffness": 1e4, "offset": [0, 0, 0.0]}),
    "contact_force": lambda c: ([c["r2"], c["q"], c["qd"], mt.Wall([0, 0, 0.1], [0, 0, 1.0])],
                                {}),
    "ForceControl": lambda c: ([c["ur5"], [0, 0, -1.0], 1.0, 1.0], {"damping": 1.0}),
    # trajectories
    "joint_trajectory": lambda c: ([[0, 0], [1, 1], 2.0], {}),
    "quintic_trajectory": lambda c: ([[0, 0], [1, 1], 2.0], {}),
    "cubic_spline": lambda c: ([[0, 1, 2], [[0, 0], [1, 1], [0, 2]]], {}),
    "cubic_via": lambda c: ([[0, 1, 2], [[0, 0], [1, 1], [0, 2]]], {}),
    "lspb_via": lambda c: ([[0, 1, 2], [[0, 0], [1, 1], [0, 2]], 10.0], {}),
    "trapezoidal_scaling": lambda c: ([], {"v_max": 1.0, "a_max": 1.0, "duration": None}),
    "cubic_scaling": lambda c: ([1.0], {}), "s_curve_scaling": lambda c: ([1.0, 1.0, 1.0], {}),
    "time_optimal": lambda c: ([c["path"], 1.0, 1.0], {"n_grid": 100}),
    "screw_trajectory": lambda c: ([np.eye(4), T, 1.0], {}),
    "sequence_points": lambda c: ([np.random.default_rng(0).random((6, 2))], {}),
    # planning
    "CollisionWorld": lambda c: ([c["r2"], [P.sphere(0.3, [1.2, 0.8, 0])]], {"self_collision": False}),
    "rrt_connect": lambda c: ([c["world"], [0, 0.0], [1.5, 0.5]],
                              {"seed": 0, "time_limit": 0.3, "max_samples": 500}),
    "rrt": lambda c: ([c["world"], [0, 0.0], [1.5, 0.5]], {"seed": 0, "time_limit": 0.3, "max_samples": 500}),
    "rrt_star": lambda c: ([c["world"], [0, 0.0], [1.5, 0.5]],
                           {"seed": 0, "time_limit": 0.3, "max_samples": 300}),
    "prm": lambda c: ([c["world"], [0, 0.0], [1.5, 0.5]],
                      {"seed": 0, "time_limit": 0.3, "n_samples": 100, "max_samples": 500}),
    "shortcut": lambda c: ([c["world"], [[0, 0.0], [0.7, 0.2], [1.5, 0.5]]], {"seed": 0, "iterations": 10}),
    "cspace_grid": lambda c: ([c["world"]], {"n": 8}),
    "grid_astar": lambda c: ([np.zeros((6, 6)), (0, 0), (5, 5)], {}),
    "grid_dijkstra": lambda c: ([np.zeros((6, 6)), (0, 0), (5, 5)], {}),
    "astar": lambda c: ([c["graph"], 0, 2], {}), "dijkstra": lambda c: ([c["graph"], 0, 2], {}),
    "dubins_path": lambda c: ([[0, 0, 0], [3, 1, 1.0], 1.0], {}),
    "path_length": lambda c: ([[[0, 0], [1, 1.0]]], {}),
    # control: state-space tools on a small system (SA, SB, SC below)
    "linearize": lambda c: ([c["r2"], c["q"], c["qd"], c["qd"]], {"dt": None, "output": None}),
    "ctrb": lambda c: ([SA, SB], {}), "obsv": lambda c: ([SA, SC], {}),
    "controllability_rank": lambda c: ([SA, SB], {}), "observability_rank": lambda c: ([SA, SC], {}),
    "is_controllable": lambda c: ([SA, SB], {}), "is_observable": lambda c: ([SA, SC], {}),
    "canonical_form": lambda c: ([SA, SB, SC, [[0.5]]], {"form": "reachable"}),
    "modal_form": lambda c: ([SA, SB, SC], {}),
    "charpoly": lambda c: ([SA], {}), "poles": lambda c: ([SA], {}),
    "is_stable": lambda c: ([SA], {"discrete": False}),
    "c2d": lambda c: ([SA, SB, 0.1], {"method": "zoh"}),
    "state_response": lambda c: ([SA, SB, [1.0, 0, 0], [0, 0.1, 0.2]], {"u": [1.0]}),
    "ss2tf": lambda c: ([SA, SB, SC, [[0.5]]], {}),
    "acker": lambda c: ([SA, SB, [-1.0, -2, -3]], {}),
    "place": lambda c: ([SA, np.c_[SB, [0, 1.0, 0]], [-1.0, -2, -3]], {}),
    "observer_gain": lambda c: ([SA, SC, [-4.0, -5, -6]], {}),
    "lqr": lambda c: ([SA, SB, np.eye(3), [[1.0]]], {}),
    "dlqr": lambda c: ([0.5 * SA, SB, np.eye(3), [[1.0]]], {}),
    "dlqe": lambda c: ([0.5 * SA, np.eye(3), SC, np.eye(3), [[1.0]]], {}),
    "kalman_predict": lambda c: ([[1.0, 0, 0], np.eye(3), SA, 0.1 * np.eye(3)],
                                 {"B": SB, "u": [1.0]}),
    "kalman_update": lambda c: ([[1.0, 0, 0], np.eye(3), [0.5], SC, [[0.1]]], {}),
    # vision: cameras, homographies, PnP, calibration, hand–eye (the data in _vision)
    **_vision(),
    # uncertainty — motion under uncertainty (grown obstacles, velocity obstacles, pre-images)
    "chi2_scale": lambda c: ([0.95, 2], {}),
    "grow_obstacle": lambda c: ([UPOLY, UCOV], {"level": 0.95, "tol": 1e-2}),
    "uncertain_obstacles": lambda c: ([[UPOLY, UPOLY + 2.0], UCOV], {"scale": 2.0}),
    "velocity_obstacle": lambda c: ([[0, 0], 0.3, [2, 0.5], 0.3, [-0.2, 0]], {"tau": 3.0}),
    "choose_velocity": lambda c: ([[1.0, 0], [_u_vo()]], {"v_max": 1.0, "seed": 0}),
    "simulate_crossing": lambda c: (["circle"], {"n_agents": 2, "dt": 0.1, "max_time": 12.0,
                                                 "n_samples": 32, "seed": 0}),
    "compliant_world": lambda c: ([UOBS, UGOAL], {"bounds": (0, 0, 4, 3), "cell": 0.5}),
    "compliant_motion": lambda c: ([_u_world(), [[1.0, 1.5]], [-1.2]], {"length": 0.5}),
    "backprojection": lambda c: ([_u_world(), None, -np.pi / 2], {}),
    "backchain": lambda c: ([_u_world(), [1.0, 2.5], [-np.pi / 2, -np.pi / 3]], {"max_stages": 4}),
    "execute_backchain": lambda c: ([_u_plan(), [[1.0, 2.5]]], {"seed": 0}),
    # sensors: an IMU on the UR5's flange along 3 samples; filters on 4 readings
    "imu_signals": lambda c: ([c["ur5"], np.full((3, 6), .2), np.full(6, .5), np.full(6, .1)],
                              {"T_frame_sensor": T, "gravity": [0, 0, -9.81]}),
    "specific_force": lambda c: ([c["ur5"], np.full(6, .2), np.full(6, .5), np.full(6, .1)], {}),
    "angular_rate": lambda c: ([c["ur5"], np.full(6, .2), np.full(6, .5)], {}),
    "SensorErrors": lambda c: ([], {"noise_density": 1e-3, "bias": W3, "bias_walk": 1e-4,
                                    "scale": 0.01, "misalignment": None, "range": 100.0}),
    "simulate_imu": lambda c: ([c["r2"], np.full((3, 2), .2), np.full((3, 2), .5), np.zeros(2)],
                               {"dt": 0.01, "accel_errors": mt.SensorErrors(noise_density=1e-3),
                                "seed": 0}),
    "simulate_imu_trajectory": lambda c: ([c["r2"], mt.joint_trajectory([0, 0], [1, 1], 0.1)],
                                          {"rate": 100.0, "seed": 0}),
    "integrate_gyro": lambda c: ([np.tile(W3, (4, 1))], {"dt": 0.01, "q0": Q4}),
    "complementary_filter": lambda c: ([np.tile(W3, (4, 1)), np.tile([0, 0, 9.81], (4, 1))],
                                       {"dt": 0.01, "kp": 1.0, "ki": 0.1}),
    "attitude_ekf": lambda c: ([np.tile(W3, (4, 1)), np.tile([0, 0, 9.81], (4, 1))],
                               {"dt": 0.01, "P0": 0.1, "gyro_bias_walk": 1e-4}),
    "attitude_errors": lambda c: ([np.tile(Q4, (4, 1)), np.tile(R, (4, 1, 1))], {}),
    # vision — features and visual servoing (an image with a square, a board, a UR5 camera)
    "harris": lambda c: ([IMG], {"k": 0.04, "block": 3}),
    "harris_corners": lambda c: ([IMG], {"num": 4, "sigma": 1.0}),
    "hough_transform": lambda c: ([IMG > 0.5], {"rho_res": 1.0}),
    "hough_lines": lambda c: ([IMG > 0.5], {"num": 2}),
    "sift": lambda c: ([BOARD], {"n_features": 10}),
    "find_checkerboard": lambda c: ([BOARD, (4, 4)], {}),
    "interaction_matrix": lambda c: ([[[0.1, -0.2], [0.0, 0.3]], [1.5, 2.0]], {}),
    "ibvs_law": lambda c: ([[[0.1, -0.2], [0.0, 0.3]], [[0.0, 0.0], [0.1, 0.1]], [1.5, 2.0]],
                           {"gain": 0.5}),
    "pbvs_law": lambda c: ([T], {"gain": 0.5}),
    "camera_jacobian": lambda c: ([c["ur5"], np.full(6, .2), T], {}),
    "camera_to_joint_velocity": lambda c: ([c["ur5"], np.full(6, .2), T, V6], {"damping": 1e-3}),
    "simulate_servo": lambda c: ([c["ur5"], np.full(6, .2) + 0.02, VK, np.eye(4), _points(c),
                                  c["T5"]], {"gain": 1.0, "dt": 0.1, "steps": 60, "tol": 0.1}),
    # uncertainty: MDPs on a small grid world, POMDPs on tiger (TIGER_B beliefs below)
    "grid_mdp": lambda c: ([GRID, (0, 0)], {"slip": 0.1, "step_cost": 1.0}),
    "value_iteration": lambda c: ([_grid()], {"tol": 1e-6, "max_iters": 1000}),
    "policy_iteration": lambda c: ([_grid()], {"max_iters": 100}),
    "q_values": lambda c: ([_grid(), np.zeros(_grid().n_states)], {}),
    "plot_policy": lambda c: ([mt.value_iteration(_grid()), _grid()], {"values": True}),
    "tiger": lambda c: ([], {"discount": 0.95}),
    "corridor_pomdp": lambda c: ([6], {"slip": 0.1, "accuracy": 0.9}),
    "belief_update": lambda c: ([mt.tiger(), [0.5, 0.5], 0, 1], {}),
    "exact_value_iteration": lambda c: ([mt.tiger()], {"horizon": 3, "tol": 1e-6}),
    "prune_alphas": lambda c: ([[[1.0, 0, 0], [0, 1, 0], [0.2, 0.2, 0.2], [0.5, 0.5, 0]]],
                               {"eps": 1e-9}),
    "pbvi": lambda c: ([mt.tiger(), TIGER_B], {"horizon": 3, "tol": 1e-6}),
    "sample_beliefs": lambda c: ([mt.tiger(), [0.5, 0.5], 10], {"seed": 0, "depth": 5}),
    "simulate_policy": lambda c: ([mt.tiger(), _tiger_policy(), [0.5, 0.5], 5], {"seed": 0, "runs": 3}),
    "plot_alpha_vectors": lambda c: ([_tiger_policy()], {}),
}
TIGER_B = np.array([[0.5, 0.5], [0.85, 0.15], [0.15, 0.85], [0.97, 0.03]])
GRID = np.zeros((4, 5), bool)
GRID[1, 1:4] = True


@functools.lru_cache(None)
def _grid():
    return mt.grid_mdp(GRID, (0, 0), slip=0.1)


@functools.lru_cache(None)
def _tiger_policy():
    return mt.exact_value_iteration(mt.tiger(), horizon=3).policy

# A first call compiles its kernels (on a cold cache under CI load a dynamics kernel for an
# unusual robot took 85–130 s): a "hang" is retried once per (function, hostile input) with
# this longer limit before it counts.
RETRY_LIMIT = 300.0
_RETRIED = set()                 # (function, label) pairs whose first hang was retried
PLANNERS = ("rrt_connect", "rrt", "rrt_star", "prm")
DYNAMICS = ("rnea", "inverse_dynamics", "mass_matrix", "forward_dynamics", "inverse_mass_matrix",
            "forward_dynamics_derivatives")


# ------------------------------------------------------------------------------ hostile values
def hostile(v, rng):
    """(value, label) — a hostile replacement for the valid value v."""
    c = ctx()
    if isinstance(v, mt.Robot):
        opts = [(c["r0"], "zero-DOF robot"), (c["ur5"] if v is not c["ur5"] else c["r2"], "other robot"),
                (None, "None"), ("ur5", "str"), (3, "int")]
    elif callable(v) and not isinstance(v, type):
        vec = make_interp_spline([0, 1, 2], [[0, 0], [1, 1], [0, 2]], k=2)
        opts = [(make_interp_spline([0, .5, 1], [[0, 0], [1, 1], [0, 0]], k=1), "kinked path"),
                (vec, "vector BSpline"), (lambda s, nu=0: 1 / 0, "raising callable"),
                (lambda s, nu=0: np.full((np.size(s), 2), np.nan), "NaN path"), ("path", "str")]
    elif isinstance(v, str):
        opts = [("", "empty str"), ("nonsense", "unknown str"), (None, "None"), (1, "int"),
                (b"ee", "bytes"), (True, "bool"), ({}, "dict")]
    elif v is None or isinstance(v, (bool, int, float, np.floating)) and np.ndim(v) == 0:
        opts = [(np.nan, "nan"), (np.inf, "inf"), (-np.inf, "-inf"), (0, "0"), (-1, "-1"),
                (1e300, "1e300"), (1e-300, "1e-300"), (2**63, "2**63"), (-(2**63), "-2**63"),
                ("x", "str"), (None, "None"), (True, "True"), (1 + 1j, "complex"), ([1, 2], "list"),
                ({}, "dict"), (0.5, "0.5")]
    elif isinstance(v, (list, tuple, np.ndarray)) and _numeric(v):
        a = np.array(v, dtype=float)
        flat = a.reshape(-1)
        k = int(rng.integers(max(1, flat.size)))

        def put(x):
            b = flat.copy()
            if b.size:
                b[k] = x
            return b.reshape(a.shape)
        opts = [(put(np.nan), "NaN entry"), (put(np.inf), "inf entry"), (put(-np.inf), "-inf entry"),
                (put(1e300), "1e300 entry"), (a * 1e200, "huge"), (put(1e308), "1e308 entry"),
                (a.reshape(-1)[:-1], "one entry short"), (a[None, None], "extra axes"),
                (np.zeros((0,) + a.shape[1:]), "empty"), (a.astype(complex) + 1j, "complex"),
                (a.astype(str), "str array"), ([[1.0], [1.0, 2.0]], "ragged"), ({"a": 1}, "dict"),
                (None, "None"), ("x", "str"), (True, "bool"), (a.astype(bool), "bool array"),
                (np.broadcast_to(a, (3,) + a.shape), "batch of 3"), (a.T.copy(), "transposed")]
    else:
        opts = [(None, "None"), ("x", "str"), ({}, "dict"), (1.0, "float"), ([], "empty list")]
    return opts[int(rng.integers(len(opts)))]


def _numeric(v):
    try:
        return np.asarray(v, dtype=float).size >= 0 and not isinstance(v, str)
    except (TypeError, ValueError):
        return False


def _slots(name, args, kwargs):
    """The mutable argument slots: positional indices, given keywords and defaulted options."""
    f = getattr(mt, name)
    slots = list(range(len(args))) + list(kwargs)
    try:
        for k, p in enumerate(inspect.signature(f).parameters.values()):
            if (p.default is not p.empty and p.name not in kwargs and k >= len(args)
                    and not p.name.startswith("_") and p.kind is not p.VAR_KEYWORD):
                slots.append(p.name)
    except (TypeError, ValueError):
        pass
    return slots


def make_case(seed, i, names):
    """Case i: (function name, args, kwargs, label)."""
    rng = np.random.default_rng([seed, i])
    name = names[i % len(names)]
    args, kwargs = TEMPLATES[name](ctx())
    args, kwargs = list(args), dict(kwargs)
    if rng.random() < 0.07 and args and isinstance(args[0], (mt.Robot, mt.CollisionWorld)):
        zero = ctx()["r0"] if isinstance(args[0], mt.Robot) else ctx()["world0"]
        args = [zero] + [np.zeros((2, 0)) if isinstance(a, (np.ndarray, list)) and np.ndim(a) == 1
                         else a for a in args[1:]]
        if name in PLANNERS:
            args[1:3] = [np.zeros(0), np.zeros(0)]
        return name, args, kwargs, "zero-DOF robot, empty/batched q"
    slots = _slots(name, args, kwargs)
    slot = slots[int(rng.integers(len(slots)))]
    old = args[slot] if isinstance(slot, int) else kwargs.get(slot, _default(name, slot))
    new, label = hostile(old, rng)
    if isinstance(slot, int):
        args[slot] = new
        where = f"arg {slot}"
    else:
        kwargs[slot] = new
        where = slot
    return name, args, kwargs, f"{where} := {label}"


def _default(name, slot):
    return inspect.signature(getattr(mt, name)).parameters[slot].default


def _has_bad_float(x, depth=0):
    if depth > 2:
        return False
    if isinstance(x, (list, tuple)):
        return any(_has_bad_float(y, depth + 1) for y in x)
    if isinstance(x, dict):
        return any(_has_bad_float(y, depth + 1) for y in x.values())
    try:
        a = np.asarray(x)
        if a.ndim == 0:              # a scalar option: inf may mean "no limit"; NaN never does
            return a.dtype.kind in "fc" and bool(np.isnan(a))
        return a.dtype.kind in "fc" and not np.all(np.isfinite(a))
    except Exception:   # noqa: BLE001
        return False


# ------------------------------------------------------------------------------ verification
def verify(name, args, kwargs, out) -> list:
    """Invariant violations of a returned value (module doc)."""
    c = ctx()
    bad_in = any(_has_bad_float(a) for a in list(args) + list(kwargs.values()))
    if name == "ik":
        return inv.check_ik(args[0], args[1], out, kwargs.get("frame"),
                            _num(kwargs.get("tol_pos", 1e-9)), _num(kwargs.get("tol_rot", 1e-9)))
    if name in PLANNERS and isinstance(args[0], mt.CollisionWorld):
        return inv.check_plan(args[0], args[1], args[2], out)
    if name == "time_optimal":
        return inv.check_time_optimal(out, args[1] if len(args) > 1 else None,
                                      args[2] if len(args) > 2 else None)
    if name in DYNAMICS and isinstance(args[0], mt.Robot) and args[0].nv and not bad_in:
        return inv.check_robot_state(args[0], args[1], np.random.default_rng(0))
    if hasattr(out, "success") and out.success is True and bad_in:
        return ["success reported for a NaN/inf input"]
    if isinstance(out, (np.ndarray, float)) and bad_in and not np.all(np.isfinite(out)):
        return ["NaN/inf input accepted: non-finite result, no error"]
    if isinstance(out, mt.Robot):
        return inv.check_robot(out, np.random.default_rng(0), n_random=1)
    del c
    return []


def _num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return 1e-9


def run_case(seed, i, names, tally, limit):
    name, args, kwargs, label = make_case(seed, i, names)
    repro = f"make_case({seed}, {i}): mt.{name} with {label}"
    key = f"{name}: {label}"
    tally.counts["cases"] += 1
    try:
        with inv.watchdog(limit), warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            try:
                out = getattr(mt, name)(*args, **kwargs)
            except mt.MantisError:
                tally.add("mantis_error")
                return
            bad = verify(name, args, kwargs, out)
    except inv.Hang:
        if (name, label) not in _RETRIED:   # a first call compiles its kernels: retry, longer
            _RETRIED.add((name, label))
            tally.counts["cases"] -= 1
            return run_case(seed, i, names, tally, RETRY_LIMIT)
        tally.add("hang", f"{key} (> {limit} s)", repro)
        return
    except TypeError as e:
        if "argument" in str(e) and ("positional" in str(e) or "keyword" in str(e)):
            tally.add("mantis_error")       # Python's own binding error
        else:
            tally.add("non_mantis", f"{key} -> {inv.short(e)}", repro)
        return
    except Exception as e:  # noqa: BLE001 - the point of the fuzzer
        tally.add("non_mantis", f"{key} -> {inv.short(e)}", repro)
        return
    for b in bad:
        cat = "false_success" if "success" in b else "invariant"
        tally.add(cat, f"{key} -> {b}", repro)
    if not bad:
        tally.counts["verified"] += 1


def test_templates_are_valid():
    """Every base call succeeds and verifies (else the fuzz cases of that function mean nothing)."""
    broken = []
    for name, make in TEMPLATES.items():
        args, kwargs = make(ctx())
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                out = getattr(mt, name)(*args, **kwargs)
                bad = verify(name, args, kwargs, out)
                if getattr(out, "success", True) is not True:
                    bad.append(f"base call not successful: {out.status}")
            except Exception as e:  # noqa: BLE001
                bad = [inv.short(e)]
        broken += [f"{name}: {b}" for b in bad]
    assert not broken, broken


def test_api_arguments():
    full = os.environ.get("MANTIS_FUZZ") == "full"
    n = inv.n_cases(600, 10_000)
    names = sorted(TEMPLATES)
    tally = inv.Tally(f"API arguments (seed {inv.seed()}, {len(names)} functions)")
    t0 = time.perf_counter()
    for i in range(n):
        run_case(inv.seed(), i, names, tally, limit=5.0 if full else 3.0)
    print("\n" + tally.report() + f"\n  ({time.perf_counter() - t0:.1f} s)")
    tally.save()
    assert tally.counts["cases"] == n
    assert tally.n_findings() == 0, tally.report()
