"""The public API of Mantis: the one export list.

``mantis/__init__.py`` reads this file at import time and loads each name from its module
on first use (``import mantis`` stays fast); type checkers and IDEs read it as the stub.
"""
from ._version import __version__ as __version__
from . import errors as errors
from .errors import (InvalidInputError as InvalidInputError, MantisError as MantisError,
                     ModelError as ModelError, ShapeError as ShapeError,
                     SingularityError as SingularityError, URDFError as URDFError)

# submodules reachable as attributes (`models` is the built-in robot library)
from . import spatial as spatial
from . import conventions as conventions
from . import testing as testing
from . import model as model
from . import kinematics as kinematics
from . import mechanisms as mechanisms
from . import trajectory as trajectory
from . import dynamics as dynamics
from . import planning as planning
from . import control as control
from . import vision as vision
from . import uncertainty as uncertainty
from . import sensors as sensors
from . import viz as viz
from .model import library as models

from .spatial.so3 import (
    skew as skew, unskew as unskew, exp3 as exp3, log3 as log3, axis_angle3 as axis_angle3,
    inv_rotation as inv_rotation, left_jacobian_so3 as left_jacobian_so3,
    right_jacobian_so3 as right_jacobian_so3, left_jacobian_so3_inv as left_jacobian_so3_inv,
    right_jacobian_so3_inv as right_jacobian_so3_inv, project_to_so3 as project_to_so3,
    distance_to_so3 as distance_to_so3, is_so3 as is_so3)
from .spatial.se3 import (
    twist_to_se3 as twist_to_se3, se3_to_twist as se3_to_twist, exp6 as exp6, log6 as log6,
    inv_transform as inv_transform, adjoint as adjoint, ad as ad,
    rp_to_transform as rp_to_transform, transform_to_rp as transform_to_rp,
    screw_axis as screw_axis, screw_to_qsh as screw_to_qsh, axis_angle6 as axis_angle6,
    transform_twist as transform_twist, transform_wrench as transform_wrench,
    left_jacobian_se3 as left_jacobian_se3, right_jacobian_se3 as right_jacobian_se3,
    left_jacobian_se3_inv as left_jacobian_se3_inv,
    right_jacobian_se3_inv as right_jacobian_se3_inv, project_to_se3 as project_to_se3,
    distance_to_se3 as distance_to_se3, is_se3 as is_se3)
from .spatial.rotations import (
    EULER_SEQUENCES as EULER_SEQUENCES, euler_to_matrix as euler_to_matrix,
    matrix_to_euler as matrix_to_euler, euler_rate_matrix as euler_rate_matrix,
    euler_rate_matrix_inv as euler_rate_matrix_inv, quat_to_matrix as quat_to_matrix,
    matrix_to_quat as matrix_to_quat, quat_multiply as quat_multiply,
    quat_conjugate as quat_conjugate, quat_inverse as quat_inverse,
    quat_normalize as quat_normalize, quat_rotate as quat_rotate, slerp_quat as slerp_quat,
    quat_exp as quat_exp, quat_log as quat_log, quat_from_xyzw as quat_from_xyzw,
    quat_to_xyzw as quat_to_xyzw, quat_rate_matrix as quat_rate_matrix,
    quat_rate_matrix_inv as quat_rate_matrix_inv, axis_angle_to_matrix as axis_angle_to_matrix,
    matrix_to_axis_angle as matrix_to_axis_angle,
    axis_angle_rate_matrix as axis_angle_rate_matrix,
    axis_angle_rate_matrix_inv as axis_angle_rate_matrix_inv,
    rotvec_to_matrix as rotvec_to_matrix, matrix_to_rotvec as matrix_to_rotvec,
    rotvec_rate_matrix as rotvec_rate_matrix, rotvec_rate_matrix_inv as rotvec_rate_matrix_inv)
from .spatial.positions import (
    cartesian_to_cylindrical as cartesian_to_cylindrical,
    cylindrical_to_cartesian as cylindrical_to_cartesian,
    cartesian_to_spherical as cartesian_to_spherical,
    spherical_to_cartesian as spherical_to_cartesian,
    cartesian_rate_matrix as cartesian_rate_matrix,
    cartesian_rate_matrix_inv as cartesian_rate_matrix_inv,
    cylindrical_rate_matrix as cylindrical_rate_matrix,
    cylindrical_rate_matrix_inv as cylindrical_rate_matrix_inv,
    spherical_rate_matrix as spherical_rate_matrix,
    spherical_rate_matrix_inv as spherical_rate_matrix_inv)
