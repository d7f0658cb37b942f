"""Body roll/pitch from a 3-axis accelerometer and three gyros by an extended Kalman filter
(seed 001, Sec. III-A: "body posture estimated by Kalman filter which handles gyros and
acceleration sensors"; the paper gives no filter details — this design is bipedlab's)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bipedlab._constants import GRAVITY
from bipedlab._errors import ParameterError
from bipedlab._params import check_range


@dataclass(frozen=True)
class AttitudeKalmanParams:
    """Noise model of :class:`AttitudeKalman`.

    Attributes:
        gyro_noise: gyro white-noise density [rad/s/sqrt(Hz)], > 0 (process noise of the
            angles: variance ``gyro_noise**2 * dt`` per tick).
        gyro_bias_walk: gyro bias random-walk density [rad/s/sqrt(s)], >= 0 (0 with
            ``estimate_bias`` keeps the bias estimate converging but never wandering).
        accel_angle_noise: standard deviation of the roll/pitch read from the accelerometer
            per tick [rad], > 0. It must cover the walking accelerations (a 0.35 m/s^2 sway
            tilts the gravity reading by 2 deg), not only the sensor noise.
        accel_gate: norm deviation scale [m/s^2], > 0: the accelerometer variance is
            multiplied by ``1 + ((|a| - g) / accel_gate)**2`` so impacts count little.
        initial_angle_std: prior std of roll and pitch at reset [rad], > 0.
        initial_bias_std: prior std of each gyro bias at reset [rad/s], >= 0.
        estimate_bias: whether the three gyro biases are states.
        g: gravity [m/s^2], > 0.
    """

    gyro_noise: float = 1e-3
    gyro_bias_walk: float = 1e-4
    accel_angle_noise: float = 0.05
    accel_gate: float = 1.0
    initial_angle_std: float = 0.1
    initial_bias_std: float = 0.02
    estimate_bias: bool = True
    g: float = GRAVITY

    def __post_init__(self) -> None:
        check_range("gyro_noise", self.gyro_noise, 0.0, 10.0, lo_open=True, unit="rad/s/sqrt(Hz)")
        check_range("gyro_bias_walk", self.gyro_bias_walk, 0.0, 1.0, unit="rad/s/sqrt(s)")
        check_range(
            "accel_angle_noise", self.accel_angle_noise, 0.0, 10.0, lo_open=True, unit="rad"
        )
        check_range("accel_gate", self.accel_gate, 0.0, 100.0, lo_open=True, unit="m/s^2")
        check_range(
            "initial_angle_std", self.initial_angle_std, 0.0, 10.0, lo_open=True, unit="rad"
        )
        check_range("initial_bias_std", self.initial_bias_std, 0.0, 10.0, unit="rad/s")
        check_range("g", self.g, 0.0, 100.0, lo_open=True, unit="m/s^2")
        if not isinstance(self.estimate_bias, bool):
            raise ParameterError("estimate_bias", "True or False", self.estimate_bias)


def accel_tilt(accel: Any) -> tuple[float, float]:
    """Roll and pitch [rad] that make gravity read as ``accel`` (body frame, proper
    acceleration: ``+g`` along body z when level and at rest, as a MuJoCo accelerometer)."""
    ax, ay, az = (float(v) for v in accel)
    return math.atan2(ay, az), math.atan2(-ax, math.hypot(ay, az))


def _vec3(v: Any, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ParameterError(name, "a finite 3-vector", v)
    return a


class AttitudeKalman:
    """Extended Kalman filter for body roll and pitch (and gyro biases).

    State ``[roll, pitch, b_x, b_y, b_z]``. Prediction integrates the Euler-angle rates of the
    bias-corrected gyro reading ``w = gyro - b`` (RPY convention ``Rz Ry Rx``)::

        roll'  = w_x + sin(roll) tan(pitch) w_y + cos(roll) tan(pitch) w_z
        pitch' = cos(roll) w_y - sin(roll) w_z

    and the update uses the roll/pitch that make gravity read as the accelerometer does. Yaw
    is not observable and not estimated (seed 001 neglects it too).

    Args:
        params: Noise parameters (default :class:`AttitudeKalmanParams`).

    Example:
        >>> kf = AttitudeKalman()
        >>> roll, pitch = kf.step([0.0, 0.0, 0.0], [0.0, 0.0, 9.81], 0.005)
    """

    def __init__(self, params: AttitudeKalmanParams | None = None) -> None:
        self.params = params or AttitudeKalmanParams()
        self.reset()

    def reset(
        self, roll: float | None = None, pitch: float | None = None, gyro_bias: Any = None
    ) -> None:
        """Forget the state. Unset angles are taken from the first accelerometer reading.

        Args:
            roll: Initial roll [rad], or None.
            pitch: Initial pitch [rad], or None.
            gyro_bias: Initial bias estimate (3,) [rad/s], or None for zeros.
        """
        p = self.params
        self._x = np.zeros(5)
        self._init = {"roll": roll, "pitch": pitch}
        self._started = False
        if gyro_bias is not None:
            self._x[2:] = _vec3(gyro_bias, "gyro_bias")
        nb = 3 if p.estimate_bias else 0
        self._P = np.diag(
            [p.initial_angle_std**2] * 2 + [p.initial_bias_std**2] * nb + [0.0] * (3 - nb)
        )

    @property
    def roll(self) -> float:
        """Current roll estimate [rad]."""
        return float(self._x[0])

    @property
    def pitch(self) -> float:
        """Current pitch estimate [rad]."""
        return float(self._x[1])

    @property
    def gyro_bias(self) -> np.ndarray:
        """Current gyro bias estimate (3,) [rad/s]."""
        return self._x[2:].copy()

    @property
    def covariance(self) -> np.ndarray:
        """State covariance (5, 5)."""
        return self._P.copy()

    def step(self, gyro: Any, accel: Any, dt: float) -> tuple[float, float]:
        """One tick: predict with the gyros over ``dt``, correct with the accelerometer.

        Args:
            gyro: Body angular velocity reading (3,) [rad/s].
            accel: Accelerometer reading (3,) [m/s^2], proper acceleration in the body frame.
            dt: Time since the previous tick [s], > 0.

        Returns:
            ``(roll, pitch)`` [rad].
        """
        w_meas = _vec3(gyro, "gyro")
        a = _vec3(accel, "accel")
        check_range("dt", dt, 0.0, 1.0, lo_open=True, unit="s")
        p = self.params
        x, P = self._x, self._P
        roll_a, pitch_a = accel_tilt(a)
        if not self._started:
            x[0] = roll_a if self._init["roll"] is None else float(self._init["roll"])
            x[1] = pitch_a if self._init["pitch"] is None else float(self._init["pitch"])
            self._started = True
        # --- predict
        r, th = x[0], x[1]
        w = w_meas - x[2:]
        sr, cr = math.sin(r), math.cos(r)
        ct = math.cos(th)
        tt = math.tan(th)
        E = np.array([[1.0, sr * tt, cr * tt], [0.0, cr, -sr]])
        rate = E @ w
        F = np.eye(5)
        F[0, 0] += dt * (cr * tt * w[1] - sr * tt * w[2])
        F[0, 1] += dt * (sr * w[1] + cr * w[2]) / (ct * ct)
        F[1, 0] += dt * (-sr * w[1] - cr * w[2])
        if p.estimate_bias:
            F[:2, 2:] = -dt * E
        x[:2] += dt * rate
        Q = np.zeros((5, 5))
        Q[:2, :2] = (p.gyro_noise**2 * dt) * (E @ E.T)
        if p.estimate_bias:
            Q[2:, 2:] = np.eye(3) * (p.gyro_bias_walk**2 * dt)
            x[2:] = x[2:]  # random walk: mean unchanged
        P[:] = F @ P @ F.T + Q
        # --- update with the accelerometer tilt
        dev = (float(np.linalg.norm(a)) - p.g) / p.accel_gate
        Rm = (p.accel_angle_noise**2) * (1.0 + dev * dev)
        innov = np.array([roll_a - x[0], pitch_a - x[1]])
        innov[0] = (innov[0] + math.pi) % (2 * math.pi) - math.pi
        S = P[:2, :2] + Rm * np.eye(2)
        K = P[:, :2] @ np.linalg.inv(S)
        x += K @ innov
        IKH = np.eye(5)
        IKH[:, :2] -= K
        P[:] = IKH @ P @ IKH.T + Rm * (K @ K.T)  # Joseph form: stays symmetric positive
        return float(x[0]), float(x[1])
