"""Decisions and motion under uncertainty (LaValle, *Planning Algorithms*, ch. 10–12):
obstacles grown by position uncertainty, velocity obstacles (Fiorini and Shiller 1998) and
pre-image backchaining (Lozano-Pérez, Mason and Taylor 1984)."""
from .obstacles import GrownObstacle, chi2_scale, grow_obstacle, uncertain_obstacles

__all__ = ["GrownObstacle", "chi2_scale", "grow_obstacle", "uncertain_obstacles"]