from .spatial.interpolation import (
    slerp as slerp, screw_interpolate as screw_interpolate,
    decoupled_interpolate as decoupled_interpolate)
from .model import (
    Robot as Robot, JointType as JointType)
from .kinematics.forward import (
    fk as fk, fk_all as fk_all, fk_space as fk_space, fk_body as fk_body)
from .kinematics.jacobian import (
    jacobian as jacobian, jacobian_space as jacobian_space, jacobian_body as jacobian_body,
    jacobian_dot as jacobian_dot, analytic_jacobian as analytic_jacobian,
    joint_torques as joint_torques)
from .kinematics.propagation import (
    jacobian_by_propagation as jacobian_by_propagation,
    joint_torques_by_propagation as joint_torques_by_propagation)
from .kinematics.manipulability import (
    manipulability as manipulability, manipulability_measures as manipulability_measures,
    manipulability_ellipsoid as manipulability_ellipsoid, force_ellipsoid as force_ellipsoid,
    singularity_analysis as singularity_analysis, is_singular as is_singular,
    static_wrench as static_wrench)
from .kinematics.workspace import (
    sample_workspace as sample_workspace, sample_configurations as sample_configurations)
from .trajectory import (
    Trajectory as Trajectory, SE3Trajectory as SE3Trajectory, TimeScaling as TimeScaling,
    cubic_scaling as cubic_scaling, quintic_scaling as quintic_scaling,
    trapezoidal_scaling as trapezoidal_scaling, s_curve_scaling as s_curve_scaling,
    JointPath as JointPath, ScrewPath as ScrewPath, CartesianPath as CartesianPath,
    joint_trajectory as joint_trajectory, screw_trajectory as screw_trajectory,
    cartesian_trajectory as cartesian_trajectory, via_velocities as via_velocities,
    cubic_via as cubic_via, cubic_spline as cubic_spline, lspb_via as lspb_via,
    time_optimal as time_optimal, TimeOptimalResult as TimeOptimalResult,
    TimeOptimalStatus as TimeOptimalStatus, sequence_points as sequence_points,
    SequenceResult as SequenceResult, tour_length as tour_length, concatenate as concatenate,
    torque_coefficients as torque_coefficients,
    quintic_trajectory as quintic_trajectory, SequenceStatus as SequenceStatus)
from .kinematics.inverse.numerical import (
    ik as ik, IKResult as IKResult, IKStatus as IKStatus)
from .kinematics.inverse.analytic import (
    analytic_ik as analytic_ik, analytic_solver as analytic_solver, ik_family as ik_family,
    ik_planar2r as ik_planar2r, ik_planar3r as ik_planar3r, ik_puma as ik_puma,
    ik_stanford as ik_stanford, ik_ur as ik_ur, ik_pieper as ik_pieper,
    AnalyticIKResult as AnalyticIKResult, AnalyticIKStatus as AnalyticIKStatus)
from .kinematics.inverse.differential import (
    pseudo_inverse as pseudo_inverse, null_space_projector as null_space_projector,
    differential_ik as differential_ik, joint_limit_gradient as joint_limit_gradient,
    manipulability_gradient as manipulability_gradient, posture_velocity as posture_velocity)
from .kinematics.inverse.tasks import (
    PoseTask as PoseTask, PositionTask as PositionTask, OrientationTask as OrientationTask,
    PostureTask as PostureTask, JacobianTask as JacobianTask,
    orientation_error as orientation_error, solve_weighted as solve_weighted,
    solve_prioritized as solve_prioritized, task_velocity as task_velocity,
    solve_tasks as solve_tasks, TaskIKResult as TaskIKResult, TaskIKStatus as TaskIKStatus)
from .kinematics.inverse.clik import (
    clik as clik, CLIKResult as CLIKResult, CLIKStatus as CLIKStatus)
