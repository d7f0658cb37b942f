"""Body posture control of seed 001 eqs. (12)-(16).

::

    d2(dphi)/dt2   = k_B (phi_d - phi)     + d_B (omega_x_d - omega_x)     (12)
    d2(dtheta)/dt2 = k_B (theta_d - theta) + d_B (omega_y_d - omega_y)     (13)
    R_B^s = R_rpy(dphi, dtheta, 0) R_B^d                                   (14), (15)
    p_B^s = p_B^in + R_B^d c - R_B^s c                                     (16)

integrated twice per tick with semi-implicit (symplectic) Euler: ``rate += dt * acc;
angle += dt * rate``. With ideal actuation (phi = phi_0 + dphi, omega_x = d(dphi)/dt) the loop
is ``s^2 + d_B s + k_B``: stable for k_B, d_B > 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bipedlab._params import check_range
from bipedlab._typing import FloatArray
from bipedlab.control._rotation import rpy_matrix

__all__ = ["BodyPostureController", "BodyPostureParams", "body_pose"]


@dataclass(frozen=True)
class BodyPostureParams:
    """Parameters of :class:`BodyPostureController`.

    Fields:
        dt: servo period [s], > 0.
        k_B: angle gain [1/s^2], > 0.
        d_B: rate gain [1/s], > 0.
        max_angle_rad: largest |dphi|, |dtheta| [rad], in (0, pi/2).
    """

    dt: float
    k_B: float
    d_B: float
    max_angle_rad: float = 0.3

    def __post_init__(self) -> None:
        check_range("dt", self.dt, 0.0, lo_open=True, unit="s")
        check_range("k_B", self.k_B, 0.0, lo_open=True, unit="1/s^2")
        check_range("d_B", self.d_B, 0.0, lo_open=True, unit="1/s")
        check_range(
            "max_angle_rad",
            self.max_angle_rad,
            0.0,
            math.pi / 2,
            lo_open=True,
            hi_open=True,
            unit="rad",
        )

    @classmethod
    def designed(
        cls, dt: float, *, natural_frequency_hz: float = 2.0, damping_ratio: float = 1.0
    ) -> BodyPostureParams:
        """Gains for the loop ``s^2 + d_B s + k_B`` with the given natural frequency and damping
        (seed 001 gives no values; docs/control.md): k_B = w_n^2, d_B = 2 zeta w_n."""
        fn = check_range("natural_frequency_hz", natural_frequency_hz, 0.0, lo_open=True, unit="Hz")
        z = check_range("damping_ratio", damping_ratio, 0.0, lo_open=True)
        wn = 2.0 * math.pi * fn
        return cls(dt=dt, k_B=wn * wn, d_B=2.0 * z * wn)


def body_pose(
    r_b_d: FloatArray,
    c_bar: FloatArray,
    dphi: float,
    dtheta: float,
    p_b_in: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Eqs. (14)-(16): (p_B^s, R_B^s) from R_B^d, the body CoM c in the base frame and the
    additional rotation; ``p_B^in`` defaults to the origin (seed 001 section III-B)."""
    rd = np.asarray(r_b_d, dtype=float)
    c = np.asarray(c_bar, dtype=float)
    rs = rpy_matrix(dphi, dtheta, 0.0) @ rd
    p_in = np.zeros(3) if p_b_in is None else np.asarray(p_b_in, dtype=float)
    return p_in + rd @ c - rs @ c, rs


class BodyPostureController:
    """Eqs. (12)-(13) double-integrated per tick.

    Args:
        params: The :class:`BodyPostureParams`.
    """

    def __init__(self, params: BodyPostureParams) -> None:
        self.params = params
        self.reset()

    def reset(self) -> None:
        """Additional rotation and its rate to zero."""
        self.angles = np.zeros(2)  # (dphi, dtheta) [rad]
        self.rates = np.zeros(2)  # their rates [rad/s]
        self.accel = np.zeros(2)

    def step(
        self, rp: FloatArray, rp_d: FloatArray, gyro: FloatArray, gyro_d: FloatArray
    ) -> FloatArray:
        """One tick.

        Args:
            rp: estimated body (roll, pitch) [rad].
            rp_d: pattern (roll, pitch) [rad].
            gyro: measured body angular velocity (x, y) [rad/s].
            gyro_d: pattern body angular velocity (x, y) [rad/s].

        Returns:
            (dphi, dtheta) [rad].
        """
        p = self.params
        acc = p.k_B * (np.asarray(rp_d, float) - np.asarray(rp, float)) + p.d_B * (
            np.asarray(gyro_d, float) - np.asarray(gyro, float)
        )
        self.accel = acc
        self.rates = self.rates + p.dt * acc
        new = self.angles + p.dt * self.rates
        clipped = np.clip(new, -p.max_angle_rad, p.max_angle_rad)
        self.rates = np.where(clipped != new, 0.0, self.rates)
        self.angles = clipped
        return self.angles.copy()
