"""Robot control (MR ch. 11) and state-space tools for linear systems (Ogata ch. 9–10).

Feedback control: error dynamics and response metrics, joint-space torque laws (PID with
anti-windup, PD + gravity, computed torque) and their compiled closed loop
(:func:`simulate_control`); operational-space control with a null-space posture task, and
impedance control.

State-space tools (names follow python-control / MATLAB): linearization of the robot dynamics
(:func:`linearize`), controllability and observability (:func:`ctrb`, :func:`obsv`, staircase
rank tests), canonical and modal forms, poles and stability, discretization (:func:`c2d`), the
state response by the matrix exponential, SISO transfer functions, pole placement
(:func:`acker`, :func:`place`), LQR (:func:`lqr`, :func:`dlqr`), Luenberger observers
(:func:`observer_gain`) and the discrete Kalman filter (:func:`kalman_predict`,
:func:`kalman_update`, :func:`dlqe`).
"""
from .closed_loop import *  # noqa: F401,F403
from .closed_loop import __all__ as _closed_loop
from .design import LQRSolution, acker, dlqr, lqr, observer_gain, place
from .error_dynamics import *  # noqa: F401,F403
from .error_dynamics import __all__ as _error_dynamics
from .estimation import Estimate, dlqe, kalman_predict, kalman_update
from .hierarchy import *  # noqa: F401,F403
from .hierarchy import __all__ as _hierarchy
from .laws import *  # noqa: F401,F403
from .laws import __all__ as _laws
from .linearize import linearize
from .statespace import (StateSpace, TransferFunction, c2d, canonical_form, charpoly,
                         controllability_rank, ctrb, is_controllable, is_observable, is_stable,
                         modal_form, observability_rank, obsv, poles, ss2tf, state_response)
from .task_space import *  # noqa: F401,F403
from .task_space import __all__ as _task_space
from .velocity import *  # noqa: F401,F403
from .velocity import __all__ as _velocity
from .environment import Wall, contact_force  # noqa: E402  (force control, MR 11.5–11.7)
from .force import Admittance, ForceControl, HybridMotionForce, JointImpedance  # noqa: E402

__all__ = (list(_error_dynamics) + list(_laws) + list(_closed_loop) + list(_task_space) +
           list(_velocity) + list(_hierarchy) +
           ["LQRSolution", "acker", "dlqr", "lqr", "observer_gain", "place", "Estimate", "dlqe",
            "kalman_predict", "kalman_update", "linearize", "StateSpace", "TransferFunction",
            "c2d", "canonical_form", "charpoly", "controllability_rank", "ctrb",
            "is_controllable", "is_observable", "is_stable", "modal_form", "observability_rank",
            "obsv", "poles", "ss2tf", "state_response"] +
           ["Wall", "contact_force", "ForceControl", "HybridMotionForce", "Admittance",
            "JointImpedance"])