from .planning import (
    CollisionWorld as CollisionWorld, signed_distance as signed_distance,
    shapes_collide as shapes_collide, dijkstra as dijkstra, astar as astar,
    grid_astar as grid_astar, grid_dijkstra as grid_dijkstra, Quadtree as Quadtree,
    PlanResult as PlanResult, PlanStatus as PlanStatus, rrt as rrt, rrt_connect as rrt_connect,
    rrt_star as rrt_star, prm as prm, prm_star as prm_star, shortcut as shortcut,
    spline_smooth as spline_smooth, cspace_grid as cspace_grid,
    minkowski_cobstacle as minkowski_cobstacle, dubins_path as dubins_path,
    potential_field as potential_field, visibility_graph as visibility_graph,
    visibility_plan as visibility_plan, voronoi_plan as voronoi_plan,
    cell_decomposition_plan as cell_decomposition_plan, navigation_plan as navigation_plan,
    randomized_potential_field as randomized_potential_field,
    reeds_shepp_path as reeds_shepp_path, lattice_plan as lattice_plan, chomp as chomp,
    DiffDrive as DiffDrive, CarLike as CarLike,
    path_length as path_length, SmoothResult as SmoothResult, SmoothStatus as SmoothStatus,
    PlanningSpace as PlanningSpace)
from .dynamics import (
    rnea as rnea, inverse_dynamics as inverse_dynamics, mass_matrix as mass_matrix,
    forward_dynamics as forward_dynamics, gravity_torques as gravity_torques,
    coriolis as coriolis, coriolis_matrix as coriolis_matrix,
    nonlinear_effects as nonlinear_effects, kinetic_energy as kinetic_energy,
    potential_energy as potential_energy, rnea_derivatives as rnea_derivatives,
    RNEADerivatives as RNEADerivatives,
    forward_dynamics_derivatives as forward_dynamics_derivatives,
    ForwardDynamicsDerivatives as ForwardDynamicsDerivatives,
    inverse_mass_matrix as inverse_mass_matrix, simulate as simulate,
    SimulationResult as SimulationResult, SimulationStatus as SimulationStatus,
    task_space_inertia as task_space_inertia, task_space_dynamics as task_space_dynamics,
    constrained_forward_dynamics as constrained_forward_dynamics,
    inverse_dynamics_trajectory as inverse_dynamics_trajectory,
    forward_dynamics_trajectory as forward_dynamics_trajectory,
    friction_torque as friction_torque, apparent_mass_matrix as apparent_mass_matrix,
    with_rotors as with_rotors)
# mantis.control — feedback control (MR ch. 11) and state-space tools (names follow python-control / MATLAB)
from .control import (
    linearize as linearize, ctrb as ctrb, obsv as obsv,
    controllability_rank as controllability_rank, observability_rank as observability_rank,
    is_controllable as is_controllable, is_observable as is_observable,
    canonical_form as canonical_form, modal_form as modal_form, charpoly as charpoly,
    poles as poles, is_stable as is_stable, c2d as c2d, state_response as state_response,
    ss2tf as ss2tf, StateSpace as StateSpace, TransferFunction as TransferFunction,
    acker as acker, place as place, lqr as lqr, dlqr as dlqr, LQRSolution as LQRSolution,
    observer_gain as observer_gain, kalman_predict as kalman_predict,
    kalman_update as kalman_update, dlqe as dlqe, Estimate as Estimate)
from .control import (
    PID as PID, PDGravity as PDGravity, ComputedTorque as ComputedTorque,
    simulate_control as simulate_control, ControlResult as ControlResult,
    ControlStatus as ControlStatus, error_dynamics as error_dynamics,
    ErrorDynamics as ErrorDynamics, response_metrics as response_metrics,
    ResponseMetrics as ResponseMetrics, scaled_inertia as scaled_inertia,
    OperationalSpace as OperationalSpace, Impedance as Impedance)
# mantis.control — velocity-input control (MR 11.3) and the torque-level task hierarchy (ETH 4.3)
from .control import (
    JointVelocity as JointVelocity, TaskSpaceVelocity as TaskSpaceVelocity,
    desired_twist as desired_twist, simulate_velocity_control as simulate_velocity_control,
    VelocityControlResult as VelocityControlResult,
    VelocityControlStatus as VelocityControlStatus, TaskHierarchy as TaskHierarchy,
    FramePosition as FramePosition, FrameOrientation as FrameOrientation,
    JointPosture as JointPosture, JointLimits as JointLimits, HierarchyTerms as HierarchyTerms)
# mantis.vision — cameras, homographies and PnP, Zhang calibration, hand–eye AX = XB (Corke 13, Zhang 2000)
from .vision import (
    Camera as Camera, project as project, back_project as back_project,
    camera_pose as camera_pose, project_world as project_world, homography as homography,
    apply_homography as apply_homography, homography_to_pose as homography_to_pose,
    solve_pnp as solve_pnp, PnPResult as PnPResult, PnPStatus as PnPStatus,
    calibrate_camera as calibrate_camera, CalibrationResult as CalibrationResult,
    CalibrationStatus as CalibrationStatus,
    intrinsics_from_homographies as intrinsics_from_homographies, hand_eye as hand_eye,
    HandEyeResult as HandEyeResult, HandEyeStatus as HandEyeStatus)
