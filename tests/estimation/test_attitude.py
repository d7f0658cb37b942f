"""Kalman attitude estimator against a synthetic walking-like ground truth."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bipedlab import ParameterError
from bipedlab.estimation import AttitudeKalman, AttitudeKalmanParams, accel_tilt
from bipedlab.kinematics import rot_z, rpy_to_matrix

DT = 0.005
BIAS = np.array([0.01, -0.008, 0.004])  # gyro biases [rad/s] (~0.5 deg/s, uncalibrated MEMS)


def _walk_imu(seed: int, duration: float = 20.0):
    """Synthetic IMU of a walking body: roll sway 3 deg at the stride period (1.5 s), pitch
    2 deg at the step period plus 1 deg lean, slow yaw; CoM accelerations of a 2 cm lateral
    sway, 0.2 m/s^2 fore-aft and 0.3 m/s^2 vertical; gyro noise 0.003 rad/s and accel noise
    0.05 m/s^2 per sample, constant gyro bias."""
    rng = np.random.default_rng(seed)
    n = int(round(duration / DT))
    t = np.arange(n) * DT
    ws, wp = 2 * np.pi / 1.5, 2 * np.pi / 0.75
    roll = math.radians(3) * np.sin(ws * t)
    pitch = math.radians(2) * np.sin(wp * t) + math.radians(1)
    yaw = 0.1 * t
    droll = math.radians(3) * ws * np.cos(ws * t)
    dpitch = math.radians(2) * wp * np.cos(wp * t)
    acc = np.column_stack(
        [0.2 * np.sin(2 * ws * t), 0.02 * ws**2 * np.sin(ws * t), 0.3 * np.sin(4 * ws * t)]
    )
    gyro = np.empty((n, 3))
    accel = np.empty((n, 3))
    for k in range(n):
        R = rpy_to_matrix(roll[k], pitch[k], yaw[k])
        # world angular velocity of R = Rz(yaw) Ry(pitch) Rx(roll)
        w_world = (
            np.array([0.0, 0.0, 0.1])
            + rot_z(yaw[k]) @ np.array([0.0, dpitch[k], 0.0])
            + R @ np.array([droll[k], 0.0, 0.0])
        )
        gyro[k] = R.T @ w_world + BIAS + rng.normal(0.0, 0.003, 3)
        accel[k] = R.T @ (acc[k] + [0.0, 0.0, 9.81]) + rng.normal(0.0, 0.05, 3)
    return t, np.column_stack([roll, pitch]), gyro, accel


def test_kalman_tracks_walking_attitude_within_1deg() -> None:
    t, truth, gyro, accel = _walk_imu(seed=1)
    kf = AttitudeKalman()
    est = np.array([kf.step(g, a, DT) for g, a in zip(gyro, accel, strict=True)])
    err = np.degrees(np.abs(est - truth))
    settled = t >= 3.0  # the gyro biases (unknown at start) take ~3 s to be learned
    # issue 3: within 1 deg during walking (max seen 0.79 deg roll, 0.51 deg pitch after 3 s;
    # RMS 0.18 deg)
    assert err[settled].max() < 1.0
    # the accelerometer alone is fooled by the walking accelerations (~3 deg here) ...
    acc_only = np.degrees(np.abs(np.array([accel_tilt(a) for a in accel]) - truth))
    assert acc_only[settled].max() > 2.0
    # ... and gyro integration alone drifts with the bias (0.5 deg/s -> >5 deg in 20 s)
    gyro_roll = truth[0, 0] + np.cumsum(gyro[:, 0]) * DT
    assert abs(math.degrees(gyro_roll[-1] - truth[-1, 0])) > 5.0
    # the biases of the two tilting axes are learned to ~10 %
    np.testing.assert_allclose(kf.gyro_bias[:2], BIAS[:2], atol=1.5e-3)


def test_kalman_converges_from_wrong_initial_attitude() -> None:
    kf = AttitudeKalman(AttitudeKalmanParams(accel_angle_noise=0.02))
    kf.reset(roll=0.3, pitch=-0.2)  # 17 and -11 deg off; robot actually level and still
    for _ in range(int(10.0 / DT)):
        roll, pitch = kf.step([0.0, 0.0, 0.0], [0.0, 0.0, 9.81], DT)
    # 10 s of a perfect level reading: residual well below 0.1 deg
    assert abs(math.degrees(roll)) < 0.1 and abs(math.degrees(pitch)) < 0.1


def test_kalman_sign_convention_and_reset() -> None:
    # body rolled +0.2 rad: gravity reads +y component (R^T [0,0,g] = g [0, sin r, cos r])
    a = np.array([0.0, 9.81 * math.sin(0.2), 9.81 * math.cos(0.2)])
    kf = AttitudeKalman()
    r, p = kf.step([0.0, 0.0, 0.0], a, DT)
    assert r == pytest.approx(0.2, abs=1e-9) and p == pytest.approx(0.0, abs=1e-9)
    # positive pitch: nose down, gravity reads -x
    r, p = accel_tilt([-9.81 * math.sin(0.1), 0.0, 9.81 * math.cos(0.1)])
    assert p == pytest.approx(0.1, abs=1e-12)
    # reset forgets: the same input sequence gives the same output
    _, _, gyro, accel = _walk_imu(seed=2, duration=1.0)
    kf.reset()
    out1 = [kf.step(g, a_, DT) for g, a_ in zip(gyro, accel, strict=True)]
    kf.reset()
    out2 = [kf.step(g, a_, DT) for g, a_ in zip(gyro, accel, strict=True)]
    assert out1 == out2
    with pytest.raises(ParameterError, match="gyro_noise"):
        AttitudeKalmanParams(gyro_noise=0.0)
    with pytest.raises(ParameterError, match="dt"):
        kf.step([0, 0, 0], [0, 0, 9.81], 0.0)
