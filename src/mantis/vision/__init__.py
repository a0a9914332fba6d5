"""Robot vision (Corke ch. 11–15; Zhang 2000; Hartley–Zisserman 4; Park 1994; Tsai 1989).

Cameras and geometry: pinhole cameras with OpenCV's distortion on robot frames (eye-in-hand) or
in the world (eye-to-hand), homographies and camera pose (PnP), Zhang's camera calibration and
hand–eye calibration AX = XB (Park–Martin, Tsai–Lenz). Image features (:mod:`.features`):
Harris corners and Hough lines as short numpy/scipy implementations, SIFT and checkerboard
corners through OpenCV. Visual servoing (:mod:`.servoing`, Chaumette & Hutchinson 2006): the
point-feature interaction matrix, IBVS and PBVS laws, and their simulation with an eye-in-hand
camera through the robot's Jacobian.

OpenCV is optional (extra ``vision``): only SIFT and checkerboard detection need it; every
other algorithm here is numpy/scipy code (OpenCV is the tests' oracle).
"""
from .camera import *  # noqa: F401,F403
from .camera import __all__ as _camera
from .homography import *  # noqa: F401,F403
from .homography import __all__ as _homography
from .calibration import *  # noqa: F401,F403
from .calibration import __all__ as _calibration
from .hand_eye import *  # noqa: F401,F403
from .hand_eye import __all__ as _hand_eye
from .features import *  # noqa: F401,F403
from .features import __all__ as _features
from .servoing import *  # noqa: F401,F403
from .servoing import __all__ as _servoing

__all__ = (list(_camera) + list(_homography) + list(_calibration) + list(_hand_eye) +
           list(_features) + list(_servoing))