# mantis.uncertainty — motion under uncertainty (grown obstacles, velocity obstacles, pre-images)
from .uncertainty import (
    GrownObstacle as GrownObstacle, chi2_scale as chi2_scale, grow_obstacle as grow_obstacle,
    uncertain_obstacles as uncertain_obstacles, VelocityObstacle as VelocityObstacle,
    velocity_obstacle as velocity_obstacle, choose_velocity as choose_velocity,
    VelocityChoice as VelocityChoice, VelocityChoiceStatus as VelocityChoiceStatus,
    simulate_crossing as simulate_crossing, CrossingResult as CrossingResult,
    CrossingStatus as CrossingStatus, CompliantWorld as CompliantWorld,
    compliant_world as compliant_world, compliant_motion as compliant_motion,
    backprojection as backprojection, backchain as backchain, BackchainResult as BackchainResult,
    BackchainStatus as BackchainStatus, execute_backchain as execute_backchain,
    BackchainRunResult as BackchainRunResult, BackchainRunStatus as BackchainRunStatus)
# mantis.control — contact environment, force, hybrid motion–force, admittance, joint impedance (MR 11.5–11.7)
from .control import (
    Wall as Wall, contact_force as contact_force, ForceControl as ForceControl,
    HybridMotionForce as HybridMotionForce, Admittance as Admittance,
    JointImpedance as JointImpedance)
# mantis.sensors — inertial sensing: IMU models on robot frames and attitude filters (Corke 3.4)
from .sensors import (
    imu_signals as imu_signals, specific_force as specific_force, angular_rate as angular_rate,
    IMUSignals as IMUSignals, SensorErrors as SensorErrors, simulate_imu as simulate_imu,
    simulate_imu_trajectory as simulate_imu_trajectory, IMUData as IMUData,
    IMUStatus as IMUStatus, integrate_gyro as integrate_gyro,
    complementary_filter as complementary_filter, attitude_ekf as attitude_ekf,
    attitude_errors as attitude_errors, plot_attitude_error as plot_attitude_error,
    AttitudeResult as AttitudeResult, AttitudeStatus as AttitudeStatus)
# mantis.vision — features and visual servoing (Corke ch. 12–15; Chaumette & Hutchinson 2006)
from .vision import (
    harris as harris, harris_corners as harris_corners, hough_transform as hough_transform,
    hough_lines as hough_lines, HoughTransform as HoughTransform, sift as sift,
    SIFTFeatures as SIFTFeatures, find_checkerboard as find_checkerboard,
    CheckerboardResult as CheckerboardResult, CheckerboardStatus as CheckerboardStatus,
    interaction_matrix as interaction_matrix, ibvs_law as ibvs_law, pbvs_law as pbvs_law,
    camera_jacobian as camera_jacobian, camera_to_joint_velocity as camera_to_joint_velocity,
    simulate_servo as simulate_servo, ServoResult as ServoResult, ServoStatus as ServoStatus)
# mantis.uncertainty — MDPs and POMDPs (Sutton & Barto ch. 4; Thrun ch. 14–15; Kaelbling et al. 1998)
from . import uncertainty as uncertainty
from .uncertainty import (
    MDP as MDP, MDPResult as MDPResult, MDPStatus as MDPStatus,
    value_iteration as value_iteration, policy_iteration as policy_iteration,
    q_values as q_values, GridMDP as GridMDP, grid_mdp as grid_mdp, plot_policy as plot_policy,
    POMDP as POMDP, AlphaPolicy as AlphaPolicy, belief_update as belief_update,
    BeliefUpdate as BeliefUpdate, BeliefStatus as BeliefStatus,
    simulate_policy as simulate_policy, PolicyRun as PolicyRun,
    PolicyRunStatus as PolicyRunStatus, POMDPResult as POMDPResult, POMDPStatus as POMDPStatus,
    exact_value_iteration as exact_value_iteration, prune_alphas as prune_alphas, pbvi as pbvi,
    sample_beliefs as sample_beliefs, tiger as tiger, corridor_pomdp as corridor_pomdp,
    plot_alpha_vectors as plot_alpha_vectors)
