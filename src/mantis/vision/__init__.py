"""Robot vision (Corke ch. 13; Zhang 2000; Hartley–Zisserman 4; Park 1994; Tsai 1989):
pinhole cameras with OpenCV's distortion on robot frames (eye-in-hand) or in the world
(eye-to-hand), homographies and camera pose (PnP), Zhang's camera calibration and hand–eye
calibration AX = XB (Park–Martin, Tsai–Lenz).

OpenCV is not needed: every algorithm here is numpy/scipy code (OpenCV is the tests' oracle).
"""
from .camera import *  # noqa: F401,F403
from .camera import __all__ as _camera
from .homography import *  # noqa: F401,F403
from .homography import __all__ as _homography
from .calibration import *  # noqa: F401,F403
from .calibration import __all__ as _calibration
from .hand_eye import *  # noqa: F401,F403
from .hand_eye import __all__ as _hand_eye

__all__ = list(_camera) + list(_homography) + list(_calibration) + list(_hand_eye)
