"""Body posture control of seed 001 eqs. (12)-(16).

::

    d2(dphi)/dt2   = k_B (phi_d - phi)     + d_B (omega_x_d - omega_x)     (12)
    d2(dtheta)/dt2 = k_B (theta_d - theta) + d_B (omega_y_d - omega_y)     (13)
    R_B^s = R_rpy(dphi, dtheta, 0) R_B^d                                   (14), (15)
    p_B^s = p_B^in + R_B^d c - R_B^s c                                     (16)

integrated twice per tick with semi-implicit (symplectic) Euler: ``rate += dt * acc;
angle += dt * rate``. With ideal actuation (phi = phi_0 + dphi, omega_x = d(dphi)/dt) the loop
is ``s^2 + d_B s + k_B``: stable for k_B, d_B > 0.

Optional slow integral action (not in seed 001, docs/running.md "Fourth round"): an angle
offset ``I`` with ``dI/dt = w_I (angle_d - angle)``, ``w_I = 2 pi integral_hz``, clipped to
``+-max_integral_rad`` (anti-windup), is added to the output angles. With the fast loop's
angle reaching the body one to one, the offset removes a steady error as a first-order lag of
bandwidth ``integral_hz`` (time constant ``1 / w_I``). Off (``integral_hz = 0``) by default.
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
        integral_hz: bandwidth of the integral action [Hz], in [0, 1]; 0 = off.
        max_integral_rad: bound of the integral's angle offset (anti-windup) [rad], in
            (0, max_angle_rad].
    """

    dt: float
    k_B: float
    d_B: float
    max_angle_rad: float = 0.3
    integral_hz: float = 0.0
    max_integral_rad: float = 0.05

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
        check_range("integral_hz", self.integral_hz, 0.0, 1.0, unit="Hz")
        check_range(
            "max_integral_rad",
            self.max_integral_rad,
            0.0,
            self.max_angle_rad,
            lo_open=True,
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
        """Additional rotation, its rate and the integral's offset to zero."""
        self.angles = np.zeros(2)  # (dphi, dtheta) [rad], the double integrator's
        self.integral = np.zeros(2)  # integral action's offset (roll, pitch) [rad]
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
            (dphi, dtheta) [rad], the integral's offset included.
        """
        p = self.params
        err = np.asarray(rp_d, float) - np.asarray(rp, float)
        acc = p.k_B * err + p.d_B * (np.asarray(gyro_d, float) - np.asarray(gyro, float))
        self.accel = acc
        self.rates = self.rates + p.dt * acc
        new = self.angles + p.dt * self.rates
        clipped: FloatArray = np.clip(new, -p.max_angle_rad, p.max_angle_rad)
        self.rates = np.where(clipped != new, 0.0, self.rates)
        self.angles = clipped
        if p.integral_hz == 0.0:
            return self.angles.copy()
        w_i = 2.0 * math.pi * p.integral_hz
        lim = p.max_integral_rad
        self.integral = np.clip(self.integral + p.dt * w_i * err, -lim, lim)
        out: FloatArray = np.clip(self.angles + self.integral, -p.max_angle_rad, p.max_angle_rad)
        return out
