"""Roll-pitch-yaw helpers of bipedlab.control: the one convention of the project,
``R_rpy(phi, theta, psi) = Rz(psi) Ry(theta) Rx(phi)`` (seed 001 eq. (1)), implemented once in
:mod:`bipedlab.kinematics` (also free of MuJoCo) and re-exported here under the control
library's names."""

from __future__ import annotations

import numpy as np

from bipedlab._typing import FloatArray
from bipedlab.kinematics._rotations import matrix_to_rpy
from bipedlab.kinematics._rotations import rpy_to_matrix as rpy_matrix

__all__ = ["matrix_rpy", "rpy_matrix"]


def matrix_rpy(r: FloatArray) -> tuple[float, float, float]:
    """Inverse of :func:`rpy_matrix` (pitch in [-pi/2, pi/2]) as a tuple of floats."""
    roll, pitch, yaw = matrix_to_rpy(np.asarray(r, dtype=float))
    return float(roll), float(pitch), float(yaw)
