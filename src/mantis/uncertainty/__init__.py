"""Decisions and motion under uncertainty (Sutton & Barto ch. 4; LaValle, *Planning Algorithms*,
ch. 10–12; Thrun *Probabilistic Robotics* ch. 14–15; Kaelbling, Littman & Cassandra 1998).

MDPs: the model (:class:`MDP`, dense or sparse transitions), :func:`value_iteration`,
:func:`policy_iteration`, :func:`q_values`, grid-world navigation with slip
(:func:`grid_mdp`) and its policy drawn on the grid (:func:`plot_policy`).
POMDPs: the model (:class:`POMDP`), the Bayes filter (:func:`belief_update`), alpha-vector
policies (:class:`AlphaPolicy`), exact value iteration with incremental pruning
(:func:`exact_value_iteration`, :func:`prune_alphas`), point-based value iteration (:func:`pbvi`,
:func:`sample_beliefs`), seeded simulation (:func:`simulate_policy`), the built-in
:func:`tiger` and :func:`corridor_pomdp` problems, and :func:`plot_alpha_vectors`.
Motion under uncertainty: obstacles grown by position uncertainty (:func:`grow_obstacle`),
velocity obstacles (Fiorini and Shiller 1998) and a crossing simulation, and pre-image
backchaining (Lozano-Pérez, Mason and Taylor 1984).
"""
from .incremental_pruning import exact_value_iteration, prune_alphas
from .mdp import MDP, MDPResult, MDPStatus, policy_iteration, q_values, value_iteration
from .plots import plot_alpha_vectors, plot_policy
from .point_based import pbvi, sample_beliefs
from .pomdp import (POMDP, AlphaPolicy, BeliefStatus, BeliefUpdate, PolicyRun, PolicyRunStatus,
                    POMDPResult, POMDPStatus, belief_update, simulate_policy)
from .problems import GridMDP, corridor_pomdp, grid_mdp, tiger
from .obstacles import GrownObstacle, chi2_scale, grow_obstacle, uncertain_obstacles
from .velocity_obstacles import (VelocityChoiceStatus, VelocityChoice, VelocityObstacle,
                                 choose_velocity, velocity_obstacle)
from .crossing import CrossingResult, CrossingStatus, simulate_crossing
from .preimage import (BackchainResult, BackchainStatus, CompliantWorld, BackchainRunResult,
                       BackchainRunStatus, backchain, backprojection, compliant_motion,
                       compliant_world, execute_backchain)

__all__ = ["MDP", "MDPResult", "MDPStatus", "value_iteration", "policy_iteration", "q_values",
           "GridMDP", "grid_mdp", "plot_policy", "POMDP", "AlphaPolicy", "belief_update",
           "BeliefUpdate", "BeliefStatus", "simulate_policy", "PolicyRun", "PolicyRunStatus",
           "POMDPResult", "POMDPStatus", "exact_value_iteration", "prune_alphas", "pbvi",
           "sample_beliefs", "tiger", "corridor_pomdp", "plot_alpha_vectors",
           "GrownObstacle", "chi2_scale", "grow_obstacle", "uncertain_obstacles",
           "VelocityObstacle", "velocity_obstacle", "choose_velocity", "VelocityChoice",
           "VelocityChoiceStatus", "simulate_crossing", "CrossingResult", "CrossingStatus",
           "CompliantWorld", "compliant_world", "compliant_motion", "backprojection",
           "backchain", "BackchainResult", "BackchainStatus", "execute_backchain",
           "BackchainRunResult", "BackchainRunStatus"]
