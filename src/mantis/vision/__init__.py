"""Robot vision (Corke ch. 11–15): image features and visual servoing.

Image features (:mod:`.features`): Harris corners and Hough lines as short numpy/scipy
implementations, SIFT and checkerboard corners through OpenCV. Visual servoing
(:mod:`.servoing`, Chaumette & Hutchinson 2006): the point-feature interaction matrix, IBVS
and PBVS laws, and their simulation with an eye-in-hand camera through the robot's Jacobian.
"""
from .features import *  # noqa: F401,F403
from .features import __all__ as _features

__all__ = list(_features)
from .servoing import *  # noqa: F401,F403
from .servoing import __all__ as _servoing

__all__ += list(_servoing)
