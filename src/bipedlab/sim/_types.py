"""Plain data of the simulator and the loop (no MuJoCo import).

The simulator's :class:`TrueState` is ground truth for logs and tests, never for controllers.
:class:`Observation` and :class:`JointCommand` live in :mod:`bipedlab.controllers` (re-exported
here for compatibility).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from bipedlab.controllers._types import JointCommand, Observation

__all__ = ["JointCommand", "Observation", "RunStatus", "TrueState"]


@dataclass
class TrueState:
    """Ground truth from the simulator (for logs and tests only).

    Attributes:
        t: time [s].
        base_pos: body-origin position (3,) [m], world.
        base_rot: body orientation (3, 3), body-to-world.
        base_rpy: body roll, pitch, yaw (3,) [rad] (``Rz Ry Rx`` convention).
        base_vel: body-origin linear velocity (3,) [m/s], world.
        base_angvel: body angular velocity (3,) [rad/s], body frame.
        com: whole-body CoM (3,) [m].
        com_vel: whole-body CoM velocity (3,) [m/s].
        foot_pos: sole-point positions (2, 3) [m], left first.
        foot_rot: foot orientations (2, 3, 3).
        foot_fz: true vertical contact force on each foot (2,) [N].
        cop: true centre of pressure of all floor contacts (2,) [m] (NaN when airborne).
        zmp_model: ZMP from the whole-body momentum rate (Newton-Euler), (2,) [m]; the
            mean over the last control period.
    """

    t: float
    base_pos: np.ndarray
    base_rot: np.ndarray
    base_rpy: np.ndarray
    base_vel: np.ndarray
    base_angvel: np.ndarray
    com: np.ndarray
    com_vel: np.ndarray
    foot_pos: np.ndarray
    foot_rot: np.ndarray
    foot_fz: np.ndarray
    cop: np.ndarray
    zmp_model: np.ndarray


class RunStatus(enum.StrEnum):
    """Outcome of a closed-loop run."""

    COMPLETED = "completed"
    FELL = "fell"
