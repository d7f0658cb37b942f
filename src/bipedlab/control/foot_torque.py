"""Foot torque control of seed 001 eqs. (28)-(31): one 2-DOF controller per foot and axis.

::

    dphi_i = TwoDof(tau_ix, tau_ix^s),  dtheta_i = TwoDof(tau_iy, tau_iy^s)      (28), (29)
    R_i^s = R_rpy(dphi_i, dtheta_i, 0) R_i^d                                      (30), (31)

Sign: a foot rolled/pitched by +q on the ground gets tau = -k_e q (right-hand rule: positive
pitch lowers the toe, the floor pushes the toe up, tau_y = -x f_z < 0), eq. (23).
"""

from __future__ import annotations

import numpy as np

from bipedlab._typing import BoolArray, FloatArray
from bipedlab.control._rotation import rpy_matrix
from bipedlab.control.twodof import TwoDofParams, TwoDofTorqueController

__all__ = ["FootTorqueControl"]


class FootTorqueControl:
    """Eqs. (28)-(31) for both feet (rows (left, right), ``kinematics.LEG_ORDER``; the two feet
    are independent loops).

    Args:
        params: :class:`TwoDofParams` of each axis (e.g. ``TwoDofParams.foot_torque(k_e, dt)``).
    """

    def __init__(self, params: TwoDofParams) -> None:
        self.params = params
        self._c = [[TwoDofTorqueController(params) for _ in range(2)] for _ in range(2)]
        self.reset()

    def reset(self) -> None:
        """All four controllers to zero."""
        for row in self._c:
            for c in row:
                c.reset()
        self.angles = np.zeros((2, 2))

    def step(
        self, tau: FloatArray, tau_s: FloatArray, r_feet_d: FloatArray, in_contact: BoolArray
    ) -> FloatArray:
        """One tick.

        Args:
            tau: measured foot moments, shape (2, 3) or (2, 2) [N m].
            tau_s: references (x, y), shape (2, 2) [N m].
            r_feet_d: desired foot orientations R_i^d, shape (2, 3, 3).
            in_contact: per foot, whether the loop is closed (else the rotation is released).

        Returns:
            R_i^s, shape (2, 3, 3); the angles (dphi_i, dtheta_i) are in ``self.angles``.
        """
        t = np.asarray(tau, float)
        ts = np.asarray(tau_s, float)
        rd = np.asarray(r_feet_d, float)
        out = np.empty((2, 3, 3))
        for i in range(2):
            act = bool(np.asarray(in_contact)[i])
            for ax in range(2):
                self.angles[i, ax] = self._c[i][ax].step(t[i, ax], ts[i, ax], active=act)
            out[i] = rpy_matrix(self.angles[i, 0], self.angles[i, 1], 0.0) @ rd[i]
        return out
