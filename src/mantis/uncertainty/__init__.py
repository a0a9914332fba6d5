"""Decisions and motion under uncertainty (LaValle, *Planning Algorithms*, ch. 10–12):
obstacles grown by position uncertainty, velocity obstacles (Fiorini and Shiller 1998) and
pre-image backchaining (Lozano-Pérez, Mason and Taylor 1984)."""
from .obstacles import GrownObstacle, chi2_scale, grow_obstacle, uncertain_obstacles
from .velocity_obstacles import (VelocityChoiceStatus, VelocityChoice, VelocityObstacle, choose_velocity,
                                 velocity_obstacle)
from .crossing import CrossingResult, CrossingStatus, simulate_crossing
from .preimage import (BackchainResult, BackchainStatus, CompliantWorld, BackchainRunResult,
                       BackchainRunStatus, backchain, backprojection, compliant_motion,
                       compliant_world, execute_backchain)

__all__ = ["GrownObstacle", "chi2_scale", "grow_obstacle", "uncertain_obstacles",
           "VelocityObstacle", "velocity_obstacle", "choose_velocity", "VelocityChoice",
           "VelocityChoiceStatus", "simulate_crossing", "CrossingResult", "CrossingStatus",
           "CompliantWorld", "compliant_world", "compliant_motion", "backprojection",
           "backchain", "BackchainResult", "BackchainStatus", "execute_backchain",
           "BackchainRunResult", "BackchainRunStatus"]
