"""Fall criterion, torso tilt, yaw and lateral drift (second-pass definitions, docs/running.md)
on synthetic series whose crossings are known by construction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bipedlab._errors import ParameterError
from bipedlab.experiments._body_motion import (
    FallCriterion,
    fall_index,
    fall_part,
    lateral_drift,
    tilt,
    yaw_drift,
)

H0 = 0.604  # hrp2lr standing CoM height [m]
CRIT = FallCriterion(standing_com_height_m=H0)


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def test_tilt_is_the_angle_of_the_body_z_axis_from_vertical_for_any_yaw():
    rng = np.random.default_rng(1)
    roll, pitch, yaw = rng.uniform(-0.6, 0.6, (3, 20))
    want = [
        math.acos(np.clip((_rz(y) @ _ry(p) @ _rx(r))[2, 2], -1, 1))
        for r, p, y in zip(roll, pitch, yaw, strict=True)
    ]
    # same formula up to rounding of the matrix products: 1e-12 rad
    np.testing.assert_allclose(tilt(roll, pitch), want, atol=1e-12)
    assert tilt(np.array([0.3]), np.array([0.0]))[0] == pytest.approx(0.3, abs=1e-15)


def test_fall_at_the_first_sample_above_20_degrees():
    t = np.radians(np.arange(0.0, 30.0, 0.5))  # 20 deg exactly at sample 40: not above
    k = fall_index(t, np.full(t.size, 0.55), CRIT)
    assert (k.k, k.reason) == (41, "tilt")


def test_fall_when_the_com_drops_below_three_quarters_of_standing():
    z = 0.6005 - 0.001 * np.arange(200)  # 0.75 h0 = 0.453 m: 0.4535 at 147, 0.4525 at 148
    k = fall_index(np.zeros(z.size), z, CRIT)
    assert (k.k, k.reason) == (148, "com_height")


def test_the_designed_running_motion_is_not_a_fall():
    """Designed tilt within 6 deg and the designed CoM dip to 0.90 h0 (docs/running.md)."""
    s = np.linspace(0.0, 20.0 * np.pi, 1000)
    t = np.radians(6.0) * np.abs(np.sin(s))
    z = H0 * (0.95 + 0.05 * np.cos(s))
    assert fall_index(t, z, CRIT) is None


def test_non_finite_state_is_a_fall():
    z = np.full(10, 0.6)
    z[6] = np.nan
    assert fall_index(np.zeros(10), z, CRIT).__dict__ == {"k": 6, "reason": "non_finite"}


def test_fall_part_start_running_stop():
    assert [fall_part(k, 10, 20) for k in (None, 9, 10, 19, 20)] == [
        "none",
        "start",
        "running",
        "running",
        "stop",
    ]


def test_yaw_drift_unwraps_across_pi():
    yaw = np.linspace(3.0, 3.3, 31)
    wrapped = (yaw + np.pi) % (2 * np.pi) - np.pi  # crosses +pi -> -pi at 3.1416
    d, m = yaw_drift(wrapped, 0, 31)
    # 0.3 rad in degrees, up to rounding of the wrap and unwrap: 1e-9 deg
    assert d == pytest.approx(math.degrees(0.3), abs=1e-9)
    assert m == pytest.approx(math.degrees(0.3), abs=1e-9)
    d, m = yaw_drift(np.r_[0.0, 0.2, -0.1], 0, 3)
    assert (d, m) == pytest.approx((math.degrees(-0.1), math.degrees(0.2)), abs=1e-12)


def test_lateral_drift_subtracts_the_designed_sway():
    k = np.arange(100)
    sway = 0.04 * np.sin(2 * np.pi * k / 24.0)
    y = sway + 0.001 * k  # 1 mm per sample sideways on top of the designed sway
    d, m = lateral_drift(y, sway, 10, 60)
    # drift over samples 10 .. 59: 49 mm; rounding of the sines only: 1e-12 m
    assert (d, m) == pytest.approx((0.049, 0.049), abs=1e-12)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: FallCriterion(standing_com_height_m=0.0), "standing_com_height_m"),
        (lambda: FallCriterion(standing_com_height_m=H0, tilt_limit_deg=0.0), "tilt_limit_deg"),
        (lambda: FallCriterion(standing_com_height_m=H0, com_height_ratio=1.0), "com_height_ratio"),
        (lambda: fall_index(np.zeros(3), np.zeros(4), CRIT), "com_z"),
        (lambda: fall_index(np.zeros((3, 2)), np.zeros(3), CRIT), "tilt_rad"),
        (lambda: tilt(np.zeros(3), np.zeros(2)), "pitch"),
        (lambda: fall_part(5, 10, 9), "k_run_end"),
        (lambda: yaw_drift(np.zeros(5), 3, 3), "k1"),
        (lambda: yaw_drift(np.zeros(5), 5, 6), "k0"),
        (lambda: yaw_drift(np.r_[0.0, np.nan, 0.0], 0, 3), "yaw"),
        (lambda: lateral_drift(np.zeros(5), np.zeros(4), 0, 5), "y_design"),
    ],
)
def test_bad_input_raises_a_parameter_error_naming_the_argument(call, name):
    with pytest.raises(ParameterError) as e:
        call()
    assert e.value.name == name
